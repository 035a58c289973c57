//! Modules: parameters registered in a [`ParamStore`] plus a forward that calls the tape ops.
//! Names follow PyTorch's (`weight`, `bias`, `running_mean`, ...), so a checkpoint reads like
//! the reference's `state_dict`.

use super::act::{bias_affine_act, Act, ChannelAffine};
use super::conv::{conv2d, conv2d_affine, conv_transpose2d, conv_transpose2d_affine, ConvGeom};
use super::norm::{batch_norm, running_affine, BnStats, BN_MOMENTUM};
use super::ops;
use super::params::{Init, Kind, ParamStore, Pid, Scope};
use super::tensor::*;
use dfdx::prelude::*;

/// Whether BatchNorm uses batch statistics (and updates its running averages) or the averages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    Train,
    /// Train mode over this many independent batches stacked along N (the steps of a
    /// sequence run as one batch): each gets its own statistics and running-average update,
    /// in order, exactly as if they had been run one after the other.
    TrainSteps(usize),
    Eval,
}

impl Mode {
    pub fn is_train(self) -> bool {
        !matches!(self, Mode::Eval)
    }
}

#[derive(Clone, Copy, Debug)]
pub struct Conv2d {
    pub w: Pid,
    pub b: Pid,
    pub geom: ConvGeom,
    /// False for a network's first layer, whose input is data: its backward skips dL/dx.
    pub input_grad: bool,
}

impl Conv2d {
    pub fn new(s: &mut Scope, cin: usize, cout: usize, geom: ConvGeom) -> Self {
        let (wi, bi) = s.weight_init().layer(cin * geom.k * geom.k);
        let w = s.add("weight", [cout, cin, geom.k, geom.k], wi, Kind::Trainable);
        let b = s.add("bias", [cout, 1, 1, 1], bi, Kind::Trainable);
        Conv2d { w, b, geom, input_grad: true }
    }
    pub fn first_layer(mut self) -> Self {
        self.input_grad = false;
        self
    }
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, x: T4<T>, act: Act) -> T4<T> {
        conv2d(x, ps.get(self.w), ps.get(self.b), self.geom, act, self.input_grad)
    }

    /// `forward(concat([x, repeat_batch(skip, k)]))` without a tape, with the skip's share
    /// computed once per frame, as [`ConvTBn::forward_shared_skip`].
    pub fn forward_shared_skip(&self, ps: &ParamStore, x: T4, skip: &T4, k: usize, act: Act) -> T4 {
        let ([cx, nk, _, _], [cs, n, _, _]) = (dims(&x), dims(skip));
        assert_eq!(nk, n * k, "{k} candidates for each of {n} frames");
        let w = ps.get(self.w);
        let [cout, cin, kh, kw] = dims(w);
        assert_eq!(cin, cx + cs, "the layer's input is [x, skip]");
        let dev = w.device().clone();
        // The weight is (cout, cin, k, k): each output channel's rows split at cx.
        let taps = kh * kw;
        let (mut w_x, mut w_skip) = (Vec::with_capacity(cout * cx * taps), Vec::with_capacity(cout * cs * taps));
        for rows in data(w).chunks_exact(cin * taps) {
            w_x.extend_from_slice(&rows[..cx * taps]);
            w_skip.extend_from_slice(&rows[cx * taps..]);
        }
        let (w_x, w_skip) = (tensor(&dev, w_x, [cout, cx, kh, kw]), tensor(&dev, w_skip, [cout, cs, kh, kw]));
        let mut z = conv2d(x, &w_x, &zeros(&dev, [cout, 1, 1, 1]), self.geom, Act::Identity, true);
        let shared = conv2d(skip.clone(), &w_skip, ps.get(self.b), self.geom, Act::Identity, true);
        add_per_frame(&mut z, &shared, k);
        ops::activation(z, act)
    }
}

/// Adds plane (c, b) of `shared` to planes (c, b*k + j) of `z` for every j < k: a frame's
/// share of a layer to each of its k candidates (adjacent along N).
fn add_per_frame(z: &mut T4, shared: &T4, k: usize) {
    let plane = dims(shared)[2] * dims(shared)[3];
    let (s, zd) = (data(shared), data_mut(z));
    for (frame_plane, src) in s.chunks_exact(plane).enumerate() {
        let first = frame_plane * k;
        for dst in zd[first * plane..(first + k) * plane].chunks_exact_mut(plane) {
            dst.iter_mut().zip(src).for_each(|(d, v)| *d += v);
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct ConvTranspose2d {
    pub w: Pid,
    pub b: Pid,
    pub geom: ConvGeom,
}

impl ConvTranspose2d {
    pub fn new(s: &mut Scope, cin: usize, cout: usize, geom: ConvGeom) -> Self {
        // PyTorch's fan-in of a transposed conv weight (in, out, k, k) is out * k * k.
        let (wi, bi) = s.weight_init().layer(cout * geom.k * geom.k);
        let w = s.add("weight", [cin, cout, geom.k, geom.k], wi, Kind::Trainable);
        let b = s.add("bias", [cout, 1, 1, 1], bi, Kind::Trainable);
        ConvTranspose2d { w, b, geom }
    }
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, x: T4<T>, act: Act) -> T4<T> {
        conv_transpose2d(x, ps.get(self.w), ps.get(self.b), self.geom, act)
    }
}

/// A fully connected layer on (F, N, 1, 1) vectors: a 1x1 convolution in CNHW.
#[derive(Clone, Copy, Debug)]
pub struct Linear {
    conv: Conv2d,
}

impl Linear {
    pub fn new(s: &mut Scope, fin: usize, fout: usize) -> Self {
        let (wi, bi) = s.weight_init().layer(fin);
        let w = s.add("weight", [fout, fin, 1, 1], wi, Kind::Trainable);
        let b = s.add("bias", [fout, 1, 1, 1], bi, Kind::Trainable);
        Linear { conv: Conv2d { w, b, geom: ConvGeom::new(1, 1, 0), input_grad: true } }
    }
    pub fn first_layer(mut self) -> Self {
        self.conv.input_grad = false;
        self
    }
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, x: T4<T>, act: Act) -> T4<T> {
        let [_, _, h, w] = dims(&x);
        assert!(h == 1 && w == 1, "Linear takes (F, N, 1, 1) vectors, got {:?}", dims(&x));
        self.conv.forward(ps, x, act)
    }
}

#[derive(Clone, Copy, Debug)]
pub struct BatchNorm2d {
    pub gamma: Pid,
    pub beta: Pid,
    pub running_mean: Pid,
    pub running_var: Pid,
}

impl BatchNorm2d {
    pub fn new(s: &mut Scope, c: usize) -> Self {
        BatchNorm2d {
            gamma: s.add("weight", [c, 1, 1, 1], s.weight_init().batch_norm_weight(), Kind::Trainable),
            beta: s.add("bias", [c, 1, 1, 1], Init::Zeros, Kind::Trainable),
            running_mean: s.add("running_mean", [c, 1, 1, 1], Init::Zeros, Kind::Buffer),
            running_var: s.add("running_var", [c, 1, 1, 1], Init::Ones, Kind::Buffer),
        }
    }

    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, mode: Mode, act: Act) -> T4<T> {
        let (gamma, beta) = (ps.get(self.gamma).clone(), ps.get(self.beta).clone());
        match mode {
            Mode::Train | Mode::TrainSteps(_) => {
                let segments = if let Mode::TrainSteps(k) = mode { k } else { 1 };
                let (y, moments) = batch_norm(x, &gamma, &beta, BnStats::Batch { segments }, act);
                let mo = moments.expect("train mode yields moments");
                let k = mo.segments;
                for s in 0..k {
                    for (ch, r) in ps.data_mut(self.running_mean).iter_mut().enumerate() {
                        *r = (1.0 - BN_MOMENTUM) * *r + BN_MOMENTUM * mo.mean[ch * k + s];
                    }
                    for (ch, r) in ps.data_mut(self.running_var).iter_mut().enumerate() {
                        *r = (1.0 - BN_MOMENTUM) * *r + BN_MOMENTUM * mo.var_unbiased[ch * k + s];
                    }
                }
                y
            }
            Mode::Eval => {
                let (mean, var) = (ps.data(self.running_mean).to_vec(), ps.data(self.running_var).to_vec());
                batch_norm(x, &gamma, &beta, BnStats::Running { mean: &mean, var: &var }, act).0
            }
        }
    }

    /// The eval-mode normalisation as a per-channel affine map, for a layer that folds it into
    /// its own output pass (the same values as `forward` in eval mode).
    pub fn running_affine(&self, ps: &ParamStore) -> ChannelAffine {
        running_affine(ps.data(self.gamma), ps.data(self.beta), ps.data(self.running_mean), ps.data(self.running_var))
    }
}

/// Without a tape and in eval mode a BatchNorm is a fixed affine map that the layer before it
/// can apply in its own output pass (nothing to keep for a backward).
fn folds_batch_norm<T: Tape<f32, Cpu>>(mode: Mode) -> bool {
    mode == Mode::Eval && !T::OWNS_TAPE
}

/// Conv -> BatchNorm -> activation.
#[derive(Clone, Copy, Debug)]
pub struct ConvBn {
    pub conv: Conv2d,
    pub bn: BatchNorm2d,
    pub act: Act,
}

impl ConvBn {
    pub fn new(s: &mut Scope, cin: usize, cout: usize, geom: ConvGeom, act: Act) -> Self {
        ConvBn {
            conv: Conv2d::new(&mut s.sub("conv"), cin, cout, geom),
            bn: BatchNorm2d::new(&mut s.sub("bn"), cout),
            act,
        }
    }
    /// The paper's down(i, o): Conv 4x4 stride 2 pad 1, BatchNorm, LeakyReLU(0.2).
    pub fn down(s: &mut Scope, cin: usize, cout: usize) -> Self {
        ConvBn::new(s, cin, cout, ConvGeom::new(4, 2, 1), Act::LeakyRelu(0.2))
    }
    pub fn first_layer(mut self) -> Self {
        self.conv = self.conv.first_layer();
        self
    }
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, mode: Mode) -> T4<T> {
        if folds_batch_norm::<T>(mode) {
            let (x, tape) = split(x);
            let (c, affine) = (&self.conv, self.bn.running_affine(ps));
            return conv2d_affine(&x, ps.get(c.w), ps.get(c.b), c.geom, &affine, self.act).put_tape(tape);
        }
        let z = self.conv.forward(ps, x, Act::Identity);
        self.bn.forward(ps, z, mode, self.act)
    }
}

/// ConvTranspose -> BatchNorm -> activation, or for the last layer ConvTranspose -> activation.
#[derive(Clone, Copy, Debug)]
pub struct ConvTBn {
    pub conv: ConvTranspose2d,
    pub bn: Option<BatchNorm2d>,
    pub act: Act,
}

impl ConvTBn {
    pub fn new(s: &mut Scope, cin: usize, cout: usize, geom: ConvGeom, act: Act, bn: bool) -> Self {
        let conv = ConvTranspose2d::new(&mut s.sub("conv"), cin, cout, geom);
        let bn = bn.then(|| BatchNorm2d::new(&mut s.sub("bn"), cout));
        ConvTBn { conv, bn, act }
    }
    /// The paper's up(i, o): ConvTranspose 4x4 stride 2 pad 1, BatchNorm, LeakyReLU(0.2);
    /// `last` drops the BatchNorm and ends in Sigmoid.
    pub fn up(s: &mut Scope, cin: usize, cout: usize, last: bool) -> Self {
        let act = if last { Act::Sigmoid } else { Act::LeakyRelu(0.2) };
        ConvTBn::new(s, cin, cout, ConvGeom::new(4, 2, 1), act, !last)
    }
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, mode: Mode) -> T4<T> {
        match &self.bn {
            Some(bn) if folds_batch_norm::<T>(mode) => {
                let (x, tape) = split(x);
                let (c, affine) = (&self.conv, bn.running_affine(ps));
                let y = conv_transpose2d_affine(&x, ps.get(c.w), ps.get(c.b), c.geom, &affine, self.act);
                y.put_tape(tape)
            }
            Some(bn) => {
                let z = self.conv.forward(ps, x, Act::Identity);
                bn.forward(ps, z, mode, self.act)
            }
            None => self.conv.forward(ps, x, self.act),
        }
    }

    /// `forward(concat([x, repeat_batch(skip, k)]))` without a tape, where `x` holds k
    /// samples per sample of `skip` (the candidates of one frame, adjacent). The transposed
    /// convolution is linear in its input channels, so the skip's share of it is computed once
    /// per frame and added to each of its k candidates: the same function with fewer products
    /// (the skips are most of the decoder's input channels), rounded differently.
    pub fn forward_shared_skip(&self, ps: &mut ParamStore, x: T4, skip: &T4, k: usize, mode: Mode) -> T4 {
        let ([cx, nk, _, _], [cs, n, _, _]) = (dims(&x), dims(skip));
        assert_eq!(nk, n * k, "{k} candidates for each of {n} frames");
        let w = ps.get(self.conv.w);
        let [cin, cout, kh, kw] = dims(w);
        assert_eq!(cin, cx + cs, "the layer's input is [x, skip]");
        let dev = w.device().clone();
        let rows = cout * kh * kw;
        let w_x = tensor(&dev, data(w)[..cx * rows].to_vec(), [cx, cout, kh, kw]);
        let w_skip = tensor(&dev, data(w)[cx * rows..].to_vec(), [cs, cout, kh, kw]);
        let geom = self.conv.geom;
        let mut z = conv_transpose2d(x, &w_x, &zeros(&dev, [cout, 1, 1, 1]), geom, Act::Identity);
        let shared = conv_transpose2d(skip.clone(), &w_skip, ps.get(self.conv.b), geom, Act::Identity);
        add_per_frame(&mut z, &shared, k);
        let plane = dims(&shared)[2] * dims(&shared)[3];
        match &self.bn {
            Some(bn) if mode == Mode::Eval => {
                let affine = bn.running_affine(ps);
                bias_affine_act(data_mut(&mut z), None, Some(&affine), plane * nk, self.act);
                z
            }
            Some(bn) => bn.forward(ps, z, mode, self.act),
            None => ops::activation(z, self.act),
        }
    }
}

/// Recurrent state (hidden, cell).
pub struct LstmState<T> {
    pub h: T4<T>,
    pub c: T4<T>,
}

impl<T: Tape<f32, Cpu>> LstmState<T> {
    pub fn zeros(dev: &Dev, d: [usize; 4]) -> Self {
        LstmState { h: zeros(dev, d).retaped::<T>(), c: zeros(dev, d).retaped::<T>() }
    }
}

/// An LSTM cell whose four gates come from one Linear over [input, hidden] (one bias).
#[derive(Clone, Copy, Debug)]
pub struct LstmCell {
    pub gates: Linear,
    pub hidden: usize,
}

impl LstmCell {
    pub fn new(s: &mut Scope, input: usize, hidden: usize) -> Self {
        LstmCell { gates: Linear::new(&mut s.sub("gates"), input + hidden, 4 * hidden), hidden }
    }
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, x: T4<T>, st: LstmState<T>) -> LstmState<T> {
        let g = self.gates.forward(ps, ops::concat(vec![x, st.h]), Act::Identity);
        let (h, c) = ops::lstm_update(g, st.c);
        LstmState { h, c }
    }
}

/// A convolutional LSTM cell: the gates from one 3x3 convolution over [input, hidden].
#[derive(Clone, Copy, Debug)]
pub struct ConvLstmCell {
    pub gates: Conv2d,
    pub hidden: usize,
}

impl ConvLstmCell {
    pub fn new(s: &mut Scope, input: usize, hidden: usize) -> Self {
        ConvLstmCell {
            gates: Conv2d::new(&mut s.sub("gates"), input + hidden, 4 * hidden, ConvGeom::new(3, 1, 1)),
            hidden,
        }
    }
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &ParamStore, x: T4<T>, st: LstmState<T>) -> LstmState<T> {
        let g = self.gates.forward(ps, ops::concat(vec![x, st.h]), Act::Identity);
        let (h, c) = ops::lstm_update(g, st.c);
        LstmState { h, c }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gradcheck::randn;
    use rand::rngs::StdRng;
    use rand::SeedableRng;

    /// A BatchNorm with running statistics and a scale and shift away from their defaults.
    fn set_batch_norm(ps: &mut ParamStore, bn: &BatchNorm2d, rng: &mut StdRng) {
        let dev = ps.device().clone();
        for (pid, lo) in [(bn.gamma, 0.5), (bn.beta, -0.5), (bn.running_mean, -0.5), (bn.running_var, 0.2)] {
            let v = data(&randn(&dev, [ps.data(pid).len(), 1, 1, 1], 0.3, rng)).to_vec();
            for (p, r) in ps.data_mut(pid).iter_mut().zip(v) {
                *p = lo + r.abs();
            }
        }
    }

    /// Eval without a tape folds the BatchNorm into the convolution's output pass; with a tape
    /// it runs the two ops. Both must give the same bits.
    #[test]
    fn folded_batch_norm_gives_the_unfolded_values_bit_for_bit() {
        let dev = Dev::default();
        let mut rng = StdRng::seed_from_u64(5);
        let mut ps = ParamStore::new(3);
        let down = ConvBn::down(&mut ps.scope("down"), 3, 5);
        let head = ConvBn::new(&mut ps.scope("head"), 3, 4, ConvGeom::new(3, 1, 1), Act::Tanh);
        let up = ConvTBn::up(&mut ps.scope("up"), 3, 4, false);
        for bn in [down.bn, head.bn, up.bn.unwrap()] {
            set_batch_norm(&mut ps, &bn, &mut rng);
        }
        let x = randn(&dev, [3, 2, 8, 8], 1.0, &mut rng);
        let pairs = [
            (down.forward(&mut ps, x.clone(), Mode::Eval), down.forward(&mut ps, x.clone().leaky_traced(), Mode::Eval)),
            (head.forward(&mut ps, x.clone(), Mode::Eval), head.forward(&mut ps, x.clone().leaky_traced(), Mode::Eval)),
            (up.forward(&mut ps, x.clone(), Mode::Eval), up.forward(&mut ps, x.clone().leaky_traced(), Mode::Eval)),
        ];
        for (folded, unfolded) in &pairs {
            let (a, b) = (data(folded), data(unfolded));
            assert_eq!(dims(folded), dims(unfolded));
            assert!(a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits()), "folded {a:?}\nunfolded {b:?}");
        }
    }

    /// The skip's share of an up layer, computed once per frame, with the BatchNorm folded in:
    /// the layer over [x, skip repeated], up to rounding.
    #[test]
    fn shared_skip_with_folded_batch_norm_matches_the_concatenated_input() {
        let dev = Dev::default();
        let mut rng = StdRng::seed_from_u64(6);
        let mut ps = ParamStore::new(3);
        let up = ConvTBn::up(&mut ps.scope("up"), 5, 4, false);
        set_batch_norm(&mut ps, &up.bn.unwrap(), &mut rng);
        let (k, x, skip) = (3, randn(&dev, [2, 6, 4, 4], 1.0, &mut rng), randn(&dev, [3, 2, 4, 4], 1.0, &mut rng));
        let shared = up.forward_shared_skip(&mut ps, x.clone(), &skip, k, Mode::Eval);
        let full = up.forward(&mut ps, ops::concat(vec![x, ops::repeat_batch(skip, k)]), Mode::Eval);
        assert_eq!(dims(&shared), dims(&full));
        for (a, b) in data(&shared).iter().zip(data(&full)) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }
}
