//! In-memory datasets and the sequence sampler that feeds training: sequences of T frames
//! `skip` apart, with the actions between them derived from the poses in the robot frame.

use super::format::{self, Manifest};
use crate::sim::{ExpertStyle, Pose};
use anyhow::{bail, Context, Result};
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// One trajectory held in memory: frames as HWC u8 (compact; converted per batch).
#[derive(Clone, Debug)]
pub struct Trajectory {
    pub name: String,
    pub frames: Vec<u8>,
    pub poses: Vec<Pose>,
    pub target: String,
    pub obstacle: String,
    /// The simulator scenario it demonstrates (generated data only).
    pub scenario: Option<format::ScenarioRecord>,
}

impl Trajectory {
    pub fn len(&self) -> usize {
        self.poses.len()
    }
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }
    pub fn frame(&self, i: usize, size: usize) -> &[u8] {
        let n = size * size * 3;
        &self.frames[i * n..(i + 1) * n]
    }
}

#[derive(Clone, Debug)]
pub struct Dataset {
    pub root: PathBuf,
    pub manifest: Manifest,
    pub train: Vec<Trajectory>,
    pub test: Vec<Trajectory>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Split {
    Train,
    Test,
}

impl Split {
    /// The split's folder name in a dataset (`train`, `test`).
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Test => "test",
        }
    }
}

impl Dataset {
    /// Loads every frame of both splits (in parallel).
    pub fn load(dir: &Path) -> Result<Dataset> {
        let manifest = Manifest::read(dir)?;
        let mut splits = Vec::new();
        for split in format::SPLITS {
            let dirs = format::trajectory_dirs(dir, split)?;
            let trajs: Result<Vec<Trajectory>> =
                dirs.par_iter().map(|d| load_trajectory(d, manifest.image_size)).collect();
            splits.push(trajs?);
        }
        let test = splits.pop().unwrap();
        let train = splits.pop().unwrap();
        if train.is_empty() {
            bail!("{} has no training trajectories", dir.display());
        }
        Ok(Dataset { root: dir.to_path_buf(), manifest, train, test })
    }

    pub fn split(&self, s: Split) -> &[Trajectory] {
        match s {
            Split::Train => &self.train,
            Split::Test => &self.test,
        }
    }

    pub fn image_size(&self) -> usize {
        self.manifest.image_size
    }

    /// How the demonstrations were driven (see [`Manifest::expert_style`]).
    pub fn expert_style(&self) -> ExpertStyle {
        self.manifest.expert_style()
    }
}

fn load_trajectory(dir: &Path, size: usize) -> Result<Trajectory> {
    let rows = format::read_poses(&dir.join(format::POSES_CSV))?;
    let mut frames = Vec::with_capacity(rows.len() * size * size * 3);
    for r in &rows {
        let p = dir.join(format::frame_name(r.frame));
        let img = image::open(&p).with_context(|| format!("cannot decode {}", p.display()))?.to_rgb8();
        if img.width() as usize != size || img.height() as usize != size {
            bail!("{}: {}x{} frame, the manifest says {size}x{size}", p.display(), img.width(), img.height());
        }
        frames.extend_from_slice(img.as_raw());
    }
    let first = rows.first();
    Ok(Trajectory {
        name: dir.file_name().unwrap_or_default().to_string_lossy().into_owned(),
        frames,
        poses: rows.iter().map(|r| r.pose).collect(),
        target: first.map(|r| r.target.clone()).unwrap_or_default(),
        obstacle: first.map(|r| r.obstacle.clone()).unwrap_or_default(),
        scenario: format::ScenarioRecord::read(dir)?,
    })
}

/// A batch of sequences laid out time-major, each step in the networks' CNHW layout:
/// `frames[t][c][b][h][w]` in [0, 1] and `actions[t][b][3]` for the step from frame t to t+1.
#[derive(Clone, Debug)]
pub struct SequenceBatch {
    pub seq_len: usize,
    pub batch: usize,
    pub size: usize,
    pub frames: Vec<f32>,
    /// `seq_len - 1` actions per sequence.
    pub actions: Vec<f32>,
}

impl SequenceBatch {
    /// Frame t of every sequence: a (3, batch, size, size) slice, a CNHW tensor's data.
    pub fn frames_at(&self, t: usize) -> &[f32] {
        let n = self.batch * 3 * self.size * self.size;
        &self.frames[t * n..(t + 1) * n]
    }
    pub fn actions_at(&self, t: usize) -> &[f32] {
        &self.actions[t * self.batch * 3..(t + 1) * self.batch * 3]
    }
}

/// Draws sequences without replacement within an epoch, reshuffling each epoch; seeded.
pub struct SequenceSampler {
    split: Split,
    seq_len: usize,
    skip: usize,
    starts: Vec<(usize, usize)>,
    cursor: usize,
    rng: StdRng,
}

impl SequenceSampler {
    pub fn new(ds: &Dataset, split: Split, seq_len: usize, skip: usize, seed: u64) -> Result<Self> {
        if seq_len < 2 || skip == 0 {
            bail!("sequences need at least 2 frames and skip >= 1 (got {seq_len} frames, skip {skip})");
        }
        let span = (seq_len - 1) * skip;
        let starts: Vec<(usize, usize)> = ds
            .split(split)
            .iter()
            .enumerate()
            .flat_map(|(ti, t)| (0..t.len().saturating_sub(span)).map(move |s| (ti, s)))
            .collect();
        if starts.is_empty() {
            bail!(
                "{}: no {split:?} trajectory is long enough for {seq_len} frames {skip} apart ({} frames)",
                ds.root.display(),
                span + 1
            );
        }
        let mut s = SequenceSampler { split, seq_len, skip, starts, cursor: 0, rng: StdRng::seed_from_u64(seed) };
        s.starts.shuffle(&mut s.rng);
        Ok(s)
    }

    /// Number of distinct sequence starts.
    pub fn len(&self) -> usize {
        self.starts.len()
    }
    pub fn is_empty(&self) -> bool {
        self.starts.is_empty()
    }

    /// A batch drawn with replacement from `rng` alone, independent of earlier draws: a
    /// training step seeded by (run seed, step) draws the same batch after a resume.
    pub fn sample(&self, ds: &Dataset, batch: usize, rng: &mut StdRng) -> SequenceBatch {
        use rand::Rng;
        let picks: Vec<(usize, usize)> = (0..batch).map(|_| self.starts[rng.gen_range(0..self.starts.len())]).collect();
        self.assemble(ds, &picks)
    }

    pub fn next_batch(&mut self, ds: &Dataset, batch: usize) -> SequenceBatch {
        let mut picks = Vec::with_capacity(batch);
        for _ in 0..batch {
            if self.cursor == self.starts.len() {
                self.starts.shuffle(&mut self.rng);
                self.cursor = 0;
            }
            picks.push(self.starts[self.cursor]);
            self.cursor += 1;
        }
        self.assemble(ds, &picks)
    }

    fn assemble(&self, ds: &Dataset, picks: &[(usize, usize)]) -> SequenceBatch {
        let batch = picks.len();
        let size = ds.image_size();
        let px = size * size;
        let (t_len, skip) = (self.seq_len, self.skip);
        let mut frames = vec![0f32; t_len * batch * 3 * px];
        let mut actions = vec![0f32; (t_len - 1) * batch * 3];
        let trajs = ds.split(self.split);
        for (b, &(ti, s)) in picks.iter().enumerate() {
            let traj = &trajs[ti];
            for t in 0..t_len {
                let src = traj.frame(s + t * skip, size);
                let step = &mut frames[t * 3 * batch * px..(t + 1) * 3 * batch * px];
                hwc_into_cnhw(src, step, batch, b, px);
                if t + 1 < t_len {
                    let a = traj.poses[s + t * skip].action_to(traj.poses[s + (t + 1) * skip]);
                    actions[(t * batch + b) * 3..(t * batch + b) * 3 + 3].copy_from_slice(&a);
                }
            }
        }
        SequenceBatch { seq_len: t_len, batch, size, frames, actions }
    }
}

/// HWC u8 image `b` of a batch of `n` into CNHW f32 in [0, 1].
pub fn hwc_into_cnhw(src: &[u8], dst: &mut [f32], n: usize, b: usize, px: usize) {
    for c in 0..3 {
        let plane = &mut dst[(c * n + b) * px..(c * n + b + 1) * px];
        for (i, d) in plane.iter_mut().enumerate() {
            *d = src[i * 3 + c] as f32 * (1.0 / 255.0);
        }
    }
}
