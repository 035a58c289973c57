//! A critic run: trains V_hat on the futures of the frozen predictor of a finished predictor
//! run (or on the simulator's true futures), then drives with both (every candidate's future,
//! the one V_hat scores best), and measures whether V_hat prefers the expert's action.

use super::Trained;
use crate::data::Split;
use crate::eval::ranking::diagnose;
use crate::models::futures::{sample_states, CandidateSet, Futures};
use crate::models::policy::CriticPolicy;
use crate::models::trunk::TrunkHead;
use crate::models::Predictor;
use crate::nn::checkpoint;
use crate::nn::layers::Mode;
use crate::nn::params::ParamStore;
use crate::rundir::config::{CriticRun, SIMULATOR};
use crate::rundir::{self, KindConfig, Measured, RunConfig, RunDir, RunState, Status};
use crate::sim::seeds::mix64;
use crate::sim::Preset;
use crate::train::objectives::{candidate_draw, CriticObjective};
use crate::train::{CriticTarget, Ended, Keep, Sink, TrainConfig};
use anyhow::{bail, Context, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;
use std::time::Instant;

/// The paper's critic training: 12,000 iterations at lr 5e-6.
pub fn train_defaults(preset: Preset) -> TrainConfig {
    TrainConfig { steps: 12_000, lr: 5e-6, ..TrainConfig::paper(preset) }
}

/// The futures a critic run scores: its predictor run's, frozen, or the simulator's.
fn futures_of(run: &RunDir, c: &CriticRun) -> Result<(Futures, String)> {
    let Some(rel) = &c.predictor_run else {
        return Ok((Futures::Simulated, SIMULATOR.to_string()));
    };
    let pred_dir = run.resolve(rel);
    let pred_cfg = RunConfig::read(&pred_dir).context("the critic's predictor run")?;
    if Status::read(&pred_dir).map(|s| s.state) != Some(RunState::Done) {
        bail!("predictor run {} has not finished", pred_dir.display());
    }
    let KindConfig::Predictor(pred) = &pred_cfg.spec else {
        bail!("{} is a {} run, not a predictor run", pred_dir.display(), pred_cfg.kind());
    };
    let mut ps = ParamStore::new(pred_cfg.seed);
    let predictor = Predictor::new(&mut ps.scope("pred"), &pred.predictor);
    checkpoint::load(&rundir::final_checkpoint(&pred_dir), &mut ps, None)?;
    Ok((Futures::Predicted { predictor, ps }, pred.predictor.name()))
}

/// V_hat of every candidate future of `set`, lower is more expert-like.
fn scores(critic: &TrunkHead, ps: &mut ParamStore, set: &CandidateSet) -> Vec<f32> {
    let dev = ps.device().clone();
    let idx: Vec<usize> = (0..set.len()).collect();
    idx.chunks(16).flat_map(|c| critic.forward(ps, set.tensor(&dev, c), Mode::Eval).as_vec()).collect()
}

pub fn execute(run: &RunDir, cfg: &RunConfig, c: &CriticRun) -> Result<Ended> {
    let (ds, preset) = super::load_dataset(run, &c.dataset)?;
    let (tc, ec) = (&c.train, &c.eval);
    let (mut futures, model) = futures_of(run, c)?;
    // The predictor is frozen: every training state's candidate futures are computed once.
    let expert_first = tc.critic_target == CriticTarget::PredictedExpert;
    let draw = candidate_draw(tc, ec.candidates.geometry, ec.candidates.step_m, expert_first);
    let states = sample_states(&ds, Split::Train, tc.skip, tc.cache_states, mix64(cfg.seed ^ 0xcac4e));
    run.begin_stage("futures", states.len() as u64)?;
    let t0 = Instant::now();
    let mut progress = |done: usize, total: usize| {
        let _ = run.update_status(|st| {
            st.step = done as u64;
            st.total_steps = total as u64;
        });
    };
    let train_set = CandidateSet::build(
        Some(&mut futures),
        &ds,
        Split::Train,
        states,
        tc.skip,
        &draw,
        cfg.seed ^ 0xf07,
        &mut progress,
    )?;
    let (held_out, split) = super::diagnostic_set(&ds, tc, ec, Some(&mut futures))?;
    run.log(&format!(
        "{model} futures of {} training states x {} candidates ({:.0} MiB) and {} held-out states in {:.1} s",
        train_set.len(),
        train_set.k,
        (train_set.image_bytes() + held_out.image_bytes()) as f64 / (1 << 20) as f64,
        held_out.len(),
        t0.elapsed().as_secs_f64()
    ));
    let mut ps = ParamStore::new(cfg.seed);
    let critic = TrunkHead::new(&mut ps.scope("critic"), &c.trunk, 1);
    let mut obj = CriticObjective { critic, train_set, held_out, cfg: tc.clone() };
    let Some(train_s) = super::train(run, tc, cfg.seed, &mut ps, &ds, &mut obj)? else {
        return Ok(Ended::Stopped);
    };
    let best = run.checkpoint("best");
    if tc.keep == Keep::BestTest && best.exists() {
        let meta = checkpoint::load(&best, &mut ps, None)?;
        run.log(&format!("driving with the best held-out checkpoint (step {})", meta.get("step").map_or("?", |s| s)));
    }
    let params = ps.trainable_count();
    let CriticObjective { critic, held_out, .. } = obj;
    let v = scores(&critic, &mut ps, &held_out);
    let r = diagnose(&held_out, split, tc.candidate_mode, tc.candidate_max_deg, &v);
    super::log_ranking(run, &r);
    let trained = Trained { model, params, train_s, ranking: Some(r) };
    let mut policy = CriticPolicy::new(futures, critic, ps, ec.candidates, StdRng::seed_from_u64(cfg.seed ^ 0xe7a1))
        .with_shadow(ec.shadow_every > 0);
    super::drive_and_report(run, cfg, &mut policy, (preset, ds.expert_style()), ec, trained, Measured::Critic)
}

/// Predicting (or rendering) the cached futures once, then V_hat forward and backward on each
/// candidate: about a millisecond an image each on a 2-core Xeon (measured 0.8-1.5 ms).
/// A decision takes about 20 ms; a shadow on true futures (60 renders and V_hat) about 70 more.
pub fn estimate_s(c: &CriticRun) -> f64 {
    let t = &c.train;
    let shadow =
        if c.eval.shadow_every > 0 && c.predictor_run.is_some() { 0.07 / c.eval.shadow_every as f64 } else { 0.0 };
    let per_decision = 0.02 + shadow;
    (t.cache_states * t.candidates) as f64 * 0.001
        + t.steps as f64 * (t.batch * t.candidates) as f64 * 0.001
        + crate::eval::trial_count(&c.eval, crate::sim::Preset::Lab) as f64 * super::DECISIONS_PER_TRIAL * per_decision
}
