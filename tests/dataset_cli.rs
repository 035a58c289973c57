//! `fisx dataset ...` end to end: generate, check, show, import, and atomicity.

mod common;
use common::*;
use std::fs;
use std::path::Path;

fn small_lab(dir: &Path) {
    ok(dir, &["dataset", "generate", "--preset", "lab", "--out", "lab", "--trajectories", "2", "--test", "1"]);
}

#[test]
fn generate_is_deterministic_and_checks_clean() {
    let d = tempfile::tempdir().unwrap();
    small_lab(d.path());
    let out = ok(d.path(), &["dataset", "check", "lab"]);
    assert!(out.contains("0 problems"), "{out}");
    ok(d.path(), &["dataset", "generate", "--preset", "lab", "--out", "again", "--trajectories", "2", "--test", "1"]);
    let a = fisx::data::format::Manifest::read(&d.path().join("lab")).unwrap();
    let b = fisx::data::format::Manifest::read(&d.path().join("again")).unwrap();
    assert_eq!(a.checksum, b.checksum, "same seed, same bytes");
    assert_eq!(a.counts.train_trajectories, 7);
    assert_eq!(a.counts.test_trajectories, 7);
    let c = ok(
        d.path(),
        &[
            "dataset",
            "generate",
            "--preset",
            "lab",
            "--out",
            "other",
            "--trajectories",
            "2",
            "--test",
            "1",
            "--seed",
            "2",
        ],
    );
    assert!(c.contains("expert succeeded"));
    let other = fisx::data::format::Manifest::read(&d.path().join("other")).unwrap();
    assert_ne!(a.checksum, other.checksum, "another seed, other data");
}

#[test]
fn round_trip_through_the_loader() {
    let d = tempfile::tempdir().unwrap();
    ok(d.path(), &["dataset", "generate", "--preset", "sim", "--out", "sim", "--trajectories", "2", "--test", "1"]);
    let ds = fisx::data::Dataset::load(&d.path().join("sim")).unwrap();
    assert_eq!(ds.train.len(), 2);
    assert_eq!(ds.test.len(), 2);
    let frames: usize = ds.train.iter().chain(&ds.test).map(|t| t.len()).sum();
    assert_eq!(frames, ds.manifest.counts.train_frames + ds.manifest.counts.test_frames);
    assert!(ds.train.iter().all(|t| t.target == "barrel" && t.obstacle != "none"));
    // Sequences: actions are the pose differences in the robot frame.
    let mut s = fisx::data::SequenceSampler::new(&ds, fisx::data::Split::Train, 5, 10, 7).unwrap();
    let b = s.next_batch(&ds, 3);
    assert_eq!(b.frames.len(), 5 * 3 * 3 * 64 * 64);
    assert_eq!(b.actions.len(), 4 * 3 * 3);
    assert!(b.frames.iter().all(|v| (0.0..=1.0).contains(v)));
    // The expert drives forward: dx of a 10-frame step is positive and about 0.1 m.
    for t in 0..4 {
        for k in 0..3 {
            let dx = b.actions_at(t)[k * 3];
            assert!(dx > 0.0 && dx < 0.3, "dx {dx}");
        }
    }
    let mut s2 = fisx::data::SequenceSampler::new(&ds, fisx::data::Split::Train, 5, 10, 7).unwrap();
    assert_eq!(s2.next_batch(&ds, 3).frames, b.frames, "seeded sampling is deterministic");
}

#[test]
fn check_finds_truncated_missing_and_bad_rows() {
    let d = tempfile::tempdir().unwrap();
    small_lab(d.path());
    let traj = d.path().join("lab/train/000000");
    // Truncate one frame, delete another, and break a CSV row.
    let f3 = traj.join("frame000003.png");
    let bytes = fs::read(&f3).unwrap();
    fs::write(&f3, &bytes[..bytes.len() / 2]).unwrap();
    fs::remove_file(traj.join("frame000005.png")).unwrap();
    let csv = d.path().join("lab/train/000001/poses.csv");
    let text = fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    lines[4] = "3,1.0,inf,0.0,cone,none".into();
    fs::write(&csv, lines.join("\n") + "\n").unwrap();
    let o = run(d.path(), &["dataset", "check", "lab"]);
    let out = stdout(&o);
    assert!(!o.status.success());
    assert!(out.contains("frame000003.png: corrupt or truncated image"), "{out}");
    assert!(out.contains("frame000005.png: missing"), "{out}");
    assert!(out.contains("000001/poses.csv:5: y is not finite (inf)"), "{out}");
    assert!(out.contains("checksum mismatch"), "{out}");
}

#[test]
fn show_writes_a_picture() {
    let d = tempfile::tempdir().unwrap();
    small_lab(d.path());
    ok(d.path(), &["dataset", "show", "lab", "--out", "sheet.png"]);
    let img = image::open(d.path().join("sheet.png")).unwrap().to_rgb8();
    assert!(img.width() > 1000 && img.height() > 500);
    let distinct: std::collections::HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(distinct.len() > 1000, "a contact sheet has many colours, got {}", distinct.len());
}

#[test]
fn generation_never_clobbers_or_leaves_half_datasets() {
    let d = tempfile::tempdir().unwrap();
    small_lab(d.path());
    let before = fs::read_to_string(d.path().join("lab/dataset.toml")).unwrap();
    let o = run(d.path(), &["dataset", "generate", "--preset", "lab", "--out", "lab", "--trajectories", "2"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("lab already exists; pass --force"), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(d.path().join("lab/dataset.toml")).unwrap(), before);
    // Kill a generation half-way: the final folder must not appear.
    let mut child = fisx()
        .current_dir(d.path())
        .args(["dataset", "generate", "--preset", "sim", "--out", "big", "--trajectories", "40"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!d.path().join("big").exists(), "an interrupted generation left a dataset behind");
    // The next run cleans the leftovers and completes.
    ok(d.path(), &["dataset", "generate", "--preset", "sim", "--out", "big", "--trajectories", "2", "--test", "1"]);
    let leftovers: Vec<_> = fs::read_dir(d.path())
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(".big."))
        .collect();
    assert!(leftovers.is_empty(), "temporary folders left: {leftovers:?}");
    ok(d.path(), &["dataset", "check", "big"]);
}

/// Writes a run in the paper's odometry format: 9 lines per frame.
fn odometry(poses: &[(f32, f32, f32)]) -> String {
    let mut s = String::new();
    for (x, y, yaw) in poses {
        let (qz, qw) = ((yaw / 2.0).sin(), (yaw / 2.0).cos());
        s.push_str(&format!(
            "position: \n  x: {x}\n  y: {y}\n  z: 0.0\norientation: \n  x: 0.0\n  y: 0.0\n  z: {qz}\n  w: {qw}\n"
        ));
    }
    s
}

fn write_jpeg(path: &Path, shade: u8) {
    let img = image::RgbImage::from_fn(64, 64, |x, y| image::Rgb([shade, (x * 4) as u8, (y * 4) as u8]));
    img.save(path).unwrap();
}

#[test]
fn import_of_the_paper_lab_layout() {
    let d = tempfile::tempdir().unwrap();
    let src = d.path().join("fis");
    for (split, run, n) in [("train", "run1", 34), ("train", "run2", 12), ("test", "run3", 33)] {
        let dir = src.join(split).join("cone").join(run);
        fs::create_dir_all(&dir).unwrap();
        let poses: Vec<(f32, f32, f32)> = (0..n).map(|i| (i as f32 * 0.03, 1.0, 0.01 * i as f32)).collect();
        for i in 0..n {
            write_jpeg(&dir.join(format!("frame{i:06}.jpg")), (i * 5) as u8);
        }
        fs::write(dir.join(format!("{run}_zed_odom.txt")), odometry(&poses)).unwrap();
    }
    let out = ok(d.path(), &["dataset", "import", "--layout", "fis-lab", "fis", "--out", "imported"]);
    // run2 has 13 files: skipped like the official loader does.
    assert!(out.contains("1 train / 1 test trajectories, 67 frames"), "{out}");
    ok(d.path(), &["dataset", "check", "imported"]);
    let ds = fisx::data::Dataset::load(&d.path().join("imported")).unwrap();
    let p = ds.train[0].poses[10];
    assert!((p.x - 0.3).abs() < 1e-5 && (p.y - 1.0).abs() < 1e-6 && (p.theta - 0.1).abs() < 1e-5, "{p:?}");
    assert_eq!(ds.train[0].target, "cone");
    // Misaligned odometry names the file and the line.
    let odom = src.join("train/cone/run1/run1_zed_odom.txt");
    let text = fs::read_to_string(&odom).unwrap();
    let broken: Vec<&str> = text.lines().enumerate().filter(|(i, _)| *i != 3).map(|(_, l)| l).collect();
    fs::write(&odom, broken.join("\n")).unwrap();
    let o = run(d.path(), &["dataset", "import", "--layout", "fis-lab", "fis", "--out", "imported2"]);
    assert!(!o.status.success());
    // The deleted line is line 4 (`z` of frame 0's position): reported there, not at the end.
    assert!(stderr(&o).contains("run1_zed_odom.txt:4: expected `z:`"), "{}", stderr(&o));
    assert!(!d.path().join("imported2").exists());
    // An extra pose after the last frame is an error naming the counts and its first line.
    let mut extra = text.clone();
    extra.push_str(&odometry(&[(9.0, 9.0, 0.0)]));
    fs::write(&odom, extra).unwrap();
    let o = run(d.path(), &["dataset", "import", "--layout", "fis-lab", "fis", "--out", "imported2"]);
    let e = stderr(&o);
    assert!(e.contains("run1_zed_odom.txt:307: 35 poses for 34 frames"), "{e}");
    assert!(!d.path().join("imported2").exists());
}

#[test]
fn import_of_the_paper_gazebo_layout() {
    let d = tempfile::tempdir().unwrap();
    let src = d.path().join("gz");
    for (split, obs, run) in [("train", "obs1", "run1"), ("train", "obs0", "run9"), ("test", "obs2", "run2")] {
        let dir = src.join(split).join(obs).join(run);
        fs::create_dir_all(dir.join("rgb")).unwrap();
        let poses: Vec<(f32, f32, f32)> = (0..20).map(|i| (0.0, i as f32 * 0.02, 1.5)).collect();
        for i in 0..20 {
            write_jpeg(&dir.join("rgb").join(format!("frame{i:06}.jpg")), 100);
        }
        fs::write(dir.join(format!("{run}_odom.txt")), odometry(&poses)).unwrap();
    }
    // A gap in the frames is an error naming the missing file.
    fs::remove_file(src.join("test/obs2/run2/rgb/frame000007.jpg")).unwrap();
    let o = run(d.path(), &["dataset", "import", "--layout", "fis-gazebo", "gz", "--out", "g"]);
    assert!(stderr(&o).contains("frame000007.jpg is missing"), "{}", stderr(&o));
    write_jpeg(&src.join("test/obs2/run2/rgb/frame000007.jpg"), 100);
    let out = ok(d.path(), &["dataset", "import", "--layout", "fis-gazebo", "gz", "--out", "g"]);
    assert!(out.contains("1 train / 1 test trajectories, 40 frames"), "obs0 is skipped: {out}");
    let ds = fisx::data::Dataset::load(&d.path().join("g")).unwrap();
    assert_eq!(ds.train[0].obstacle, "obs1");
}
