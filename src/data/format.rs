//! The native dataset format (datasets/README.md is its user-facing description):
//!
//! ```text
//! DIR/dataset.toml                      manifest
//! DIR/{train,test}/NNNNNN/frameNNNNNN.png
//! DIR/{train,test}/NNNNNN/poses.csv     frame,x,y,theta,target,obstacle
//! DIR/{train,test}/NNNNNN/scenario.toml generated data only: the simulator scenario's seed
//! ```

use crate::atomic;
use crate::sim::{ExpertStyle, Pose};
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::fs;
use std::path::{Path, PathBuf};

pub const FORMAT_VERSION: u32 = 1;
pub const MANIFEST: &str = "dataset.toml";
pub const POSES_CSV: &str = "poses.csv";
pub const POSES_HEADER: &str = "frame,x,y,theta,target,obstacle";
pub const SPLITS: [&str; 2] = ["train", "test"];
pub const SCENARIO_TOML: &str = "scenario.toml";

/// Which simulator scenario a generated trajectory demonstrates: with the manifest's preset,
/// the class in poses.csv and the manifest's distractor flag it rebuilds the world, so the
/// simulator can render the true future of any action from any of its states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScenarioRecord {
    pub seed: u64,
}

/// On disk the seed is a string: TOML integers stop at 2^63.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    seed: String,
}

impl ScenarioRecord {
    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = format!(
            "# the simulator scenario of this demonstration (fisx dataset generate)\nseed = \"{}\"\n",
            self.seed
        );
        let path = dir.join(SCENARIO_TOML);
        fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
    }

    /// The record in `dir`, or None when the trajectory has none (imported data).
    pub fn read(dir: &Path) -> Result<Option<ScenarioRecord>> {
        let path = dir.join(SCENARIO_TOML);
        if !path.exists() {
            return Ok(None);
        }
        let text = fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
        let f: ScenarioFile = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        let seed = f
            .seed
            .parse()
            .map_err(|_| anyhow::anyhow!("{}: seed `{}` is not a whole number below 2^64", path.display(), f.seed))?;
        Ok(Some(ScenarioRecord { seed }))
    }
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format_version: u32,
    /// `lab` or `sim` for generated data; for imported data the preset it corresponds to.
    pub preset: String,
    /// `generated` or `imported:<layout>`.
    pub source: String,
    pub generator_seed: Option<u64>,
    pub image_size: usize,
    /// How the actions used in training are derived from the poses.
    pub action_convention: String,
    pub camera: CameraInfo,
    pub counts: Counts,
    #[serde(default)]
    pub generation: Option<GenerationInfo>,
    /// `sha256:<hex>` over every file but the manifest, see [`checksum`].
    pub checksum: String,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraInfo {
    pub hfov_deg: f32,
    /// Nominal height and the per-episode range it was randomised over, metres.
    pub height_m: f32,
    pub height_range_m: [f32; 2],
    pub pitch_range_deg: [f32; 2],
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Counts {
    pub train_trajectories: usize,
    pub test_trajectories: usize,
    pub train_frames: usize,
    pub test_frames: usize,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GenerationInfo {
    /// Trajectories per class (target or obstacle type) and how many of them are test.
    pub per_class: usize,
    pub test_per_class: usize,
    pub classes: Vec<String>,
    pub distractor: bool,
    /// How the expert drove; manifests written before the style existed are `recovering`.
    #[serde(default = "ExpertStyle::recovering")]
    pub expert: ExpertStyle,
    /// Expert demonstrations tried and those that succeeded (only successes are kept).
    pub expert_attempts: usize,
    pub expert_successes: usize,
    /// What the kept frames show (manifests written before it was counted have none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub views: Option<ViewCounts>,
}

/// How many of the kept frames (train and test) show the target, and on `sim` the obstacle,
/// by the renderer's masks with the success rule's threshold: a frame without the target
/// gives an image-only model nothing to steer toward.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ViewCounts {
    pub frames: usize,
    pub target_in_view: usize,
    pub obstacle_in_view: usize,
    /// First frames of trajectories, and those that show the target.
    pub first_frames: usize,
    pub first_target_in_view: usize,
}

impl ViewCounts {
    pub fn add(&mut self, o: ViewCounts) {
        self.frames += o.frames;
        self.target_in_view += o.target_in_view;
        self.obstacle_in_view += o.obstacle_in_view;
        self.first_frames += o.first_frames;
        self.first_target_in_view += o.first_target_in_view;
    }

    /// "the target is in view in 61% of frames (98% of first frames), the obstacle in 35%"
    /// (`obstacles`: the preset has them).
    pub fn describe(&self, obstacles: bool) -> String {
        let pct =
            |a: usize, b: usize| if b == 0 { "no".to_string() } else { format!("{:.0}%", 100.0 * a as f64 / b as f64) };
        let mut s = format!(
            "the target is in view in {} of frames ({} of first frames)",
            pct(self.target_in_view, self.frames),
            pct(self.first_target_in_view, self.first_frames)
        );
        if obstacles {
            s += &format!(", the obstacle in {}", pct(self.obstacle_in_view, self.frames));
        }
        s
    }
}

pub const ACTION_CONVENTION: &str =
    "robot-frame: (dx forward m, dy left m, dtheta ccw rad) from pose t to pose t+skip, in the frame of pose t";

impl Manifest {
    /// How the demonstrations were driven: the generator's record; for imported (recorded)
    /// data `human`, which is what a person teleoperating is. Closed-loop trials compare with
    /// an expert of the same style.
    pub fn expert_style(&self) -> ExpertStyle {
        self.generation.as_ref().map_or(ExpertStyle::Human, |g| g.expert)
    }

    pub fn read(dir: &Path) -> Result<Manifest> {
        let path = dir.join(MANIFEST);
        let text = fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}: is {} a fisx dataset?", path.display(), dir.display()))?;
        let m: Manifest = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e))?;
        if m.format_version != FORMAT_VERSION {
            bail!(
                "{}: format_version {} is not supported (this fisx reads version {FORMAT_VERSION})",
                path.display(),
                m.format_version
            );
        }
        Ok(m)
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = toml::to_string_pretty(self)?;
        let header = "# fisx dataset manifest; the format is described in datasets/README.md\n";
        atomic::write_file(&dir.join(MANIFEST), format!("{header}{text}").as_bytes())
    }
}

/// One row of poses.csv.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseRow {
    pub frame: usize,
    pub pose: Pose,
    pub target: String,
    pub obstacle: String,
}

pub fn frame_name(i: usize) -> String {
    format!("frame{i:06}.png")
}

pub fn trajectory_name(i: usize) -> String {
    format!("{i:06}")
}

pub fn write_poses(path: &Path, rows: &[PoseRow]) -> Result<()> {
    let mut s = String::with_capacity(rows.len() * 48);
    s.push_str(POSES_HEADER);
    s.push('\n');
    for r in rows {
        s.push_str(&format!(
            "{},{:.6},{:.6},{:.6},{},{}\n",
            r.frame, r.pose.x, r.pose.y, r.pose.theta, r.target, r.obstacle
        ));
    }
    fs::write(path, s).with_context(|| format!("cannot write {}", path.display()))
}

/// Reads poses.csv; errors name the file and line.
pub fn read_poses(path: &Path) -> Result<Vec<PoseRow>> {
    let text = fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines();
    match lines.next() {
        Some(h) if h.trim() == POSES_HEADER => {}
        other => bail!("{}:1: expected the header `{POSES_HEADER}`, found `{}`", path.display(), other.unwrap_or("")),
    }
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        let lineno = i + 2;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 6 {
            bail!("{}:{lineno}: expected 6 fields ({POSES_HEADER}), found {}", path.display(), f.len());
        }
        let num = |k: usize, what: &str| -> Result<f32> {
            let v: f32 = f[k]
                .trim()
                .parse()
                .map_err(|_| anyhow::anyhow!("{}:{lineno}: {what} `{}` is not a number", path.display(), f[k]))?;
            if !v.is_finite() {
                bail!("{}:{lineno}: {what} is not finite ({})", path.display(), f[k]);
            }
            Ok(v)
        };
        let frame: usize = f[0]
            .trim()
            .parse()
            .map_err(|_| anyhow::anyhow!("{}:{lineno}: frame `{}` is not a frame number", path.display(), f[0]))?;
        if frame != rows.len() {
            bail!("{}:{lineno}: frame {frame} out of order (expected {})", path.display(), rows.len());
        }
        rows.push(PoseRow {
            frame,
            pose: Pose::new(num(1, "x")?, num(2, "y")?, num(3, "theta")?),
            target: f[4].trim().to_string(),
            obstacle: f[5].trim().to_string(),
        });
    }
    Ok(rows)
}

/// Trajectory folders of a split, sorted by name.
pub fn trajectory_dirs(dir: &Path, split: &str) -> Result<Vec<PathBuf>> {
    let root = dir.join(split);
    if !root.exists() {
        return Ok(Vec::new());
    }
    let mut out: Vec<PathBuf> = fs::read_dir(&root)
        .with_context(|| format!("cannot list {}", root.display()))?
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    out.sort();
    Ok(out)
}

/// SHA-256 over every file of the dataset except the manifest, in sorted path order, each
/// as its relative path, a NUL, its length and its bytes. Any change to a frame or a CSV,
/// a missing file or an extra one changes it.
pub fn checksum(dir: &Path) -> Result<String> {
    let mut files = Vec::new();
    for split in SPLITS {
        for t in trajectory_dirs(dir, split)? {
            for e in fs::read_dir(&t).with_context(|| format!("cannot list {}", t.display()))? {
                let p = e?.path();
                if p.is_file() {
                    files.push(p);
                }
            }
        }
    }
    files.sort();
    let mut h = Sha256::new();
    for p in &files {
        let rel = p.strip_prefix(dir).unwrap_or(p).to_string_lossy().replace('\\', "/");
        let bytes = fs::read(p).with_context(|| format!("cannot read {}", p.display()))?;
        h.update(rel.as_bytes());
        h.update([0u8]);
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    Ok(format!("sha256:{:x}", h.finalize()))
}

/// Encodes an RGB frame as PNG.
pub fn encode_png(rgb: &[u8], size: usize) -> Result<Vec<u8>> {
    use image::ImageEncoder;
    let mut out = Vec::with_capacity(size * size * 2);
    image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        image::codecs::png::CompressionType::Fast,
        image::codecs::png::FilterType::Sub,
    )
    .write_image(rgb, size as u32, size as u32, image::ExtendedColorType::Rgb8)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_round_trip_and_errors_name_the_line() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join(POSES_CSV);
        let rows: Vec<PoseRow> = (0..3)
            .map(|i| PoseRow {
                frame: i,
                pose: Pose::new(i as f32, 0.5, -0.25),
                target: "cone".into(),
                obstacle: "none".into(),
            })
            .collect();
        write_poses(&p, &rows).unwrap();
        assert_eq!(read_poses(&p).unwrap(), rows);
        fs::write(&p, format!("{POSES_HEADER}\n0,1,2,3,a,b\n1,1,nan,3,a,b\n")).unwrap();
        let e = read_poses(&p).unwrap_err().to_string();
        assert!(e.ends_with("poses.csv:3: y is not finite (nan)"), "{e}");
        fs::write(&p, format!("{POSES_HEADER}\n0,1,2\n")).unwrap();
        let e = read_poses(&p).unwrap_err().to_string();
        assert!(e.contains("poses.csv:2: expected 6 fields"), "{e}");
    }

    #[test]
    fn generation_records_before_the_expert_style_read_as_recovering() {
        let old = "per_class = 2\ntest_per_class = 1\nclasses = [\"cone\"]\ndistractor = false\n\
                   expert_attempts = 2\nexpert_successes = 2\n";
        let g: GenerationInfo = toml::from_str(old).unwrap();
        assert_eq!(g.expert, ExpertStyle::Recovering);
        let new: GenerationInfo = toml::from_str(&format!("{old}expert = \"human\"\n")).unwrap();
        assert_eq!(new.expert, ExpertStyle::Human);
    }
}
