//! Faults a real machine and a real user produce, each run through the real binary: the run
//! must fail or refuse with a message saying why, and nothing that finished may change.

mod common;
#[path = "common/runs.rs"]
mod runs;
use common::*;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

extern "C" {
    fn kill(pid: i32, sig: i32) -> i32;
}

const SIGKILL: i32 = 9;

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap_or_else(|_| "null".into())).unwrap_or_default()
}

/// A sweep of behavioral cloning on a tiny lab dataset; `steps` sets how long the run trains.
fn spec(dataset: &str, steps: u64) -> String {
    format!(
        r#"name = "f"
seeds = [1]
{dataset}
[defaults.train]
steps = {steps}
batch = 8
log_every = 5
eval_every = 1000
eval_batches = 1
checkpoint_every = 20
[defaults.trunk]
nf = 8
[defaults.eval]
trials_per_class = 1
classes = ["cone"]
dtw_placements = 1
distractor_placements = 0
candidates = {{ count = 4 }}
[variants.bc]
kind = "bc"
"#
    )
}

const GENERATED: &str = "[datasets.lab]\npreset = \"lab\"\ntrajectories = 2\ntest = 1";

/// The run folder of a kind in a sweep's runs folder, once its config is written.
fn find_run(root: &Path, kind: &str) -> Option<PathBuf> {
    fs::read_dir(root)
        .ok()?
        .flatten()
        .map(|e| e.path())
        .find(|p| fs::read_to_string(p.join("config.toml")).unwrap_or_default().contains(&format!("kind = \"{kind}\"")))
}

fn run_of(root: &Path, kind: &str) -> PathBuf {
    find_run(root, kind).unwrap_or_else(|| panic!("no {kind} run in {}", root.display()))
}

fn wait_for(what: &str, secs: u64, mut cond: impl FnMut() -> bool) {
    let t0 = Instant::now();
    while !cond() {
        assert!(t0.elapsed() < Duration::from_secs(secs), "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn sweep_child(dir: &Path, extra: &[&str]) -> Child {
    fisx()
        .current_dir(dir)
        .args(["sweep", "s.toml", "--no-tui", "--threads", "1"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn pid_alive(pid: u64) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
        && !fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default().contains(") Z ")
}

/// Every file of a finished run that must never change, with its bytes.
fn finished_files(run: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    ["config.toml", "results.json", "trials.jsonl", "metrics.jsonl", "checkpoints/last.safetensors"]
        .iter()
        .map(|f| (run.join(f), fs::read(run.join(f)).unwrap()))
        .collect()
}

fn assert_unchanged(files: &[(PathBuf, Vec<u8>)]) {
    for (p, bytes) in files {
        assert!(&fs::read(p).unwrap() == bytes, "{} changed", p.display());
    }
}

#[test]
fn killing_the_sweep_stops_its_runs_and_the_next_sweep_resumes_them() {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("s.toml"), spec(GENERATED, 5000)).unwrap();
    let root = d.path().join("runs/f");
    let mut sweep = sweep_child(d.path(), &[]);
    let bc = {
        let mut found = None;
        wait_for("the bc run to train", 120, || {
            found = find_run(&root, "bc").filter(|p| json(&p.join("status.json"))["step"].as_u64().unwrap_or(0) >= 40);
            found.is_some()
        });
        found.unwrap()
    };
    let child_pid = json(&bc.join("status.json"))["pid"].as_u64().unwrap();
    let dataset = finished_files_of_dataset(&root);
    // SAFETY: a signal to the sweep this test started.
    unsafe { kill(sweep.id() as i32, SIGKILL) };
    sweep.wait().unwrap();
    // The run notices its sweep is gone, checkpoints and stops: no orphan.
    wait_for("the orphaned run to stop", 60, || !pid_alive(child_pid));
    let st = json(&bc.join("status.json"));
    let console = fs::read_to_string(bc.join("console.txt")).unwrap_or_default();
    assert_eq!(st["state"], "stopped", "{st}\n{console}");
    let stopped_at = st["step"].as_u64().unwrap();
    // The next sweep resumes it from its checkpoint and leaves the finished dataset alone.
    let mut again = sweep_child(d.path(), &[]);
    wait_for("the resumed run", 120, || json(&bc.join("status.json"))["step"].as_u64().unwrap_or(0) > stopped_at);
    let log = fs::read_to_string(bc.join("log.txt")).unwrap();
    assert!(
        log.contains("resuming from the last checkpoint") && log.contains(&format!("at step {stopped_at}")),
        "{log}"
    );
    // SAFETY: as above.
    unsafe { kill(again.id() as i32, 15) };
    again.wait().unwrap();
    assert_unchanged(&dataset);
}

fn finished_files_of_dataset(root: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let ds = run_of(root, "dataset");
    ["config.toml", "results.json", "dataset/dataset.toml"]
        .iter()
        .map(|f| (ds.join(f), fs::read(ds.join(f)).unwrap()))
        .collect()
}

#[test]
fn a_killed_run_is_reported_with_its_signal_and_resumes_with_each_step_logged_once() {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("s.toml"), spec(GENERATED, 400)).unwrap();
    let root = d.path().join("runs/f");
    let sweep = sweep_child(d.path(), &[]);
    let mut bc = None;
    wait_for("a checkpoint", 120, || {
        bc = find_run(&root, "bc");
        bc.as_ref().is_some_and(|b| json(&b.join("status.json"))["step"].as_u64().unwrap_or(0) >= 45)
    });
    let bc = bc.unwrap();
    let pid = json(&bc.join("status.json"))["pid"].as_u64().unwrap();
    // SAFETY: a signal to the run the sweep started.
    unsafe { kill(pid as i32, SIGKILL) };
    let out = sweep.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("failed: lab/bc/seed1: killed by SIGKILL"), "{text}");
    // Its status still says running; its process is gone, so it reads as interrupted.
    let watch = ok(d.path(), &["watch", "runs/f", "--no-tui"]);
    assert!(watch.contains("lab/bc/seed1: interrupted at train"), "{watch}");
    let dry = ok(d.path(), &["sweep", "s.toml", "--dry-run"]);
    assert!(dry.lines().any(|l| l.contains("lab/bc/seed1") && l.contains("interrupted")), "{dry}");
    // Resumed from its last checkpoint (step 40), each step is logged once.
    ok(d.path(), &["sweep", "s.toml", "--no-tui", "--threads", "1"]);
    let steps: Vec<u64> = fs::read_to_string(bc.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|v| v["split"] == "train")
        .map(|v| v["step"].as_u64().unwrap())
        .collect();
    assert!(steps.windows(2).all(|w| w[0] < w[1]), "{steps:?}");
    assert_eq!(steps.last(), Some(&400));
}

#[test]
fn a_tampered_config_and_a_regenerated_dataset_are_refused_then_rerun_on_request() {
    let d = tempfile::tempdir().unwrap();
    ok(d.path(), &["dataset", "generate", "--preset", "lab", "--out", "data", "--trajectories", "2", "--test", "1"]);
    fs::write(d.path().join("s.toml"), spec("[datasets.lab]\npath = \"data\"", 20)).unwrap();
    ok(d.path(), &["sweep", "s.toml", "--no-tui"]);
    let bc = run_of(&d.path().join("runs/f"), "bc");
    let finished = finished_files(&bc);
    // A finished run's config edited in place.
    let cfg = fs::read_to_string(bc.join("config.toml")).unwrap();
    fs::write(bc.join("config.toml"), cfg.replace("steps = 20", "steps = 300")).unwrap();
    let o = run(d.path(), &["sweep", "s.toml", "--no-tui"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("lab/bc/seed1") && e.contains("its config.toml differs from the plan") && e.contains("steps = 300"),
        "{e}"
    );
    assert!(e.contains("--rerun-changed"), "{e}");
    fs::write(bc.join("config.toml"), cfg).unwrap();
    assert_unchanged(&finished);
    // The dataset regenerated at the same path with another seed.
    ok(
        d.path(),
        &[
            "dataset",
            "generate",
            "--preset",
            "lab",
            "--out",
            "data",
            "--trajectories",
            "2",
            "--test",
            "1",
            "--seed",
            "7",
            "--force",
        ],
    );
    let o = run(d.path(), &["sweep", "s.toml", "--no-tui"]);
    assert!(stderr(&o).contains("its dataset changed"), "{}", stderr(&o));
    assert_unchanged(&finished);
    // On request the changed run is set aside, whole, and run again on the new data.
    let out = ok(d.path(), &["sweep", "s.toml", "--no-tui", "--rerun-changed"]);
    assert!(out.contains("its folder moved to"), "{out}");
    let replaced: Vec<PathBuf> =
        fs::read_dir(d.path().join("runs/f/.replaced")).unwrap().flatten().map(|e| e.path()).collect();
    assert_eq!(replaced.len(), 1);
    assert_eq!(fs::read(replaced[0].join("results.json")).unwrap(), finished[1].1, "the old results are kept");
    assert_eq!(json(&bc.join("status.json"))["state"], "done");
}

#[test]
fn a_modified_frame_fails_the_run_naming_the_dataset() {
    let d = tempfile::tempdir().unwrap();
    ok(d.path(), &["dataset", "generate", "--preset", "lab", "--out", "data", "--trajectories", "2", "--test", "1"]);
    // A frame that still decodes, with one pixel changed.
    let frame = first_png(&d.path().join("data/train"));
    let mut img = image::open(&frame).unwrap().to_rgb8();
    let px = img.get_pixel_mut(10, 10);
    px.0[0] = px.0[0].wrapping_add(1);
    img.save(&frame).unwrap();
    runs::write_run(&d.path().join("r"), &runs::bc_config(&d.path().join("data"), 10, 1e-3));
    let o = run(d.path(), &["run", "r"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("data/dataset.toml: the dataset's files no longer match its checksum"), "{e}");
    assert!(json(&d.path().join("r/status.json"))["message"].as_str().unwrap().contains("no longer match"));
}

fn first_png(dir: &Path) -> PathBuf {
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        let mut entries: Vec<PathBuf> = fs::read_dir(&d).unwrap().flatten().map(|e| e.path()).collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "png") {
                return p;
            }
        }
    }
    panic!("no frame in {}", dir.display())
}

#[test]
fn a_diverging_run_never_checkpoints_non_finite_parameters() {
    let d = tempfile::tempdir().unwrap();
    runs::small_lab(&d.path().join("data"));
    let mut cfg = runs::bc_config(&d.path().join("data"), 200, 1e9);
    if let fisx::rundir::KindConfig::Bc(c) = &mut cfg.spec {
        c.train.checkpoint_every = 1;
    }
    runs::write_run(&d.path().join("r"), &cfg);
    let o = run(d.path(), &["run", "r"]);
    assert_eq!(o.status.code(), Some(1));
    let msg = json(&d.path().join("r/status.json"))["message"].as_str().unwrap().to_string();
    assert!(msg.contains("is not finite"), "{msg}");
    // Whatever checkpoint exists is finite, so a retry starts from it (or from scratch) and says which.
    let ck = d.path().join("r/checkpoints/last.safetensors");
    let o2 = run(d.path(), &["run", "r"]);
    let out = stdout(&o2);
    if ck.exists() {
        assert!(out.contains("resuming from the last checkpoint"), "{out}");
        assert!(!out.contains("holds non-finite"), "{out}");
    } else {
        assert!(out.contains("training from scratch (no checkpoint)"), "{out}");
    }
    // The same divergence, at the same step, named the same way.
    assert_eq!(json(&d.path().join("r/status.json"))["message"].as_str().unwrap(), msg);
}

#[test]
fn stale_and_foreign_locks_are_taken_over_and_a_live_one_is_named() {
    let d = tempfile::tempdir().unwrap();
    runs::small_lab(&d.path().join("data"));
    for (name, lock) in [("dead", "4194303 1 gone"), ("foreign", "1")] {
        let dir = d.path().join(name);
        runs::write_run(&dir, &runs::bc_config(&d.path().join("data"), 10, 1e-3));
        fs::write(dir.join(".lock"), lock).unwrap();
        ok(d.path(), &["run", name]);
        assert_eq!(json(&dir.join("status.json"))["state"], "done", "{name}");
    }
    // A lock held by a live run: the second `fisx run` names its process.
    let dir = d.path().join("live");
    runs::write_run(&dir, &runs::bc_config(&d.path().join("data"), 100000, 1e-3));
    let mut first = fisx().arg("run").arg(&dir).arg("--threads").arg("1").stdout(Stdio::null()).spawn().unwrap();
    wait_for("the first run", 60, || json(&dir.join("status.json"))["step"].as_u64().unwrap_or(0) > 0);
    let o = run(d.path(), &["run", "live"]);
    assert!(stderr(&o).contains(&format!("is being run by process {}", first.id())), "{}", stderr(&o));
    // SAFETY: a signal to the run this test started.
    unsafe { kill(first.id() as i32, 15) };
    assert_eq!(first.wait().unwrap().code(), Some(3));
}

#[test]
fn a_closed_stdout_ends_the_sweep_quietly_and_its_run_stops() {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("s.toml"), spec(GENERATED, 100000)).unwrap();
    let mut sweep = fisx()
        .current_dir(d.path())
        .args(["sweep", "s.toml", "--no-tui", "--threads", "1"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read until the bc run has started, then close the pipe: the next line the sweep prints
    // (a progress line every few seconds) meets a closed pipe.
    let mut out = sweep.stdout.take().unwrap();
    let mut seen = String::new();
    let mut buf = [0u8; 4096];
    while !seen.contains("started  lab/bc/seed1") {
        let n = std::io::Read::read(&mut out, &mut buf).unwrap();
        assert!(n > 0, "the sweep ended early: {seen}");
        seen.push_str(&String::from_utf8_lossy(&buf[..n]));
    }
    drop(out);
    let o = sweep.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    let bc = run_of(&d.path().join("runs/f"), "bc");
    let t0 = Instant::now();
    while json(&bc.join("status.json"))["state"] != "stopped" {
        let console = fs::read_to_string(bc.join("console.txt")).unwrap_or_default();
        let st = json(&bc.join("status.json"));
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the run did not stop with its sweep ({:?}): {st}\n{console}",
            o.status
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn watch_on_a_folder_without_runs_says_so() {
    let d = tempfile::tempdir().unwrap();
    fs::create_dir(d.path().join("empty")).unwrap();
    let o = run(d.path(), &["watch", "empty", "--no-tui"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("empty holds no runs"), "{}", stderr(&o));
}

#[test]
fn a_sweep_with_nothing_to_train_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("s.toml"), format!("name = \"f\"\n{GENERATED}\n[variants]\n")).unwrap();
    let o = run(d.path(), &["sweep", "s.toml", "--no-tui"]);
    assert!(stderr(&o).contains("[variants] is empty"), "{}", stderr(&o));
    assert!(!d.path().join("runs").exists());
}

#[test]
fn a_report_is_not_replaced_by_one_from_another_runs_folder() {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("s.toml"), spec(GENERATED, 10)).unwrap();
    let out = ok(d.path(), &["sweep", "s.toml", "--no-tui"]);
    assert!(out.contains("report: reports/f/report.md"), "{out}");
    let before = fs::read(d.path().join("reports/f/report.md")).unwrap();
    // The same sweep into another runs folder writes its report beside that folder.
    fs::create_dir(d.path().join("elsewhere")).unwrap();
    let out = ok(d.path(), &["sweep", "s.toml", "--no-tui", "--runs", "elsewhere/runs"]);
    assert!(out.contains("report: elsewhere/reports/f/report.md"), "{out}");
    // Asked to write over the first report from the other folder, fisx refuses.
    let o = run(d.path(), &["report", "elsewhere/runs/f", "--out", "reports/f"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("Not replaced"), "{}", stderr(&o));
    assert_eq!(fs::read(d.path().join("reports/f/report.md")).unwrap(), before);
}

#[test]
fn a_full_disk_fails_the_run_saying_so_and_leaves_no_partial_checkpoint() {
    let d = tempfile::tempdir().unwrap();
    runs::small_lab(&d.path().join("data"));
    let small = d.path().join("small");
    fs::create_dir(&small).unwrap();
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=1m", "tmpfs"])
        .arg(&small)
        .output()
        .is_ok_and(|o| o.status.success());
    if !mounted {
        eprintln!("skipped: cannot mount a small tmpfs here (needs root in a machine that allows mounts)");
        return;
    }
    // The checkpoint (parameters and Adam's moments, several MB) cannot fit in 1 MB.
    let dir = small.join("r");
    runs::write_run(&dir, &runs::bc_config(&d.path().join("data"), 40, 1e-3));
    let o = run(d.path(), &["run", dir.to_str().unwrap()]);
    let st = json(&dir.join("status.json"));
    let leftovers: Vec<String> = fs::read_dir(dir.join("checkpoints"))
        .map(|it| it.flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    let _ = std::process::Command::new("umount").arg(&small).status();
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("No space left on device"), "{}", stderr(&o));
    assert_eq!(st["state"], "failed", "{st}");
    assert!(st["message"].as_str().unwrap().contains("No space left on device"), "{st}");
    assert!(leftovers.is_empty(), "a partial checkpoint was left: {leftovers:?}");
}
