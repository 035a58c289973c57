//! Enc and Dec of ../shared/reference/architecture.md: three down(i, o) stages kept as U-Net
//! skips, a conv (cs x 8 x 8) or linear (g-vector) state, and a decoder that upsamples through
//! the skips.

use super::{PredictorConfig, Skips, StateKind};
use crate::nn::layers::{ConvBn, ConvTBn, Mode};
use crate::nn::params::{ParamStore, Scope};
use crate::nn::tensor::*;
use crate::nn::{ops, Act, ConvGeom};
use dfdx::prelude::*;

pub struct Encoder {
    e1: ConvBn,
    e2: ConvBn,
    e3: ConvBn,
    /// conv: [3x3 to cs, Tanh]; linear: [down(4nf, 8nf), 4x4 valid to g, Tanh].
    head: Vec<ConvBn>,
}

impl Encoder {
    pub fn new(s: &mut Scope, c: &PredictorConfig) -> Self {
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

    /// The state and the skips [e1, e2, e3] (shallow to deep).
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, mode: Mode) -> (T4<T>, Skips<T>) {
        let mut skips = Vec::with_capacity(3);
        let mut h = x;
        for layer in [&self.e1, &self.e2, &self.e3] {
            h = layer.forward(ps, h, mode);
            skips.push(share(&h));
        }
        for layer in &self.head {
            h = layer.forward(ps, h, mode);
        }
        (h, Skips(skips))
    }
}

pub struct Decoder {
    /// linear state only: ConvTranspose 4x4 valid (g -> 8nf) + BN + LReLU, then up(8nf, 4nf).
    stem: Vec<ConvTBn>,
    d3: ConvTBn,
    d2: ConvTBn,
    d1: ConvTBn,
    /// Each up layer also takes the encoder's stage of its size (architecture.md).
    skips: bool,
}

impl Decoder {
    pub fn new(s: &mut Scope, c: &PredictorConfig) -> Self {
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
        // Input channels from the layer below, plus the skip's when there are skips.
        let with_skip = |below: usize, skip: usize| below + if c.skips { skip } else { 0 };
        Decoder {
            stem,
            d3: ConvTBn::up(&mut s.sub("d3"), with_skip(c_in, 4 * nf), 2 * nf, false),
            d2: ConvTBn::up(&mut s.sub("d2"), with_skip(2 * nf, 2 * nf), nf, false),
            d1: ConvTBn::up(&mut s.sub("d1"), with_skip(nf, nf), 3, true),
            skips: c.skips,
        }
    }

    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, h: T4<T>, skips: Skips<T>, mode: Mode) -> T4<T> {
        let mut d = h;
        for layer in &self.stem {
            d = layer.forward(ps, d, mode);
        }
        if !self.skips {
            let d = self.d3.forward(ps, d, mode);
            let d = self.d2.forward(ps, d, mode);
            return self.d1.forward(ps, d, mode);
        }
        let [e1, e2, e3]: [T4<T>; 3] = skips.0.try_into().unwrap_or_else(|_| panic!("the encoder keeps three skips"));
        let d = self.d3.forward(ps, ops::concat(vec![d, e3]), mode);
        let d = self.d2.forward(ps, ops::concat(vec![d, e2]), mode);
        self.d1.forward(ps, ops::concat(vec![d, e1]), mode)
    }

    /// `forward` over `k` states per frame (a frame's candidates, adjacent) with the frames'
    /// own skips, without a tape: each skip's share of its up layer is computed once per frame
    /// ([`ConvTBn::forward_shared_skip`]), not once per candidate.
    pub fn forward_candidates(&self, ps: &mut ParamStore, h: T4, skips: &Skips<NoneTape>, k: usize, mode: Mode) -> T4 {
        if !self.skips {
            return self.forward(ps, h, Skips(vec![]), mode);
        }
        let mut d = h;
        for layer in &self.stem {
            d = layer.forward(ps, d, mode);
        }
        let [e1, e2, e3] = &skips.0[..] else { panic!("the encoder keeps three skips") };
        let d = self.d3.forward_shared_skip(ps, d, e3, k, mode);
        let d = self.d2.forward_shared_skip(ps, d, e2, k, mode);
        self.d1.forward_shared_skip(ps, d, e1, k, mode)
    }
}
