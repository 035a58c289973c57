//! Forward consistency (Pathak et al. 2018): a goal-conditioned policy trained jointly with a
//! Det-Linear forward model; drives towards the goal image of each trial.

use super::Trained;
use crate::models::policy::GoalConditionedPolicy;
use crate::models::trunk::GoalPolicy;
use crate::models::Predictor;
use crate::nn::params::ParamStore;
use crate::rundir::config::ForwardConsistencyRun;
use crate::rundir::{Measured, RunConfig, RunDir};
use crate::train::objectives::ForwardConsistencyObjective;
use crate::train::Ended;
use anyhow::Result;

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &ForwardConsistencyRun) -> Result<Ended> {
    let (ds, preset) = super::load_dataset(run, &c.dataset)?;
    let mut ps = ParamStore::new(cfg.seed);
    let policy = GoalPolicy::new(&mut ps.scope("policy"), &c.trunk);
    let forward = Predictor::new(&mut ps.scope("forward"), &c.predictor);
    let batches = super::pairs(&ds, &c.train)?;
    let mut obj = ForwardConsistencyObjective { policy, forward, batches, cfg: c.train.clone() };
    let Some(train_s) = super::train(run, &c.train, cfg.seed, &mut ps, &ds, &mut obj)? else {
        return Ok(Ended::Stopped);
    };
    let trained = Trained { model: cfg.model.clone(), params: ps.trainable_count(), train_s, ranking: None };
    let mut policy = GoalConditionedPolicy { net: obj.policy, ps };
    super::drive_and_report(
        run,
        cfg,
        &mut policy,
        (preset, ds.expert_style()),
        &c.eval,
        trained,
        Measured::ForwardConsistency,
    )
}

/// The forward model dominates: a Det-Linear predictor step per sample.
pub fn estimate_s(c: &ForwardConsistencyRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * t.batch as f64 * 0.0041
        + crate::eval::trial_count(&c.eval, crate::sim::Preset::Lab) as f64 * super::DECISIONS_PER_TRIAL * 0.001
}
