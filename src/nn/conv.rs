//! Convolution and transposed convolution as dfdx tape ops.
//!
//! Both are im2col plus gemm: the im2col matrix has a row per (input channel, kernel row,
//! kernel column) and a column per (image, output pixel), and with CNHW activations a
//! product's output is already the next layer's input. The batch is cut into chunks of a few
//! images whose im2col matrix fits in the L2 cache; each core takes its share of chunks and
//! runs im2col, the product and col2im on one chunk before the next, so the large column
//! matrices never go to memory. Backward rebuilds a chunk's columns rather than keeping
//! them: that is cheaper than reading them back from memory. Bias and activation are fused
//! into the output pass.

use super::act::{act_backward, bias_act, bias_grad, Act};
use super::gemm::{matmul, matmul_new, matmul_serial, Strided};
use super::tensor::*;
use dfdx::prelude::*;
use rayon::prelude::*;
use std::ops::Range;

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

/// Images per chunk: a chunk's im2col matrix (and gemm's packed copy of it) stays in the L2
/// cache, so the columns are written, packed and multiplied without a trip to memory, and no
/// matrix ever grows past the allocator's mmap threshold (page faults on every use).
const CHUNK_FLOATS: usize = 1 << 16;

/// Most tasks a layer is split into. Fixed, not the thread count, so that the weight
/// gradient's sum over tasks has one order on every machine.
const MAX_GROUPS: usize = 8;

thread_local! {
    static CHUNK_BUDGET: std::cell::Cell<usize> = const { std::cell::Cell::new(CHUNK_FLOATS) };
}

/// Runs `f` with chunks of `floats` (tests use 1 to put every image in its own chunk).
#[cfg(test)]
pub(crate) fn with_chunk_budget<R>(floats: usize, f: impl FnOnce() -> R) -> R {
    let old = CHUNK_BUDGET.with(|b| b.replace(floats));
    let r = f();
    CHUNK_BUDGET.with(|b| b.set(old));
    r
}

/// The batch's images cut into chunks of about the cache budget (`per_image` floats of
/// im2col each), dealt out in order to at most [`MAX_GROUPS`] groups: one task per group.
fn image_groups(n: usize, per_image: usize) -> Vec<Vec<Range<usize>>> {
    let per_chunk = (CHUNK_BUDGET.with(|b| b.get()) / per_image.max(1)).clamp(1, n.max(1));
    let chunks: Vec<Range<usize>> = (0..n).step_by(per_chunk).map(|i| i..(i + per_chunk).min(n)).collect();
    let per_group = chunks.len().div_ceil(MAX_GROUPS).max(1);
    chunks.chunks(per_group).map(|g| g.to_vec()).collect()
}

/// Runs `task` on every group (in parallel when the layer is big enough to pay for it) and
/// returns the results in group order.
fn each_group<R: Send>(
    groups: &[Vec<Range<usize>>],
    work: usize,
    task: impl Fn(&[Range<usize>]) -> R + Sync,
) -> Vec<R> {
    if work >= super::act::PAR_MIN && groups.len() > 1 {
        groups.par_iter().map(|g| task(g)).collect()
    } else {
        groups.iter().map(|g| task(g)).collect()
    }
}

/// A tensor's buffer shared by tasks that each write their own images' planes.
#[derive(Clone, Copy)]
struct SharedOut(*mut f32, usize);
// SAFETY: only handed to tasks with disjoint image ranges (see `planes`).
unsafe impl Send for SharedOut {}
unsafe impl Sync for SharedOut {}

impl SharedOut {
    fn new(x: &mut [f32]) -> Self {
        SharedOut(x.as_mut_ptr(), x.len())
    }
    /// The (h x w) plane of channel `c`, image `b`, of a (C, n, h, w) tensor.
    ///
    /// # Safety
    /// No two live planes may be the same one: callers give each task its own images.
    #[allow(clippy::mut_from_ref)]
    unsafe fn plane(&self, c: usize, b: usize, n: usize, plane: usize) -> &mut [f32] {
        let off = (c * n + b) * plane;
        assert!(off + plane <= self.1);
        unsafe { std::slice::from_raw_parts_mut(self.0.add(off), plane) }
    }
    /// Columns `j0..j0+cols` of this row-major matrix with rows of `row_len`: a gemm target.
    fn columns(&self, rows: usize, row_len: usize, j0: usize, cols: usize) -> *mut f32 {
        assert!(rows * row_len <= self.1 && j0 + cols <= row_len);
        unsafe { self.0.add(j0) }
    }
}

/// cols[(c, kh, kw), (b, oh, ow)] = x[c, b, oh*s + kh - p, ow*s + kw - p] (0 outside), for the
/// images `imgs` only. Every element is written exactly once, so the buffer is not zeroed.
fn im2col(x: &[f32], e: Extents, g: ConvGeom, imgs: Range<usize>) -> Vec<f32> {
    use std::mem::MaybeUninit;
    let row = imgs.len() * e.ho * e.wo;
    let len = e.c * g.k * g.k * row;
    let mut cols: Vec<f32> = Vec::with_capacity(len);
    let fill = |(r, out): (usize, &mut [MaybeUninit<f32>])| {
        let (c, kh, kw) = (r / (g.k * g.k), (r / g.k) % g.k, r % g.k);
        let (lo, hi) = valid_range(g, kw, e.w, e.wo);
        for (i, b) in imgs.clone().enumerate() {
            let plane = &x[(c * e.n + b) * e.h * e.w..(c * e.n + b + 1) * e.h * e.w];
            for oh in 0..e.ho {
                let ih = (oh * g.stride + kh) as isize - g.pad as isize;
                let dst = &mut out[(i * e.ho + oh) * e.wo..(i * e.ho + oh + 1) * e.wo];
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
    if row > 0 {
        cols.spare_capacity_mut()[..len].chunks_mut(row).enumerate().for_each(fill);
    }
    // SAFETY: `fill` wrote every element of every row: dst[..lo], dst[lo..hi] and dst[hi..]
    // cover each output row segment, and rows out of the input are zero-filled whole.
    unsafe { cols.set_len(len) };
    cols
}

/// The adjoint of im2col for the images `imgs`: x[c, b, ih, iw] += cols[(c, kh, kw), (b, oh, ow)].
fn col2im(cols: &[f32], e: Extents, g: ConvGeom, imgs: Range<usize>, x: SharedOut) {
    let row = imgs.len() * e.ho * e.wo;
    for c in 0..e.c {
        for (i, b) in imgs.clone().enumerate() {
            // SAFETY: this task alone owns the images `imgs`.
            let xp = unsafe { x.plane(c, b, e.n, e.h * e.w) };
            for kh in 0..g.k {
                for kw in 0..g.k {
                    let r = (c * g.k + kh) * g.k + kw;
                    let src_row = &cols[r * row + i * e.ho * e.wo..r * row + (i + 1) * e.ho * e.wo];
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
        }
    }
}

/// Adds the per-group partial weight gradients into `dw`, in group order.
fn add_partials(dw: &mut [f32], partials: Vec<Vec<f32>>) {
    for p in partials {
        for (d, v) in dw.iter_mut().zip(&p) {
            *d += v;
        }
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
    let (px, npx, ckk) = (ho * wo, n * ho * wo, cin * k * k);
    if g.pointwise() {
        return pointwise_conv(x, tape, w, b, act, input_grad);
    }
    let groups = image_groups(n, ckk * px);
    let mut y = vec![0f32; cout * npx];
    let out = SharedOut::new(&mut y);
    each_group(&groups, cout * npx * ckk, |chunks| {
        for imgs in chunks {
            let cols = im2col(data(&x), e, g, imgs.clone());
            let (j0, nc) = (imgs.start * px, imgs.len() * px);
            let (wm, cm) = (Strided::rows(data(w), cout, ckk), Strided::rows(&cols, ckk, nc));
            // SAFETY: each task writes the output columns of its own images only.
            unsafe { matmul_serial(cout, nc, ckk, wm, cm, out.columns(cout, npx, j0, nc), npx, false) };
        }
    });
    bias_act(&mut y, Some(data(b)), npx, act);
    let y = tensor(x.device(), y, [cout, n, ho, wo]);
    if T::OWNS_TAPE {
        let (w, b, y) = (w.clone(), b.clone(), y.clone());
        tape.add_backward_op(move |grads| {
            let dz = output_grad(grads, &y, &b, act, npx);
            let mut dx = input_grad.then(|| std::mem::take(grad_mut(grads, &x)));
            let dx_out = dx.as_deref_mut().map(SharedOut::new);
            // Per group: dW += dZ cols^T over its images, and dX += col2im(W^T dZ).
            let partials = each_group(&groups, 2 * cout * npx * ckk, |chunks| {
                let mut dw = vec![0f32; cout * ckk];
                for imgs in chunks {
                    let cols = im2col(data(&x), e, g, imgs.clone());
                    let (j0, nc) = (imgs.start * px, imgs.len() * px);
                    let dzm = Strided::columns(&dz, cout, npx, j0, nc);
                    let colsm = Strided::rows(&cols, ckk, nc);
                    // SAFETY: dw is this task's own buffer of cout x ckk.
                    unsafe { matmul_serial(cout, ckk, nc, dzm, colsm.t(), dw.as_mut_ptr(), ckk, true) };
                    if let Some(dx_out) = dx_out {
                        let mut dcols = cols;
                        let wt = Strided::rows(data(&w), cout, ckk).t();
                        // SAFETY: dcols holds ckk x nc elements, all written.
                        unsafe { matmul_serial(ckk, nc, cout, wt, dzm, dcols.as_mut_ptr(), nc, false) };
                        col2im(&dcols, e, g, imgs.clone(), dx_out);
                    }
                }
                dw
            });
            add_partials(grad_mut(grads, &w), partials);
            if let Some(dx) = dx {
                *grad_mut(grads, &x) = dx;
            }
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// A 1x1 convolution: the input is already its own im2col matrix, so one product does it.
fn pointwise_conv<T: Tape<f32, Cpu>>(x: T4, mut tape: T, w: &T4, b: &T4, act: Act, input_grad: bool) -> T4<T> {
    let [cin, n, h, wd] = dims(&x);
    let cout = dims(w)[0];
    let npx = n * h * wd;
    let mut y = matmul_new(cout, npx, cin, data(w), false, data(&x), false);
    bias_act(&mut y, Some(data(b)), npx, act);
    let y = tensor(x.device(), y, [cout, n, h, wd]);
    if T::OWNS_TAPE {
        let (w, b, y) = (w.clone(), b.clone(), y.clone());
        tape.add_backward_op(move |grads| {
            let dz = output_grad(grads, &y, &b, act, npx);
            matmul(cout, cin, npx, &dz, false, data(&x), true, grad_mut(grads, &w), true);
            if input_grad {
                matmul(cin, npx, cout, data(&w), true, &dz, false, grad_mut(grads, &x), true);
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
    let (px, nin, ckk) = (h * wd, n * h * wd, cout * k * k);
    let groups = image_groups(n, ckk * px);
    let mut y = vec![0f32; cout * n * ho * wo];
    let out = SharedOut::new(&mut y);
    // Per chunk of images: cols = W^T x, scattered into the output by col2im.
    each_group(&groups, cout * nin * ckk, |chunks| {
        for imgs in chunks {
            let (j0, nc) = (imgs.start * px, imgs.len() * px);
            let mut cols: Vec<f32> = Vec::with_capacity(ckk * nc);
            let (wt, xm) = (Strided::rows(data(w), cin, ckk).t(), Strided::columns(data(&x), cin, nin, j0, nc));
            // SAFETY: cols has capacity ckk x nc, all of which the product writes.
            unsafe {
                matmul_serial(ckk, nc, cin, wt, xm, cols.as_mut_ptr(), nc, false);
                cols.set_len(ckk * nc);
            }
            col2im(&cols, e, g, imgs.clone(), out);
        }
    });
    bias_act(&mut y, Some(data(b)), n * ho * wo, act);
    let y = tensor(x.device(), y, [cout, n, ho, wo]);
    if T::OWNS_TAPE {
        let (w, b, y) = (w.clone(), b.clone(), y.clone());
        tape.add_backward_op(move |grads| {
            let dz = output_grad(grads, &y, &b, act, n * ho * wo);
            let mut dx = std::mem::take(grad_mut(grads, &x));
            let dx_out = SharedOut::new(&mut dx);
            // Per group: cols = im2col(dZ); dX += W cols and dW += x cols^T over its images.
            let partials = each_group(&groups, 2 * cout * nin * ckk, |chunks| {
                let mut dw = vec![0f32; cin * ckk];
                for imgs in chunks {
                    let cols = im2col(&dz, e, g, imgs.clone());
                    let (j0, nc) = (imgs.start * px, imgs.len() * px);
                    let colsm = Strided::rows(&cols, ckk, nc);
                    let wm = Strided::rows(data(&w), cin, ckk);
                    let xm = Strided::columns(data(&x), cin, nin, j0, nc);
                    // SAFETY: this task owns the dX columns of its images and its dw buffer.
                    unsafe {
                        matmul_serial(cin, nc, ckk, wm, colsm, dx_out.columns(cin, nin, j0, nc), nin, true);
                        matmul_serial(cin, ckk, nc, xm, colsm.t(), dw.as_mut_ptr(), ckk, true);
                    }
                }
                dw
            });
            add_partials(grad_mut(grads, &w), partials);
            *grad_mut(grads, &x) = dx;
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
