//! Training: one loop for every model (seeded batches, Adam, periodic test evaluation,
//! metrics, checkpoints, resume, stop requests, non-finite guards) and an objective per model.
//! The loop reports through a [`Sink`]; it knows nothing of run folders.

pub mod objectives;

use crate::data::{Dataset, Split};
use crate::nn::loss::Distance;
use crate::nn::params::ParamStore;
use crate::nn::tensor::*;
use crate::nn::{checkpoint, Adam};
use crate::sim::seeds::mix64;
use anyhow::{bail, Result};
use dfdx::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::path::PathBuf;
use std::time::Instant;

/// Which split a metrics row measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MetricSplit {
    Train,
    Test,
}

/// One row of a training log: the loss at `step` (steps done, counted from 1) and its terms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MetricRow {
    pub step: u64,
    pub split: MetricSplit,
    pub loss: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lr: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples_per_s: Option<f64>,
    #[serde(default)]
    pub time_s: f64,
    /// The objective's named terms (`kl`, `recon`, ...).
    #[serde(flatten)]
    pub terms: BTreeMap<String, f64>,
}

/// Where training reports: a run folder implements it, a test can collect in memory.
pub trait Sink {
    /// A line for people.
    fn log(&self, msg: &str);
    /// A row of the training log.
    fn metric(&self, row: &MetricRow) -> Result<()>;
    /// Progress of the current stage: `step` of `total`, the last loss and time left.
    fn progress(&self, step: u64, total: u64, last_loss: Option<f64>, eta_s: Option<f64>) -> Result<()>;
    /// Training stopped on request at `step`, checkpointed; `message` says how to resume.
    fn stopped(&self, step: u64, message: &str) -> Result<()>;
    /// Where the checkpoint `name` (`last`, `best`) lives.
    fn checkpoint(&self, name: &str) -> PathBuf;
    /// True once a stop was requested: checkpoint and return [`Ended::Stopped`].
    fn stop_requested(&self) -> bool;
    /// Training (re)starts after `step` steps: drop logged rows past it, so that each step is
    /// logged once. Returns the `time_s` of the last row kept (0 without one).
    fn rewind_metrics(&self, step: u64) -> Result<f64>;
}

pub use crate::models::futures::{CandidateMode, CandidateStep};
pub use crate::nn::loss::CandidateLoss;

/// What V_hat regresses onto.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CriticTarget {
    /// The paper's text: distance between the true next image and the predicted one.
    TrueNext,
    /// The official code: distance to the image predicted for the expert action.
    PredictedExpert,
}

/// Which parameters a critic drives with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Keep {
    /// The official code: the checkpoint with the best held-out loss.
    #[default]
    BestTest,
    /// The parameters after the last step.
    Last,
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
    /// How V_hat's scores of a state's candidates are fitted (critic only).
    pub critic_loss: CandidateLoss,
    /// The training candidates' step length (critic and handcrafted critic).
    pub candidate_step: CandidateStep,
    /// Training states whose candidate futures the critic is trained on, predicted once (the
    /// predictor is frozen); more states cost memory (16 candidates of 12 KiB each) and the
    /// time to predict them.
    pub cache_states: usize,
    /// Which parameters the critic drives with.
    pub keep: Keep,
    /// Weight of the forward model's own loss in forward consistency.
    pub fc_lambda: f32,
    /// Predictors, an extension (the paper: 0): this many extra pairs per training batch whose
    /// action turns by a heading uniform in +-30 degrees (the candidates' range) at the
    /// expert's step length and whose next frame the simulator renders, drawn from
    /// `cache_states` training states (generated data only). Demonstrations rarely turn that
    /// far (the human-style lab expert: 1% of its pairs beyond 10 degrees), so without them a
    /// predictor can learn to ignore the action. The robot's analogue is random-action play data.
    #[serde(default)]
    pub counterfactual_pairs: usize,
    /// Critics, an extension (the paper: 0): this many more training states off the expert's
    /// path, each an expert state displaced sideways and turned, with the rendered view after
    /// the expert's noise-free command from there as the target
    /// ([`crate::models::futures::CandidateSet::off_path`]); generated data only. In the
    /// closed loop a critic drives through states no demonstration visits. Not written when 0,
    /// so the runs that leave it off keep their ids.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub off_path_states: usize,
    /// How the learning rate moves over the steps: the paper's constant `lr` (default), or an
    /// extension. Not written when constant, so the runs that leave it keep their ids.
    #[serde(default, skip_serializing_if = "LrSchedule::is_constant")]
    pub lr_schedule: LrSchedule,
    /// Stochastic predictors, an extension (the paper: 0): the KL weight rises linearly from 0
    /// to `beta` over this many steps (KL annealing, Bowman et al. 2016), so the decoder learns
    /// to read z before the prior is asked to match the posterior. Held-out rows use `beta`
    /// throughout, so curves compare. Not written when 0.
    #[serde(default, skip_serializing_if = "is_zero_u64")]
    pub beta_warmup: u64,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

fn is_zero_u64(n: &u64) -> bool {
    *n == 0
}

/// The learning rate at each step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LrSchedule {
    /// `lr` at every step (the paper and its code).
    #[default]
    Constant,
    /// Half a cosine from `lr` at the first step to zero after the last (Loshchilov and Hutter
    /// 2017, without restarts): large steps while the model finds the action, small ones to
    /// settle it in a short schedule.
    Cosine,
}

impl LrSchedule {
    fn is_constant(&self) -> bool {
        *self == LrSchedule::Constant
    }

    /// The rate for the step that follows `done` of `steps` steps.
    pub fn at(self, lr: f32, done: u64, steps: u64) -> f32 {
        match self {
            LrSchedule::Constant => lr,
            LrSchedule::Cosine => {
                let t = done as f64 / steps.max(1) as f64;
                (lr as f64 * 0.5 * (1.0 + (std::f64::consts::PI * t).cos())) as f32
            }
        }
    }
}

impl TrainConfig {
    /// Keys every config writes only when they are not the default.
    pub const OPTIONAL_KEYS: &'static [&'static str] = &["lr_schedule", "beta_warmup"];
    /// Keys a critic's config writes only when they are not the default.
    pub const CRITIC_OPTIONAL_KEYS: &'static [&'static str] = &["off_path_states", "lr_schedule", "beta_warmup"];

    /// The KL weight for the step that follows `done` steps: `beta`, or its warm-up ramp.
    pub fn beta_at(&self, done: u64) -> f32 {
        match self.beta_warmup {
            0 => self.beta,
            n => self.beta * ((done + 1) as f32 / n as f32).min(1.0),
        }
    }

    /// The paper's hyperparameters shared by every model (20,000 steps of batch 60 on pairs at
    /// lr 1e-3); each run kind overrides what differs for it. `skip` makes the expert move
    /// about 0.2 m between sequence elements (the step length of the candidates), which is 8
    /// frames of the lab data and 16 of the sim data.
    pub fn paper(preset: crate::sim::Preset) -> Self {
        let skip = match preset {
            crate::sim::Preset::Lab => 8,
            crate::sim::Preset::Sim => 16,
        };
        TrainConfig {
            steps: 20_000,
            batch: 60,
            lr: 1e-3,
            seq_len: 2,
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
            critic_loss: CandidateLoss::L1,
            candidate_step: CandidateStep::Expert,
            cache_states: 4096,
            keep: Keep::BestTest,
            fc_lambda: 1.0,
            counterfactual_pairs: 0,
            off_path_states: 0,
            lr_schedule: LrSchedule::Constant,
            beta_warmup: 0,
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
    /// Measurements of the model beyond its loss, taken once per test evaluation and logged
    /// in its row (a predictor's counterfactual quality); they must leave the model unchanged.
    fn probe(&mut self, _ps: &mut ParamStore, _ds: &Dataset) -> Vec<(&'static str, f64)> {
        Vec::new()
    }
    /// Told before each training step how many steps are done (for schedules inside the loss).
    fn at_step(&mut self, _done: u64) {}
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
    run: &dyn Sink,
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
        if let Some(name) = ps.first_non_finite() {
            bail!(
                "{} holds non-finite values in `{name}` (written by an older fisx); remove it to train from scratch",
                last.display()
            );
        }
        start = meta.get("step").and_then(|s| s.parse().ok()).unwrap_or(0);
        best = meta.get("best_test_loss").and_then(|s| s.parse().ok()).unwrap_or(f64::INFINITY);
        run.log(&format!("resuming from the last checkpoint, {} at step {start}", last.display()));
    } else {
        run.log("training from scratch (no checkpoint)");
    }
    // Rows past the checkpoint came from steps that are about to run again.
    let time_offset = run.rewind_metrics(start)?;
    run.progress(start, cfg.steps, None, None)?;
    // Only finite parameters are checkpointed: a run that diverged resumes from before it did.
    let save = |ps: &ParamStore, adam: &Adam, step: u64, best: f64, name: &str| -> Result<()> {
        if let Some(p) = ps.first_non_finite() {
            bail!(
                "step {step}: parameter `{p}` is not finite after the update (lr {}); not checkpointed, so a retry \
                 resumes from the last finite checkpoint",
                adam.lr
            );
        }
        let meta =
            HashMap::from([("step".to_string(), step.to_string()), ("best_test_loss".to_string(), best.to_string())]);
        checkpoint::save(&run.checkpoint(name), ps, Some(adam), &meta)
    };
    let t0 = Instant::now();
    let elapsed = || time_offset + t0.elapsed().as_secs_f64();
    let mut window = Instant::now();
    let mut window_steps = 0u64;
    for step in start..cfg.steps {
        if run.stop_requested() {
            save(ps, &adam, step, best, "last")?;
            let message = format!("stopped at step {step}; run again to resume");
            run.stopped(step, &message)?;
            run.log(&message);
            return Ok(Ended::Stopped);
        }
        adam.lr = cfg.lr_schedule.at(cfg.lr, step, cfg.steps);
        obj.at_step(step);
        let (loss, terms) = obj.loss(ps, ds, Split::Train, mix64(seed ^ mix64(step)), true);
        let total = loss.array();
        for (name, v) in terms.iter().chain([&("loss", total)]) {
            if !v.is_finite() {
                // Steps are counted from 1, as in metrics.jsonl.
                bail!("step {}: loss term `{name}` is not finite ({v})", step + 1);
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
            run.metric(&MetricRow {
                step: done,
                split: MetricSplit::Train,
                loss: total as f64,
                lr: Some(adam.lr),
                samples_per_s: Some(rate),
                time_s: elapsed(),
                terms: terms.iter().map(|(n, v)| (n.to_string(), *v as f64)).collect(),
            })?;
            let per_step = secs / window_steps as f64;
            run.progress(done, cfg.steps, Some(total as f64), Some(per_step * (cfg.steps - done) as f64))?;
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
            let probed = obj.probe(ps, ds);
            run.metric(&MetricRow {
                step: done,
                split: MetricSplit::Test,
                loss: test_loss,
                lr: None,
                samples_per_s: None,
                time_s: elapsed(),
                terms: sums
                    .iter()
                    .map(|(n, v)| (n.to_string(), v / k))
                    .chain(probed.into_iter().map(|(n, v)| (n.to_string(), v)))
                    .collect(),
            })?;
            if test_loss < best {
                best = test_loss;
                save(ps, &adam, done, best, "best")?;
            }
        }
        if done % cfg.checkpoint_every == 0 || done == cfg.steps {
            save(ps, &adam, done, best, "last")?;
        }
    }
    run.progress(cfg.steps, cfg.steps, None, Some(0.0))?;
    run.log(&format!("training finished: {} steps in {:.1} s", cfg.steps - start, t0.elapsed().as_secs_f64()));
    Ok(Ended::Finished)
}

#[cfg(test)]
mod tests {
    use super::{LrSchedule, TrainConfig};

    #[test]
    fn beta_warms_up_linearly_then_holds() {
        let mut cfg = TrainConfig { beta: 0.01, ..TrainConfig::paper(crate::sim::Preset::Lab) };
        assert_eq!(cfg.beta_at(0), 0.01);
        cfg.beta_warmup = 100;
        assert!((cfg.beta_at(0) - 0.0001).abs() < 1e-9, "the first step weighs 1/100");
        assert!((cfg.beta_at(49) - 0.005).abs() < 1e-9);
        assert_eq!(cfg.beta_at(99), 0.01);
        assert_eq!(cfg.beta_at(5000), 0.01);
    }

    #[test]
    fn cosine_schedule_runs_from_lr_to_zero_and_constant_stays() {
        let steps = 2000;
        assert_eq!(LrSchedule::Cosine.at(2e-3, 0, steps), 2e-3);
        assert!((LrSchedule::Cosine.at(2e-3, steps / 2, steps) - 1e-3).abs() < 1e-9);
        assert!(LrSchedule::Cosine.at(2e-3, steps - 1, steps) > 0.0);
        let rates: Vec<f32> = (0..steps).map(|s| LrSchedule::Cosine.at(2e-3, s, steps)).collect();
        assert!(rates.windows(2).all(|w| w[1] < w[0]), "the cosine decreases at every step");
        assert!((0..steps).all(|s| LrSchedule::Constant.at(2e-3, s, steps) == 2e-3));
    }
}
