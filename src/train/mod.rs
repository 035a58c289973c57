//! Training: one loop for every model (seeded batches, Adam, periodic test evaluation,
//! metrics, checkpoints, resume, stop requests, non-finite guards) and an objective per model.

pub mod objectives;

use crate::data::{Dataset, Split};
use crate::nn::loss::Distance;
use crate::nn::params::ParamStore;
use crate::nn::tensor::*;
use crate::nn::{checkpoint, Adam};
use crate::rundir::{RunDir, RunState, Status};
use crate::sim::seeds::mix64;
use anyhow::{bail, Result};
use dfdx::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::time::Instant;

/// How the critic's training candidates are drawn around each expert state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CandidateMode {
    /// The paper's text: headings uniform in [-max_deg, +max_deg].
    Uniform,
    /// The official code: the expert action plus candidates within +-max_deg of its heading.
    ExpertNeighbourhood,
}

/// What V_hat regresses onto.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CriticTarget {
    /// The paper's text: distance between the true next image and the predicted one.
    TrueNext,
    /// The official code: distance to the image predicted for the expert action.
    PredictedExpert,
}

/// Training hyperparameters. Every field is explicit in a resolved run config; the defaults
/// per model are the paper's (see [`TrainConfig::paper`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    pub steps: u64,
    pub batch: usize,
    pub lr: f32,
    /// Frames per training sequence (the predictor; 2 for models that learn from pairs).
    pub seq_len: usize,
    /// Frames between consecutive sequence elements.
    pub skip: usize,
    /// Weight of the KL term.
    pub beta: f32,
    pub distance: Distance,
    pub log_every: u64,
    pub eval_every: u64,
    pub eval_batches: usize,
    pub checkpoint_every: u64,
    /// Candidates per state (critic and handcrafted critic).
    pub candidates: usize,
    pub candidate_mode: CandidateMode,
    pub candidate_max_deg: f32,
    pub critic_target: CriticTarget,
    /// Weight of the forward model's own loss in forward consistency.
    pub fc_lambda: f32,
}

impl TrainConfig {
    /// The paper's hyperparameters for a model kind. `skip` makes the expert move about 0.2 m
    /// between sequence elements (the step length of the candidates), which is 8 frames of the
    /// lab data and 16 of the sim data.
    pub fn paper(kind: crate::rundir::Kind, preset: crate::sim::Preset) -> Self {
        use crate::rundir::Kind;
        let skip = match preset {
            crate::sim::Preset::Lab => 8,
            crate::sim::Preset::Sim => 16,
        };
        let (steps, lr, seq_len) = match kind {
            Kind::Predictor => (60_000, 1e-3, 5),
            Kind::Critic => (12_000, 5e-6, 2),
            _ => (20_000, 1e-3, 2),
        };
        TrainConfig {
            steps,
            batch: 60,
            lr,
            seq_len,
            skip,
            beta: 1e-4,
            distance: Distance::L1,
            log_every: 10,
            eval_every: 500,
            eval_batches: 4,
            checkpoint_every: 500,
            candidates: 16,
            candidate_mode: CandidateMode::Uniform,
            candidate_max_deg: 30.0,
            critic_target: CriticTarget::TrueNext,
            fc_lambda: 1.0,
        }
    }
}

/// A model's training objective: the loss of one batch.
pub trait Objective {
    /// The loss of the batch drawn from `split` with `seed`, and its named terms.
    fn loss(
        &mut self,
        ps: &mut ParamStore,
        ds: &Dataset,
        split: Split,
        seed: u64,
        train: bool,
    ) -> (Scalar<Taped>, Vec<(&'static str, f32)>);
    /// Samples per batch (for throughput).
    fn samples(&self) -> usize;
}

/// How a training loop ended.
#[derive(Debug, PartialEq, Eq)]
pub enum Ended {
    Finished,
    Stopped,
}

/// Runs (or resumes) training; checkpoints go to RUN/checkpoints/last.safetensors and, by
/// test loss, best.safetensors.
pub fn train_loop(
    run: &RunDir,
    cfg: &TrainConfig,
    seed: u64,
    ps: &mut ParamStore,
    ds: &Dataset,
    obj: &mut dyn Objective,
) -> Result<Ended> {
    let mut adam = Adam::new(cfg.lr);
    let last = run.checkpoint("last");
    let mut start = 0u64;
    let mut best = f64::INFINITY;
    if last.exists() {
        let meta = checkpoint::load(&last, ps, Some(&mut adam))?;
        start = meta.get("step").and_then(|s| s.parse().ok()).unwrap_or(0);
        best = meta.get("best_test_loss").and_then(|s| s.parse().ok()).unwrap_or(f64::INFINITY);
        run.log(&format!("resuming from {} at step {start}", last.display()));
    }
    let mut status = Status::new("train", cfg.steps);
    status.step = start;
    run.write_status(&status)?;
    let save = |ps: &ParamStore, adam: &Adam, step: u64, best: f64, name: &str| -> Result<()> {
        let meta =
            HashMap::from([("step".to_string(), step.to_string()), ("best_test_loss".to_string(), best.to_string())]);
        checkpoint::save(&run.checkpoint(name), ps, Some(adam), &meta)
    };
    let t0 = Instant::now();
    let mut window = Instant::now();
    let mut window_steps = 0u64;
    for step in start..cfg.steps {
        if run.stop_requested() {
            save(ps, &adam, step, best, "last")?;
            status.step = step;
            status.state = RunState::Stopped;
            status.message = format!("stopped at step {step}; run again to resume");
            run.write_status(&status)?;
            run.log(&status.message);
            return Ok(Ended::Stopped);
        }
        let (loss, terms) = obj.loss(ps, ds, Split::Train, mix64(seed ^ mix64(step)), true);
        let total = loss.array();
        for (name, v) in terms.iter().chain([&("loss", total)]) {
            if !v.is_finite() {
                bail!("step {step}: loss term `{name}` is not finite ({v})");
            }
        }
        let mut grads = loss.backward();
        adam.update(ps, &mut grads);
        drop(grads);
        window_steps += 1;
        let done = step + 1;
        if done % cfg.log_every == 0 || done == cfg.steps {
            let secs = window.elapsed().as_secs_f64();
            let rate = (window_steps * obj.samples() as u64) as f64 / secs.max(1e-9);
            let mut m = serde_json::json!({"step": done, "split": "train", "loss": total, "lr": cfg.lr,
                "samples_per_s": rate, "time_s": t0.elapsed().as_secs_f64()});
            for (name, v) in &terms {
                m[*name] = serde_json::json!(v);
            }
            run.metric(&m)?;
            let per_step = secs / window_steps as f64;
            status.step = done;
            status.last_loss = Some(total as f64);
            status.eta_s = Some(per_step * (cfg.steps - done) as f64);
            status.updated_s = crate::rundir::status::now_s();
            run.write_status(&status)?;
            window = Instant::now();
            window_steps = 0;
        }
        if (done % cfg.eval_every == 0 || done == cfg.steps) && !ds.test.is_empty() {
            let mut sums: Vec<(&'static str, f64)> = Vec::new();
            let mut total_test = 0f64;
            for b in 0..cfg.eval_batches {
                // The same test batches at every evaluation, so curves compare.
                let (l, terms) = obj.loss(ps, ds, Split::Test, mix64(seed ^ 0x7e57 ^ b as u64), false);
                total_test += l.array() as f64;
                for (i, (n, v)) in terms.iter().enumerate() {
                    if sums.len() <= i {
                        sums.push((n, 0.0));
                    }
                    sums[i].1 += *v as f64;
                }
            }
            let k = cfg.eval_batches.max(1) as f64;
            let test_loss = total_test / k;
            let mut m = serde_json::json!({"step": done, "split": "test", "loss": test_loss, "time_s": t0.elapsed().as_secs_f64()});
            for (n, v) in &sums {
                m[*n] = serde_json::json!(v / k);
            }
            run.metric(&m)?;
            if test_loss < best {
                best = test_loss;
                save(ps, &adam, done, best, "best")?;
            }
        }
        if done % cfg.checkpoint_every == 0 || done == cfg.steps {
            save(ps, &adam, done, best, "last")?;
        }
    }
    status.step = cfg.steps;
    status.eta_s = Some(0.0);
    run.write_status(&status)?;
    run.log(&format!("training finished: {} steps in {:.1} s", cfg.steps - start, t0.elapsed().as_secs_f64()));
    Ok(Ended::Finished)
}
