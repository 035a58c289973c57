//! A critic run: trains V_hat on the frozen predictor of a finished predictor run, then
//! drives with both (predict every candidate's future, take the one V_hat scores best), and
//! measures whether V_hat prefers the expert's action.

use crate::eval::ranking::critic_ranking;
use crate::models::policy::CriticPolicy;
use crate::models::trunk::TrunkHead;
use crate::models::Predictor;
use crate::nn::checkpoint;
use crate::nn::params::ParamStore;
use crate::rundir::config::CriticRun;
use crate::rundir::results::PolicyResults;
use crate::rundir::{self, KindConfig, Measured, Results, RunConfig, RunDir, RunState, Status};
use crate::sim::Preset;
use crate::train::objectives::{Batches, CriticObjective};
use crate::train::{train_loop, Ended, Sink, TrainConfig};
use anyhow::{bail, Context, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::time::Instant;

/// Training states the ranking diagnostic scores.
const RANKING_STATES: usize = 64;

/// The paper's critic training: 12,000 iterations at lr 5e-6.
pub fn train_defaults(preset: Preset) -> TrainConfig {
    TrainConfig { steps: 12_000, lr: 5e-6, ..TrainConfig::paper(preset) }
}

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &CriticRun) -> Result<Ended> {
    let ds = super::load_dataset(run, &c.dataset)?;
    let preset = super::preset_of(&ds)?;
    let (tc, ec) = (&c.train, &c.eval);
    let pred_dir = run.resolve(&c.predictor_run);
    let pred_cfg = RunConfig::read(&pred_dir).context("the critic's predictor run")?;
    if Status::read(&pred_dir).map(|s| s.state) != Some(RunState::Done) {
        bail!("predictor run {} has not finished", pred_dir.display());
    }
    let KindConfig::Predictor(pred) = &pred_cfg.spec else {
        bail!("{} is a {} run, not a predictor run", pred_dir.display(), pred_cfg.kind());
    };
    let mut predictor_ps = ParamStore::new(pred_cfg.seed);
    let predictor = Predictor::new(&mut predictor_ps.scope("pred"), &pred.predictor);
    checkpoint::load(&rundir::final_checkpoint(&pred_dir), &mut predictor_ps, None)?;
    let batches = Batches::new(&ds, 2, tc.skip, tc.batch)?;
    let mut ps = ParamStore::new(cfg.seed);
    let t0 = Instant::now();
    let critic = TrunkHead::new(&mut ps.scope("critic"), &c.trunk, 1);
    let mut obj = CriticObjective { predictor, predictor_ps, critic, batches, cfg: tc.clone() };
    run.begin_stage("train", tc.steps)?;
    if train_loop(run, tc, cfg.seed, &mut ps, &ds, &mut obj)? == Ended::Stopped {
        return Ok(Ended::Stopped);
    }
    let params = ps.trainable_count();
    let CriticObjective { predictor, mut predictor_ps, critic, .. } = obj;
    let r = critic_ranking(
        &predictor,
        &mut predictor_ps,
        &critic,
        &mut ps,
        &ds,
        tc.skip,
        RANKING_STATES,
        tc.candidate_max_deg,
        cfg.seed ^ 0x4a4e,
    )?;
    run.log(&format!(
        "expert action in the top {} of {} on training states: critic {:.0}%, oracle {:.0}%, chance {:.0}%",
        r.top,
        r.candidates,
        100.0 * r.critic.rate,
        100.0 * r.oracle.rate,
        100.0 * r.chance
    ));
    let train_s = t0.elapsed().as_secs_f64();
    let mut policy = CriticPolicy {
        predictor,
        predictor_ps,
        critic,
        critic_ps: ps,
        candidates: ec.candidates,
        rng: StdRng::seed_from_u64(cfg.seed ^ 0xe7a1),
    };
    let t1 = Instant::now();
    let closed_loop = super::drive(run, &mut policy, preset, ec)?;
    let measured = PolicyResults {
        model: pred.predictor.name(),
        preset,
        params,
        closed_loop,
        ranking: Some(r),
        train_s,
        eval_s: t1.elapsed().as_secs_f64(),
    };
    run.write_results(&Results::new(&cfg.name, Measured::Critic(measured)))?;
    Ok(Ended::Finished)
}

/// Every training sample runs the predictor and V_hat on each candidate.
pub fn estimate_s(c: &CriticRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * (t.batch * t.candidates) as f64 * 0.0009
        + super::trial_count(&c.eval, None) as f64 * super::DECISIONS_PER_TRIAL * 0.02
}
