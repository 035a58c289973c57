//! Adam, updating the parameter store in place, with PyTorch's defaults and update rule.

use super::params::{Kind, ParamStore};
use super::tensor::*;

#[derive(Clone, Debug)]
pub struct Adam {
    pub lr: f32,
    pub beta1: f32,
    pub beta2: f32,
    pub eps: f32,
    pub step: u64,
    /// First and second moments, one buffer per store entry (empty for buffers).
    pub m: Vec<Vec<f32>>,
    pub v: Vec<Vec<f32>>,
}

impl Adam {
    pub fn new(lr: f32) -> Self {
        Adam { lr, beta1: 0.9, beta2: 0.999, eps: 1e-8, step: 0, m: Vec::new(), v: Vec::new() }
    }

    /// One update from the gradients of a backward pass. Trainable tensors that took no part
    /// in the pass have zero gradient (and still decay their moments, as in PyTorch when the
    /// gradient is zero rather than absent).
    pub fn update(&mut self, ps: &mut ParamStore, grads: &mut Grads) {
        self.step += 1;
        let t = self.step as i32;
        let bc1 = 1.0 - self.beta1.powi(t);
        let bc2 = 1.0 - self.beta2.powi(t);
        let step_size = self.lr / bc1;
        let bc2_sqrt = bc2.sqrt();
        let n = ps.entries().len();
        self.m.resize(n, Vec::new());
        self.v.resize(n, Vec::new());
        for (i, e) in ps.entries_mut().iter_mut().enumerate() {
            if e.kind != Kind::Trainable {
                continue;
            }
            let g = grad_mut(grads, &e.tensor);
            let len = g.len();
            if self.m[i].len() != len {
                self.m[i] = vec![0.0; len];
                self.v[i] = vec![0.0; len];
            }
            let g = std::mem::take(g);
            let (m, v) = (&mut self.m[i], &mut self.v[i]);
            let p = data_mut(&mut e.tensor);
            assert_eq!(p.len(), len, "Adam: a gradient of {len} values for a tensor of {}", p.len());
            let h = Step { beta1: self.beta1, beta2: self.beta2, step_size, bc2_sqrt, eps: self.eps };
            step_on(super::isa::isa(), p, m, v, &g, h);
        }
    }
}

/// The constants of one step.
#[derive(Clone, Copy)]
struct Step {
    beta1: f32,
    beta2: f32,
    step_size: f32,
    bc2_sqrt: f32,
    eps: f32,
}

super::isa::vectorized_fn! {
    /// [`step`] at the width of `set`: square roots and divisions are exact at every width,
    /// so every width gives the same bits.
    fn step_on = step(p: &mut [f32], m: &mut [f32], v: &mut [f32], g: &[f32], h: Step)
}

/// One Adam step of a tensor `p` with moments `m`, `v` and gradient `g`.
#[inline(always)]
fn step(p: &mut [f32], m: &mut [f32], v: &mut [f32], g: &[f32], h: Step) {
    let (c1, c2) = (1.0 - h.beta1, 1.0 - h.beta2);
    for (((p, m), v), &g) in p.iter_mut().zip(m.iter_mut()).zip(v.iter_mut()).zip(g) {
        *m = h.beta1 * *m + c1 * g;
        *v = h.beta2 * *v + c2 * g * g;
        *p -= h.step_size * *m / (v.sqrt() / h.bc2_sqrt + h.eps);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::layers::{ConvBn, ConvTBn, Mode};
    use crate::nn::loss::{distance, Distance};
    use crate::nn::params::{Init, ParamStore};
    use dfdx::prelude::*;

    #[test]
    fn update_follows_adams_equations() {
        let mut ps = ParamStore::new(0);
        let p = ps.add("p", [3, 1, 1, 1], Init::Zeros, Kind::Trainable);
        ps.data_mut(p).copy_from_slice(&[1.0, -2.0, 0.5]);
        let mut adam = Adam::new(0.1);
        let gs = [[0.5f32, -1.0, 2.0], [0.1, 0.3, -0.2]];
        let (mut m, mut v, mut x) = ([0f64; 3], [0f64; 3], [1.0f64, -2.0, 0.5]);
        for (t, g) in gs.iter().enumerate() {
            let mut grads = Grads::leaky();
            grad_mut(&mut grads, ps.get(p)).copy_from_slice(g);
            adam.update(&mut ps, &mut grads);
            for k in 0..3 {
                let gk = g[k] as f64;
                m[k] = 0.9 * m[k] + 0.1 * gk;
                v[k] = 0.999 * v[k] + 0.001 * gk * gk;
                let mh = m[k] / (1.0 - 0.9f64.powi(t as i32 + 1));
                let vh = v[k] / (1.0 - 0.999f64.powi(t as i32 + 1));
                x[k] -= 0.1 * mh / (vh.sqrt() + 1e-8);
                assert!((ps.data(p)[k] as f64 - x[k]).abs() < 1e-5, "step {t} [{k}]");
            }
        }
    }

    /// Each kernel set's build of the step gives the bits of the one-element-at-a-time
    /// formula (lengths past a vector's width, so the wide loops and their tails both run).
    #[test]
    fn the_step_gives_the_scalar_bits_at_every_width() {
        use crate::nn::isa::{detected, Isa};
        let n = 1000;
        let wave = |f: f32| (0..n).map(move |k| (k as f32 * f).sin() * 0.3).collect::<Vec<f32>>();
        let (p0, m0, g) = (wave(0.37), wave(0.11), wave(0.73));
        let v0: Vec<f32> = wave(0.29).iter().map(|x| x * x).collect();
        let h = Step { beta1: 0.9, beta2: 0.999, step_size: 3e-3, bc2_sqrt: 0.05f32.sqrt(), eps: 1e-8 };
        for set in [Isa::Portable, Isa::Avx2, Isa::Avx512].into_iter().filter(|&s| s <= detected()) {
            let (mut p, mut m, mut v) = (p0.clone(), m0.clone(), v0.clone());
            step_on(set, &mut p, &mut m, &mut v, &g, h);
            for k in 0..n {
                let bx = std::hint::black_box;
                let mk = bx(h.beta1) * m0[k] + bx(1.0 - h.beta1) * g[k];
                let vk = bx(h.beta2) * v0[k] + bx(1.0 - h.beta2) * g[k] * g[k];
                let pk = p0[k] - bx(h.step_size) * mk / (vk.sqrt() / bx(h.bc2_sqrt) + bx(h.eps));
                assert_eq!(
                    (p[k].to_bits(), m[k].to_bits(), v[k].to_bits()),
                    (pk.to_bits(), mk.to_bits(), vk.to_bits()),
                    "[{k}] with {set:?}"
                );
            }
        }
    }

    #[test]
    fn trains_a_small_conv_autoencoder() {
        let mut ps = ParamStore::new(3);
        let enc1 = ConvBn::down(&mut ps.scope("e1"), 3, 8).first_layer();
        let enc2 = ConvBn::down(&mut ps.scope("e2"), 8, 16);
        let dec2 = ConvTBn::up(&mut ps.scope("d2"), 16, 8, false);
        let dec1 = ConvTBn::up(&mut ps.scope("d1"), 8, 3, true);
        let dev = ps.device().clone();
        // Eight smooth 16x16 images.
        let imgs: Vec<f32> = (0..3 * 8 * 16 * 16)
            .map(|i| {
                let (c, n, y, x) = (i / 2048, (i / 256) % 8, (i / 16) % 16, i % 16);
                0.5 + 0.4 * ((x as f32 * 0.3 + n as f32).sin() * (y as f32 * 0.2 + c as f32).cos())
            })
            .collect();
        let x = tensor(&dev, imgs, [3, 8, 16, 16]);
        let mut adam = Adam::new(3e-3);
        let mut losses = Vec::new();
        for _ in 0..150 {
            let h = enc1.forward(&mut ps, x.clone().leaky_traced(), Mode::Train);
            let h = enc2.forward(&mut ps, h, Mode::Train);
            let h = dec2.forward(&mut ps, h, Mode::Train);
            let y = dec1.forward(&mut ps, h, Mode::Train);
            let loss = distance(y, &x, Distance::L1);
            losses.push(loss.array());
            let mut grads = loss.backward();
            adam.update(&mut ps, &mut grads);
        }
        let (first, last) = (losses[0], *losses.last().unwrap());
        assert!(last < first / 4.0, "loss {first} -> {last}");
    }
}
