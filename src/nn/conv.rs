//! Convolution and transposed convolution as dfdx tape ops.
//!
//! Both are one batched im2col plus one gemm per layer: the im2col matrix has a row per
//! (input channel, kernel row, kernel column) and a column per (image, output pixel), so the
//! whole batch goes through a single large product, and with CNHW activations the product's
//! output is already the next layer's input. Bias and activation are fused into the output
//! pass. Backward reuses the forward's im2col matrix.

use super::act::{act_backward, bias_act, bias_grad, Act};
use super::gemm::{matmul, matmul_new};
use super::tensor::*;
use dfdx::prelude::*;
use rayon::prelude::*;

/// Square kernel, stride and zero padding of a convolution (dilation 1, one group).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConvGeom {
    pub k: usize,
    pub stride: usize,
    pub pad: usize,
}

impl ConvGeom {
    pub const fn new(k: usize, stride: usize, pad: usize) -> Self {
        ConvGeom { k, stride, pad }
    }
    /// Output size of a convolution over `n` pixels.
    pub fn out(&self, n: usize) -> usize {
        assert!(n + 2 * self.pad >= self.k, "kernel {} larger than padded input {n}+2*{}", self.k, self.pad);
        (n + 2 * self.pad - self.k) / self.stride + 1
    }
    /// Output size of the transposed convolution over `n` pixels.
    pub fn transposed_out(&self, n: usize) -> usize {
        (n - 1) * self.stride + self.k - 2 * self.pad
    }
    fn pointwise(&self) -> bool {
        self.k == 1 && self.stride == 1 && self.pad == 0
    }
}

/// Spatial extents of one im2col: input planes `h` x `w`, output `ho` x `wo`.
#[derive(Clone, Copy, Debug)]
struct Extents {
    c: usize,
    n: usize,
    h: usize,
    w: usize,
    ho: usize,
    wo: usize,
}

/// The range of output columns whose input column `ow*s + kw - p` lies in [0, w).
fn valid_range(g: ConvGeom, kw: usize, w: usize, wo: usize) -> (usize, usize) {
    let (s, p) = (g.stride as isize, g.pad as isize);
    let kw = kw as isize;
    let lo = ((p - kw).max(0) + s - 1) / s;
    let hi = ((w as isize - 1 + p - kw).div_euclid(s) + 1).clamp(0, wo as isize);
    (lo.min(hi) as usize, hi.max(0) as usize)
}

/// cols[(c, kh, kw), (n, oh, ow)] = x[c, n, oh*s + kh - p, ow*s + kw - p] (0 outside).
/// Every element is written exactly once, so the buffer is not zero-filled first.
fn im2col(x: &[f32], e: Extents, g: ConvGeom) -> Vec<f32> {
    use std::mem::MaybeUninit;
    let row = e.n * e.ho * e.wo;
    let len = e.c * g.k * g.k * row;
    let mut cols: Vec<f32> = Vec::with_capacity(len);
    let fill = |(r, out): (usize, &mut [MaybeUninit<f32>])| {
        let (c, kh, kw) = (r / (g.k * g.k), (r / g.k) % g.k, r % g.k);
        let (lo, hi) = valid_range(g, kw, e.w, e.wo);
        for b in 0..e.n {
            let plane = &x[(c * e.n + b) * e.h * e.w..(c * e.n + b + 1) * e.h * e.w];
            for oh in 0..e.ho {
                let ih = (oh * g.stride + kh) as isize - g.pad as isize;
                let dst = &mut out[(b * e.ho + oh) * e.wo..(b * e.ho + oh + 1) * e.wo];
                if ih < 0 || ih >= e.h as isize {
                    dst.iter_mut().for_each(|d| {
                        d.write(0.0);
                    });
                    continue;
                }
                let src = &plane[ih as usize * e.w..(ih as usize + 1) * e.w];
                dst[..lo].iter_mut().for_each(|d| {
                    d.write(0.0);
                });
                dst[hi..].iter_mut().for_each(|d| {
                    d.write(0.0);
                });
                let first = lo * g.stride + kw - g.pad;
                if g.stride == 1 {
                    for (d, s) in dst[lo..hi].iter_mut().zip(&src[first..first + (hi - lo)]) {
                        d.write(*s);
                    }
                } else if g.stride == 2 {
                    // Pairs of inputs per output: chunks the compiler turns into shuffles.
                    let n = hi - lo;
                    let src = &src[first..];
                    let full = n.min(src.len() / 2);
                    for (d, s) in dst[lo..lo + full].iter_mut().zip(src.chunks_exact(2)) {
                        d.write(s[0]);
                    }
                    for (i, d) in dst[lo + full..hi].iter_mut().enumerate() {
                        d.write(src[2 * (full + i)]);
                    }
                } else {
                    for (i, d) in dst[lo..hi].iter_mut().enumerate() {
                        d.write(src[first + i * g.stride]);
                    }
                }
            }
        }
    };
    let spare = &mut cols.spare_capacity_mut()[..len];
    if len >= super::act::PAR_MIN {
        spare.par_chunks_mut(row).enumerate().for_each(fill);
    } else {
        spare.chunks_mut(row).enumerate().for_each(fill);
    }
    // SAFETY: `fill` wrote every element of every row: dst[..lo], dst[lo..hi] and dst[hi..]
    // cover each output row segment, and rows out of the input are zero-filled whole.
    unsafe { cols.set_len(len) };
    cols
}

/// The adjoint of im2col: x[c, n, ih, iw] += cols[(c, kh, kw), (n, oh, ow)]. Parallel over
/// (channel, image) planes, so that layers with few channels still use every core.
fn col2im(cols: &[f32], e: Extents, g: ConvGeom, x: &mut [f32]) {
    let row = e.n * e.ho * e.wo;
    let plane_len = e.h * e.w;
    let add = |(pl, xp): (usize, &mut [f32])| {
        let (c, b) = (pl / e.n, pl % e.n);
        for kh in 0..g.k {
            for kw in 0..g.k {
                let r = (c * g.k + kh) * g.k + kw;
                let src_row = &cols[r * row + b * e.ho * e.wo..r * row + (b + 1) * e.ho * e.wo];
                let (lo, hi) = valid_range(g, kw, e.w, e.wo);
                for oh in 0..e.ho {
                    let ih = (oh * g.stride + kh) as isize - g.pad as isize;
                    if ih < 0 || ih >= e.h as isize {
                        continue;
                    }
                    let src = &src_row[oh * e.wo..(oh + 1) * e.wo];
                    let dst = &mut xp[ih as usize * e.w..(ih as usize + 1) * e.w];
                    let first = lo * g.stride + kw - g.pad;
                    if g.stride == 1 {
                        for (d, s) in dst[first..first + (hi - lo)].iter_mut().zip(&src[lo..hi]) {
                            *d += s;
                        }
                    } else if g.stride == 2 {
                        let n = hi - lo;
                        let dst = &mut dst[first..];
                        let full = n.min(dst.len() / 2);
                        for (d, s) in dst.chunks_exact_mut(2).zip(&src[lo..lo + full]) {
                            d[0] += s;
                        }
                        for (i, s) in src[lo + full..hi].iter().enumerate() {
                            dst[2 * (full + i)] += s;
                        }
                    } else {
                        for (i, s) in src[lo..hi].iter().enumerate() {
                            dst[first + i * g.stride] += s;
                        }
                    }
                }
            }
        }
    };
    if x.len() >= super::act::PAR_MIN {
        x.par_chunks_mut(plane_len).enumerate().for_each(add);
    } else {
        x.chunks_mut(plane_len).enumerate().for_each(add);
    }
}

/// The gradient at a layer's pre-activation (taken from its output `y`), after adding the
/// bias gradient of each channel's `plane` elements.
fn output_grad(grads: &mut Grads, y: &T4, b: &T4, act: Act, plane: usize) -> Vec<f32> {
    let mut dz = take_grad(grads, y);
    act_backward(&mut dz, data(y), act);
    bias_grad(grad_mut(grads, b), &dz, plane);
    dz
}

/// y = act(conv(x, w) + b). `x` is (Cin, N, H, W), `w` (Cout, Cin, K, K) as PyTorch stores it,
/// `b` (Cout, 1, 1, 1). With `input_grad` false the backward skips dL/dx (first layers,
/// whose input is data).
pub fn conv2d<T: Tape<f32, Cpu>>(x: T4<T>, w: &T4, b: &T4, g: ConvGeom, act: Act, input_grad: bool) -> T4<T> {
    let (x, mut tape) = split(x);
    let [cin, n, h, wd] = dims(&x);
    let [cout, wcin, k, k2] = dims(w);
    assert!(wcin == cin && k == g.k && k2 == g.k, "conv2d: weight {:?} for input {:?} and {g:?}", dims(w), dims(&x));
    let (ho, wo) = (g.out(h), g.out(wd));
    let e = Extents { c: cin, n, h, w: wd, ho, wo };
    let npx = n * ho * wo;
    let ckk = cin * k * k;
    let cols = (!g.pointwise()).then(|| im2col(data(&x), e, g));
    let mut y = matmul_new(cout, npx, ckk, data(w), false, cols.as_deref().unwrap_or(data(&x)), false);
    bias_act(&mut y, Some(data(b)), npx, act);
    let y = tensor(x.device(), y, [cout, n, ho, wo]);
    if T::OWNS_TAPE {
        let (w, b, y) = (w.clone(), b.clone(), y.clone());
        tape.add_backward_op(move |grads| {
            let dz = output_grad(grads, &y, &b, act, npx);
            let cols_ref = cols.as_deref().unwrap_or(data(&x));
            matmul(cout, ckk, npx, &dz, false, cols_ref, true, grad_mut(grads, &w), true);
            if input_grad {
                if g.pointwise() {
                    matmul(cin, npx, cout, data(&w), true, &dz, false, grad_mut(grads, &x), true);
                } else {
                    let dcols = matmul_new(ckk, npx, cout, data(&w), true, &dz, false);
                    col2im(&dcols, e, g, grad_mut(grads, &x));
                }
            }
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// y = act(conv_transpose(x, w) + b). `x` is (Cin, N, H, W), `w` (Cin, Cout, K, K) as PyTorch
/// stores it; the output is (Cout, N, (H-1)s - 2p + K, ...).
pub fn conv_transpose2d<T: Tape<f32, Cpu>>(x: T4<T>, w: &T4, b: &T4, g: ConvGeom, act: Act) -> T4<T> {
    let (x, mut tape) = split(x);
    let [cin, n, h, wd] = dims(&x);
    let [wcin, cout, k, k2] = dims(w);
    assert!(wcin == cin && k == g.k && k2 == g.k, "conv_transpose2d: weight {:?} for input {:?}", dims(w), dims(&x));
    let (ho, wo) = (g.transposed_out(h), g.transposed_out(wd));
    // The transposed conv is the adjoint of the conv from y's extents to x's.
    let e = Extents { c: cout, n, h: ho, w: wo, ho: h, wo: wd };
    assert_eq!((g.out(ho), g.out(wo)), (h, wd), "conv_transpose2d: geometry does not invert");
    let nin = n * h * wd;
    let ckk = cout * k * k;
    let cols = matmul_new(ckk, nin, cin, data(w), true, data(&x), false);
    let mut y = vec![0f32; cout * n * ho * wo];
    col2im(&cols, e, g, &mut y);
    drop(cols);
    bias_act(&mut y, Some(data(b)), n * ho * wo, act);
    let y = tensor(x.device(), y, [cout, n, ho, wo]);
    if T::OWNS_TAPE {
        let (w, b, y) = (w.clone(), b.clone(), y.clone());
        tape.add_backward_op(move |grads| {
            let dz = output_grad(grads, &y, &b, act, n * ho * wo);
            let cols_y = im2col(&dz, e, g);
            matmul(cin, nin, ckk, data(&w), false, &cols_y, false, grad_mut(grads, &x), true);
            matmul(cin, ckk, nin, data(&x), false, &cols_y, true, grad_mut(grads, &w), true);
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// Flop counts (multiply-adds x 2) of the forward pass, for benchmarks.
pub fn conv2d_flops(cin: usize, cout: usize, k: usize, n: usize, ho: usize, wo: usize) -> f64 {
    2.0 * (cin * cout * k * k * n * ho * wo) as f64
}

#[cfg(test)]
pub(crate) mod reference {
    //! Direct loop implementations, the ground truth for the tests.

    /// NCHW-free: works on CNHW like the ops.
    #[allow(clippy::too_many_arguments)]
    pub fn conv2d(x: &[f32], xd: [usize; 4], w: &[f32], wd: [usize; 4], b: &[f32], s: usize, p: usize) -> Vec<f32> {
        let [cin, n, h, wi] = xd;
        let [cout, _, k, _] = wd;
        let ho = (h + 2 * p - k) / s + 1;
        let wo = (wi + 2 * p - k) / s + 1;
        let mut y = vec![0f32; cout * n * ho * wo];
        for co in 0..cout {
            for bi in 0..n {
                for oh in 0..ho {
                    for ow in 0..wo {
                        let mut acc = b[co] as f64;
                        for ci in 0..cin {
                            for kh in 0..k {
                                for kw in 0..k {
                                    let ih = (oh * s + kh) as isize - p as isize;
                                    let iw = (ow * s + kw) as isize - p as isize;
                                    if ih >= 0 && iw >= 0 && (ih as usize) < h && (iw as usize) < wi {
                                        acc += x[((ci * n + bi) * h + ih as usize) * wi + iw as usize] as f64
                                            * w[((co * cin + ci) * k + kh) * k + kw] as f64;
                                    }
                                }
                            }
                        }
                        y[((co * n + bi) * ho + oh) * wo + ow] = acc as f32;
                    }
                }
            }
        }
        y
    }

    /// Transposed conv by scattering each input pixel through the kernel.
    #[allow(clippy::too_many_arguments)]
    pub fn conv_transpose2d(
        x: &[f32],
        xd: [usize; 4],
        w: &[f32],
        wd: [usize; 4],
        b: &[f32],
        s: usize,
        p: usize,
    ) -> Vec<f32> {
        let [cin, n, h, wi] = xd;
        let [_, cout, k, _] = wd;
        let ho = (h - 1) * s + k - 2 * p;
        let wo = (wi - 1) * s + k - 2 * p;
        let mut y = vec![0f64; cout * n * ho * wo];
        for ci in 0..cin {
            for bi in 0..n {
                for ih in 0..h {
                    for iw in 0..wi {
                        let xv = x[((ci * n + bi) * h + ih) * wi + iw] as f64;
                        for co in 0..cout {
                            for kh in 0..k {
                                for kw in 0..k {
                                    let oh = (ih * s + kh) as isize - p as isize;
                                    let ow = (iw * s + kw) as isize - p as isize;
                                    if oh >= 0 && ow >= 0 && (oh as usize) < ho && (ow as usize) < wo {
                                        y[((co * n + bi) * ho + oh as usize) * wo + ow as usize] +=
                                            xv * w[((ci * cout + co) * k + kh) * k + kw] as f64;
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        let plane = n * ho * wo;
        y.iter().enumerate().map(|(i, v)| (*v + b[i / plane] as f64) as f32).collect()
    }
}
