//! `fisx dataset check`: everything that can be wrong with a dataset on disk, reported at once
//! (missing or corrupt frames, CSV rows without frames and frames without rows, non-finite
//! poses, counts and checksum that disagree with the manifest).

use super::format::{self, Manifest};
use anyhow::Result;
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::fs;
use std::path::Path;

#[derive(Debug, Default)]
pub struct CheckReport {
    pub trajectories: usize,
    pub frames: usize,
    pub problems: Vec<String>,
}

impl CheckReport {
    pub fn ok(&self) -> bool {
        self.problems.is_empty()
    }
}

pub fn check(dir: &Path) -> Result<CheckReport> {
    let mut report = CheckReport::default();
    let manifest = match Manifest::read(dir) {
        Ok(m) => Some(m),
        Err(e) => {
            report.problems.push(format!("{e:#}"));
            None
        }
    };
    let size = manifest.as_ref().map(|m| m.image_size).unwrap_or(64);
    let mut counts = [(0usize, 0usize); 2];
    for (si, split) in format::SPLITS.iter().enumerate() {
        let dirs = format::trajectory_dirs(dir, split)?;
        let results: Vec<(usize, Vec<String>)> = dirs.par_iter().map(|d| check_trajectory(d, size)).collect();
        for (frames, problems) in results {
            counts[si].0 += 1;
            counts[si].1 += frames;
            report.problems.extend(problems);
        }
    }
    report.trajectories = counts[0].0 + counts[1].0;
    report.frames = counts[0].1 + counts[1].1;
    if let Some(m) = &manifest {
        let c = &m.counts;
        let expect = [(c.train_trajectories, c.train_frames), (c.test_trajectories, c.test_frames)];
        for (si, split) in format::SPLITS.iter().enumerate() {
            if counts[si] != expect[si] {
                report.problems.push(format!(
                    "{}: counts say {} {split} trajectories with {} frames, found {} with {}",
                    dir.join(format::MANIFEST).display(),
                    expect[si].0,
                    expect[si].1,
                    counts[si].0,
                    counts[si].1
                ));
            }
        }
        let sum = format::checksum(dir)?;
        if sum != m.checksum {
            report.problems.push(format!(
                "{}: checksum mismatch: the manifest says {}, the files give {sum} (a file was changed, added or removed)",
                dir.join(format::MANIFEST).display(),
                m.checksum
            ));
        }
    }
    Ok(report)
}

/// Returns the number of good frames and the problems of one trajectory folder.
fn check_trajectory(dir: &Path, size: usize) -> (usize, Vec<String>) {
    let mut problems = Vec::new();
    let rows = match format::read_poses(&dir.join(format::POSES_CSV)) {
        Ok(r) => r,
        Err(e) => return (0, vec![format!("{e:#}")]),
    };
    let mut files: BTreeSet<String> = fs::read_dir(dir)
        .map(|it| {
            it.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with("frame") && n.ends_with(".png"))
                .collect()
        })
        .unwrap_or_default();
    let mut good = 0;
    for r in &rows {
        let name = format::frame_name(r.frame);
        let path = dir.join(&name);
        if !files.remove(&name) {
            problems.push(format!("{}: missing (poses.csv has a row for frame {})", path.display(), r.frame));
            continue;
        }
        match image::open(&path) {
            Ok(img) if img.width() as usize == size && img.height() as usize == size => good += 1,
            Ok(img) => {
                problems.push(format!("{}: {}x{}, expected {size}x{size}", path.display(), img.width(), img.height()))
            }
            Err(e) => problems.push(format!("{}: corrupt or truncated image ({e})", path.display())),
        }
    }
    for extra in files {
        problems.push(format!("{}: frame without a row in poses.csv", dir.join(extra).display()));
    }
    (good, problems)
}
