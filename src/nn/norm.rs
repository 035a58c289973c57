//! BatchNorm2d fused with the activation that follows it, as one tape op. In CNHW each
//! channel's statistics run over one contiguous plane of N*H*W values.
//!
//! A batch can hold several independent batches stacked along N (`segments`, one per step of a
//! sequence, so that a layer runs once for all steps); each is normalised by its own
//! statistics, exactly as if the layer had run on them one after the other.

use super::act::{Act, ChannelAffine, PAR_MIN};
use super::isa::isa;
use super::ops::add_grad;
use super::tensor::*;
use dfdx::prelude::*;
use rayon::prelude::*;

pub const BN_EPS: f32 = 1e-5;
pub const BN_MOMENTUM: f32 = 0.1;

/// Which statistics normalise the batch.
#[derive(Clone, Copy, Debug)]
pub enum BnStats<'a> {
    /// The batch's own mean and (biased) variance, as PyTorch in train mode, per each of
    /// `segments` equal parts of N.
    Batch { segments: usize },
    /// Fixed running averages, as PyTorch in eval mode.
    Running { mean: &'a [f32], var: &'a [f32] },
}

/// Batch statistics of a train-mode pass, for the running averages: mean and unbiased variance,
/// indexed [channel * segments + segment].
pub struct BatchMoments {
    pub segments: usize,
    pub mean: Vec<f32>,
    pub var_unbiased: Vec<f32>,
}

/// Two sums over paired elements, (sum f(a_i, b_i).0, sum f(a_i, b_i).1): eight f32 lanes
/// per block of 1024 values (they vectorise), blocks added in f64 (accurate over planes of a
/// million values).
#[inline(always)]
fn sums2(a: &[f32], b: &[f32], f: impl Fn(f32, f32) -> (f32, f32)) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let (mut t0, mut t1) = (0f64, 0f64);
    for (ab, bb) in a.chunks(1024).zip(b.chunks(1024)) {
        let (mut l0, mut l1) = ([0f32; 8], [0f32; 8]);
        let (a8, b8) = (ab.chunks_exact(8), bb.chunks_exact(8));
        let (ar, br) = (a8.remainder(), b8.remainder());
        for (x, y) in a8.zip(b8) {
            for l in 0..8 {
                let (u, v) = f(x[l], y[l]);
                l0[l] += u;
                l1[l] += v;
            }
        }
        for (x, y) in ar.iter().zip(br) {
            let (u, v) = f(*x, *y);
            l0[0] += u;
            l1[0] += v;
        }
        t0 += l0.iter().map(|&l| l as f64).sum::<f64>();
        t1 += l1.iter().map(|&l| l as f64).sum::<f64>();
    }
    (t0, t1)
}

super::isa::vectorized_fn! {
    /// A plane's mean and biased variance, at the width of `set`.
    fn plane_moments_on = plane_moments(p: &[f32]) -> (f32, f32)
}

#[inline(always)]
fn plane_moments(p: &[f32]) -> (f32, f32) {
    let m = p.len() as f64;
    let mu = (sums2(p, p, |v, _| (v, 0.0)).0 / m) as f32;
    let var = (sums2(p, p, |v, _| ((v - mu) * (v - mu), 0.0)).0 / m) as f32;
    (mu, var)
}

super::isa::vectorized_fn! {
    /// out = act(x * scale + shift), at the width of `set`.
    fn normalise_on = normalise(out: &mut [f32], x: &[f32], scale: f32, shift: f32, act: Act)
}

#[inline(always)]
fn normalise(out: &mut [f32], x: &[f32], scale: f32, shift: f32, act: Act) {
    super::act::apply_into(out, act, |i| x[i] * scale + shift);
}

super::isa::vectorized_fn! {
    /// d *= act'(y) in place, then (sum d, sum d (x - mu)), at the width of `set`.
    fn backward_sums_on = backward_sums(d: &mut [f32], y: &[f32], x: &[f32], mu: f32, act: Act) -> (f64, f64)
}

#[inline(always)]
fn backward_sums(d: &mut [f32], y: &[f32], x: &[f32], mu: f32, act: Act) -> (f64, f64) {
    super::act::act_backward_serial(d, y, act);
    sums2(d, x, |g, v| (g, g * (v - mu)))
}

super::isa::vectorized_fn! {
    /// One plane of dL/dx in place of dL/dz: with batch statistics (`means` of dz and
    /// dz * xhat) or running ones.
    fn input_grad_on = input_grad(d: &mut [f32], x: &[f32], mu: f32, iv: f32, ga: f32, means: Option<(f32, f32)>)
}

#[inline(always)]
fn input_grad(d: &mut [f32], x: &[f32], mu: f32, iv: f32, ga: f32, means: Option<(f32, f32)>) {
    match means {
        Some((s, sx)) => {
            for (gz, &v) in d.iter_mut().zip(x) {
                let xhat = (v - mu) * iv;
                *gz = ga * iv * (*gz - s - xhat * sx);
            }
        }
        None => {
            for gz in d.iter_mut() {
                *gz *= ga * iv;
            }
        }
    }
}

fn for_channels<F: Fn(usize, &mut [f32]) + Sync + Send>(buf: &mut [f32], plane: usize, f: F) {
    if buf.len() >= PAR_MIN {
        buf.par_chunks_mut(plane).enumerate().for_each(|(c, r)| f(c, r));
    } else {
        buf.chunks_mut(plane).enumerate().for_each(|(c, r)| f(c, r));
    }
}

/// 1 / sqrt(var + eps).
fn inv_std(var: f32) -> f32 {
    1.0 / (var + BN_EPS).sqrt()
}

/// The normalisation of one plane as z * scale + shift.
fn fold(gamma: f32, beta: f32, mean: f32, inv_std: f32) -> (f32, f32) {
    (gamma * inv_std, beta - gamma * inv_std * mean)
}

/// The eval-mode BatchNorm (running statistics) as a per-channel affine map, for ops that
/// apply it in their own output pass: the values [`batch_norm`] computes with
/// [`BnStats::Running`], bit for bit.
pub fn running_affine(gamma: &[f32], beta: &[f32], mean: &[f32], var: &[f32]) -> ChannelAffine {
    let (scale, shift) = (0..gamma.len()).map(|c| fold(gamma[c], beta[c], mean[c], inv_std(var[c]))).unzip();
    ChannelAffine { scale, shift }
}

/// y = act(gamma * (x - mean) / sqrt(var + eps) + beta) per channel; `gamma`, `beta` are
/// (C, 1, 1, 1).
pub fn batch_norm<T: Tape<f32, Cpu>>(
    x: T4<T>,
    gamma: &T4,
    beta: &T4,
    stats: BnStats,
    act: Act,
) -> (T4<T>, Option<BatchMoments>) {
    let (x, mut tape) = split(x);
    let d = dims(&x);
    let c = d[0];
    // Statistics run over `planes` contiguous blocks of `m` values: channel-major, then segment.
    let segments = match stats {
        BnStats::Batch { segments } => segments.max(1),
        BnStats::Running { .. } => 1,
    };
    assert_eq!(d[1] % segments, 0, "batch_norm: batch {} in {segments} segments", d[1]);
    let planes = c * segments;
    let m = d[1] / segments * d[2] * d[3];
    let xs = data(&x);
    let (mean, inv, moments) = match stats {
        BnStats::Batch { .. } => {
            let per: Vec<(f32, f32)> =
                (0..planes).into_par_iter().map(|pl| plane_moments_on(isa(), &xs[pl * m..(pl + 1) * m])).collect();
            let mean: Vec<f32> = per.iter().map(|p| p.0).collect();
            let inv: Vec<f32> = per.iter().map(|p| 1.0 / (p.1 + BN_EPS).sqrt()).collect();
            let unbiased = per.iter().map(|p| p.1 * m as f32 / (m.max(2) - 1) as f32).collect();
            (mean.clone(), inv, Some(BatchMoments { segments, mean, var_unbiased: unbiased }))
        }
        BnStats::Running { mean, var } => (mean.to_vec(), var.iter().map(|&v| inv_std(v)).collect(), None),
    };
    let (g, bt) = (data(gamma), data(beta));
    let mut y = vec![0f32; xs.len()];
    for_channels(&mut y, m, |pl, out| {
        let (scale, shift) = fold(g[pl / segments], bt[pl / segments], mean[pl], inv[pl]);
        normalise_on(isa(), out, &xs[pl * m..(pl + 1) * m], scale, shift, act);
    });
    let y = tensor(x.device(), y, d);
    let batch_stats = matches!(stats, BnStats::Batch { .. });
    if T::OWNS_TAPE {
        let (gamma, beta, y) = (gamma.clone(), beta.clone(), y.clone());
        tape.add_backward_op(move |grads| {
            let mut dz = take_grad(grads, &y);
            let (xs, ys) = (data(&x), data(&y));
            // Per plane: dz *= act'(y) in place, then sum(dz) and sum(dz * xhat) in one pass.
            let plane_sums = |(pl, d): (usize, &mut [f32])| {
                let span = pl * m..(pl + 1) * m;
                let (s, sx) = backward_sums_on(isa(), d, &ys[span.clone()], &xs[span], mean[pl], act);
                (s as f32, (sx * inv[pl] as f64) as f32)
            };
            let sums: Vec<(f32, f32)> = if dz.len() >= PAR_MIN {
                dz.par_chunks_mut(m).enumerate().map(plane_sums).collect()
            } else {
                dz.chunks_mut(m).enumerate().map(plane_sums).collect()
            };
            {
                let dg = grad_mut(grads, &gamma);
                for (pl, s) in sums.iter().enumerate() {
                    dg[pl / segments] += s.1;
                }
            }
            {
                let db = grad_mut(grads, &beta);
                for (pl, s) in sums.iter().enumerate() {
                    db[pl / segments] += s.0;
                }
            }
            let g = data(&gamma);
            for_channels(&mut dz, m, |pl, d| {
                let means = batch_stats.then(|| (sums[pl].0 / m as f32, sums[pl].1 / m as f32));
                input_grad_on(isa(), d, &xs[pl * m..(pl + 1) * m], mean[pl], inv[pl], g[pl / segments], means);
            });
            add_grad(grads, &x, dz);
            Ok(())
        });
    }
    (y.put_tape(tape), moments)
}
