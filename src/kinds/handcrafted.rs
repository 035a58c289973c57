//! The handcrafted critic Q_hat(I, a): scores a candidate action from the current frame,
//! without a predictor; drives by the candidate it scores best.

use crate::models::policy::HandcraftedPolicy;
use crate::models::trunk::HandcraftedCritic;
use crate::nn::params::ParamStore;
use crate::rundir::config::TrunkRun;
use crate::rundir::results::PolicyResults;
use crate::rundir::{Measured, Results, RunConfig, RunDir};
use crate::train::objectives::{Batches, HandcraftedObjective};
use crate::train::{train_loop, Ended};
use anyhow::Result;
use std::time::Instant;

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &TrunkRun) -> Result<Ended> {
    let ds = super::load_dataset(run, &c.dataset)?;
    let preset = super::preset_of(&ds)?;
    let batches = Batches::new(&ds, 2, c.train.skip, c.train.batch)?;
    let mut ps = ParamStore::new(cfg.seed);
    let t0 = Instant::now();
    let net = HandcraftedCritic::new(&mut ps.scope("handcrafted"), &c.trunk);
    let mut obj = HandcraftedObjective { net, batches, cfg: c.train.clone() };
    run.begin_stage("train", c.train.steps)?;
    if train_loop(run, &c.train, cfg.seed, &mut ps, &ds, &mut obj)? == Ended::Stopped {
        return Ok(Ended::Stopped);
    }
    let train_s = t0.elapsed().as_secs_f64();
    let params = ps.trainable_count();
    let mut policy = HandcraftedPolicy { net: obj.net, ps, candidates: c.eval.candidates };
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
    run.write_results(&Results::new(&cfg.name, Measured::Handcrafted(measured)))?;
    Ok(Ended::Finished)
}

/// As behavioral cloning, with the candidates' action branch on top.
pub fn estimate_s(c: &TrunkRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * t.batch as f64 * 0.00067 * 1.6
        + super::trial_count(&c.eval, None) as f64 * super::DECISIONS_PER_TRIAL * 0.001
}
