//! The objective of every model (architecture.md, "Training").

use super::{CandidateMode, CriticTarget, Objective, TrainConfig};
use crate::data::{Dataset, SequenceBatch, SequenceSampler, Split};
use crate::models::predictor::{actions_tensor, sequence_frames, Predictor};
use crate::models::trunk::{GoalPolicy, HandcraftedCritic, TrunkHead};
use crate::nn::layers::Mode;
use crate::nn::loss::{distance, per_sample_l1};
use crate::nn::params::ParamStore;
use crate::nn::tensor::*;
use anyhow::Result;
use dfdx::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn mode(train: bool) -> Mode {
    if train {
        Mode::Train
    } else {
        Mode::Eval
    }
}

/// Seeded batch sampling for both splits.
pub struct Batches {
    train: SequenceSampler,
    test: Option<SequenceSampler>,
    batch: usize,
}

impl Batches {
    pub fn new(ds: &Dataset, seq_len: usize, skip: usize, batch: usize) -> Result<Self> {
        let train = SequenceSampler::new(ds, Split::Train, seq_len, skip, 0)?;
        let test = if ds.test.is_empty() { None } else { SequenceSampler::new(ds, Split::Test, seq_len, skip, 0).ok() };
        Ok(Batches { train, test, batch })
    }

    pub fn draw(&self, ds: &Dataset, split: Split, seed: u64) -> (SequenceBatch, StdRng) {
        let mut rng = StdRng::seed_from_u64(seed);
        let sampler = match split {
            Split::Test => self.test.as_ref().unwrap_or(&self.train),
            Split::Train => &self.train,
        };
        (sampler.sample(ds, self.batch, &mut rng), rng)
    }
}

/// An L1 regression term onto `target` (no gradient), with its value for the log.
fn l1_term(pred: T4<Taped>, target: &T4, name: &'static str) -> (Scalar<Taped>, Vec<(&'static str, f32)>) {
    let loss = distance(pred, target, crate::nn::loss::Distance::L1);
    let value = loss.array();
    (loss, vec![(name, value)])
}

fn frames(dev: &Dev, b: &SequenceBatch, t: usize) -> T4 {
    sequence_frames(dev, b, t, t + 1)
}

/// The future image predictor: per-step pixel distance plus beta * KL.
pub struct PredictorObjective {
    pub model: Predictor,
    pub batches: Batches,
    pub cfg: TrainConfig,
}

impl Objective for PredictorObjective {
    fn loss(
        &mut self,
        ps: &mut ParamStore,
        ds: &Dataset,
        split: Split,
        seed: u64,
        train: bool,
    ) -> (Scalar<Taped>, Vec<(&'static str, f32)>) {
        let (b, mut rng) = self.batches.draw(ds, split, seed);
        let (loss, parts) = self.model.sequence_loss(ps, &b, self.cfg.beta, self.cfg.distance, &mut rng, mode(train));
        let mut terms = vec![("recon", parts.recon)];
        if self.model.cfg.stochastic {
            terms.push(("kl", parts.kl));
        }
        (loss, terms)
    }
    fn samples(&self) -> usize {
        self.batches.batch
    }
}

/// Candidate actions around each expert action: `n` per state, rows of 3, states adjacent.
/// The step length is the expert's translation, so candidates differ from it only in heading.
pub fn training_candidates(expert: &[f32], n: usize, mode: CandidateMode, max_deg: f32, rng: &mut StdRng) -> Vec<f32> {
    let states = expert.len() / 3;
    let mut out = Vec::with_capacity(states * n * 3);
    for s in 0..states {
        let e = &expert[3 * s..3 * s + 3];
        let r = (e[0] * e[0] + e[1] * e[1]).sqrt();
        for j in 0..n {
            let phi = match mode {
                CandidateMode::Uniform => rng.gen_range(-max_deg..=max_deg).to_radians(),
                CandidateMode::ExpertNeighbourhood if j == 0 => {
                    out.extend_from_slice(e);
                    continue;
                }
                CandidateMode::ExpertNeighbourhood => e[2] + rng.gen_range(-max_deg..=max_deg).to_radians(),
            };
            out.extend_from_slice(&[r * phi.cos(), r * phi.sin(), phi]);
        }
    }
    out
}

/// V_hat on a frozen predictor.
pub struct CriticObjective {
    pub predictor: Predictor,
    pub predictor_ps: ParamStore,
    pub critic: TrunkHead,
    pub batches: Batches,
    pub cfg: TrainConfig,
}

impl Objective for CriticObjective {
    fn loss(
        &mut self,
        ps: &mut ParamStore,
        ds: &Dataset,
        split: Split,
        seed: u64,
        train: bool,
    ) -> (Scalar<Taped>, Vec<(&'static str, f32)>) {
        let (b, mut rng) = self.batches.draw(ds, split, seed);
        let dev = ps.device().clone();
        let k = self.cfg.candidates;
        let px = b.size * b.size;
        let mut mode_c = self.cfg.candidate_mode;
        if self.cfg.critic_target == CriticTarget::PredictedExpert {
            mode_c = CandidateMode::ExpertNeighbourhood; // candidate 0 is the expert action
        }
        let cands = training_candidates(b.actions_at(0), k, mode_c, self.cfg.candidate_max_deg, &mut rng);
        let pred = self.predictor.predict_candidates(
            &mut self.predictor_ps,
            frames(&dev, &b, 0),
            &cands,
            k,
            &mut rng,
            Mode::Eval,
        );
        let target: Vec<f32> = match self.cfg.critic_target {
            CriticTarget::TrueNext => per_sample_l1(data(&pred), b.frames_at(1), b.batch * k, k, px),
            CriticTarget::PredictedExpert => {
                // The expert's prediction is candidate 0 of each state.
                let (p, n) = (data(&pred), b.batch * k);
                let expert: Vec<f32> = (0..3)
                    .flat_map(|c| {
                        (0..b.batch)
                            .flat_map(move |s| p[(c * n + s * k) * px..(c * n + s * k + 1) * px].iter().copied())
                    })
                    .collect();
                per_sample_l1(p, &expert, n, k, px)
            }
        };
        let n = b.batch * k;
        let v = self.critic.forward(ps, pred.leaky_traced(), mode(train));
        l1_term(v, &tensor(&dev, target, [1, n, 1, 1]), "critic_l1")
    }
    fn samples(&self) -> usize {
        self.batches.batch * self.cfg.candidates
    }
}

/// Behavioral cloning: L1 to the expert action.
pub struct BcObjective {
    pub net: TrunkHead,
    pub batches: Batches,
}

impl Objective for BcObjective {
    fn loss(
        &mut self,
        ps: &mut ParamStore,
        ds: &Dataset,
        split: Split,
        seed: u64,
        train: bool,
    ) -> (Scalar<Taped>, Vec<(&'static str, f32)>) {
        let (b, _) = self.batches.draw(ds, split, seed);
        let dev = ps.device().clone();
        let a = self.net.forward(ps, frames(&dev, &b, 0).leaky_traced(), mode(train));
        l1_term(a, &actions_tensor(&dev, b.actions_at(0), b.batch), "action_l1")
    }
    fn samples(&self) -> usize {
        self.batches.batch
    }
}

/// The handcrafted critic: Q_hat(I, a) regresses -|dtheta_expert - dtheta_a|.
pub struct HandcraftedObjective {
    pub net: HandcraftedCritic,
    pub batches: Batches,
    pub cfg: TrainConfig,
}

impl Objective for HandcraftedObjective {
    fn loss(
        &mut self,
        ps: &mut ParamStore,
        ds: &Dataset,
        split: Split,
        seed: u64,
        train: bool,
    ) -> (Scalar<Taped>, Vec<(&'static str, f32)>) {
        let (b, mut rng) = self.batches.draw(ds, split, seed);
        let dev = ps.device().clone();
        let k = self.cfg.candidates;
        let expert = b.actions_at(0);
        let cands = training_candidates(expert, k, CandidateMode::Uniform, self.cfg.candidate_max_deg, &mut rng);
        let target: Vec<f32> = (0..b.batch * k).map(|i| -(expert[(i / k) * 3 + 2] - cands[i * 3 + 2]).abs()).collect();
        let q = self.net.forward(
            ps,
            frames(&dev, &b, 0).leaky_traced(),
            actions_tensor(&dev, &cands, b.batch * k).leaky_traced(),
            k,
            mode(train),
        );
        l1_term(q, &tensor(&dev, target, [1, b.batch * k, 1, 1]), "q_l1")
    }
    fn samples(&self) -> usize {
        self.batches.batch * self.cfg.candidates
    }
}

/// Forward consistency: lambda |f(I_t, a_t) - I_t+1| + |f(I_t, pi(I_t, I_t+1)) - I_t+1| + |a_t - pi(I_t, I_t+1)|.
pub struct ForwardConsistencyObjective {
    pub policy: GoalPolicy,
    pub forward: Predictor,
    pub batches: Batches,
    pub cfg: TrainConfig,
}

impl Objective for ForwardConsistencyObjective {
    fn loss(
        &mut self,
        ps: &mut ParamStore,
        ds: &Dataset,
        split: Split,
        seed: u64,
        train: bool,
    ) -> (Scalar<Taped>, Vec<(&'static str, f32)>) {
        let (b, _) = self.batches.draw(ds, split, seed);
        let dev = ps.device().clone();
        let m = mode(train);
        let (now, next) = (frames(&dev, &b, 0), frames(&dev, &b, 1));
        let expert = actions_tensor(&dev, b.actions_at(0), b.batch);
        let a_hat = self.policy.forward(ps, now.clone().leaky_traced(), next.clone().leaky_traced(), m);
        let a_hat2 = share(&a_hat);
        let (h, skips) = self.forward.encode(ps, now.leaky_traced(), m);
        let skips2 = skips.share();
        let h2 = share(&h);
        let with_expert = self.forward.decode(ps, h, expert.clone().leaky_traced(), None, skips, m);
        let with_policy = self.forward.decode(ps, h2, a_hat, None, skips2, m);
        let d = crate::nn::loss::Distance::L1;
        let fwd = distance(with_expert, &next, d);
        let cons = distance(with_policy, &next, d);
        let act = distance(a_hat2, &expert, d);
        let (f, c, a) = (fwd.array(), cons.array(), act.array());
        let loss = fwd * self.cfg.fc_lambda + cons + act;
        (loss, vec![("forward_l1", f), ("consistency_l1", c), ("action_l1", a)])
    }
    fn samples(&self) -> usize {
        self.batches.batch
    }
}
