//! The objective of every model (architecture.md, "Training").

use super::{CandidateStep, CriticTarget, Objective, TrainConfig};
use crate::data::{Dataset, SequenceBatch, SequenceSampler, Split};
use crate::models::futures::{CandidateDraw, CandidateSet};
use crate::models::policy::Geometry;
use crate::models::predictor::{actions_tensor, sequence_frames, Predictor};
use crate::models::trunk::{GoalPolicy, HandcraftedCritic, TrunkHead};
use crate::nn::layers::Mode;
use crate::nn::loss::{candidate_loss, distance};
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

/// The future image predictor: per-step pixel distance plus beta * KL; with
/// `counterfactual`, also on `cfg.counterfactual_pairs` of its rendered pairs per training
/// batch (an extension, see [`TrainConfig::counterfactual_pairs`]).
pub struct PredictorObjective {
    pub model: Predictor,
    pub batches: Batches,
    pub cfg: TrainConfig,
    pub counterfactual: Option<CandidateSet>,
    /// Measures the model at each test evaluation (see [`Objective::probe`]).
    pub probe: Option<PredictorProbe>,
    /// Training steps done, for the KL weight's warm-up ([`TrainConfig::beta_at`]).
    pub done: u64,
}

/// A measurement of a predictor between training steps, named terms for its metrics row.
pub type PredictorProbe = Box<dyn FnMut(&Predictor, &mut ParamStore, &Dataset) -> Vec<(&'static str, f64)>>;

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
        let beta = match split {
            Split::Train => self.cfg.beta_at(self.done),
            Split::Test => self.cfg.beta,
        };
        let (mut loss, parts) = self.model.sequence_loss(ps, &b, beta, self.cfg.distance, &mut rng, mode(train));
        let mut terms = vec![("recon", parts.recon)];
        if self.model.cfg.stochastic {
            terms.push(("kl", parts.kl));
            if self.cfg.beta_warmup > 0 && split == Split::Train {
                terms.push(("beta", beta));
            }
        }
        // Held-out rows stay the paper's loss on expert pairs, comparable with and without.
        if let (Some(pool), Split::Train) = (&self.counterfactual, split) {
            let picks: Vec<usize> =
                (0..self.cfg.counterfactual_pairs).map(|_| rng.gen_range(0..pool.len() * pool.k)).collect();
            let pairs = pool.pairs(ds, Split::Train, &picks);
            let (extra, p) = self.model.sequence_loss(ps, &pairs, beta, self.cfg.distance, &mut rng, mode(train));
            terms.push(("counterfactual_recon", p.recon));
            loss = loss + extra;
        }
        (loss, terms)
    }
    fn samples(&self) -> usize {
        self.batches.batch
    }
    fn probe(&mut self, ps: &mut ParamStore, ds: &Dataset) -> Vec<(&'static str, f64)> {
        match &mut self.probe {
            Some(probe) => probe(&self.model, ps, ds),
            None => Vec::new(),
        }
    }
    fn at_step(&mut self, done: u64) {
        self.done = done;
    }
}

/// How a critic's training (and held-out) candidates are drawn: `cfg`'s mode, range and step
/// length, run time's geometry and step `run_step_m`.
pub fn candidate_draw(cfg: &TrainConfig, geometry: Geometry, run_step_m: f32, expert_first: bool) -> CandidateDraw {
    CandidateDraw {
        k: cfg.candidates,
        mode: cfg.candidate_mode,
        max_deg: cfg.candidate_max_deg,
        step_m: match cfg.candidate_step {
            CandidateStep::Expert => None,
            CandidateStep::RunTime => Some(run_step_m),
        },
        geometry,
        expert_first,
        exclude_deg: 0.0,
    }
}

/// V_hat on the cached futures of a frozen predictor (or of the simulator): training batches
/// from `train_set`, held-out batches from `held_out` (the ranking diagnostic's states, so
/// test rows carry the ranking rate over steps).
pub struct CriticObjective {
    pub critic: TrunkHead,
    pub train_set: CandidateSet,
    pub held_out: CandidateSet,
    pub cfg: TrainConfig,
}

impl CriticObjective {
    fn targets(&self, set: &CandidateSet, picks: &[usize]) -> Vec<f32> {
        let per = match self.cfg.critic_target {
            CriticTarget::TrueNext => &set.to_next,
            CriticTarget::PredictedExpert => &set.to_expert,
        };
        let k = set.k;
        picks.iter().flat_map(|&s| per[s * k..(s + 1) * k].iter().copied()).collect()
    }
}

impl Objective for CriticObjective {
    fn loss(
        &mut self,
        ps: &mut ParamStore,
        _ds: &Dataset,
        split: Split,
        seed: u64,
        train: bool,
    ) -> (Scalar<Taped>, Vec<(&'static str, f32)>) {
        let set = if split == Split::Test { &self.held_out } else { &self.train_set };
        let mut rng = StdRng::seed_from_u64(seed);
        let picks: Vec<usize> = (0..self.cfg.batch).map(|_| rng.gen_range(0..set.len())).collect();
        let dev = ps.device().clone();
        let target = self.targets(set, &picks);
        let v = self.critic.forward(ps, set.tensor(&dev, &picks).leaky_traced(), mode(train));
        let held_out_terms = (!train).then(|| crate::eval::ranking::batch_terms(set, &picks, data(&v)));
        let loss = candidate_loss(v, &target, set.k, self.cfg.critic_loss);
        let mut terms = vec![("critic_loss", loss.array())];
        if let Some((top, corr)) = held_out_terms {
            terms.push(("expert_top3", top));
            terms.push(("correlation", corr));
        }
        (loss, terms)
    }
    fn samples(&self) -> usize {
        self.cfg.batch * self.cfg.candidates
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

/// The handcrafted critic: Q_hat(I, a) regresses -|dtheta_expert - dtheta_a| (with the
/// critic's `critic_loss`).
pub struct HandcraftedObjective {
    pub net: HandcraftedCritic,
    pub batches: Batches,
    pub cfg: TrainConfig,
    /// Candidates as the critic's (see [`candidate_draw`]).
    pub draw: CandidateDraw,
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
        let cands: Vec<f32> = expert.chunks(3).flat_map(|e| self.draw.draw([e[0], e[1], e[2]], &mut rng)).collect();
        // Fitted as -Q_hat onto |dtheta_expert - dtheta_a| (lower is better), so that the
        // critic's losses apply: with `l1` this is the paper's |Q_hat + |dtheta_e - dtheta_a||.
        let target: Vec<f32> = (0..b.batch * k).map(|i| (expert[(i / k) * 3 + 2] - cands[i * 3 + 2]).abs()).collect();
        let q = self.net.forward(
            ps,
            frames(&dev, &b, 0).leaky_traced(),
            actions_tensor(&dev, &cands, b.batch * k).leaky_traced(),
            k,
            mode(train),
        );
        let loss = candidate_loss(-q, &target, k, self.cfg.critic_loss);
        let value = loss.array();
        (loss, vec![("q_loss", value)])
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
