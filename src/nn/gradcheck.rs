//! Gradient checks: every op's backward against central finite differences of its forward,
//! for inputs and weights, and forward passes against direct loop implementations.
//!
//! The kernels are f32-only (the hot path is), so the checks use f32 ops with the loss
//! accumulated in f64, a step of 1e-2 and mixed absolute/relative tolerances. Linear ops are
//! exact under finite differences up to rounding; the others are smooth away from the
//! activation kinks that random inputs rarely hit.

use super::act::Act;
use super::conv::{self, conv2d, conv_transpose2d, ConvGeom};
use super::loss::{candidate_loss, distance, kl_normal, CandidateLoss, Distance};
use super::norm::{batch_norm, BnStats};
use super::ops;
use super::tensor::*;
use dfdx::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;

type Tp = Taped;

pub enum Out {
    Map(T4<Tp>),
    Loss(Scalar<Tp>),
}

/// sum(y * r) as a tape op: the probe that turns an output map into a scalar.
fn weighted_sum(y: T4<Tp>, r: &T4) -> Scalar<Tp> {
    let (y, mut tape) = split(y);
    let v: f64 = data(&y).iter().zip(data(r)).map(|(a, b)| (*a as f64) * (*b as f64)).sum();
    let out: Scalar = y.device().tensor_from_vec(vec![v as f32], ());
    let (out2, r) = (out.clone(), r.clone());
    tape.add_backward_op(move |grads| {
        let g = grads.get_or_alloc_mut(&out2).unwrap()[0];
        for (d, w) in grad_mut(grads, &y).iter_mut().zip(data(&r)) {
            *d += g * w;
        }
        Ok(())
    });
    out.put_tape(tape)
}

pub fn randn(dev: &Dev, d: [usize; 4], scale: f32, rng: &mut StdRng) -> T4 {
    let v: Vec<f32> = (0..numel(d)).map(|_| rng.sample::<f32, _>(StandardNormal) * scale).collect();
    tensor(dev, v, d)
}

/// Loss value in f64 for the given inputs (probe weights fixed).
fn loss_value(f: &dyn Fn(Vec<T4<Tp>>) -> Out, inputs: &[T4], probe: &Option<T4>) -> f64 {
    let traced: Vec<T4<Tp>> = inputs.iter().map(|t| t.clone().leaky_traced()).collect();
    match f(traced) {
        Out::Map(y) => {
            let (y, _) = split(y);
            data(&y).iter().zip(data(probe.as_ref().unwrap())).map(|(a, b)| *a as f64 * *b as f64).sum()
        }
        Out::Loss(l) => {
            let (l, _) = l.split_tape();
            l.array() as f64
        }
    }
}

/// Checks d loss / d input for every input against central differences.
pub fn check(name: &str, inputs: Vec<T4>, f: &dyn Fn(Vec<T4<Tp>>) -> Out) {
    check_with(name, inputs, f, 1e-2, 2e-2, 2e-3)
}

pub fn check_with(name: &str, inputs: Vec<T4>, f: &dyn Fn(Vec<T4<Tp>>) -> Out, eps: f32, rtol: f64, atol: f64) {
    let mut rng = StdRng::seed_from_u64(99);
    let dev = inputs[0].device().clone();
    let traced: Vec<T4<Tp>> = inputs.iter().map(|t| t.clone().leaky_traced()).collect();
    let (loss, probe) = match f(traced) {
        Out::Map(y) => {
            let probe = randn(&dev, dims(&y), 1.0, &mut rng);
            (weighted_sum(y, &probe), Some(probe))
        }
        Out::Loss(l) => (l, None),
    };
    let mut grads = loss.backward();
    for (i, inp) in inputs.iter().enumerate() {
        let analytic = grads.get_or_alloc_mut(inp).unwrap().to_vec();
        let n = numel(dims(inp));
        let picks: Vec<usize> = if n <= 40 { (0..n).collect() } else { (0..40).map(|_| rng.gen_range(0..n)).collect() };
        for k in picks {
            let mut plus = inputs.to_vec();
            let mut minus = inputs.to_vec();
            let mut p = data(&plus[i]).to_vec();
            p[k] += eps;
            plus[i] = tensor(&dev, p, dims(inp));
            let mut m = data(&minus[i]).to_vec();
            m[k] -= eps;
            minus[i] = tensor(&dev, m, dims(inp));
            let numeric = (loss_value(f, &plus, &probe) - loss_value(f, &minus, &probe)) / (2.0 * eps as f64);
            let a = analytic[k] as f64;
            let err = (a - numeric).abs();
            assert!(
                err <= atol + rtol * a.abs().max(numeric.abs()),
                "{name}: d/d input {i} [{k}]: analytic {a:.6}, numeric {numeric:.6}"
            );
        }
    }
}

fn split_all(v: Vec<T4<Tp>>) -> Vec<T4> {
    v.into_iter().map(|t| split(t).0).collect()
}

fn first_and_rest(v: Vec<T4<Tp>>) -> (T4<Tp>, Vec<T4>) {
    let mut it = v.into_iter();
    let x = it.next().unwrap();
    (x, split_all(it.collect()))
}

/// Every output within 1e-4 of the direct loops' for the geometry (kernel, stride, pad).
fn assert_matches_reference(got: &[f32], want: &[f32], (k, s, p): (usize, usize, usize)) {
    assert_eq!(got.len(), want.len(), "k{k} s{s} p{p}: output size");
    for (a, e) in got.iter().zip(want) {
        assert!((a - e).abs() < 1e-4, "k{k} s{s} p{p}: {a} vs {e}");
    }
}

const GEOMS: [(usize, usize, usize); 5] = [(3, 1, 1), (4, 2, 1), (3, 2, 0), (2, 1, 2), (1, 1, 0)];

#[test]
fn conv2d_forward_matches_direct_loops() {
    // Whole batch as one chunk, then one image per chunk (several tasks, partial sums).
    for budget in [usize::MAX, 1] {
        conv::with_chunk_budget(budget, || {
            let dev = Dev::default();
            let mut rng = StdRng::seed_from_u64(1);
            for &(k, s, p) in &GEOMS {
                for (n, h, w) in [(1, 7, 5), (3, 6, 9)] {
                    let x = randn(&dev, [3, n, h, w], 1.0, &mut rng);
                    let wt = randn(&dev, [4, 3, k, k], 0.5, &mut rng);
                    let b = randn(&dev, [4, 1, 1, 1], 0.5, &mut rng);
                    let y = conv2d(x.clone(), &wt, &b, ConvGeom::new(k, s, p), Act::Identity, true);
                    let want = conv::reference::conv2d(data(&x), dims(&x), data(&wt), dims(&wt), data(&b), s, p);
                    assert_matches_reference(data(&y), &want, (k, s, p));
                }
            }
        });
    }
}

#[test]
fn conv2d_scratch_reused_across_layers_keeps_each_layouts_padding() {
    // A thread keeps its im2col buffers from layer to layer: a layer without padding fills
    // the cells that the next layer's padding must find zero, and back.
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(3);
    let x = randn(&dev, [2, 2, 6, 6], 1.0, &mut rng);
    for &(k, s, p) in &[(3, 1, 0), (3, 1, 1), (2, 1, 0), (3, 1, 1), (4, 2, 0), (4, 2, 1), (3, 2, 1)] {
        let wt = randn(&dev, [3, 2, k, k], 0.5, &mut rng);
        let b = randn(&dev, [3, 1, 1, 1], 0.5, &mut rng);
        let y = conv2d(x.clone(), &wt, &b, ConvGeom::new(k, s, p), Act::Identity, true);
        let want = conv::reference::conv2d(data(&x), dims(&x), data(&wt), dims(&wt), data(&b), s, p);
        assert_matches_reference(data(&y), &want, (k, s, p));
    }
}

#[test]
fn conv_transpose2d_forward_matches_direct_loops() {
    // Whole batch as one chunk, then one image per chunk (several tasks, partial sums).
    for budget in [usize::MAX, 1] {
        conv::with_chunk_budget(budget, || {
            let dev = Dev::default();
            let mut rng = StdRng::seed_from_u64(2);
            for &(k, s, p) in &[(4, 2, 1), (3, 1, 1), (4, 1, 0), (3, 2, 1), (2, 2, 0)] {
                // The last two give output phases of whole 8-lane rows: the direct product.
                for (n, h, w) in [(1, 4, 3), (2, 5, 5), (2, 8, 8), (1, 6, 5)] {
                    let x = randn(&dev, [3, n, h, w], 1.0, &mut rng);
                    let wt = randn(&dev, [3, 5, k, k], 0.5, &mut rng);
                    let b = randn(&dev, [5, 1, 1, 1], 0.5, &mut rng);
                    let y = conv_transpose2d(x.clone(), &wt, &b, ConvGeom::new(k, s, p), Act::Identity);
                    let want =
                        conv::reference::conv_transpose2d(data(&x), dims(&x), data(&wt), dims(&wt), data(&b), s, p);
                    assert_matches_reference(data(&y), &want, (k, s, p));
                }
            }
        });
    }
}

#[test]
fn conv2d_gradients() {
    // Whole batch as one chunk, then one image per chunk (several tasks, partial sums).
    for budget in [usize::MAX, 1] {
        conv::with_chunk_budget(budget, || {
            let dev = Dev::default();
            let mut rng = StdRng::seed_from_u64(3);
            for &(k, s, p) in &GEOMS {
                for (act, n) in [(Act::Identity, 1), (Act::Tanh, 2), (Act::LeakyRelu(0.2), 2)] {
                    let inputs = vec![
                        randn(&dev, [3, n, 6, 5], 1.0, &mut rng),
                        randn(&dev, [4, 3, k, k], 0.4, &mut rng),
                        randn(&dev, [4, 1, 1, 1], 0.3, &mut rng),
                    ];
                    // Leaky ReLU has a kink: a smaller step keeps the differences from straddling it.
                    let eps = if matches!(act, Act::LeakyRelu(_)) { 1e-3 } else { 1e-2 };
                    check_with(
                        &format!("conv2d k{k} s{s} p{p} {act:?}"),
                        inputs,
                        &|v| {
                            let (x, r) = first_and_rest(v);
                            Out::Map(conv2d(x, &r[0], &r[1], ConvGeom::new(k, s, p), act, true))
                        },
                        eps,
                        2e-2,
                        5e-3,
                    );
                }
            }
        });
    }
}

#[test]
fn conv_transpose2d_gradients() {
    // Whole batch as one chunk, then one image per chunk (several tasks, partial sums).
    for budget in [usize::MAX, 1] {
        conv::with_chunk_budget(budget, || {
            let dev = Dev::default();
            let mut rng = StdRng::seed_from_u64(4);
            for &(k, s, p) in &[(4, 2, 1), (3, 1, 1), (4, 1, 0), (3, 2, 1)] {
                for act in [Act::Identity, Act::Sigmoid] {
                    let inputs = vec![
                        randn(&dev, [3, 2, 4, 3], 1.0, &mut rng),
                        randn(&dev, [3, 2, k, k], 0.4, &mut rng),
                        randn(&dev, [2, 1, 1, 1], 0.3, &mut rng),
                    ];
                    check(&format!("conv_transpose2d k{k} s{s} p{p} {act:?}"), inputs, &|v| {
                        let (x, r) = first_and_rest(v);
                        Out::Map(conv_transpose2d(x, &r[0], &r[1], ConvGeom::new(k, s, p), act))
                    });
                }
            }
        });
    }
}

/// A kernel that covers the whole input (the linear state's 4x4 map to its vector, and the
/// transposed one back), whose im2col and col2im are transposes: values and gradients, with
/// one image a chunk and all in one.
#[test]
fn convolutions_whose_kernel_covers_the_input() {
    for budget in [usize::MAX, 1] {
        conv::with_chunk_budget(budget, || {
            let dev = Dev::default();
            let mut rng = StdRng::seed_from_u64(7);
            let g = ConvGeom::new(4, 1, 0);
            let x = randn(&dev, [3, 3, 4, 4], 1.0, &mut rng);
            let wt = randn(&dev, [5, 3, 4, 4], 0.5, &mut rng);
            let b = randn(&dev, [5, 1, 1, 1], 0.5, &mut rng);
            let y = conv2d(x.clone(), &wt, &b, g, Act::Identity, true);
            let want = conv::reference::conv2d(data(&x), dims(&x), data(&wt), dims(&wt), data(&b), 1, 0);
            assert_matches_reference(data(&y), &want, (4, 1, 0));
            let v = randn(&dev, [3, 3, 1, 1], 1.0, &mut rng);
            let wt_t = randn(&dev, [3, 5, 4, 4], 0.5, &mut rng);
            let y = conv_transpose2d(v.clone(), &wt_t, &b, g, Act::Identity);
            let want = conv::reference::conv_transpose2d(data(&v), dims(&v), data(&wt_t), dims(&wt_t), data(&b), 1, 0);
            assert_matches_reference(data(&y), &want, (4, 1, 0));
            check("conv2d covering its input", vec![x.clone(), wt.clone(), b.clone()], &|v| {
                let (x, r) = first_and_rest(v);
                Out::Map(conv2d(x, &r[0], &r[1], g, Act::Tanh, true))
            });
            // An input with a gradient from another use first: col2im adds to it.
            check("conv2d covering an input used twice", vec![x, wt, b.clone()], &|v| {
                let (x, r) = first_and_rest(v);
                let t = ops::activation(x, Act::Tanh);
                let first = conv2d(share(&t), &r[0], &r[1], g, Act::Identity, true);
                Out::Map(ops::concat(vec![first, conv2d(t, &r[0], &r[1], g, Act::Tanh, true)]))
            });
            check("conv_transpose2d from a vector", vec![v, wt_t, b], &|v| {
                let (x, r) = first_and_rest(v);
                Out::Map(conv_transpose2d(x, &r[0], &r[1], g, Act::Tanh))
            });
        });
    }
}

/// On 8x8 maps of 16 channels the weight gradient is summed straight from the input's
/// phases, where the CPU has the kernels; with one image a chunk and both in one.
#[test]
fn conv2d_gradients_on_whole_vectors() {
    for budget in [usize::MAX, 1] {
        conv::with_chunk_budget(budget, || {
            let dev = Dev::default();
            let mut rng = StdRng::seed_from_u64(23);
            for g in [ConvGeom::new(3, 1, 1), ConvGeom::new(4, 2, 1)] {
                let inputs = vec![
                    randn(&dev, [3, 2, 8, 8], 1.0, &mut rng),
                    randn(&dev, [16, 3, g.k, g.k], 0.3, &mut rng),
                    randn(&dev, [16, 1, 1, 1], 0.3, &mut rng),
                ];
                check(&format!("conv2d 8x8 -> 16 channels {g:?}"), inputs, &|v| {
                    let (x, r) = first_and_rest(v);
                    Out::Map(conv2d(x, &r[0], &r[1], g, Act::Tanh, true))
                });
            }
        });
    }
}

/// On 8x8 inputs to 16x16 the forward runs directly by phase, with rows of 8 in pairs where
/// the CPU has AVX-512.
#[test]
fn conv_transpose2d_gradients_on_whole_vectors() {
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(22);
    let inputs = vec![
        randn(&dev, [3, 2, 8, 8], 1.0, &mut rng),
        randn(&dev, [3, 2, 4, 4], 0.4, &mut rng),
        randn(&dev, [2, 1, 1, 1], 0.3, &mut rng),
    ];
    check("conv_transpose2d 8x8 k4 s2 p1", inputs, &|v| {
        let (x, r) = first_and_rest(v);
        Out::Map(conv_transpose2d(x, &r[0], &r[1], ConvGeom::new(4, 2, 1), Act::Tanh))
    });
}

/// An input that feeds several ops gets the sum of their gradients, whichever op's backward
/// gives it its first (moved in as computed) and whichever add to it: each op's backward runs
/// once first and once after others, in one chunk and with one image a chunk. The 8-wide
/// planes take the direct convolutions where the CPU has them.
#[test]
fn an_input_used_by_several_ops_gets_the_sum_of_their_gradients() {
    for budget in [usize::MAX, 1] {
        conv::with_chunk_budget(budget, || {
            let dev = Dev::default();
            let mut rng = StdRng::seed_from_u64(21);
            for reversed in [false, true] {
                let inputs = vec![
                    randn(&dev, [4, 2, 8, 8], 1.0, &mut rng),
                    randn(&dev, [4, 4, 3, 3], 0.3, &mut rng),
                    randn(&dev, [4, 1, 1, 1], 0.3, &mut rng),
                    randn(&dev, [4, 1, 1, 1], 0.5, &mut rng),
                    randn(&dev, [4, 1, 1, 1], 0.5, &mut rng),
                    randn(&dev, [4, 4, 3, 3], 0.3, &mut rng),
                ];
                check(&format!("shared input, reversed {reversed}"), inputs, &|v| {
                    let (x, r) = first_and_rest(v);
                    let g = ConvGeom::new(3, 1, 1);
                    // The tape runs the ops' backwards in the reverse of the order they ran.
                    let op = |i: usize, x: T4<Tp>| match i {
                        0 => conv2d(x, &r[0], &r[1], g, Act::Tanh, true),
                        1 => batch_norm(x, &r[2], &r[3], BnStats::Batch { segments: 1 }, Act::Tanh).0,
                        2 => ops::activation(x, Act::Tanh),
                        _ => conv_transpose2d(x, &r[4], &r[1], g, Act::Identity),
                    };
                    let order: Vec<usize> = if reversed { vec![3, 2, 1, 0] } else { vec![0, 1, 2, 3] };
                    let outs = order.into_iter().map(|i| op(i, share(&x))).collect();
                    Out::Map(ops::concat(outs))
                });
            }
        });
    }
}

#[test]
fn batch_norm_gradients_train_and_eval() {
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(5);
    let mut rng_segments = StdRng::seed_from_u64(15);
    for act in [Act::Identity, Act::LeakyRelu(0.2), Act::Tanh] {
        let inputs = vec![
            randn(&dev, [3, 2, 3, 4], 1.0, &mut rng),
            randn(&dev, [3, 1, 1, 1], 0.5, &mut rng),
            randn(&dev, [3, 1, 1, 1], 0.5, &mut rng),
        ];
        check(&format!("batch_norm train {act:?}"), inputs.clone(), &|v| {
            let (x, r) = first_and_rest(v);
            Out::Map(batch_norm(x, &r[0], &r[1], BnStats::Batch { segments: 1 }, act).0)
        });
        let stacked = vec![
            randn(&dev, [3, 6, 2, 3], 1.0, &mut rng_segments),
            randn(&dev, [3, 1, 1, 1], 0.5, &mut rng_segments),
            randn(&dev, [3, 1, 1, 1], 0.5, &mut rng_segments),
        ];
        check(&format!("batch_norm train, 3 segments {act:?}"), stacked, &|v| {
            let (x, r) = first_and_rest(v);
            Out::Map(batch_norm(x, &r[0], &r[1], BnStats::Batch { segments: 3 }, act).0)
        });
        check(&format!("batch_norm eval {act:?}"), inputs, &|v| {
            let (x, r) = first_and_rest(v);
            let (mean, var) = ([0.1, -0.2, 0.3], [0.5, 1.5, 2.0]);
            Out::Map(batch_norm(x, &r[0], &r[1], BnStats::Running { mean: &mean, var: &var }, act).0)
        });
    }
}

#[test]
fn batch_norm_forward_normalises_each_channel() {
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(6);
    let x = randn(&dev, [2, 4, 3, 3], 3.0, &mut rng);
    let gamma = tensor(&dev, vec![1.0, 2.0], [2, 1, 1, 1]);
    let beta = tensor(&dev, vec![0.0, 1.0], [2, 1, 1, 1]);
    let (y, m) = batch_norm(x.clone(), &gamma, &beta, BnStats::Batch { segments: 1 }, Act::Identity);
    let y = data(&y);
    let plane = 36;
    for c in 0..2 {
        let p = &y[c * plane..(c + 1) * plane];
        let mean: f32 = p.iter().sum::<f32>() / plane as f32;
        let var: f32 = p.iter().map(|v| (v - mean).powi(2)).sum::<f32>() / plane as f32;
        assert!((mean - [0.0, 1.0][c]).abs() < 1e-4);
        assert!((var - [1.0, 4.0][c]).abs() < 1e-2, "var {var}");
    }
    let m = m.unwrap();
    let xs = &data(&x)[..plane];
    let mu: f32 = xs.iter().sum::<f32>() / plane as f32;
    let unbiased: f32 = xs.iter().map(|v| (v - mu).powi(2)).sum::<f32>() / (plane - 1) as f32;
    assert!((m.mean[0] - mu).abs() < 1e-5 && (m.var_unbiased[0] - unbiased).abs() < 1e-4);
    // Eval mode uses the given statistics instead.
    let (ye, _) =
        batch_norm(x.clone(), &gamma, &beta, BnStats::Running { mean: &[1.0, 0.0], var: &[4.0, 1.0] }, Act::Identity);
    let want = (data(&x)[0] - 1.0) / (4.0f32 + 1e-5).sqrt();
    assert!((data(&ye)[0] - want).abs() < 1e-5);
}

#[test]
fn pointwise_and_layout_op_gradients() {
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(7);
    for act in [Act::Sigmoid, Act::Tanh, Act::LeakyRelu(0.2)] {
        check(&format!("activation {act:?}"), vec![randn(&dev, [2, 3, 2, 2], 1.0, &mut rng)], &|v| {
            Out::Map(ops::activation(v.into_iter().next().unwrap(), act))
        });
    }
    let cat = vec![randn(&dev, [2, 3, 2, 2], 1.0, &mut rng), randn(&dev, [3, 3, 2, 2], 1.0, &mut rng)];
    check("concat", cat.clone(), &|v| Out::Map(ops::concat(v)));
    // An input twice (its shares are added in order), and a first input with a gradient of
    // its own from another use (the kept share is added to it).
    check("concat of an input twice", cat.clone(), &|v| {
        let mut it = v.into_iter();
        let (a, b) = (it.next().unwrap(), it.next().unwrap());
        Out::Map(ops::concat(vec![share(&a), b, a]))
    });
    check("concat of an input used again", cat, &|v| {
        let mut it = v.into_iter();
        let (a, b) = (it.next().unwrap(), it.next().unwrap());
        let t = ops::activation(a, Act::Tanh);
        let inner = ops::concat(vec![share(&t), b]);
        Out::Map(ops::concat(vec![inner, t]))
    });
    let steps = vec![randn(&dev, [2, 3, 2, 2], 1.0, &mut rng), randn(&dev, [2, 1, 2, 2], 1.0, &mut rng)];
    check("concat_batch", steps, &|v| Out::Map(ops::concat_batch(v)));
    check("slice_batch", vec![randn(&dev, [2, 5, 2, 3], 1.0, &mut rng)], &|v| {
        Out::Map(ops::slice_batch(v.into_iter().next().unwrap(), 1, 3))
    });
    check("flatten", vec![randn(&dev, [3, 2, 2, 3], 1.0, &mut rng)], &|v| {
        Out::Map(ops::flatten(v.into_iter().next().unwrap()))
    });
    check("unflatten", vec![randn(&dev, [12, 2, 1, 1], 1.0, &mut rng)], &|v| {
        Out::Map(ops::unflatten(v.into_iter().next().unwrap(), 3, 2, 2))
    });
    check("repeat_batch", vec![randn(&dev, [2, 3, 2, 2], 1.0, &mut rng)], &|v| {
        Out::Map(ops::repeat_batch(v.into_iter().next().unwrap(), 4))
    });
    check("reshape", vec![randn(&dev, [4, 2, 2, 2], 1.0, &mut rng)], &|v| {
        Out::Map(ops::reshape(v.into_iter().next().unwrap(), [2, 2, 4, 2]))
    });
    check("upsample2", vec![randn(&dev, [2, 2, 3, 2], 1.0, &mut rng)], &|v| {
        Out::Map(ops::upsample2(v.into_iter().next().unwrap()))
    });
    check("max_pool2", vec![randn(&dev, [2, 2, 4, 6], 1.0, &mut rng)], &|v| {
        Out::Map(ops::max_pool2(v.into_iter().next().unwrap()))
    });
}

/// Steps stacked along N with `Mode::TrainSteps` give what running the steps one after the
/// other gives: outputs, gradients and running averages.
#[test]
fn stacked_steps_equal_sequential_steps() {
    use super::layers::{BatchNorm2d, Mode};
    use super::params::ParamStore;
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(11);
    let steps: Vec<T4> = (0..3).map(|_| randn(&dev, [2, 4, 3, 3], 2.0, &mut rng)).collect();
    let run = |stacked: bool| {
        let mut ps = ParamStore::new(1);
        let bn = BatchNorm2d::new(&mut ps.scope("bn"), 2);
        let xs: Vec<T4<OwnedTape<f32, Cpu>>> = steps.iter().map(|x| x.clone().leaky_traced()).collect();
        let ys = if stacked {
            let y = bn.forward(&mut ps, ops::concat_batch(xs), Mode::TrainSteps(3), Act::LeakyRelu(0.2));
            let later: Vec<_> = (1..3).map(|_| share(&y)).collect();
            let mut ys = vec![ops::slice_batch(y, 0, 4)];
            for (t, y) in later.into_iter().enumerate() {
                ys.push(ops::slice_batch(y, 4 * (t + 1), 4));
            }
            ys
        } else {
            xs.into_iter().map(|x| bn.forward(&mut ps, x, Mode::Train, Act::LeakyRelu(0.2))).collect()
        };
        let weights = [1.0f32, -2.0, 0.5];
        let outs: Vec<Vec<f32>> = ys.iter().map(|y| data(y).to_vec()).collect();
        let loss = ys.into_iter().zip(weights).map(|(y, w)| (y * w).sum::<Rank0, _>()).reduce(|a, b| a + b).unwrap();
        let g = loss.backward();
        let grads: Vec<Vec<f32>> = steps.iter().map(|x| g.get(x).as_vec()).collect();
        let e = ps.entries();
        (outs, grads, e.iter().map(|e| data(&e.tensor).to_vec()).collect::<Vec<_>>(), g.get(&e[0].tensor).as_vec())
    };
    let (a, b) = (run(true), run(false));
    let close = |x: &[Vec<f32>], y: &[Vec<f32>], what: &str| {
        for (u, v) in x.iter().zip(y) {
            for (p, q) in u.iter().zip(v) {
                assert!((p - q).abs() < 1e-4, "{what}: {p} vs {q}");
            }
        }
    };
    close(&a.0, &b.0, "outputs");
    close(&a.1, &b.1, "input gradients");
    close(&a.2, &b.2, "parameters and running averages");
    close(&[a.3], &[b.3], "gamma gradient");
}

#[test]
fn layout_ops_forward() {
    let dev = Dev::default();
    // flatten orders features channel-major per sample, as torch's flatten(1) of NCHW.
    let x = tensor(&dev, (0..12).map(|v| v as f32).collect(), [3, 2, 2, 1]);
    let f = ops::flatten(x);
    assert_eq!(dims(&f), [6, 2, 1, 1]);
    // sample 0 holds x[c][0][h]: 0,1 | 4,5 | 8,9; in (F, N) layout with N innermost.
    assert_eq!(&data(&f)[..6], &[0.0, 2.0, 1.0, 3.0, 4.0, 6.0]);
    let u = ops::unflatten(f, 3, 2, 1);
    assert_eq!(data(&u), (0..12).map(|v| v as f32).collect::<Vec<_>>().as_slice());
    let p = ops::max_pool2(tensor(&dev, vec![1.0, 5.0, 3.0, 2.0], [1, 1, 2, 2]));
    assert_eq!(data(&p), &[5.0]);
    let up = ops::upsample2(tensor(&dev, vec![1.0, 2.0], [1, 1, 1, 2]));
    assert_eq!(data(&up), &[1.0, 1.0, 2.0, 2.0, 1.0, 1.0, 2.0, 2.0]);
    let r = ops::repeat_batch(tensor(&dev, vec![1.0, 2.0], [1, 2, 1, 1]), 3);
    assert_eq!(data(&r), &[1.0, 1.0, 1.0, 2.0, 2.0, 2.0]);
    // Two channels, batches of 1 and 2: each channel's planes follow one another.
    let a = tensor(&dev, vec![1.0, 2.0], [2, 1, 1, 1]);
    let b = tensor(&dev, vec![3.0, 4.0, 5.0, 6.0], [2, 2, 1, 1]);
    let cat = ops::concat_batch(vec![a, b]);
    assert_eq!(data(&cat), &[1.0, 3.0, 4.0, 2.0, 5.0, 6.0]);
    assert_eq!(data(&ops::slice_batch(cat, 1, 2)), &[3.0, 4.0, 5.0, 6.0]);
}

#[test]
fn recurrent_and_latent_op_gradients() {
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(8);
    let lstm = vec![randn(&dev, [8, 3, 2, 1], 1.0, &mut rng), randn(&dev, [2, 3, 2, 1], 1.0, &mut rng)];
    check("lstm_update h", lstm.clone(), &|v| {
        let mut it = v.into_iter();
        let (h, _) = ops::lstm_update(it.next().unwrap(), it.next().unwrap());
        Out::Map(h)
    });
    // Both outputs at once: h feeds the probe, c a second term via concat.
    check("lstm_update h and c", lstm, &|v| {
        let mut it = v.into_iter();
        let (h, c) = ops::lstm_update(it.next().unwrap(), it.next().unwrap());
        Out::Map(ops::concat(vec![h, c]))
    });
    let eps = randn(&dev, [2, 3, 2, 2], 1.0, &mut rng);
    check(
        "reparameterize",
        vec![randn(&dev, [2, 3, 2, 2], 1.0, &mut rng), randn(&dev, [2, 3, 2, 2], 0.5, &mut rng)],
        &|v| {
            let mut it = v.into_iter();
            Out::Map(ops::reparameterize(it.next().unwrap(), it.next().unwrap(), &eps))
        },
    );
}

#[test]
fn loss_gradients_and_values() {
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(9);
    let target = randn(&dev, [3, 2, 2, 2], 1.0, &mut rng);
    for dist in [Distance::L1, Distance::SmoothL1] {
        check(&format!("{dist:?}"), vec![randn(&dev, [3, 2, 2, 2], 1.0, &mut rng)], &|v| {
            Out::Loss(distance(v.into_iter().next().unwrap(), &target, dist))
        });
    }
    let scores_target: Vec<f32> = (0..12).map(|_| rng.gen_range(0.0..1.0)).collect();
    for kind in [CandidateLoss::L1, CandidateLoss::CentredL1, CandidateLoss::Listwise] {
        check(&format!("candidate loss {kind:?}"), vec![randn(&dev, [1, 12, 1, 1], 1.0, &mut rng)], &|v| {
            Out::Loss(candidate_loss(v.into_iter().next().unwrap(), &scores_target, 4, kind))
        });
    }
    let kl_inputs: Vec<T4> = (0..4).map(|_| randn(&dev, [2, 3, 2, 1], 0.7, &mut rng)).collect();
    check("kl_normal", kl_inputs.clone(), &|v| {
        let mut it = v.into_iter();
        Out::Loss(kl_normal(it.next().unwrap(), it.next().unwrap(), it.next().unwrap(), it.next().unwrap()))
    });
    // Values: L1 of a constant offset, KL of identical and of shifted unit Gaussians.
    let a = tensor(&dev, vec![1.0; 8], [2, 2, 2, 1]);
    let b = tensor(&dev, vec![0.5; 8], [2, 2, 2, 1]);
    assert!((distance(a.clone(), &b, Distance::L1).array() - 0.5).abs() < 1e-6);
    assert!((distance(a.clone(), &b, Distance::SmoothL1).array() - 0.125).abs() < 1e-6);
    let z = tensor(&dev, vec![0.0; 8], [2, 2, 2, 1]);
    assert!(kl_normal(z.clone(), z.clone(), z.clone(), z.clone()).array().abs() < 1e-7);
    // KL(N(1,1) || N(0,1)) = 1/2 per element: 8 elements over a batch of 2 gives 2.
    assert!((kl_normal(a, z.clone(), z.clone(), z).array() - 2.0).abs() < 1e-5);
    // Candidate losses: centring ignores a state's offset; listwise is log k at a tie.
    let v = tensor(&dev, vec![1.0, 2.0, 3.0, 5.0, 6.0, 7.0], [1, 6, 1, 1]);
    let t = [0.0, 1.0, 2.0, 0.0, 1.0, 2.0];
    assert!((candidate_loss(v.clone(), &t, 3, CandidateLoss::L1).array() - 3.0).abs() < 1e-6);
    assert!(candidate_loss(v, &t, 3, CandidateLoss::CentredL1).array().abs() < 1e-6);
    let tie = tensor(&dev, vec![0.5; 4], [1, 4, 1, 1]);
    let l = candidate_loss(tie, &[0.3, 0.1, 0.2, 0.4], 4, CandidateLoss::Listwise).array();
    assert!((l - 4f32.ln()).abs() < 1e-5, "{l}");
}

/// Output and every gradient of `f` for fixed inputs and probe weights.
fn value_and_grads(f: &dyn Fn(Vec<T4<Tp>>) -> T4<Tp>, inputs: &[T4], probe: &T4) -> (Vec<f32>, Vec<Vec<f32>>) {
    let y = f(inputs.iter().map(|t| t.clone().leaky_traced()).collect());
    let out = data(&y).to_vec();
    let mut grads = weighted_sum(y, probe).backward();
    (out, inputs.iter().map(|t| grads.get_or_alloc_mut(t).unwrap().to_vec()).collect())
}

/// Chunks of two images dealt to tasks three chunks at a time, the last chunk of a task
/// shorter (its reused buffers change layout), give the whole batch's outputs and gradients.
#[test]
fn chunked_convolutions_match_the_whole_batch() {
    let dev = Dev::default();
    let mut rng = StdRng::seed_from_u64(6);
    let n = 19;
    for &(k, s, p) in &[(4, 2, 1), (3, 1, 1), (3, 2, 0)] {
        for transposed in [false, true] {
            let (x, w, per_image) = if transposed {
                let x = randn(&dev, [3, n, 4, 5], 1.0, &mut rng);
                (x, randn(&dev, [3, 2, k, k], 0.4, &mut rng), 2 * k * k * 4 * 5)
            } else {
                let g = ConvGeom::new(k, s, p);
                let x = randn(&dev, [3, n, 7, 6], 1.0, &mut rng);
                (x, randn(&dev, [2, 3, k, k], 0.4, &mut rng), 3 * k * k * g.out(7) * g.out(6))
            };
            let b = randn(&dev, [2, 1, 1, 1], 0.3, &mut rng);
            let g = ConvGeom::new(k, s, p);
            let f = |v: Vec<T4<Tp>>| {
                let (x, r) = first_and_rest(v);
                if transposed {
                    conv_transpose2d(x, &r[0], &r[1], g, Act::Tanh)
                } else {
                    conv2d(x, &r[0], &r[1], g, Act::Tanh, true)
                }
            };
            let inputs = [x, w, b];
            let probe = randn(&dev, dims(&f(inputs.iter().map(|t| t.clone().leaky_traced()).collect())), 1.0, &mut rng);
            let whole = conv::with_chunk_budget(usize::MAX, || value_and_grads(&f, &inputs, &probe));
            let chunked = conv::with_chunk_budget(2 * per_image, || value_and_grads(&f, &inputs, &probe));
            let close = |a: &[f32], b: &[f32]| a.iter().zip(b).all(|(u, v)| (u - v).abs() <= 1e-4 * (1.0 + u.abs()));
            let what = format!("k{k} s{s} p{p} transposed {transposed}");
            assert!(close(&whole.0, &chunked.0), "{what}: outputs differ");
            for (i, (a, c)) in whole.1.iter().zip(&chunked.1).enumerate() {
                assert!(close(a, c), "{what}: gradient of input {i} differs");
            }
        }
    }
}
