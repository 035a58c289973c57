//! A dataset run: generates a dataset with the embedded simulator into RUN/dataset.

use crate::data::generate::{classes, generate};
use crate::progress::Progress;
use crate::rundir::config::DatasetRun;
use crate::rundir::results::DatasetResults;
use crate::rundir::{self, Measured, Results, RunConfig, RunDir};
use crate::sim::Preset;
use crate::train::{Ended, Sink};
use anyhow::Result;

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &DatasetRun) -> Result<Ended> {
    let out = run.path.join(rundir::DATASET);
    if out.join(crate::data::format::MANIFEST).exists() {
        run.log("dataset already generated");
        return Ok(Ended::Finished);
    }
    let g = &c.generate;
    let total = (g.per_class * classes(g.preset).len()) as u64;
    run.begin_stage("generate", total)?;
    let s = generate(&g.options(out), Progress::new("generating", total))?;
    run.progress(total, total, None, None)?;
    let frames = s.manifest.counts.train_frames + s.manifest.counts.test_frames;
    run.write_results(Results::new(
        &cfg.name,
        Measured::Dataset(DatasetResults { manifest: s.manifest, seconds: s.seconds }),
    ))?;
    run.log(&format!("generated {frames} frames in {:.1} s", s.seconds));
    Ok(Ended::Finished)
}

/// Rendering about 2,000 frames a second on two cores.
pub fn estimate_s(c: &DatasetRun) -> f64 {
    let g = &c.generate;
    let frames_per = if g.preset == Preset::Lab { 85.0 } else { 310.0 };
    g.per_class as f64 * classes(g.preset).len() as f64 * frames_per / 2000.0
}
