//! `fisx dataset generate`: expert demonstrations rendered by the simulator, written in the
//! native format. The dataset is built in a temporary sibling folder and renamed into place,
//! so an interrupted run never leaves a half dataset under the final name.

use super::format::{self, CameraInfo, Counts, GenerationInfo, Manifest, PoseRow};
use crate::atomic::{self, TempDirGuard};
use crate::progress::Progress;
use crate::sim::seeds::{scenario_seed, SeedPurpose};
use crate::sim::{demonstrate, ObstacleKind, Outcome, Preset, Scenario, ScenarioSpec, TargetKind};
use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Expert attempts per trajectory slot before generation gives up on it.
const MAX_ATTEMPTS: usize = 50;

/// What to generate, without where: the part of [`GenerateOptions`] that a dataset run's
/// config records (and so its id covers).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateSpec {
    pub preset: Preset,
    pub seed: u64,
    pub per_class: usize,
    pub test_per_class: usize,
    pub distractor: bool,
}

impl GenerateSpec {
    /// Options that write this dataset to `out`.
    pub fn options(&self, out: PathBuf) -> GenerateOptions {
        GenerateOptions {
            preset: self.preset,
            seed: self.seed,
            per_class: self.per_class,
            test_per_class: self.test_per_class,
            distractor: self.distractor,
            out,
            force: false,
        }
    }
}

#[derive(Clone, Debug)]
pub struct GenerateOptions {
    pub preset: Preset,
    pub seed: u64,
    /// Trajectories per class: per target (lab) or per obstacle type (sim).
    pub per_class: usize,
    /// How many of each class's trajectories go to the test split.
    pub test_per_class: usize,
    /// Lab only: every scenario gets a look-alike distractor.
    pub distractor: bool,
    pub out: PathBuf,
    pub force: bool,
}

impl GenerateOptions {
    /// The paper's sizes: lab 7 targets x 35 (32 train, 3 test), sim 2 obstacles x 100 (91/9).
    pub fn paper_defaults(preset: Preset) -> Self {
        let (per_class, test_per_class) = match preset {
            Preset::Lab => (35, 3),
            Preset::Sim => (100, 9),
        };
        GenerateOptions {
            preset,
            seed: 1,
            per_class,
            test_per_class,
            distractor: false,
            out: PathBuf::from("datasets").join(preset.name()),
            force: false,
        }
    }
}

/// The classes of a preset and the scenario spec each one fixes.
pub fn classes(preset: Preset) -> Vec<(String, ScenarioSpec)> {
    match preset {
        Preset::Lab => TargetKind::LAB
            .iter()
            .map(|t| (t.name().to_string(), ScenarioSpec { target: Some(*t), ..Default::default() }))
            .collect(),
        Preset::Sim => ObstacleKind::ALL
            .iter()
            .map(|o| (o.name().to_string(), ScenarioSpec { obstacle: Some(*o), ..Default::default() }))
            .collect(),
    }
}

/// The scenario spec of class `name` of `preset` (None for an unknown class).
pub fn class_spec(preset: Preset, name: &str, distractor: bool) -> Option<ScenarioSpec> {
    classes(preset).into_iter().find(|(n, _)| n == name).map(|(_, s)| ScenarioSpec { distractor, ..s })
}

struct Job {
    split: &'static str,
    number: usize,
    class: usize,
    index: usize,
}

#[derive(Debug, Clone)]
pub struct Summary {
    pub manifest: Manifest,
    pub path: PathBuf,
    pub seconds: f64,
}

pub fn generate(opts: &GenerateOptions, progress: Progress) -> Result<Summary> {
    if opts.per_class == 0 {
        bail!("--trajectories must be at least 1");
    }
    if opts.test_per_class >= opts.per_class {
        bail!("--test ({}) must be smaller than --trajectories ({})", opts.test_per_class, opts.per_class);
    }
    if opts.distractor && opts.preset != Preset::Lab {
        bail!("--distractor applies to the lab preset only");
    }
    if opts.out.exists() && !opts.force {
        bail!("{} already exists; pass --force to replace it, or --out to write elsewhere", opts.out.display());
    }
    let started = std::time::Instant::now();
    let classes = classes(opts.preset);
    let mut jobs = Vec::new();
    let mut numbers = [0usize; 2];
    for (c, _) in classes.iter().enumerate() {
        for i in 0..opts.per_class {
            let test = i >= opts.per_class - opts.test_per_class;
            let s = test as usize;
            jobs.push(Job { split: format::SPLITS[s], number: numbers[s], class: c, index: i });
            numbers[s] += 1;
        }
    }
    atomic::remove_stale_siblings(&opts.out, "building");
    let tmp = TempDirGuard::new(atomic::temp_sibling(&opts.out, "building"))?;
    for split in format::SPLITS {
        fs::create_dir_all(tmp.path().join(split))?;
    }
    let progress = Mutex::new(progress);
    let results: Vec<Result<(usize, usize)>> = jobs
        .par_iter()
        .map(|job| {
            let r = write_trajectory(opts, &classes[job.class], job, tmp.path());
            progress.lock().unwrap().inc(1);
            r
        })
        .collect();
    progress.lock().unwrap().finish();
    let mut attempts = 0;
    let mut counts = Counts::default();
    for (job, r) in jobs.iter().zip(results) {
        let (tried, frames) = r?;
        attempts += tried;
        if job.split == "train" {
            counts.train_trajectories += 1;
            counts.train_frames += frames;
        } else {
            counts.test_trajectories += 1;
            counts.test_frames += frames;
        }
    }
    let nominal = crate::sim::world::CameraSpec::nominal();
    let manifest = Manifest {
        format_version: format::FORMAT_VERSION,
        preset: opts.preset.name().to_string(),
        source: "generated".into(),
        generator_seed: Some(opts.seed),
        image_size: nominal.size,
        action_convention: format::ACTION_CONVENTION.into(),
        camera: CameraInfo {
            hfov_deg: nominal.hfov.to_degrees(),
            height_m: nominal.height,
            height_range_m: [0.4, 0.5],
            pitch_range_deg: [-6.0, 0.0],
        },
        counts,
        generation: Some(GenerationInfo {
            per_class: opts.per_class,
            test_per_class: opts.test_per_class,
            classes: classes.iter().map(|(n, _)| n.clone()).collect(),
            distractor: opts.distractor,
            expert_attempts: attempts,
            expert_successes: jobs.len(),
        }),
        checksum: format::checksum(tmp.path())?,
    };
    manifest.write(tmp.path())?;
    let built = tmp.disarm();
    atomic::commit_dir(&built, &opts.out, opts.force).inspect_err(|_| {
        let _ = fs::remove_dir_all(&built);
    })?;
    Ok(Summary { manifest, path: opts.out.clone(), seconds: started.elapsed().as_secs_f64() })
}

/// Renders one successful demonstration into its folder; returns (attempts, frames).
fn write_trajectory(
    opts: &GenerateOptions,
    class: &(String, ScenarioSpec),
    job: &Job,
    root: &Path,
) -> Result<(usize, usize)> {
    let spec = ScenarioSpec { distractor: opts.distractor, ..class.1 };
    for attempt in 0..MAX_ATTEMPTS {
        let seed = scenario_seed(SeedPurpose::Dataset, opts.seed, job.class, job.index * MAX_ATTEMPTS + attempt);
        let scn = Scenario::generate(opts.preset, seed, spec);
        let demo = demonstrate(&scn, seed, true);
        if demo.outcome != Outcome::Success {
            continue;
        }
        let dir = root.join(job.split).join(format::trajectory_name(job.number));
        fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let obstacle = scn.obstacle.map(|(k, _)| k.name()).unwrap_or("none");
        let mut rows = Vec::with_capacity(demo.poses.len());
        for (i, (frame, pose)) in demo.frames.iter().zip(&demo.poses).enumerate() {
            let png = format::encode_png(&frame.rgb, frame.size)?;
            let path = dir.join(format::frame_name(i));
            fs::write(&path, png).with_context(|| format!("cannot write {}", path.display()))?;
            rows.push(PoseRow { frame: i, pose: *pose, target: scn.target.name().into(), obstacle: obstacle.into() });
        }
        format::write_poses(&dir.join(format::POSES_CSV), &rows)?;
        format::ScenarioRecord { seed }.write(&dir)?;
        return Ok((attempt + 1, rows.len()));
    }
    bail!("the expert failed {MAX_ATTEMPTS} scenarios in a row for class {} slot {}", class.0, job.index)
}
