//! The handcrafted critic Q_hat(I, a): scores a candidate action from the current frame,
//! without a predictor; drives by the candidate it scores best.

use super::Trained;
use crate::models::policy::HandcraftedPolicy;
use crate::models::trunk::HandcraftedCritic;
use crate::nn::params::ParamStore;
use crate::rundir::config::TrunkRun;
use crate::rundir::{Measured, RunConfig, RunDir};
use crate::train::objectives::HandcraftedObjective;
use crate::train::Ended;
use anyhow::Result;

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &TrunkRun) -> Result<Ended> {
    let (ds, preset) = super::load_dataset(run, &c.dataset)?;
    let mut ps = ParamStore::new(cfg.seed);
    let net = HandcraftedCritic::new(&mut ps.scope("handcrafted"), &c.trunk);
    let mut obj = HandcraftedObjective { net, batches: super::pairs(&ds, &c.train)?, cfg: c.train.clone() };
    let Some(train_s) = super::train(run, &c.train, cfg.seed, &mut ps, &ds, &mut obj)? else {
        return Ok(Ended::Stopped);
    };
    let trained = Trained { model: cfg.model.clone(), params: ps.trainable_count(), train_s, ranking: None };
    let mut policy = HandcraftedPolicy { net: obj.net, ps, candidates: c.eval.candidates };
    super::drive_and_report(run, cfg, &mut policy, preset, &c.eval, trained, Measured::Handcrafted)
}

/// As behavioral cloning, with the candidates' action branch on top.
pub fn estimate_s(c: &TrunkRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * t.batch as f64 * 0.00067 * 1.6
        + super::trial_count(&c.eval, None) as f64 * super::DECISIONS_PER_TRIAL * 0.001
}
