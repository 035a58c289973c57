//! A critic run: trains V_hat on the frozen predictor of a finished predictor run, then
//! drives with both (predict every candidate's future, take the one V_hat scores best), and
//! measures whether V_hat prefers the expert's action.

use super::Trained;
use crate::eval::ranking::critic_ranking;
use crate::models::policy::CriticPolicy;
use crate::models::trunk::TrunkHead;
use crate::models::Predictor;
use crate::nn::checkpoint;
use crate::nn::params::ParamStore;
use crate::rundir::config::CriticRun;
use crate::rundir::{self, KindConfig, Measured, RunConfig, RunDir, RunState, Status};
use crate::sim::Preset;
use crate::train::objectives::CriticObjective;
use crate::train::{Ended, Sink, TrainConfig};
use anyhow::{bail, Context, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;

/// Training states the ranking diagnostic scores.
const RANKING_STATES: usize = 64;

/// The paper's critic training: 12,000 iterations at lr 5e-6.
pub fn train_defaults(preset: Preset) -> TrainConfig {
    TrainConfig { steps: 12_000, lr: 5e-6, ..TrainConfig::paper(preset) }
}

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &CriticRun) -> Result<Ended> {
    let (ds, preset) = super::load_dataset(run, &c.dataset)?;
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
    let mut ps = ParamStore::new(cfg.seed);
    let critic = TrunkHead::new(&mut ps.scope("critic"), &c.trunk, 1);
    let batches = super::pairs(&ds, tc)?;
    let mut obj = CriticObjective { predictor, predictor_ps, critic, batches, cfg: tc.clone() };
    let Some(train_s) = super::train(run, tc, cfg.seed, &mut ps, &ds, &mut obj)? else {
        return Ok(Ended::Stopped);
    };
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
    let trained = Trained { model: pred.predictor.name(), params, train_s, ranking: Some(r) };
    let mut policy = CriticPolicy {
        predictor,
        predictor_ps,
        critic,
        critic_ps: ps,
        candidates: ec.candidates,
        rng: StdRng::seed_from_u64(cfg.seed ^ 0xe7a1),
    };
    super::drive_and_report(run, cfg, &mut policy, preset, ec, trained, Measured::Critic)
}

/// Every training sample runs the predictor and V_hat on each candidate.
pub fn estimate_s(c: &CriticRun) -> f64 {
    let t = &c.train;
    t.steps as f64 * (t.batch * t.candidates) as f64 * 0.0009
        + super::trial_count(&c.eval, None) as f64 * super::DECISIONS_PER_TRIAL * 0.02
}
