//! One interface for closed-loop control: given the current frame (and, for forward
//! consistency, the goal image) return an action (dx forward, dy left, dtheta) in the robot
//! frame.

use super::futures::Futures;
use super::trunk::{GoalPolicy, HandcraftedCritic, TrunkHead};
use crate::nn::layers::Mode;
use crate::nn::params::ParamStore;
use crate::nn::tensor::*;
use crate::sim::{Env, Renderer};
use rand::rngs::StdRng;
use serde::{Deserialize, Serialize};

pub trait Policy {
    /// `frame` and `goal` are 64x64 RGB, HWC bytes as the simulator renders them.
    fn act(&mut self, frame: &[u8], goal: Option<&[u8]>) -> [f32; 3];

    /// The simulator's state before each decision. Only the controls use it (the privileged
    /// ceiling reads the target's bearing, a critic on true futures renders them); every
    /// learned policy sees images only.
    fn observe_state(&mut self, _env: &Env) {}

    /// After [`Policy::act`], from the same state: a critic on predicted futures decides again
    /// on the rendered true futures (when asked to; see [`CriticPolicy::with_shadow`]), and its
    /// predictions are matched against the rendered view of `privileged_deg`, the heading change
    /// the privileged policy takes from here. The trial is driven by `act`'s choice; nothing
    /// here changes it.
    fn shadow(&mut self, _env: &Env, _privileged_deg: f32) -> Option<Shadow> {
        None
    }
}

/// The same critic, the same state, the candidates' rendered true futures in place of its
/// predictor's: which of the two limits a critic policy where it actually drives. Measured
/// outside the timed decision; the trial goes on with the predicted futures' choice.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shadow {
    /// The heading change the critic chooses on the rendered futures.
    pub chosen_deg: f32,
    /// The candidate whose predicted future is nearest (L1) the rendered view of the privileged
    /// choice: where the predictions on this state point, whatever the critic makes of them.
    pub oracle_deg: f32,
    /// Mean |predicted - rendered| per pixel in [0, 1], over the candidates.
    pub l1: f32,
    /// Mean |I(+15) - I(-15)| per pixel in [0, 1] between the candidates nearest +-15 degrees,
    /// predicted and rendered: the counterfactual section's action sensitivity, on this state.
    pub sensitivity: f32,
    pub true_sensitivity: f32,
}

/// How a candidate's translation relates to its heading change phi.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Geometry {
    /// The official code: the step goes along the final heading, (R cos phi, R sin phi, phi).
    #[default]
    Heading,
    /// An extension: along the chord of an arc that turns by phi, (R cos phi/2, R sin phi/2,
    /// phi), as the expert's own steps do.
    Chord,
}

/// The action of step length `r` and heading change `phi` in `geometry`.
pub fn action_at(r: f32, phi: f32, geometry: Geometry) -> [f32; 3] {
    let along = match geometry {
        Geometry::Heading => phi,
        Geometry::Chord => 0.5 * phi,
    };
    [r * along.cos(), r * along.sin(), phi]
}

/// Candidate actions for one decision.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CandidateConfig {
    pub count: usize,
    /// Headings spread evenly over [-max_deg, +max_deg].
    pub max_deg: f32,
    /// Step length R in metres.
    pub step_m: f32,
    /// Where a candidate's step goes; training candidates follow the same rule.
    pub geometry: Geometry,
}

impl Default for CandidateConfig {
    fn default() -> Self {
        CandidateConfig { count: 60, max_deg: 30.0, step_m: 0.2, geometry: Geometry::Heading }
    }
}

impl CandidateConfig {
    /// The actions for phi evenly over the range (see [`action_at`]), as rows of 3.
    pub fn actions(&self) -> Vec<f32> {
        let n = self.count.max(1);
        (0..n)
            .flat_map(|j| {
                let f = if n == 1 { 0.5 } else { j as f32 / (n - 1) as f32 };
                let phi = (-self.max_deg + 2.0 * self.max_deg * f).to_radians();
                action_at(self.step_m, phi, self.geometry)
            })
            .collect()
    }
}

/// An HWC u8 frame as a (3, 1, 64, 64) tensor in [0, 1].
pub fn frame_tensor(dev: &Dev, frame: &[u8], size: usize) -> T4 {
    let px = size * size;
    let mut v = vec![0f32; 3 * px];
    crate::data::loader::hwc_into_cnhw(frame, &mut v, 1, 0, px);
    tensor(dev, v, [3, 1, size, size])
}

fn argbest(scores: &[f32], lowest: bool) -> usize {
    let mut best = 0;
    for (i, &s) in scores.iter().enumerate() {
        if (lowest && s < scores[best]) || (!lowest && s > scores[best]) {
            best = i;
        }
    }
    best
}

/// Future image similarity: predict the image under each candidate, score each with V_hat,
/// take the most expert-like (smallest V_hat). With simulated futures the candidates' true
/// views are rendered in [`Policy::observe_state`].
pub struct CriticPolicy {
    pub futures: Futures,
    pub critic: TrunkHead,
    pub critic_ps: ParamStore,
    pub candidates: CandidateConfig,
    pub rng: StdRng,
    rendered: Option<T4>,
    renderer: Renderer,
    /// Whether [`Policy::shadow`] measures; with it, the last decision's predicted futures.
    shadow: bool,
    last_predicted: Option<T4>,
}

impl CriticPolicy {
    pub fn new(
        futures: Futures,
        critic: TrunkHead,
        critic_ps: ParamStore,
        candidates: CandidateConfig,
        rng: StdRng,
    ) -> Self {
        CriticPolicy {
            futures,
            critic,
            critic_ps,
            candidates,
            rng,
            rendered: None,
            renderer: Renderer::new(),
            shadow: false,
            last_predicted: None,
        }
    }

    /// Every decision on predicted futures is also made on the rendered ones ([`Shadow`]).
    pub fn with_shadow(mut self, on: bool) -> Self {
        self.shadow = on && matches!(self.futures, Futures::Predicted { .. });
        self
    }

    /// The candidates' true next views from the simulator's state, as one (3, k, 64, 64) batch.
    fn render_candidates(&mut self, env: &Env) -> T4 {
        let acts = self.candidates.actions();
        let k = acts.len() / 3;
        let px = 64 * 64;
        let mut v = vec![0f32; 3 * k * px];
        for (j, a) in acts.chunks(3).enumerate() {
            let pose = env.pose().apply([a[0], a[1], a[2]]);
            let f = self.renderer.render(&env.scenario.world, pose, env.steps() as u32 + 1);
            crate::data::loader::hwc_into_cnhw(&f.rgb, &mut v, k, j, px);
        }
        tensor(self.critic_ps.device(), v, [3, k, 64, 64])
    }

    /// V_hat of every candidate's future for one frame.
    pub fn scores(&mut self, frame: &[u8]) -> Vec<f32> {
        let dev = self.critic_ps.device().clone();
        let acts = self.candidates.actions();
        let k = acts.len() / 3;
        let futures = match &mut self.futures {
            Futures::Predicted { predictor, ps } => {
                let x = frame_tensor(&dev, frame, 64);
                let f = predictor.predict_candidates(ps, x, &acts, k, &mut self.rng, Mode::Eval);
                if self.shadow {
                    // Shares the buffer: the critic's forward pass reads it without writing.
                    self.last_predicted = Some(f.clone());
                }
                f
            }
            Futures::Simulated => self.rendered.take().expect("true futures are rendered in observe_state"),
        };
        self.critic.forward(&mut self.critic_ps, futures, Mode::Eval).as_vec()
    }
}

impl Policy for CriticPolicy {
    fn observe_state(&mut self, env: &Env) {
        if let Futures::Simulated = self.futures {
            self.rendered = Some(self.render_candidates(env));
        }
    }

    fn shadow(&mut self, env: &Env, privileged_deg: f32) -> Option<Shadow> {
        let predicted = self.last_predicted.take()?.as_vec();
        let rendered = self.render_candidates(env);
        let truth = rendered.as_vec();
        let acts = self.candidates.actions();
        let k = acts.len() / 3;
        let scores = self.critic.forward(&mut self.critic_ps, rendered, Mode::Eval).as_vec();
        let l1 = predicted.iter().zip(&truth).map(|(p, t)| (p - t).abs() as f64).sum::<f64>() / predicted.len() as f64;
        let nearest = |deg: f32| {
            let r = deg.to_radians();
            (0..k).min_by(|&a, &b| (acts[3 * a + 2] - r).abs().total_cmp(&(acts[3 * b + 2] - r).abs())).unwrap_or(0)
        };
        // Planes are (3, k, 64, 64): candidate j's image is 3 strips of 64 * 64.
        let px = 64 * 64;
        let diff = |x: &[f32], i: usize, y: &[f32], j: usize| -> f64 {
            let sum: f64 = (0..3)
                .map(|c| {
                    let (a, b) = (&x[(c * k + i) * px..][..px], &y[(c * k + j) * px..][..px]);
                    a.iter().zip(b).map(|(p, q)| (p - q).abs() as f64).sum::<f64>()
                })
                .sum();
            sum / (3 * px) as f64
        };
        // The counterfactual section's sensitivity, between the candidates nearest +-15 degrees.
        let (lo, hi) = (nearest(-15.0), nearest(15.0));
        let privileged = nearest(privileged_deg);
        let to_privileged: Vec<f64> = (0..k).map(|j| diff(&predicted, j, &truth, privileged)).collect();
        let oracle = (0..k).min_by(|&a, &b| to_privileged[a].total_cmp(&to_privileged[b]));
        Some(Shadow {
            chosen_deg: acts[3 * argbest(&scores, true) + 2].to_degrees(),
            oracle_deg: acts[3 * oracle.unwrap_or(0) + 2].to_degrees(),
            l1: l1 as f32,
            sensitivity: diff(&predicted, hi, &predicted, lo) as f32,
            true_sensitivity: diff(&truth, hi, &truth, lo) as f32,
        })
    }

    fn act(&mut self, frame: &[u8], _goal: Option<&[u8]>) -> [f32; 3] {
        let s = self.scores(frame);
        let acts = self.candidates.actions();
        let j = argbest(&s, true);
        [acts[3 * j], acts[3 * j + 1], acts[3 * j + 2]]
    }
}

/// Behavioral cloning: execute the predicted action.
pub struct BcPolicy {
    pub net: TrunkHead,
    pub ps: ParamStore,
}

impl Policy for BcPolicy {
    fn act(&mut self, frame: &[u8], _goal: Option<&[u8]>) -> [f32; 3] {
        let x = frame_tensor(self.ps.device(), frame, 64);
        let a = self.net.forward(&mut self.ps, x, Mode::Eval).as_vec();
        [a[0], a[1], a[2]]
    }
}

/// The handcrafted critic: the candidate with the highest Q_hat(I, a).
pub struct HandcraftedPolicy {
    pub net: HandcraftedCritic,
    pub ps: ParamStore,
    pub candidates: CandidateConfig,
}

impl Policy for HandcraftedPolicy {
    fn act(&mut self, frame: &[u8], _goal: Option<&[u8]>) -> [f32; 3] {
        let dev = self.ps.device().clone();
        let acts = self.candidates.actions();
        let k = acts.len() / 3;
        let x = frame_tensor(&dev, frame, 64);
        let a = super::predictor::actions_tensor(&dev, &acts, k);
        let q = self.net.forward(&mut self.ps, x, a, k, Mode::Eval).as_vec();
        let j = argbest(&q, false);
        [acts[3 * j], acts[3 * j + 1], acts[3 * j + 2]]
    }
}

/// Forward consistency: the goal-conditioned policy, given the task's goal image.
pub struct GoalConditionedPolicy {
    pub net: GoalPolicy,
    pub ps: ParamStore,
}

impl Policy for GoalConditionedPolicy {
    fn act(&mut self, frame: &[u8], goal: Option<&[u8]>) -> [f32; 3] {
        let dev = self.ps.device().clone();
        let x = frame_tensor(&dev, frame, 64);
        let g = frame_tensor(&dev, goal.expect("forward consistency needs the goal image"), 64);
        let a = self.net.forward(&mut self.ps, x, g, Mode::Eval).as_vec();
        [a[0], a[1], a[2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidates_span_the_range() {
        let c = CandidateConfig::default().actions();
        assert_eq!(c.len(), 180);
        assert!((c[2] + 30f32.to_radians()).abs() < 1e-6);
        assert!((c[179] - 30f32.to_radians()).abs() < 1e-6);
        for j in 0..60 {
            let r = (c[3 * j].powi(2) + c[3 * j + 1].powi(2)).sqrt();
            assert!((r - 0.2).abs() < 1e-6);
        }
    }
}
