//! Behavioral cloning: the trunk regresses the expert's action from the current frame, then
//! drives by it.

use crate::models::policy::BcPolicy;
use crate::models::trunk::TrunkHead;
use crate::nn::params::ParamStore;
use crate::rundir::config::TrunkRun;
use crate::rundir::results::PolicyResults;
use crate::rundir::{Measured, Results, RunConfig, RunDir};
use crate::train::objectives::{Batches, BcObjective};
use crate::train::{train_loop, Ended};
use anyhow::Result;
use std::time::Instant;

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &TrunkRun) -> Result<Ended> {
    let ds = super::load_dataset(run, &c.dataset)?;
    let preset = super::preset_of(&ds)?;
    let batches = Batches::new(&ds, 2, c.train.skip, c.train.batch)?;
    let mut ps = ParamStore::new(cfg.seed);
    let t0 = Instant::now();
    let net = TrunkHead::new(&mut ps.scope("bc"), &c.trunk, 3);
    let mut obj = BcObjective { net, batches };
    run.begin_stage("train", c.train.steps)?;
    if train_loop(run, &c.train, cfg.seed, &mut ps, &ds, &mut obj)? == Ended::Stopped {
        return Ok(Ended::Stopped);
    }
    let train_s = t0.elapsed().as_secs_f64();
    let params = ps.trainable_count();
    let mut policy = BcPolicy { net: obj.net, ps };
    let t1 = Instant::now();
    let closed_loop = super::drive(run, &mut policy, preset, &c.eval)?;
    let measured = PolicyResults {
        model: cfg.kind().name().into(),
        preset,
        params,
        closed_loop,
        ranking: None,
        train_s,
        eval_s: t1.elapsed().as_secs_f64(),
    };
    run.write_results(&Results::new(&cfg.name, Measured::Bc(measured)))?;
    Ok(Ended::Finished)
}

pub fn estimate_s(c: &TrunkRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * t.batch as f64 * 0.00067
        + super::trial_count(&c.eval, None) as f64 * super::DECISIONS_PER_TRIAL * 0.001
}
