//! Forward consistency (Pathak et al. 2018): a goal-conditioned policy trained jointly with a
//! Det-Linear forward model; drives towards the goal image of each trial.

use crate::models::policy::GoalConditionedPolicy;
use crate::models::trunk::GoalPolicy;
use crate::models::Predictor;
use crate::nn::params::ParamStore;
use crate::rundir::config::ForwardConsistencyRun;
use crate::rundir::results::PolicyResults;
use crate::rundir::{Measured, Results, RunConfig, RunDir};
use crate::train::objectives::{Batches, ForwardConsistencyObjective};
use crate::train::{train_loop, Ended};
use anyhow::Result;
use std::time::Instant;

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &ForwardConsistencyRun) -> Result<Ended> {
    let ds = super::load_dataset(run, &c.dataset)?;
    let preset = super::preset_of(&ds)?;
    let batches = Batches::new(&ds, 2, c.train.skip, c.train.batch)?;
    let mut ps = ParamStore::new(cfg.seed);
    let t0 = Instant::now();
    let policy = GoalPolicy::new(&mut ps.scope("policy"), &c.trunk);
    let forward = Predictor::new(&mut ps.scope("forward"), &c.predictor);
    let mut obj = ForwardConsistencyObjective { policy, forward, batches, cfg: c.train.clone() };
    run.begin_stage("train", c.train.steps)?;
    if train_loop(run, &c.train, cfg.seed, &mut ps, &ds, &mut obj)? == Ended::Stopped {
        return Ok(Ended::Stopped);
    }
    let train_s = t0.elapsed().as_secs_f64();
    let params = ps.trainable_count();
    let mut policy = GoalConditionedPolicy { net: obj.policy, ps };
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
    run.write_results(&Results::new(&cfg.name, Measured::ForwardConsistency(measured)))?;
    Ok(Ended::Finished)
}

/// The forward model dominates: a Det-Linear predictor step per sample.
pub fn estimate_s(c: &ForwardConsistencyRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * t.batch as f64 * 0.0041
        + super::trial_count(&c.eval, None) as f64 * super::DECISIONS_PER_TRIAL * 0.001
}
