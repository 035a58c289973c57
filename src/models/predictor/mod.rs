//! The future image predictor f(I_t, a_t, z_t) -> I_{t+1} of ../shared/reference/architecture.md
//! in its four variants (state conv or linear, stochastic or deterministic).
//!
//! Enc keeps its three down-sampling stages as U-Net skips; Act turns the action into a code
//! shaped like the state; the prior p(z_t | I_1..t) and posterior q(z_t | I_1..t+1) are
//! recurrent cells with mean and log-variance heads; Fuse mixes [state, action, z] back to the
//! state's width; Dec upsamples through the skips to the image.
//!
//! Enc and Dec come in two families: architecture.md's (`reference.rs`, what the sweeps train)
//! and the official code's VGG network (`vgg.rs`, `arch = "paper-arch"`). The rest (Act, the
//! prior and posterior, Fuse, the loss) is shared.

mod reference;
mod vgg;

use crate::data::SequenceBatch;
use crate::nn::layers::{Conv2d, ConvLstmCell, Linear, LstmCell, LstmState, Mode};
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

/// Which network family: architecture.md's (default, what the ablation trains) or the
/// official code's VGG predictor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Architecture {
    #[default]
    Reference,
    /// official-code.md: VGG blocks, a state x 2 x 2 map, LSTMCell prior and posterior.
    /// Uses the `vgg` widths; `state`, `nf`, `cs`, `g`, `ac`, `zc` and `hid` do not apply.
    PaperArch,
}

/// Widths of the paper-arch predictor; the defaults are the official code's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VggWidths {
    /// Channels of the first block (then x2, x4, x8): 64.
    pub width: usize,
    /// Channels of the 2 x 2 state map: 128.
    pub state: usize,
    /// Channels of the 2 x 2 action code (Act is Linear(3, 4a) Tanh Linear(4a, 4a) Tanh): 16.
    pub action: usize,
    /// Channels of the 2 x 2 latent z: 16.
    pub latent: usize,
    /// LSTMCell width of the prior and posterior: 256.
    pub hidden: usize,
}

impl Default for VggWidths {
    fn default() -> Self {
        VggWidths { width: 64, state: 128, action: 16, latent: 16, hidden: 256 }
    }
}

/// Widths of the predictor; the defaults are the reference widths of architecture.md.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PredictorConfig {
    pub arch: Architecture,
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
    /// The encoder's three stages reach the decoder as U-Net skips (architecture.md). `false`,
    /// a control (reference networks only): the decoder sees only the fused state, so it
    /// cannot copy the current frame's detail and every change, a turn's pan among them, has
    /// to pass through the state and the action code.
    pub skips: bool,
    /// Multiplies the action (dx, dy, dtheta) before Act. [1, 1, 1]: metres and radians as
    /// they are, as architecture.md and the official code. The expert's heading changes over a
    /// training pair are a few hundredths of a radian, so at that scale Act's input hardly
    /// varies from one action to the next; an extension (e.g. [5, 50, 10]) brings a 0.2 m step,
    /// 2 cm sideways and 0.1 rad to about 1.
    pub action_scale: [f32; 3],
    /// Side of Fuse's two kernels at the conv state's 8x8: 1 (architecture.md and the official
    /// code) or 3, an extension. A 1x1 fusion mixes the action into the state where it stands;
    /// a turn pans the view by about a pixel per degree (two cells of 8x8 for 15 degrees), so
    /// with 1x1 only the decoder's 4x4 kernels can move content that far. Not written when 1, so
    /// the runs that leave it keep their ids.
    #[serde(skip_serializing_if = "is_one")]
    pub fuse_kernel: usize,
    /// Side of Mix's two kernels, for the linear state: 0 (none: architecture.md) or an odd side
    /// such as 3, an extension. A vector state reaches every cell of the decoder's 8x8, but
    /// the e3 skip beside it holds the current frame's content where it stands, so a pan has
    /// to be drawn through the g-vector or moved by the 4x4 up layers. Mix, two convolutions
    /// with Tanh over [the decoded state, e3] before d3, lets the action carried by the state
    /// move the skip's content by up to a cell per convolution. Not written when 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub mix_kernel: usize,
    /// Widths of `arch = "paper-arch"`.
    pub vgg: VggWidths,
}

impl PredictorConfig {
    /// Keys a config writes only when they are not the default.
    pub const OPTIONAL_KEYS: &'static [&'static str] = &["fuse_kernel", "mix_kernel"];

    /// Refuses combinations the networks cannot build: the key at fault and why.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let reference = self.arch == Architecture::Reference;
        if !self.skips && !reference {
            return Err((
                "skips",
                "`skips = false` applies to the reference networks (architecture.md), not to \
                 `arch = \"paper-arch\"`"
                    .into(),
            ));
        }
        if self.fuse_kernel != 1 && (self.fuse_kernel.is_multiple_of(2) || self.state != StateKind::Conv || !reference)
        {
            return Err((
                "fuse_kernel",
                format!(
                    "fuse_kernel = {} : the fusion's kernel is 1 (architecture.md) or an odd side such as 3, and \
                     only for the reference networks' conv state (a linear state has no map to move; see \
                     mix_kernel)",
                    self.fuse_kernel
                ),
            ));
        }
        if self.mix_kernel != 0
            && (self.mix_kernel.is_multiple_of(2) || self.state != StateKind::Linear || !reference || !self.skips)
        {
            return Err((
                "mix_kernel",
                format!(
                    "mix_kernel = {} : Mix is 0 (none, architecture.md) or an odd side such as 3, and only for the \
                     reference networks' linear state with its skips (the conv state widens its fusion with \
                     fuse_kernel)",
                    self.mix_kernel
                ),
            ));
        }
        Ok(())
    }
}

impl Default for PredictorConfig {
    fn default() -> Self {
        PredictorConfig {
            arch: Architecture::Reference,
            state: StateKind::Conv,
            stochastic: true,
            nf: 16,
            cs: 32,
            g: 128,
            ac: 8,
            zc: 8,
            hid: 32,
            init: WeightInit::Paper,
            skips: true,
            action_scale: [1.0; 3],
            fuse_kernel: 1,
            mix_kernel: 0,
            vgg: VggWidths::default(),
        }
    }
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// The shapes the parts of a predictor exchange, derived from its config.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Dims {
    /// Channels and side of the state map (side 1 for a vector state).
    state: usize,
    hw: usize,
    /// Channels of the action code and of z, at the state's side.
    action: usize,
    latent: usize,
    /// Width of the prior's and posterior's recurrent cell, and its side (1 for an LSTMCell).
    hidden: usize,
    rnn_hw: usize,
}

impl PredictorConfig {
    pub fn variant(state: StateKind, stochastic: bool) -> Self {
        PredictorConfig { state, stochastic, ..Default::default() }
    }
    /// The official code's predictor (stochastic, official widths).
    pub fn paper_arch() -> Self {
        PredictorConfig { arch: Architecture::PaperArch, ..Default::default() }
    }
    fn dims(&self) -> Dims {
        match (self.arch, self.state) {
            (Architecture::PaperArch, _) => {
                let v = &self.vgg;
                Dims { state: v.state, hw: 2, action: v.action, latent: v.latent, hidden: v.hidden, rnn_hw: 1 }
            }
            (Architecture::Reference, StateKind::Conv) => {
                Dims { state: self.cs, hw: 8, action: self.ac, latent: self.zc, hidden: self.hid, rnn_hw: 8 }
            }
            // As the PyTorch reference: the linear state's cell is at least 128 wide.
            (Architecture::Reference, StateKind::Linear) => {
                Dims { state: self.g, hw: 1, action: self.ac, latent: self.zc, hidden: self.hid.max(128), rnn_hw: 1 }
            }
        }
    }
    pub fn name(&self) -> String {
        let noise = if self.stochastic { "stoch" } else { "det" };
        match (self.arch, self.state) {
            (Architecture::PaperArch, _) if self.stochastic => "paper-arch".into(),
            (Architecture::PaperArch, _) => "paper-arch-det".into(),
            (Architecture::Reference, StateKind::Conv) => format!("{noise}-conv"),
            (Architecture::Reference, StateKind::Linear) => format!("{noise}-linear"),
        }
    }
}

/// Encoder activations kept for the decoder, shallow to deep.
pub struct Skips<T>(pub Vec<T4<T>>);

impl<T: Tape<f32, Cpu>> Skips<T> {
    /// The same activations on a shared tape, for a second decoder pass.
    pub fn share(&self) -> Self {
        Skips(self.0.iter().map(share).collect())
    }
    fn map(self, f: impl Fn(T4<T>) -> T4<T>) -> Self {
        Skips(self.0.into_iter().map(f).collect())
    }
}

enum Encoder {
    Reference(reference::Encoder),
    Vgg(vgg::VggEncoder),
}

impl Encoder {
    fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, mode: Mode) -> (T4<T>, Skips<T>) {
        match self {
            Encoder::Reference(e) => e.forward(ps, x, mode),
            Encoder::Vgg(e) => e.forward(ps, x, mode),
        }
    }
}

enum Decoder {
    Reference(reference::Decoder),
    Vgg(vgg::VggDecoder),
}

impl Decoder {
    fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, h: T4<T>, skips: Skips<T>, mode: Mode) -> T4<T> {
        match self {
            Decoder::Reference(d) => d.forward(ps, h, skips, mode),
            Decoder::Vgg(d) => d.forward(ps, h, skips, mode),
        }
    }

    /// `forward` over `k` states per frame with the frames' skips (see
    /// [`reference::Decoder::forward_candidates`]); paper-arch repeats the skips.
    fn forward_candidates(&self, ps: &mut ParamStore, h: T4, skips: Skips<NoneTape>, k: usize, mode: Mode) -> T4 {
        match self {
            Decoder::Reference(d) => d.forward_candidates(ps, h, &skips, k, mode),
            Decoder::Vgg(d) => d.forward(ps, h, skips.map(|s| ops::repeat_batch(s, k)), mode),
        }
    }
}

/// Act: a Tanh MLP from the action (dx, dy, dtheta) to a code shaped like the state.
/// Reference: Linear(3,32) Tanh Linear(32,32) Tanh Linear(32, ac*hw*hw) Tanh;
/// paper-arch: Linear(3, 4a) Tanh Linear(4a, 4a) Tanh.
struct ActionEncoder {
    layers: Vec<Linear>,
    /// (channels, side) of the code.
    shape: (usize, usize),
    /// Per component, what the action is multiplied by first.
    scale: [f32; 3],
}

impl ActionEncoder {
    fn new(s: &mut Scope, c: &PredictorConfig) -> Self {
        let d = c.dims();
        let out = d.action * d.hw * d.hw;
        let widths = match c.arch {
            Architecture::Reference => vec![3, 32, 32, out],
            Architecture::PaperArch => vec![3, out, out],
        };
        let layers = widths
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let l = Linear::new(&mut s.sub(&format!("l{}", i + 1)), w[0], w[1]);
                if i == 0 {
                    l.first_layer()
                } else {
                    l
                }
            })
            .collect();
        ActionEncoder { layers, shape: (d.action, d.hw), scale: c.action_scale }
    }

    /// `a` is (3, N, 1, 1).
    fn forward<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, a: T4<T>) -> T4<T> {
        let mut h = if self.scale == [1.0; 3] {
            a
        } else {
            let n = dims(&a)[1];
            let s: Vec<f32> = self.scale.iter().flat_map(|&k| std::iter::repeat_n(k, n)).collect();
            let s = tensor(a.device(), s, [3, n, 1, 1]);
            a * s
        };
        for l in &self.layers {
            h = l.forward(ps, h, Act::Tanh);
        }
        let (c, hw) = self.shape;
        if hw == 1 {
            h
        } else {
            ops::unflatten(h, c, hw, hw)
        }
    }
}

/// A learned prior or posterior: recurrent cell, then mean and log-variance heads.
enum Gaussian {
    /// ConvLSTM over the conv state map; Conv 3x3 heads.
    Conv { cell: ConvLstmCell, mu: Conv2d, lv: Conv2d },
    /// Linear embedding of the (flattened) state, LSTMCell, Linear heads; `map` is the
    /// (channels, side) z is reshaped to (paper-arch: a 2 x 2 map), side 1 for a vector.
    Linear { emb: Linear, cell: LstmCell, mu: Linear, lv: Linear, map: (usize, usize) },
}

impl Gaussian {
    fn new(s: &mut Scope, c: &PredictorConfig) -> Self {
        let d = c.dims();
        if d.rnn_hw > 1 {
            return Gaussian::Conv {
                cell: ConvLstmCell::new(&mut s.sub("cell"), d.state, d.hidden),
                mu: Conv2d::new(&mut s.sub("mu"), d.hidden, d.latent, ConvGeom::new(3, 1, 1)),
                lv: Conv2d::new(&mut s.sub("logvar"), d.hidden, d.latent, ConvGeom::new(3, 1, 1)),
            };
        }
        let (input, z) = (d.state * d.hw * d.hw, d.latent * d.hw * d.hw);
        Gaussian::Linear {
            emb: Linear::new(&mut s.sub("emb"), input, d.hidden),
            cell: LstmCell::new(&mut s.sub("cell"), d.hidden, d.hidden),
            mu: Linear::new(&mut s.sub("mu"), d.hidden, z),
            lv: Linear::new(&mut s.sub("logvar"), d.hidden, z),
            map: (d.latent, d.hw),
        }
    }

    /// Returns (mean, log-variance, next state).
    fn forward<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, x: T4<T>, st: LstmState<T>) -> (T4<T>, T4<T>, LstmState<T>) {
        match self {
            Gaussian::Conv { cell, mu, lv } => {
                let (out, out2, st) = detach_output(cell.forward(ps, x, st));
                (mu.forward(ps, out, Act::Identity), lv.forward(ps, out2, Act::Identity), st)
            }
            Gaussian::Linear { emb, cell, mu, lv, map: (c, hw) } => {
                let x = if dims(&x)[2] > 1 { ops::flatten(x) } else { x };
                let (out, out2, st) = detach_output(cell.forward(ps, emb.forward(ps, x, Act::Identity), st));
                let (m, l) = (mu.forward(ps, out, Act::Identity), lv.forward(ps, out2, Act::Identity));
                if *hw == 1 {
                    (m, l, st)
                } else {
                    (ops::unflatten(m, *c, *hw, *hw), ops::unflatten(l, *c, *hw, *hw), st)
                }
            }
        }
    }
}

/// Two handles on a cell's output h for the mean and log-variance heads, and the state to
/// carry to the next step. The tape (the cell's and everything before it) moves to the first
/// head, which always reaches the loss; the carried state keeps none, since after the last
/// step it is dropped and a tape left on it would silently take the cell's backward with it.
fn detach_output<T: Tape<f32, Cpu>>(st: LstmState<T>) -> (T4<T>, T4<T>, LstmState<T>) {
    let (h, tape) = st.h.split_tape();
    let out2 = h.clone().put_tape(T::default());
    let carried = h.clone().put_tape(T::default());
    (h.put_tape(tape), out2, LstmState { h: carried, c: st.c })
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
        assert!(
            cfg.skips || cfg.arch == Architecture::Reference,
            "skips = false applies to the reference networks only (checked when the config is read)"
        );
        let d = cfg.dims();
        let fuse_in = d.state + d.action + if cfg.stochastic { d.latent } else { 0 };
        // Fuse: architecture.md maps straight back to the state's width; the official code keeps
        // the concatenated width through its first 1x1 conv.
        let fuse_mid = match cfg.arch {
            Architecture::Reference => d.state,
            Architecture::PaperArch => fuse_in,
        };
        // Registration order fixes the initial values (one seeded stream): enc, act, prior,
        // post, fuse, dec.
        let enc = match cfg.arch {
            Architecture::Reference => Encoder::Reference(reference::Encoder::new(&mut s.sub("enc"), cfg)),
            Architecture::PaperArch => Encoder::Vgg(vgg::VggEncoder::new(&mut s.sub("enc"), &cfg.vgg)),
        };
        let act = ActionEncoder::new(&mut s.sub("act"), cfg);
        let prior = cfg.stochastic.then(|| Gaussian::new(&mut s.sub("prior"), cfg));
        let post = cfg.stochastic.then(|| Gaussian::new(&mut s.sub("post"), cfg));
        let k = cfg.fuse_kernel;
        let fuse1 = Conv2d::new(&mut s.sub("fuse1"), fuse_in, fuse_mid, ConvGeom::new(k, 1, k / 2));
        let fuse2 = Conv2d::new(&mut s.sub("fuse2"), fuse_mid, d.state, ConvGeom::new(k, 1, k / 2));
        let dec = match cfg.arch {
            Architecture::Reference => Decoder::Reference(reference::Decoder::new(&mut s.sub("dec"), cfg)),
            Architecture::PaperArch => Decoder::Vgg(vgg::VggDecoder::new(&mut s.sub("dec"), &cfg.vgg)),
        };
        Predictor { enc, act, prior, post, fuse1, fuse2, dec, cfg: cfg.clone() }
    }

    fn latent_dims(&self, batch: usize) -> [usize; 4] {
        let d = self.cfg.dims();
        [d.latent, batch, d.hw, d.hw]
    }

    fn rnn_dims(&self, batch: usize) -> [usize; 4] {
        let d = self.cfg.dims();
        [d.hidden, batch, d.rnn_hw, d.rnn_hw]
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
        let f = self.fuse(ps, state, action, z);
        self.dec.forward(ps, f, skips, mode)
    }

    /// Fuse([state, Act(a), z]): the decoder's input.
    fn fuse<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, state: T4<T>, action: T4<T>, z: Option<T4<T>>) -> T4<T> {
        let a = self.act.forward(ps, action);
        let mut parts = vec![state, a];
        parts.extend(z);
        let f = self.fuse1.forward(ps, ops::concat(parts), Act::Tanh);
        self.fuse2.forward(ps, f, Act::Tanh)
    }

    /// The training loss over a batch of sequences: for t = 1..T, the distance between the
    /// frame predicted from (I_{t-1}, a_{t-1}, z) and I_t, plus beta * KL(q || p) with z from
    /// the posterior, which reads I_t.
    ///
    /// With teacher forcing the steps depend on one another only through the prior's and
    /// posterior's cells, so Enc runs once over all frames and Dec once over all steps, the
    /// steps stacked along the batch (`Mode::TrainSteps`: BatchNorm keeps per-step statistics,
    /// so this computes what running the steps one by one does, with fewer, larger products).
    /// Only the small recurrent cells step through time.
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
        let n = batch.batch;
        let steps = batch.seq_len.checked_sub(1).filter(|&s| s > 0).expect("sequences have at least 2 frames");
        let stacked = |k: usize| if mode.is_train() { Mode::TrainSteps(k) } else { mode };
        let actions: Vec<f32> = (0..steps).flat_map(|t| batch.actions_at(t).iter().copied()).collect();
        let actions = actions_tensor(&dev, &actions, steps * n).leaky_traced();
        let targets = sequence_frames(&dev, batch, 1, steps + 1);
        let mut parts = LossParts::default();
        let mut kl_total: Option<Scalar<Taped>> = None;
        let (h, skips, z) = if let (Some(prior), Some(post)) = (&self.prior, &self.post) {
            // Enc of every frame: the prior reads Enc(I_{t-1}), the posterior Enc(I_t).
            let frames = sequence_frames(&dev, batch, 0, steps + 1).leaky_traced();
            let (h_all, skips_all) = self.encode(ps, frames, stacked(steps + 1));
            let mut prior_st = LstmState::zeros(&dev, self.rnn_dims(n));
            let mut post_st = LstmState::zeros(&dev, self.rnn_dims(n));
            let mut zs = Vec::with_capacity(steps);
            for t in 1..=steps {
                let (mu, lv, st) = post.forward(ps, ops::slice_batch(share(&h_all), t * n, n), post_st);
                post_st = st;
                let (mu_p, lv_p, st) = prior.forward(ps, ops::slice_batch(share(&h_all), (t - 1) * n, n), prior_st);
                prior_st = st;
                let eps = standard_normal(&dev, self.latent_dims(n), rng);
                zs.push(ops::reparameterize(share(&mu), share(&lv), &eps));
                let kl = kl_normal(mu, lv, mu_p, lv_p);
                parts.kl += kl.array();
                kl_total = Some(match kl_total {
                    Some(s) => s + kl,
                    None => kl,
                });
            }
            let inputs = steps * n;
            let skips = skips_all.map(|s| ops::slice_batch(s, 0, inputs));
            (ops::slice_batch(h_all, 0, inputs), skips, Some(ops::concat_batch(zs)))
        } else {
            let frames = sequence_frames(&dev, batch, 0, steps).leaky_traced();
            let (h, skips) = self.encode(ps, frames, stacked(steps));
            (h, skips, None)
        };
        let pred = self.decode(ps, h, actions, z, skips, stacked(steps));
        // The mean over all steps' pixels times the step count: the sum of per-step means.
        let rec = distance(pred, &targets, dist) * steps as f32;
        parts.recon = rec.array();
        let total = match kl_total {
            Some(kl) => rec + kl * beta,
            None => rec,
        };
        (total, parts)
    }

    /// One prediction step without a tape for `k` candidate actions per frame: `frames` is
    /// (3, N, H, W), `actions` has N*k rows (robot frame, the candidates of one frame
    /// adjacent). Enc runs once per frame, and so does each skip's share of Dec; z is drawn
    /// once per frame from the prior at its zero state (stochastic variants) and shared by
    /// that frame's candidates.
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
        let actions = actions_tensor(&dev, actions, n * k);
        if k == 1 {
            return self.decode(ps, h, actions, z, skips, mode);
        }
        let fused = self.fuse(ps, ops::repeat_batch(h, k), actions, z);
        self.dec.forward_candidates(ps, fused, skips, k, mode)
    }
}

/// Frames `from..to` of a batch of sequences stacked along N, step-major: (3, (to-from)*N, H, W);
/// `from..from + 1` is one step's frames.
pub fn sequence_frames(dev: &Dev, batch: &SequenceBatch, from: usize, to: usize) -> T4 {
    let (n, px) = (batch.batch, batch.size * batch.size);
    let parts: Vec<&[f32]> =
        (0..3).flat_map(|c| (from..to).map(move |t| &batch.frames_at(t)[c * n * px..(c + 1) * n * px])).collect();
    tensor(dev, crate::nn::ops::concat_copy(&parts), [3, (to - from) * n, batch.size, batch.size])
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// `action_scale` multiplies the action before Act: the same weights give for `a` scaled
    /// what the unscaled predictor gives for `a` multiplied by the scale.
    #[test]
    fn the_action_scale_multiplies_the_action() {
        let mut rng = StdRng::seed_from_u64(5);
        // PyTorch's init: under the paper's N(0, 0.02) the action moves the output by about 1e-7.
        let plain = PredictorConfig {
            nf: 8,
            cs: 16,
            ac: 4,
            stochastic: false,
            init: WeightInit::Pytorch,
            ..Default::default()
        };
        let scaled = PredictorConfig { action_scale: [2.0, 1.0, 10.0], ..plain.clone() };
        let mut ps = ParamStore::new(1);
        let p = Predictor::new(&mut ps.scope("pred"), &plain);
        let mut ps2 = ParamStore::new(1);
        let q = Predictor::new(&mut ps2.scope("pred"), &scaled);
        let dev = ps.device().clone();
        let frames = tensor(&dev, (0..3 * 64 * 64).map(|_| rng.gen::<f32>()).collect(), [3, 1, 64, 64]);
        let a = [0.2, 0.01, 0.05, 0.2, -0.01, -0.1];
        let a_times_scale = [0.4, 0.01, 0.5, 0.4, -0.01, -1.0];
        let want = p.predict_candidates(&mut ps, frames.clone(), &a_times_scale, 2, &mut rng, Mode::Eval).as_vec();
        let got = q.predict_candidates(&mut ps2, frames.clone(), &a, 2, &mut rng, Mode::Eval).as_vec();
        let worst = got.iter().zip(&want).map(|(x, y)| (x - y).abs()).fold(0f32, f32::max);
        assert!(worst < 1e-5, "off by {worst}");
        let unscaled = p.predict_candidates(&mut ps, frames, &a, 2, &mut rng, Mode::Eval).as_vec();
        let moved = unscaled.iter().zip(&got).map(|(x, y)| (x - y).abs()).fold(0f32, f32::max);
        assert!(moved > 10.0 * worst.max(1e-7), "the scale changes the prediction: {moved} against {worst}");
    }

    /// Fuse with `fuse_kernel = 1` changes the fused state only where the state changed; with
    /// 3, two convolutions reach two cells on either side and no farther.
    #[test]
    fn a_wider_fusion_reaches_neighbouring_cells() {
        let mut rng = StdRng::seed_from_u64(9);
        for (k, reach) in [(1usize, 0usize), (3, 2)] {
            let cfg = PredictorConfig { nf: 8, cs: 4, ac: 2, stochastic: false, fuse_kernel: k, ..Default::default() };
            let mut ps = ParamStore::new(1);
            let p = Predictor::new(&mut ps.scope("pred"), &cfg);
            let dev = ps.device().clone();
            let mut state: Vec<f32> = (0..4 * 64).map(|_| rng.gen_range(-0.5..0.5)).collect();
            let fuse = |ps: &ParamStore, state: &[f32]| {
                let a = actions_tensor(&dev, &[0.2, 0.0, 0.1], 1);
                p.fuse(ps, tensor(&dev, state.to_vec(), [4, 1, 8, 8]), a, None).as_vec()
            };
            let before = fuse(&ps, &state);
            // One cell of the state's first channel, at row 4, column 4.
            state[4 * 8 + 4] += 0.5;
            let after = fuse(&ps, &state);
            for c in 0..4 {
                for (y, x) in (0..8usize).flat_map(|y| (0..8usize).map(move |x| (y, x))) {
                    let i = c * 64 + y * 8 + x;
                    let within = y.abs_diff(4) <= reach && x.abs_diff(4) <= reach;
                    let moved = (after[i] - before[i]).abs() > 1e-7;
                    if !within {
                        assert!(!moved, "fuse_kernel {k}: cell ({y}, {x}) moved beyond the reach {reach}");
                    }
                    if c == 0 && (y, x) == (4 + reach, 4 + reach) {
                        assert!(moved, "fuse_kernel {k}: the farthest cell in reach did not move");
                    }
                }
            }
        }
    }

    /// Dec over a frame's candidates with each skip's share computed once is Dec over the
    /// candidates with the skips repeated, up to rounding, for both states and both BatchNorm
    /// modes.
    #[test]
    fn candidates_share_their_frames_skips() {
        let mut rng = StdRng::seed_from_u64(3);
        for (state, with_skips, mix) in [
            (StateKind::Conv, true, 0),
            (StateKind::Linear, true, 0),
            (StateKind::Linear, false, 0),
            (StateKind::Linear, true, 3),
        ] {
            let cfg = PredictorConfig {
                state,
                nf: 8,
                cs: 16,
                g: 32,
                ac: 4,
                skips: with_skips,
                mix_kernel: mix,
                ..Default::default()
            };
            let mut ps = ParamStore::new(1);
            let p = Predictor::new(&mut ps.scope("pred"), &cfg);
            let dev = ps.device().clone();
            let (n, k) = (2, 3);
            let frames = tensor(&dev, (0..3 * n * 64 * 64).map(|_| rng.gen::<f32>()).collect(), [3, n, 64, 64]);
            let (_, skips) = p.encode(&mut ps, frames, Mode::Eval);
            let d = p.cfg.dims();
            let fused = standard_normal(&dev, [d.state, n * k, d.hw, d.hw], &mut rng);
            for mode in [Mode::Eval, Mode::Train] {
                let repeated = skips.share().map(|s| ops::repeat_batch(s, k));
                let want = p.dec.forward(&mut ps, fused.clone(), repeated, mode).as_vec();
                let got = p.dec.forward_candidates(&mut ps, fused.clone(), skips.share(), k, mode).as_vec();
                assert_eq!(got.len(), want.len());
                let worst = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0f32, f32::max);
                assert!(worst < 1e-5, "{state:?} skips {with_skips} mix {mix} {mode:?}: off by {worst}");
            }
        }
    }
}
