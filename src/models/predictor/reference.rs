//! Enc and Dec of ../shared/reference/architecture.md: three down(i, o) stages kept as U-Net
//! skips, a conv (cs x 8 x 8) or linear (g-vector) state, and a decoder that upsamples through
//! the skips.

use super::{PredictorConfig, Skips, StateKind};
use crate::nn::layers::{Conv2d, ConvBn, ConvTBn, Mode};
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
    /// linear state with `mix_kernel`: Conv kxk (8nf -> 4nf) Tanh, Conv kxk (4nf -> 4nf) Tanh
    /// over [stem, e3], the map d3 takes beside e3.
    mix: Vec<Conv2d>,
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
        let k = c.mix_kernel;
        let mix = match k {
            0 => vec![],
            _ => vec![
                Conv2d::new(&mut s.sub("mix1"), 8 * nf, 4 * nf, ConvGeom::new(k, 1, k / 2)),
                Conv2d::new(&mut s.sub("mix2"), 4 * nf, 4 * nf, ConvGeom::new(k, 1, k / 2)),
            ],
        };
        // Input channels from the layer below, plus the skip's when there are skips.
        let with_skip = |below: usize, skip: usize| below + if c.skips { skip } else { 0 };
        Decoder {
            stem,
            mix,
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
        let d = self.mixed(ps, d, &e3);
        let d = self.d3.forward(ps, ops::concat(vec![d, e3]), mode);
        let d = self.d2.forward(ps, ops::concat(vec![d, e2]), mode);
        self.d1.forward(ps, ops::concat(vec![d, e1]), mode)
    }

    /// Mix([d, e3]) when the decoder has one, else `d`.
    fn mixed<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, d: T4<T>, e3: &T4<T>) -> T4<T> {
        let Some((first, rest)) = self.mix.split_first() else { return d };
        let m = first.forward(ps, ops::concat(vec![d, share(e3)]), Act::Tanh);
        rest.iter().fold(m, |m, conv| conv.forward(ps, m, Act::Tanh))
    }

    /// `forward` over `k` states per frame (a frame's candidates, adjacent) with the frames'
    /// own skips, without a tape: each skip's share of its up layer is computed once per frame
    /// ([`ConvTBn::forward_shared_skip`]), not once per candidate. Mix, where there is one,
    /// takes e3 repeated for each candidate.
    pub fn forward_candidates(&self, ps: &mut ParamStore, h: T4, skips: &Skips<NoneTape>, k: usize, mode: Mode) -> T4 {
        if !self.skips {
            return self.forward(ps, h, Skips(vec![]), mode);
        }
        let mut d = h;
        for layer in &self.stem {
            d = layer.forward(ps, d, mode);
        }
        let [e1, e2, e3] = &skips.0[..] else { panic!("the encoder keeps three skips") };
        if let Some((first, rest)) = self.mix.split_first() {
            let m = first.forward_shared_skip(ps, d, e3, k, Act::Tanh);
            d = rest.iter().fold(m, |m, conv| conv.forward(ps, m, Act::Tanh));
        }
        let d = self.d3.forward_shared_skip(ps, d, e3, k, mode);
        let d = self.d2.forward_shared_skip(ps, d, e2, k, mode);
        self.d1.forward_shared_skip(ps, d, e1, k, mode)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params::ParamStore;
    use rand::{rngs::StdRng, Rng, SeedableRng};

    /// Without Mix, d3's map is the stem's alone; with `mix_kernel = 3`, a change in one cell of
    /// e3 reaches two cells on either side of it (two 3x3 convolutions) and no farther.
    #[test]
    fn mix_moves_the_skip_by_its_reach() {
        let mut rng = StdRng::seed_from_u64(5);
        for (k, reach) in [(0usize, None), (3, Some(2usize))] {
            let cfg = PredictorConfig { state: StateKind::Linear, nf: 4, g: 8, mix_kernel: k, ..Default::default() };
            let mut ps = ParamStore::new(1);
            let dec = Decoder::new(&mut ps.scope("dec"), &cfg);
            let dev = ps.device().clone();
            let mut noise = |n: usize| (0..n).map(|_| rng.gen_range(-0.5f32..0.5)).collect::<Vec<_>>();
            let d = tensor(&dev, noise(16 * 64), [16, 1, 8, 8]);
            let mut e3 = noise(16 * 64);
            let mixed = |e3: &[f32]| dec.mixed(&ps, d.clone(), &tensor(&dev, e3.to_vec(), [16, 1, 8, 8])).as_vec();
            let before = mixed(&e3);
            e3[4 * 8 + 4] += 0.5;
            let after = mixed(&e3);
            let moved: Vec<(usize, usize)> = (0..before.len())
                .filter(|&i| (after[i] - before[i]).abs() > 1e-7)
                .map(|i| ((i % 64) / 8, i % 8))
                .collect();
            match reach {
                None => assert!(moved.is_empty(), "without Mix the skip does not enter the stem's map"),
                Some(r) => {
                    assert!(moved.iter().all(|&(y, x)| y.abs_diff(4) <= r && x.abs_diff(4) <= r), "{moved:?}");
                    assert!(moved.contains(&(4 + r, 4 - r)), "the farthest cell in reach did not move");
                }
            }
        }
    }
}
