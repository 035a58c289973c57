//! Behavioral cloning: the trunk regresses the expert's action from the current frame, then
//! drives by it.

use super::Trained;
use crate::models::policy::BcPolicy;
use crate::models::trunk::TrunkHead;
use crate::nn::params::ParamStore;
use crate::rundir::config::TrunkRun;
use crate::rundir::{Measured, RunConfig, RunDir};
use crate::train::objectives::BcObjective;
use crate::train::Ended;
use anyhow::Result;

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &TrunkRun) -> Result<Ended> {
    let (ds, preset) = super::load_dataset(run, &c.dataset)?;
    let mut ps = ParamStore::new(cfg.seed);
    let net = TrunkHead::new(&mut ps.scope("bc"), &c.trunk, 3);
    let mut obj = BcObjective { net, batches: super::pairs(&ds, &c.train)? };
    let Some(train_s) = super::train(run, &c.train, cfg.seed, &mut ps, &ds, &mut obj)? else {
        return Ok(Ended::Stopped);
    };
    let trained = Trained { model: cfg.model.clone(), params: ps.trainable_count(), train_s, ranking: None };
    let mut policy = BcPolicy { net: obj.net, ps };
    super::drive_and_report(run, cfg, &mut policy, preset, &c.eval, trained, Measured::Bc)
}

pub fn estimate_s(c: &TrunkRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * t.batch as f64 * 0.00067
        + super::trial_count(&c.eval, None) as f64 * super::DECISIONS_PER_TRIAL * 0.001
}
