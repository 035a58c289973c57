//! `fisx dataset import`: the paper's own data layout (official code) into the native format.
//!
//! - fis-lab:    SRC/{train,test}/<target>/<run>/frameNNNNNN.jpg and <run>/<run>_zed_odom.txt
//! - fis-gazebo: SRC/{train,test}/<obstacle>/<run>/rgb/frameNNNNNN.jpg and <run>/<run>_odom.txt
//!
//! The odometry text is a printed ROS Pose per frame, 9 lines each (x on line +1, y on +2,
//! qz on +7, qw on +8, the value after ': '). Poses are world-frame; the native format keeps
//! world poses and derives robot-frame actions from them, as the paper's text describes.

use super::format::{self, CameraInfo, Counts, Manifest, PoseRow};
use crate::atomic::{self, TempDirGuard};
use crate::sim::Pose;
use anyhow::{bail, Context, Result};
use std::fs;
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Layout {
    /// The lab (office) data: runs of more than 30 files, odometry `<run>_zed_odom.txt`.
    FisLab,
    /// The Gazebo data: frames under `rgb/`, odometry `<run>_odom.txt`; `obs0` folders skipped.
    FisGazebo,
}

impl Layout {
    fn name(self) -> &'static str {
        match self {
            Layout::FisLab => "fis-lab",
            Layout::FisGazebo => "fis-gazebo",
        }
    }
}

/// One run found in the source tree.
struct Run {
    split: &'static str,
    class: String,
    frames_dir: PathBuf,
    odom: PathBuf,
}

fn sorted_dirs(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = fs::read_dir(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    v.sort();
    Ok(v)
}

fn find_runs(src: &Path, layout: Layout) -> Result<Vec<Run>> {
    let mut runs = Vec::new();
    for split in format::SPLITS {
        let root = src.join(split);
        if !root.is_dir() {
            bail!("{} is missing: the {} layout has train/ and test/ folders", root.display(), layout.name());
        }
        for class_dir in sorted_dirs(&root)? {
            let class = class_dir.file_name().unwrap().to_string_lossy().into_owned();
            if layout == Layout::FisGazebo && class.contains("obs0") {
                continue; // the official loader skips these too
            }
            for run_dir in sorted_dirs(&class_dir)? {
                let run = run_dir.file_name().unwrap().to_string_lossy().into_owned();
                let (frames_dir, odom) = match layout {
                    Layout::FisLab => (run_dir.clone(), run_dir.join(format!("{run}_zed_odom.txt"))),
                    Layout::FisGazebo => (run_dir.join("rgb"), run_dir.join(format!("{run}_odom.txt"))),
                };
                if layout == Layout::FisLab && fs::read_dir(&run_dir)?.count() <= 30 {
                    continue; // the official loader skips runs of 30 files or fewer
                }
                runs.push(Run { split, class: class.clone(), frames_dir, odom });
            }
        }
    }
    if runs.is_empty() {
        bail!("no runs found under {} in the {} layout", src.display(), layout.name());
    }
    Ok(runs)
}

/// The keys of the 9 lines of a printed ROS Pose, in order.
const POSE_LINES: [&str; 9] = ["position", "x", "y", "z", "orientation", "x", "y", "z", "w"];

/// Parses the 9-line-per-frame odometry text into world-frame poses. Every line is checked
/// against its place in the block, so a missing or extra line is reported where it happens.
pub fn read_odometry(path: &Path) -> Result<Vec<Pose>> {
    let text = fs::read_to_string(path).with_context(|| format!("cannot read odometry {}", path.display()))?;
    let lines: Vec<&str> = text.lines().collect();
    // The files end with a newline, sometimes a blank line more.
    let mut n = lines.len();
    while n > 0 && lines[n - 1].trim().is_empty() {
        n -= 1;
    }
    for (i, line) in lines[..n].iter().enumerate() {
        let want = POSE_LINES[i % 9];
        let key = line.trim().split_once(':').map(|(k, _)| k.trim());
        if key != Some(want) {
            bail!(
                "{}:{}: expected `{want}:` (line {} of the pose of frame {}), found `{}`; a line is missing or extra \
                 here (each frame's pose has 9 lines: position, x, y, z, orientation, x, y, z, w)",
                path.display(),
                i + 1,
                i % 9 + 1,
                i / 9,
                line.trim()
            );
        }
    }
    if !n.is_multiple_of(9) {
        bail!("{}:{}: the pose of frame {} is cut short after {} of its 9 lines", path.display(), n + 1, n / 9, n % 9);
    }
    let value = |i: usize, what: &str| -> Result<f32> {
        let v = lines[i].trim().split_once(':').map(|(_, v)| v.trim()).unwrap_or("");
        let x: f32 = v.parse().map_err(|_| {
            anyhow::anyhow!("{}:{}: expected `{what}: <number>`, found `{}`", path.display(), i + 1, lines[i].trim())
        })?;
        if !x.is_finite() {
            bail!("{}:{}: {what} is not finite", path.display(), i + 1);
        }
        Ok(x)
    };
    (0..n / 9)
        .map(|b| {
            let i = b * 9;
            let (x, y) = (value(i + 1, "x")?, value(i + 2, "y")?);
            let (qz, qw) = (value(i + 7, "z")?, value(i + 8, "w")?);
            Ok(Pose::new(x, y, crate::sim::geom::wrap_angle(2.0 * qz.atan2(qw))))
        })
        .collect()
}

/// Frame numbers present, which must run 0..n without gaps.
fn frame_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut nums: Vec<(usize, PathBuf)> = fs::read_dir(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter_map(|p| {
            let name = p.file_name()?.to_str()?.to_string();
            let num = name.strip_prefix("frame")?.strip_suffix(".jpg")?.parse().ok()?;
            Some((num, p))
        })
        .collect();
    nums.sort();
    for (i, (n, _)) in nums.iter().enumerate() {
        if *n != i {
            bail!("{}: frame{i:06}.jpg is missing (frames must run from frame000000.jpg without gaps)", dir.display());
        }
    }
    Ok(nums.into_iter().map(|(_, p)| p).collect())
}

pub fn import(src: &Path, layout: Layout, out: &Path, force: bool) -> Result<Manifest> {
    if out.exists() && !force {
        bail!("{} already exists; pass --force to replace it", out.display());
    }
    let runs = find_runs(src, layout)?;
    atomic::remove_stale_siblings(out, "importing");
    let tmp = TempDirGuard::new(atomic::temp_sibling(out, "importing"))?;
    let mut counts = Counts::default();
    let size = 64;
    for run in &runs {
        let frames = frame_files(&run.frames_dir)?;
        let poses = read_odometry(&run.odom)?;
        if poses.len() != frames.len() {
            // The first line that has no counterpart: the pose after the last frame, or the
            // end of the file where a frame's pose is missing.
            let first = 9 * poses.len().min(frames.len()) + 1;
            let what = if poses.len() > frames.len() {
                "poses without a frame start"
            } else {
                "frames without a pose: the file ends"
            };
            bail!(
                "{}:{first}: {} poses for {} frames in {}; {what} here. Each frame needs exactly one pose",
                run.odom.display(),
                poses.len(),
                frames.len(),
                run.frames_dir.display()
            );
        }
        let number = if run.split == "train" { counts.train_trajectories } else { counts.test_trajectories };
        let dir = tmp.path().join(run.split).join(format::trajectory_name(number));
        fs::create_dir_all(&dir)?;
        let (target, obstacle) = match layout {
            Layout::FisLab => (run.class.clone(), "none".to_string()),
            Layout::FisGazebo => ("barrel".to_string(), run.class.clone()),
        };
        let mut rows = Vec::new();
        for (i, f) in frames.iter().enumerate() {
            let img = image::open(f).with_context(|| format!("cannot decode {}", f.display()))?.to_rgb8();
            let img = if img.width() as usize != size || img.height() as usize != size {
                image::imageops::resize(&img, size as u32, size as u32, image::imageops::FilterType::Triangle)
            } else {
                img
            };
            fs::write(dir.join(format::frame_name(i)), format::encode_png(img.as_raw(), size)?)?;
            rows.push(PoseRow { frame: i, pose: poses[i], target: target.clone(), obstacle: obstacle.clone() });
        }
        format::write_poses(&dir.join(format::POSES_CSV), &rows)?;
        if run.split == "train" {
            counts.train_trajectories += 1;
            counts.train_frames += rows.len();
        } else {
            counts.test_trajectories += 1;
            counts.test_frames += rows.len();
        }
    }
    let manifest = Manifest {
        format_version: format::FORMAT_VERSION,
        preset: match layout {
            Layout::FisLab => "lab",
            Layout::FisGazebo => "sim",
        }
        .into(),
        source: format!("imported:{}", layout.name()),
        generator_seed: None,
        image_size: size,
        action_convention: format::ACTION_CONVENTION.into(),
        camera: CameraInfo {
            hfov_deg: 60.0,
            height_m: 0.45,
            height_range_m: [0.45, 0.45],
            pitch_range_deg: [0.0, 0.0],
        },
        counts,
        generation: None,
        checksum: format::checksum(tmp.path())?,
    };
    manifest.write(tmp.path())?;
    let built = tmp.disarm();
    atomic::commit_dir(&built, out, force)?;
    Ok(manifest)
}
