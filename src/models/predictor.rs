//! The future image predictor f(I_t, a_t, z_t) -> I_{t+1} of ../shared/reference/architecture.md
//! in its four variants (state conv or linear, stochastic or deterministic).
//!
//! Enc keeps its three down-sampling stages as U-Net skips; Act turns the action into a code
//! shaped like the state; the prior p(z_t | I_1..t) and posterior q(z_t | I_1..t+1) are
//! recurrent cells with mean and log-variance heads; Fuse mixes [state, action, z] back to the
//! state's width; Dec upsamples through the skips to the image.

use crate::data::SequenceBatch;
use crate::nn::layers::{Conv2d, ConvBn, ConvLstmCell, ConvTBn, Linear, LstmCell, LstmState, Mode};
use crate::nn::loss::{distance, kl_normal, Distance};
use crate::nn::params::{ParamStore, Scope, WeightInit};
use crate::nn::tensor::*;
use crate::nn::{ops, Act, ConvGeom};
use dfdx::prelude::*;
use rand::rngs::StdRng;
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StateKind {
    /// A cs x 8 x 8 state map; the action code differs at every location.
    Conv,
    /// A g-vector state.
    Linear,
}

/// Widths of the predictor; the defaults are the reference widths of architecture.md.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PredictorConfig {
    pub state: StateKind,
    pub stochastic: bool,
    pub nf: usize,
    /// Conv-state channels at 8x8.
    pub cs: usize,
    /// Linear-state size.
    pub g: usize,
    /// Action code channels (conv) or size (linear).
    pub ac: usize,
    /// Latent channels (conv) or size (linear).
    pub zc: usize,
    /// Recurrent hidden width (the linear state uses at least 128, as the reference does).
    pub hid: usize,
    /// Initialisation of every layer: the paper's code (default) or PyTorch's defaults.
    pub init: WeightInit,
}

impl Default for PredictorConfig {
    fn default() -> Self {
        PredictorConfig {
            state: StateKind::Conv,
            stochastic: true,
            nf: 16,
            cs: 32,
            g: 128,
            ac: 8,
            zc: 8,
            hid: 32,
            init: WeightInit::Paper,
        }
    }
}

impl PredictorConfig {
    pub fn variant(state: StateKind, stochastic: bool) -> Self {
        PredictorConfig { state, stochastic, ..Default::default() }
    }
    /// As the PyTorch reference: the linear state's cell is at least 128 wide.
    pub fn hidden(&self) -> usize {
        match self.state {
            StateKind::Conv => self.hid,
            StateKind::Linear => self.hid.max(128),
        }
    }
    /// Channels of the state (cs for conv, g for linear).
    pub fn state_dim(&self) -> usize {
        match self.state {
            StateKind::Conv => self.cs,
            StateKind::Linear => self.g,
        }
    }
    /// Spatial size of the state, action code and z: 8 (conv) or 1 (linear).
    pub fn state_hw(&self) -> usize {
        match self.state {
            StateKind::Conv => 8,
            StateKind::Linear => 1,
        }
    }
    pub fn name(&self) -> String {
        format!(
            "{}-{}",
            if self.stochastic { "stoch" } else { "det" },
            match self.state {
                StateKind::Conv => "conv",
                StateKind::Linear => "linear",
            }
        )
    }
}

/// Encoder activations kept for the decoder.
pub struct Skips<T> {
    pub e1: T4<T>,
    pub e2: T4<T>,
    pub e3: T4<T>,
}

struct Encoder {
    e1: ConvBn,
    e2: ConvBn,
    e3: ConvBn,
    /// conv: [3x3 to cs, Tanh]; linear: [down(4nf, 8nf), 4x4 valid to g, Tanh].
    head: Vec<ConvBn>,
}

impl Encoder {
    fn new(s: &mut Scope, c: &PredictorConfig) -> Self {
        let nf = c.nf;
        let head = match c.state {
            StateKind::Conv => vec![ConvBn::new(&mut s.sub("head"), 4 * nf, c.cs, ConvGeom::new(3, 1, 1), Act::Tanh)],
            StateKind::Linear => vec![
                ConvBn::down(&mut s.sub("head0"), 4 * nf, 8 * nf),
                ConvBn::new(&mut s.sub("head1"), 8 * nf, c.g, ConvGeom::new(4, 1, 0), Act::Tanh),
            ],
        };
        Encoder {
            e1: ConvBn::down(&mut s.sub("e1"), 3, nf).first_layer(),
            e2: ConvBn::down(&mut s.sub("e2"), nf, 2 * nf),
            e3: ConvBn::down(&mut s.sub("e3"), 2 * nf, 4 * nf),
            head,
        }
    }

    fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, mode: Mode) -> (T4<T>, Skips<T>) {
        let e1 = self.e1.forward(ps, x, mode);
        let s1 = share(&e1);
        let e2 = self.e2.forward(ps, e1, mode);
        let s2 = share(&e2);
        let e3 = self.e3.forward(ps, e2, mode);
        let s3 = share(&e3);
        let mut h = e3;
        for layer in &self.head {
            h = layer.forward(ps, h, mode);
        }
        (h, Skips { e1: s1, e2: s2, e3: s3 })
    }
}

struct Decoder {
    /// linear state only: ConvTranspose 4x4 valid (g -> 8nf) + BN + LReLU, then up(8nf, 4nf).
    stem: Vec<ConvTBn>,
    d3: ConvTBn,
    d2: ConvTBn,
    d1: ConvTBn,
}

impl Decoder {
    fn new(s: &mut Scope, c: &PredictorConfig) -> Self {
        let nf = c.nf;
        let (stem, c_in) = match c.state {
            StateKind::Conv => (vec![], c.cs),
            StateKind::Linear => (
                vec![
                    ConvTBn::new(&mut s.sub("stem0"), c.g, 8 * nf, ConvGeom::new(4, 1, 0), Act::LeakyRelu(0.2), true),
                    ConvTBn::up(&mut s.sub("stem1"), 8 * nf, 4 * nf, false),
                ],
                4 * nf,
            ),
        };
        Decoder {
            stem,
            d3: ConvTBn::up(&mut s.sub("d3"), c_in + 4 * nf, 2 * nf, false),
            d2: ConvTBn::up(&mut s.sub("d2"), 4 * nf, nf, false),
            d1: ConvTBn::up(&mut s.sub("d1"), 2 * nf, 3, true),
        }
    }

    fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, h: T4<T>, skips: Skips<T>, mode: Mode) -> T4<T> {
        let mut d = h;
        for layer in &self.stem {
            d = layer.forward(ps, d, mode);
        }
        let d = self.d3.forward(ps, ops::concat(vec![d, skips.e3]), mode);
        let d = self.d2.forward(ps, ops::concat(vec![d, skips.e2]), mode);
        self.d1.forward(ps, ops::concat(vec![d, skips.e1]), mode)
    }
}

/// Act: Linear(3,32) Tanh Linear(32,32) Tanh Linear(32, ac*hw*hw) Tanh, shaped like the state.
struct ActionEncoder {
    l1: Linear,
    l2: Linear,
    l3: Linear,
    ac: usize,
    hw: usize,
}

impl ActionEncoder {
    fn new(s: &mut Scope, c: &PredictorConfig) -> Self {
        let hw = c.state_hw();
        ActionEncoder {
            l1: Linear::new(&mut s.sub("l1"), 3, 32).first_layer(),
            l2: Linear::new(&mut s.sub("l2"), 32, 32),
            l3: Linear::new(&mut s.sub("l3"), 32, c.ac * hw * hw),
            ac: c.ac,
            hw,
        }
    }

    /// `a` is (3, N, 1, 1).
    fn forward<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, a: T4<T>) -> T4<T> {
        let h = self.l1.forward(ps, a, Act::Tanh);
        let h = self.l2.forward(ps, h, Act::Tanh);
        let h = self.l3.forward(ps, h, Act::Tanh);
        if self.hw == 1 {
            h
        } else {
            ops::unflatten(h, self.ac, self.hw, self.hw)
        }
    }
}

/// A learned prior or posterior: recurrent cell, then mean and log-variance heads.
enum Gaussian {
    Conv { cell: ConvLstmCell, mu: Conv2d, lv: Conv2d },
    Linear { emb: Linear, cell: LstmCell, mu: Linear, lv: Linear },
}

impl Gaussian {
    fn new(s: &mut Scope, c: &PredictorConfig) -> Self {
        let h = c.hidden();
        match c.state {
            StateKind::Conv => Gaussian::Conv {
                cell: ConvLstmCell::new(&mut s.sub("cell"), c.cs, h),
                mu: Conv2d::new(&mut s.sub("mu"), h, c.zc, ConvGeom::new(3, 1, 1)),
                lv: Conv2d::new(&mut s.sub("logvar"), h, c.zc, ConvGeom::new(3, 1, 1)),
            },
            StateKind::Linear => Gaussian::Linear {
                emb: Linear::new(&mut s.sub("emb"), c.g, h),
                cell: LstmCell::new(&mut s.sub("cell"), h, h),
                mu: Linear::new(&mut s.sub("mu"), h, c.zc),
                lv: Linear::new(&mut s.sub("logvar"), h, c.zc),
            },
        }
    }

    /// Returns (mean, log-variance, next state).
    fn forward<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, x: T4<T>, st: LstmState<T>) -> (T4<T>, T4<T>, LstmState<T>) {
        let (out, st) = match self {
            Gaussian::Conv { cell, .. } => {
                let st = cell.forward(ps, x, st);
                (share(&st.h), st)
            }
            Gaussian::Linear { emb, cell, .. } => {
                let st = cell.forward(ps, emb.forward(ps, x, Act::Identity), st);
                (share(&st.h), st)
            }
        };
        let out2 = share(&out);
        let (mu, lv) = match self {
            Gaussian::Conv { mu, lv, .. } => (mu.forward(ps, out, Act::Identity), lv.forward(ps, out2, Act::Identity)),
            Gaussian::Linear { mu, lv, .. } => {
                (mu.forward(ps, out, Act::Identity), lv.forward(ps, out2, Act::Identity))
            }
        };
        (mu, lv, st)
    }
}

/// Loss terms of one sequence, for logging.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct LossParts {
    /// Sum over steps of the mean pixel distance.
    pub recon: f32,
    /// Sum over steps of KL(q || p) / batch (before the beta weight).
    pub kl: f32,
}

pub struct Predictor {
    pub cfg: PredictorConfig,
    enc: Encoder,
    act: ActionEncoder,
    prior: Option<Gaussian>,
    post: Option<Gaussian>,
    fuse1: Conv2d,
    fuse2: Conv2d,
    dec: Decoder,
}

impl Predictor {
    /// Registers the predictor's parameters under `scope`.
    pub fn new(s: &mut Scope, cfg: &PredictorConfig) -> Self {
        let before = s.weight_init();
        s.set_weight_init(cfg.init);
        let p = Self::build(s, cfg);
        s.set_weight_init(before);
        p
    }

    fn build(s: &mut Scope, cfg: &PredictorConfig) -> Self {
        let sdim = cfg.state_dim();
        let zin = if cfg.stochastic { cfg.zc } else { 0 };
        Predictor {
            enc: Encoder::new(&mut s.sub("enc"), cfg),
            act: ActionEncoder::new(&mut s.sub("act"), cfg),
            prior: cfg.stochastic.then(|| Gaussian::new(&mut s.sub("prior"), cfg)),
            post: cfg.stochastic.then(|| Gaussian::new(&mut s.sub("post"), cfg)),
            fuse1: Conv2d::new(&mut s.sub("fuse1"), sdim + cfg.ac + zin, sdim, ConvGeom::new(1, 1, 0)),
            fuse2: Conv2d::new(&mut s.sub("fuse2"), sdim, sdim, ConvGeom::new(1, 1, 0)),
            dec: Decoder::new(&mut s.sub("dec"), cfg),
            cfg: cfg.clone(),
        }
    }

    fn latent_dims(&self, batch: usize) -> [usize; 4] {
        let hw = self.cfg.state_hw();
        [self.cfg.zc, batch, hw, hw]
    }

    fn rnn_dims(&self, batch: usize) -> [usize; 4] {
        let hw = self.cfg.state_hw();
        [self.cfg.hidden(), batch, hw, hw]
    }

    /// Enc(I): the state and the skips.
    pub fn encode<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, frame: T4<T>, mode: Mode) -> (T4<T>, Skips<T>) {
        self.enc.forward(ps, frame, mode)
    }

    /// Dec(Fuse([state, Act(a), z]), skips).
    pub fn decode<T: Tape<f32, Cpu>>(
        &self,
        ps: &mut ParamStore,
        state: T4<T>,
        action: T4<T>,
        z: Option<T4<T>>,
        skips: Skips<T>,
        mode: Mode,
    ) -> T4<T> {
        let a = self.act.forward(ps, action);
        let mut parts = vec![state, a];
        parts.extend(z);
        let f = self.fuse1.forward(ps, ops::concat(parts), Act::Tanh);
        let f = self.fuse2.forward(ps, f, Act::Tanh);
        self.dec.forward(ps, f, skips, mode)
    }

    /// The training loss over a batch of sequences: for t = 1..T, the distance between the
    /// frame predicted from (I_{t-1}, a_{t-1}, z) and I_t, plus beta * KL(q || p) with z from
    /// the posterior, which reads I_t.
    pub fn sequence_loss(
        &self,
        ps: &mut ParamStore,
        batch: &SequenceBatch,
        beta: f32,
        dist: Distance,
        rng: &mut StdRng,
        mode: Mode,
    ) -> (Scalar<Taped>, LossParts) {
        let dev = ps.device().clone();
        let (n, size) = (batch.batch, batch.size);
        let frame = |t: usize| tensor(&dev, batch.frames_at(t).to_vec(), [3, n, size, size]);
        let mut total: Option<Scalar<Taped>> = None;
        let mut parts = LossParts::default();
        let mut prior_st = LstmState::zeros(&dev, self.rnn_dims(n));
        let mut post_st = LstmState::zeros(&dev, self.rnn_dims(n));
        // The posterior encodes I_t; in train mode that is exactly Enc(I_t) of the next step
        // (BatchNorm uses the same batch statistics), so it is kept rather than recomputed.
        let mut next_enc: Option<(T4<Taped>, Skips<Taped>)> = None;
        for t in 1..batch.seq_len {
            let (h, skips) = match next_enc.take() {
                Some(e) => e,
                None => self.encode(ps, frame(t - 1).leaky_traced(), mode),
            };
            let action = actions_tensor(&dev, batch.actions_at(t - 1), n).leaky_traced();
            let target = frame(t);
            let z = if let (Some(prior), Some(post)) = (&self.prior, &self.post) {
                let (ht, skips_t) = self.encode(ps, target.clone().leaky_traced(), mode);
                let ht_next = share(&ht);
                next_enc = Some((ht_next, skips_t));
                let (mu, lv, st) = post.forward(ps, ht, post_st);
                post_st = st;
                let (mu_p, lv_p, st) = prior.forward(ps, share(&h), prior_st);
                prior_st = st;
                let eps = standard_normal(&dev, self.latent_dims(n), rng);
                let z = ops::reparameterize(share(&mu), share(&lv), &eps);
                let kl = kl_normal(mu, lv, mu_p, lv_p);
                parts.kl += kl.array();
                total = Some(match total {
                    Some(s) => s + kl * beta,
                    None => kl * beta,
                });
                Some(z)
            } else {
                None
            };
            let pred = self.decode(ps, h, action, z, skips, mode);
            let rec = distance(pred, &target, dist);
            parts.recon += rec.array();
            total = Some(match total {
                Some(s) => s + rec,
                None => rec,
            });
        }
        (total.expect("sequences have at least 2 frames"), parts)
    }

    /// One prediction step without a tape for `k` candidate actions per frame: `frames` is
    /// (3, N, H, W), `actions` has N*k rows (robot frame, the candidates of one frame
    /// adjacent). Enc runs once per frame; z is drawn once per frame from the prior at its
    /// zero state (stochastic variants) and shared by that frame's candidates.
    /// Returns (3, N*k, H, W).
    pub fn predict_candidates(
        &self,
        ps: &mut ParamStore,
        frames: T4,
        actions: &[f32],
        k: usize,
        rng: &mut StdRng,
        mode: Mode,
    ) -> T4 {
        let dev = ps.device().clone();
        let n = dims(&frames)[1];
        let (h, skips) = self.encode(ps, frames, mode);
        let z = self.prior.as_ref().map(|prior| {
            let st = LstmState::zeros(&dev, self.rnn_dims(n));
            let (mu, lv, _) = prior.forward(ps, h.clone(), st);
            let eps = standard_normal(&dev, self.latent_dims(n), rng);
            ops::repeat_batch(ops::reparameterize(mu, lv, &eps), k)
        });
        let rep = |t: T4| if k == 1 { t } else { ops::repeat_batch(t, k) };
        let skips = Skips { e1: rep(skips.e1), e2: rep(skips.e2), e3: rep(skips.e3) };
        self.decode(ps, rep(h), actions_tensor(&dev, actions, n * k), z, skips, mode)
    }
}

/// Actions (N x 3, row per sample) as a (3, N, 1, 1) tensor.
pub fn actions_tensor(dev: &Dev, a: &[f32], n: usize) -> T4 {
    assert_eq!(a.len(), n * 3);
    let mut v = vec![0f32; 3 * n];
    for b in 0..n {
        for k in 0..3 {
            v[k * n + b] = a[b * 3 + k];
        }
    }
    tensor(dev, v, [3, n, 1, 1])
}

pub fn standard_normal(dev: &Dev, d: [usize; 4], rng: &mut StdRng) -> T4 {
    tensor(dev, (0..numel(d)).map(|_| rng.sample::<f32, _>(StandardNormal)).collect(), d)
}
