//! Loss terms as tape ops producing dfdx scalars (which dfdx's own `+` and `*` then combine).

use super::ops::add_grad;
use super::tensor::*;
use dfdx::prelude::*;
use rayon::prelude::*;

fn scalar(dev: &Dev, v: f32) -> Scalar {
    dev.tensor_from_vec(vec![v], ())
}

fn scalar_grad(grads: &mut Grads, s: &Scalar) -> f32 {
    grads.get_or_alloc_mut(s).expect("gradient allocation")[0]
}

/// Pixel distance used by the reconstruction terms.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distance {
    /// mean |p - t| (the paper's text).
    L1,
    /// mean SmoothL1(p - t) with beta 1, PyTorch's default (the official code).
    SmoothL1,
}

/// mean over all elements of d(pred - target). `target` carries no gradient.
pub fn distance<T: Tape<f32, Cpu>>(pred: T4<T>, target: &T4, dist: Distance) -> Scalar<T> {
    let (pred, mut tape) = split(pred);
    assert_eq!(dims(&pred), dims(target), "loss between {:?} and {:?}", dims(&pred), dims(target));
    let (p, t) = (data(&pred), data(target));
    let n = p.len() as f64;
    // Partial sums per fixed chunk, added in order: rayon's own reduction tree follows the
    // thread count, and the loss must not.
    let partials: Vec<f64> = p
        .par_chunks(4096)
        .zip(t.par_chunks(4096))
        .map(|(a, b)| {
            a.iter()
                .zip(b)
                .map(|(x, y)| {
                    let d = (x - y).abs() as f64;
                    match dist {
                        Distance::L1 => d,
                        Distance::SmoothL1 if d < 1.0 => 0.5 * d * d,
                        Distance::SmoothL1 => d - 0.5,
                    }
                })
                .sum::<f64>()
        })
        .collect();
    let sum: f64 = partials.iter().sum();
    let out = scalar(pred.device(), (sum / n) as f32);
    if T::OWNS_TAPE {
        let (out2, target) = (out.clone(), target.clone());
        tape.add_backward_op(move |grads| {
            let g = scalar_grad(grads, &out2) / n as f32;
            let (p, t) = (data(&pred), data(&target));
            let dp: Vec<f32> = p
                .par_iter()
                .zip(t)
                .with_min_len(4096)
                .map(|(&p, &t)| {
                    let e = p - t;
                    g * match dist {
                        Distance::L1 => e.signum() * (e != 0.0) as i32 as f32,
                        Distance::SmoothL1 if e.abs() < 1.0 => e,
                        Distance::SmoothL1 => e.signum(),
                    }
                })
                .collect();
            add_grad(grads, &pred, dp);
            Ok(())
        });
    }
    out.put_tape(tape)
}

/// How a critic's scores of one state's candidates are fitted to their targets (lower is
/// better for both).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CandidateLoss {
    /// mean |v - t| (the paper).
    #[default]
    L1,
    /// An extension: mean |(v - mean_s v) - (t - mean_s t)| over each state s's candidates.
    /// How much a state's futures differ overall no longer counts, only their order; the
    /// argmin is unchanged.
    CentredL1,
    /// An extension: per state, the cross-entropy of softmax(-v) with the candidate of the
    /// lowest target, averaged over states.
    Listwise,
}

/// The loss of `v`, (1, states * k, 1, 1) with each state's `k` candidates adjacent, against
/// `target` (no gradient). Returns the loss and each element's gradient factor.
fn candidate_loss_and_grad(v: &[f32], target: &[f32], k: usize, kind: CandidateLoss) -> (f64, Vec<f32>) {
    let n = v.len();
    let mut g = vec![0f32; n];
    let mut sum = 0f64;
    match kind {
        CandidateLoss::L1 => {
            for i in 0..n {
                let e = v[i] - target[i];
                sum += e.abs() as f64;
                g[i] = e.signum() * (e != 0.0) as i32 as f32 / n as f32;
            }
        }
        CandidateLoss::CentredL1 => {
            for s in 0..n / k {
                let r = s * k..(s + 1) * k;
                let mv = v[r.clone()].iter().sum::<f32>() / k as f32;
                let mt = target[r.clone()].iter().sum::<f32>() / k as f32;
                let signs: Vec<f32> = r
                    .clone()
                    .map(|i| {
                        let e = (v[i] - mv) - (target[i] - mt);
                        sum += e.abs() as f64;
                        e.signum() * (e != 0.0) as i32 as f32
                    })
                    .collect();
                let ms = signs.iter().sum::<f32>() / k as f32;
                for (j, i) in r.enumerate() {
                    g[i] = (signs[j] - ms) / n as f32;
                }
            }
        }
        CandidateLoss::Listwise => {
            let states = n / k;
            for s in 0..states {
                let r = s * k..(s + 1) * k;
                let best = r.clone().min_by(|&a, &b| target[a].total_cmp(&target[b])).unwrap();
                let m = r.clone().map(|i| -v[i]).fold(f32::NEG_INFINITY, f32::max);
                let z: f64 = r.clone().map(|i| ((-v[i] - m) as f64).exp()).sum();
                sum += v[best] as f64 + m as f64 + z.ln();
                for i in r {
                    let p = ((-v[i] - m) as f64).exp() / z;
                    g[i] = ((i == best) as i32 as f32 - p as f32) / states as f32;
                }
            }
            return (sum / states as f64, g);
        }
    }
    (sum / n as f64, g)
}

/// The critic's loss over states of `k` candidates: see [`CandidateLoss`].
pub fn candidate_loss<T: Tape<f32, Cpu>>(v: T4<T>, target: &[f32], k: usize, kind: CandidateLoss) -> Scalar<T> {
    let (v, mut tape) = split(v);
    assert_eq!(data(&v).len(), target.len(), "scores and targets differ in length");
    assert!(k > 0 && target.len().is_multiple_of(k), "{} scores are not whole states of {k}", target.len());
    let (loss, g) = candidate_loss_and_grad(data(&v), target, k, kind);
    let out = scalar(v.device(), loss as f32);
    if T::OWNS_TAPE {
        let out2 = out.clone();
        tape.add_backward_op(move |grads| {
            let up = scalar_grad(grads, &out2);
            for (d, gi) in grad_mut(grads, &v).iter_mut().zip(&g) {
                *d += up * gi;
            }
            Ok(())
        });
    }
    out.put_tape(tape)
}

/// KL(q || p) of diagonal Gaussians given means and log-variances, summed over latent
/// elements and divided by the batch size (dim 1 in CNHW).
pub fn kl_normal<T: Tape<f32, Cpu>>(mu_q: T4<T>, lv_q: T4<T>, mu_p: T4<T>, lv_p: T4<T>) -> Scalar<T> {
    let mut tape = T::default();
    let mut xs = Vec::new();
    for x in [mu_q, lv_q, mu_p, lv_p] {
        let (x, t) = split(x);
        tape = tape.merge(t);
        xs.push(x);
    }
    let d = dims(&xs[0]);
    assert!(xs.iter().all(|x| dims(x) == d), "kl_normal: shapes differ");
    let batch = d[1] as f32;
    let (mq, lq, mp, lp) = (data(&xs[0]), data(&xs[1]), data(&xs[2]), data(&xs[3]));
    let mut sum = 0f64;
    for k in 0..mq.len() {
        let dm = mq[k] - mp[k];
        sum += ((lp[k] - lq[k]) / 2.0 + (lq[k].exp() + dm * dm) / (2.0 * lp[k].exp()) - 0.5) as f64;
    }
    let out = scalar(xs[0].device(), sum as f32 / batch);
    if T::OWNS_TAPE {
        let out2 = out.clone();
        tape.add_backward_op(move |grads| {
            let g = scalar_grad(grads, &out2) / batch;
            let (mq, lq, mp, lp) = (data(&xs[0]), data(&xs[1]), data(&xs[2]), data(&xs[3]));
            let n = mq.len();
            let mut parts = [vec![0f32; n], vec![0f32; n], vec![0f32; n], vec![0f32; n]];
            for k in 0..n {
                let dm = mq[k] - mp[k];
                let ip = (-lp[k]).exp();
                parts[0][k] = g * dm * ip;
                parts[1][k] = g * (-0.5 + 0.5 * lq[k].exp() * ip);
                parts[2][k] = -g * dm * ip;
                parts[3][k] = g * (0.5 - 0.5 * (lq[k].exp() + dm * dm) * ip);
            }
            for (x, p) in xs.iter().zip(parts) {
                for (a, b) in grad_mut(grads, x).iter_mut().zip(p) {
                    *a += b;
                }
            }
            Ok(())
        });
    }
    out.put_tape(tape)
}

/// Per-candidate (no gradient) mean absolute difference between `a` (3, N*k, H, W) and `b` (3, N, H, W)
/// repeated k times (or (3, N*k, ...) when `k` is 1 and the shapes agree).
pub fn per_sample_l1(a: &[f32], b: &[f32], n_a: usize, k: usize, px: usize) -> Vec<f32> {
    let n_b = n_a / k;
    (0..n_a)
        .map(|i| {
            let j = i / k;
            let mut s = 0f32;
            for c in 0..3 {
                let pa = &a[(c * n_a + i) * px..(c * n_a + i + 1) * px];
                let pb = &b[(c * n_b + j) * px..(c * n_b + j + 1) * px];
                s += pa.iter().zip(pb).map(|(x, y)| (x - y).abs()).sum::<f32>();
            }
            s / (3 * px) as f32
        })
        .collect()
}
