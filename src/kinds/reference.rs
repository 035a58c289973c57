//! A reference run: a floor (straight ahead, a random candidate) or the privileged ceiling
//! (the candidate heading nearest the target's bearing) through the same held-out trials as
//! every model. Nothing is trained; the dataset fixes the preset.

use super::Trained;
use crate::data::format::Manifest;
use crate::rundir::config::ReferenceRun;
use crate::rundir::{Measured, RunConfig, RunDir};
use crate::sim::Preset;
use crate::train::Ended;
use anyhow::{Context, Result};

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &ReferenceRun) -> Result<Ended> {
    let dir = run.resolve(&c.dataset);
    let manifest = Manifest::read(&dir)?;
    let preset = Preset::parse(&manifest.preset)
        .with_context(|| format!("dataset preset `{}` is neither lab nor sim", manifest.preset))?;
    let mut policy = c.policy.build(c.eval.candidates, cfg.seed ^ 0x5eed);
    let trained = Trained { model: cfg.model.clone(), params: 0, train_s: 0.0, ranking: None };
    super::drive_and_report(
        run,
        cfg,
        policy.as_mut(),
        (preset, manifest.expert_style()),
        &c.eval,
        trained,
        Measured::Reference,
    )
}

/// Rendering dominates: about a millisecond a step.
pub fn estimate_s(c: &ReferenceRun) -> f64 {
    crate::eval::trial_count(&c.eval, crate::sim::Preset::Lab) as f64 * super::DECISIONS_PER_TRIAL * 0.002
}
