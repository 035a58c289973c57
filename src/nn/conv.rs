//! Convolution and transposed convolution as dfdx tape ops.
//!
//! Both are im2col plus gemm: the im2col matrix has a row per (input channel, kernel row,
//! kernel column) and a column per (image, output pixel), and with CNHW activations a
//! product's output is already the next layer's input. The batch is cut into chunks of a few
//! images whose im2col matrix fits in the L2 cache; each core takes its share of chunks and
//! runs im2col, the product and col2im on one chunk before the next, so the large column
//! matrices never go to memory. im2col reads a chunk's input split by stride phase, so that
//! each of its rows is a run of whole-row copies (see [`Phases`]). Where the output rows fill
//! vectors, a convolution's forward product reads the windows from those phases in place
//! instead ([`direct`]), with gemm's bits; a transposed convolution's forward runs the same
//! kernels on each phase of its output, a stride-1 convolution of its zero-padded input with
//! the taps that reach that phase ([`TransposedPhases`]), in place of the product, col2im's
//! scatter and the zeroed output they add into; a convolution's input gradient, the
//! transposed convolution of its output gradient, runs the same way. Backward rebuilds a chunk's
//! columns rather than keeping them: that is cheaper than reading them back from memory.
//! Weight gradients sum over a task's chunks into the task's own buffer, and the tasks' sums
//! are added in a fixed order. Bias and activation are fused into the output pass.

use super::act::{act_backward, bias_affine_act, bias_affine_act_channel, bias_grad, Act, ChannelAffine};
use super::direct;
use super::gemm::{
    abt_reads_windows, matmul, matmul_abt_into, matmul_abt_windows, matmul_new, matmul_serial, Strided, ABT_MIN_K,
};
use super::isa::Isa;
use super::ops::remove_grad;
use super::shared::SharedMut;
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

/// The (h x w) plane of channel `c`, image `b`, of a (C, n, h, w) tensor shared by tasks.
///
/// # Safety
/// No two live planes may be the same one: callers give each task its own images.
unsafe fn image_plane<'a>(x: &SharedMut<'a>, c: usize, b: usize, n: usize, plane: usize) -> &'a mut [f32] {
    // SAFETY: the caller's promise: this task alone writes image `b`.
    unsafe { x.part((c * n + b) * plane, plane) }
}

/// Columns `j0..j0+cols` of the row-major matrix with rows of `row_len` in `x`: a gemm target.
fn columns(x: &SharedMut<'_>, rows: usize, row_len: usize, j0: usize, cols: usize) -> *mut f32 {
    assert!(rows * row_len <= x.len() && j0 + cols <= row_len);
    let extent = if rows == 0 { 0 } else { (rows - 1) * row_len + cols };
    x.ptr_at(j0, extent)
}

/// A chunk's images zero-padded and split by stride phase: plane (c, i, a, a2) holds
/// xpad[c, imgs.start + i, s*u + a, s*v + a2] at (u, v). Each im2col row (c, kh, kw) is then a
/// window of plane (c, i, kh % s, kw % s) shifted by (kh / s, kw / s): whole contiguous rows
/// copied without bounds tests, where the direct form gathers every s-th element and tests
/// every edge. The input is gathered once here instead of k*k/s^2 times.
struct Phases {
    data: Vec<f32>,
    /// Images in the chunk.
    n: usize,
    s: usize,
    hq: usize,
    wq: usize,
}

impl Phases {
    /// The phases of `n` images in `buf`: all zero (`zero_all`), or with at least their zero
    /// padding. Every plane has its padding at the same places and nothing ever writes
    /// there, so a reused buffer keeps it.
    fn in_buffer(e: Extents, g: ConvGeom, n: usize, mut buf: Vec<f32>, zero_all: bool) -> Phases {
        let (s, p) = (g.stride, g.pad);
        let (hq, wq) = ((e.h + 2 * p).div_ceil(s), (e.w + 2 * p).div_ceil(s));
        let len = e.c * n * s * s * hq * wq;
        if zero_all {
            buf.clear();
        }
        buf.resize(len, 0.0);
        Phases { data: buf, n, s, hq, wq }
    }

    fn plane_at(&self, c: usize, i: usize, a: usize, a2: usize) -> usize {
        (((c * self.n + i) * self.s + a) * self.s + a2) * self.hq * self.wq
    }

    /// Where each input element lies in its (c, i)'s block of s*s planes (which starts at
    /// `plane_at(c, i, 0, 0)`): input row ih starts at `rows[ih]`, and per column phase, in
    /// input-column order, (first input column iw0, count of such columns, offset in that row)
    /// places columns iw0, iw0 + s, ... there. iw0 runs 0..s.
    fn row_layout(&self, e: Extents, g: ConvGeom) -> (Vec<usize>, Vec<(usize, usize, usize)>) {
        let (s, p) = (g.stride, g.pad);
        let plane = self.hq * self.wq;
        let rows = (0..e.h).map(|ih| ((ih + p) % s) * s * plane + (ih + p) / s * self.wq).collect();
        let mut cols: Vec<(usize, usize, usize)> = (0..s)
            .filter_map(|a2| {
                let v0 = p.saturating_sub(a2).div_ceil(s);
                let iw0 = s * v0 + a2 - p;
                (iw0 < e.w).then(|| (iw0, (e.w - iw0).div_ceil(s), a2 * plane + v0))
            })
            .collect();
        cols.sort_unstable();
        (rows, cols)
    }

    /// Visits each input row (c, i, ih) of the chunk with its segments, one per column
    /// phase: (first input column iw0 of that phase, count of such columns, offset in the
    /// phases where they go), as [`Phases::row_layout`] places them.
    fn for_each_row(&self, e: Extents, g: ConvGeom, mut f: impl FnMut(usize, usize, usize, &[(usize, usize, usize)])) {
        let (rows, cols) = self.row_layout(e, g);
        let mut segs = Vec::with_capacity(cols.len());
        for c in 0..e.c {
            for i in 0..self.n {
                let block = self.plane_at(c, i, 0, 0);
                for (ih, &r) in rows.iter().enumerate() {
                    segs.clear();
                    segs.extend(cols.iter().map(|&(iw0, count, off)| (iw0, count, block + r + off)));
                    f(c, i, ih, &segs);
                }
            }
        }
    }

    /// The phases of x's images `imgs`, in `buf` (see [`Phases::in_buffer`]).
    fn split(x: &[f32], e: Extents, g: ConvGeom, imgs: Range<usize>, buf: Vec<f32>) -> Phases {
        let mut ph = Phases::in_buffer(e, g, imgs.len(), buf, false);
        let s = g.stride;
        let (rows, cols) = ph.row_layout(e, g);
        let src = &x[(imgs.start * e.h * e.w)..];
        let layout = SplitLayout {
            s,
            planes: e.c,
            n: ph.n,
            stride_n: e.n * e.h * e.w,
            hw: e.h * e.w,
            w: e.w,
            block: s * s * ph.hq * ph.wq,
        };
        split_planes(super::isa::isa(), src, &mut ph.data, layout, &rows, &cols);
        ph
    }

    /// x's images `imgs` += these phases, unpadded and interleaved.
    fn add_into(&self, e: Extents, g: ConvGeom, imgs: Range<usize>, x: SharedMut<'_>) {
        let s = g.stride;
        self.for_each_row(e, g, |c, i, ih, segs| {
            // SAFETY: this task alone owns the images `imgs`.
            let plane = unsafe { image_plane(&x, c, imgs.start + i, e.n, e.h * e.w) };
            let dst = &mut plane[ih * e.w..(ih + 1) * e.w];
            if let [(0, ne, even), (1, no, odd)] = *segs {
                let (ev, od) = (&self.data[even..even + ne], &self.data[odd..odd + no]);
                for ((pair, v0), v1) in dst.chunks_exact_mut(2).zip(ev).zip(od) {
                    pair[0] += v0;
                    pair[1] += v1;
                }
                if ne > no {
                    dst[e.w - 1] += ev[no];
                }
                return;
            }
            for &(iw0, count, src) in segs {
                let src = &self.data[src..src + count];
                if s == 1 {
                    // Contiguous: a loop that vectorises, where step_by adds one at a time.
                    dst[iw0..iw0 + count].iter_mut().zip(src).for_each(|(d, v)| *d += v);
                } else {
                    dst[iw0..].iter_mut().step_by(s).zip(src).for_each(|(d, v)| *d += v);
                }
            }
        });
    }

    /// Calls `f(row r, image i, offset)` for each (im2col row, image): the ho windows of wo
    /// elements at `offset + oh * wq` in the phases are that image's part of row r = (c, kh, kw).
    fn for_each_window(&self, e: Extents, g: ConvGeom, mut f: impl FnMut(usize, usize, usize)) {
        let (k, s) = (g.k, self.s);
        // Per kernel tap: its phase plane within a (c, i) group and its shift in that plane.
        let taps: Vec<(usize, usize)> = (0..k * k)
            .map(|t| {
                let (kh, kw) = (t / k, t % k);
                ((kh % s) * s + kw % s, (kh / s) * self.wq + kw / s)
            })
            .collect();
        let plane = self.hq * self.wq;
        for c in 0..e.c {
            for (t, &(phase, shift)) in taps.iter().enumerate() {
                for i in 0..self.n {
                    f(c * k * k + t, i, ((c * self.n + i) * s * s + phase) * plane + shift);
                }
            }
        }
    }
}

/// Two disjoint mutable ranges (offset, length) of one buffer.
fn two_mut(data: &mut [f32], a: (usize, usize), b: (usize, usize)) -> (&mut [f32], &mut [f32]) {
    if a.0 < b.0 {
        let (lo, hi) = data.split_at_mut(b.0);
        (&mut lo[a.0..a.0 + a.1], &mut hi[..b.1])
    } else {
        let (lo, hi) = data.split_at_mut(a.0);
        (&mut hi[..a.1], &mut lo[b.0..b.0 + b.1])
    }
}

/// Where [`split_planes`] reads and writes: `planes` channels of `n` images, the source's
/// (c, i) plane of `hw` at c * stride_n + i * hw with rows of `w`, the destination's block of
/// phases for (c, i) at (c * n + i) * block, for a convolution of stride `s`.
#[derive(Clone, Copy)]
struct SplitLayout {
    s: usize,
    planes: usize,
    n: usize,
    stride_n: usize,
    hw: usize,
    w: usize,
    block: usize,
}

super::isa::vectorized_fn! {
    /// [`Phases::split`]'s copies at the width of `set`.
    fn split_planes = split_planes_loops(
        x: &[f32], data: &mut [f32], l: SplitLayout, rows: &[usize], cols: &[(usize, usize, usize)],
    )
}

/// Copies each input row of `x` into the phases: row ih of a plane goes to `rows[ih]` in its
/// block, its columns iw0, iw0 + s, ... (one entry of `cols` per column phase) to the run at
/// the entry's offset. The rows are 4 to 64 long, so the common cases get loops of a known
/// width (a few vector moves and shuffles), where a general loop per row spent most of its
/// time on its own setup and on calls to memcpy.
#[inline(always)]
fn split_planes_loops(x: &[f32], data: &mut [f32], l: SplitLayout, rows: &[usize], cols: &[(usize, usize, usize)]) {
    match (cols, l.w) {
        ([(0, _, at)], 8) => split_rows::<8, 1>(x, data, l, rows, [*at, 0]),
        ([(0, _, at)], 16) => split_rows::<16, 1>(x, data, l, rows, [*at, 0]),
        ([(0, _, at)], 32) => split_rows::<32, 1>(x, data, l, rows, [*at, 0]),
        ([(0, _, at)], 64) => split_rows::<64, 1>(x, data, l, rows, [*at, 0]),
        ([(0, _, even), (1, _, odd)], 8) => split_rows::<8, 2>(x, data, l, rows, [*even, *odd]),
        ([(0, _, even), (1, _, odd)], 16) => split_rows::<16, 2>(x, data, l, rows, [*even, *odd]),
        ([(0, _, even), (1, _, odd)], 32) => split_rows::<32, 2>(x, data, l, rows, [*even, *odd]),
        ([(0, _, even), (1, _, odd)], 64) => split_rows::<64, 2>(x, data, l, rows, [*even, *odd]),
        _ => each_plane(x, data, l, |src, block| {
            for (row, &at) in src.chunks_exact(l.w).zip(rows) {
                for &(iw0, count, off) in cols {
                    let dst = &mut block[at + off..][..count];
                    dst.iter_mut().zip(row[iw0..].iter().step_by(l.s)).for_each(|(d, v)| *d = *v);
                }
            }
        }),
    }
}

/// [`split_planes_loops`] for rows of `W` and stride `S` (1, or 2 with the even columns at
/// `at[0]` and the odd ones at `at[1]`).
#[inline(always)]
fn split_rows<const W: usize, const S: usize>(
    x: &[f32],
    data: &mut [f32],
    l: SplitLayout,
    rows: &[usize],
    at: [usize; 2],
) {
    each_plane(x, data, l, |src, block| {
        for (row, &r) in src.chunks_exact(W).zip(rows) {
            let row: &[f32; W] = row.try_into().unwrap();
            if S == 1 {
                block[r + at[0]..][..W].copy_from_slice(row);
            } else {
                let (even, odd) = two_mut(block, (r + at[0], W / 2), (r + at[1], W / 2));
                for ((pair, e), o) in row.chunks_exact(2).zip(even.iter_mut()).zip(odd.iter_mut()) {
                    *e = pair[0];
                    *o = pair[1];
                }
            }
        }
    })
}

/// Calls `f(input plane, its block of phases)` for each (channel, image) of the layout.
#[inline(always)]
fn each_plane(x: &[f32], data: &mut [f32], l: SplitLayout, mut f: impl FnMut(&[f32], &mut [f32])) {
    for c in 0..l.planes {
        for i in 0..l.n {
            let b = c * l.n + i;
            let src = &x[c * l.stride_n + i * l.hw..][..l.hw];
            f(src, &mut data[b * l.block..(b + 1) * l.block]);
        }
    }
}

/// Rows of a window: im2col copies ho rows of wo elements out of a phase plane (row stride
/// wq) into contiguous memory, col2im adds them back. The predictor's rows are 1 to 64 long,
/// too short for memcpy's fixed cost, so the common widths get a copy of a known length
/// that compiles to a few vector moves.
#[derive(Clone, Copy)]
enum WindowOp {
    Copy,
    Add,
}

fn window_rows<const W: usize>(op: WindowOp, cols: &mut [f32], plane: &mut [f32], rs: usize) {
    for (oh, c) in cols.chunks_exact_mut(W).enumerate() {
        let c: &mut [f32; W] = c.try_into().expect("chunk of W");
        let p: &mut [f32; W] = (&mut plane[oh * rs..oh * rs + W]).try_into().expect("row of W");
        match op {
            WindowOp::Copy => *c = *p,
            WindowOp::Add => p.iter_mut().zip(c.iter()).for_each(|(d, v)| *d += v),
        }
    }
}

/// Applies `op` between the contiguous `cols` (rows of `wo`) and the window of `plane` with
/// row stride `rs`.
fn window(op: WindowOp, wo: usize, cols: &mut [f32], plane: &mut [f32], rs: usize) {
    match wo {
        1 => window_rows::<1>(op, cols, plane, rs),
        2 => window_rows::<2>(op, cols, plane, rs),
        4 => window_rows::<4>(op, cols, plane, rs),
        8 => window_rows::<8>(op, cols, plane, rs),
        16 => window_rows::<16>(op, cols, plane, rs),
        32 => window_rows::<32>(op, cols, plane, rs),
        64 => window_rows::<64>(op, cols, plane, rs),
        _ => {
            for (oh, c) in cols.chunks_exact_mut(wo).enumerate() {
                let p = &mut plane[oh * rs..oh * rs + wo];
                match op {
                    WindowOp::Copy => c.copy_from_slice(p),
                    WindowOp::Add => p.iter_mut().zip(c.iter()).for_each(|(d, v)| *d += v),
                }
            }
        }
    }
}

/// Buffers a thread reuses from chunk to chunk and from layer to layer (see [`with_scratch`]):
/// allocating and zeroing them for every chunk cost about as much as filling them, and fresh
/// ones for every layer still put a twentieth of a training step into zeroing.
#[derive(Default)]
struct Scratch {
    /// Phases of the input being im2col'd (their zero padding kept from chunk to chunk).
    split: Vec<f32>,
    /// Where `split`'s zero padding is: (input height, width, stride, pad). Every plane has it
    /// at the same places for one layout, so a buffer is reused as it is only for that layout.
    split_layout: Option<(usize, usize, usize, usize)>,
    /// Phases col2im accumulates into (zeroed for every chunk).
    acc: Vec<f32>,
    /// The chunk's im2col matrix, or a product of that shape.
    cols: Vec<f32>,
    /// Where each (image, im2col row)'s window starts in `split` or `padded` (the direct products).
    offsets: Vec<usize>,
    /// A chunk's dZ transposed (pixels x channels), for the direct weight gradient.
    dzt: Vec<f32>,
    /// The zero-padded input of a direct transposed product (apart from `split`, which the
    /// backward's im2col of the layer's input holds at the same time), and its layout.
    padded: Vec<f32>,
    padded_layout: Option<(usize, usize, usize, usize)>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// Runs `f` with this thread's scratch buffers (an empty set if `f` itself asks again).
fn with_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    let mut sc = SCRATCH.with(|s| s.take());
    let r = f(&mut sc);
    SCRATCH.with(|s| s.replace(sc));
    r
}

impl Scratch {
    /// `cols` with `len` elements, whatever they hold: callers overwrite all of them.
    fn cols(&mut self, len: usize) -> &mut [f32] {
        self.cols.resize(len, 0.0);
        &mut self.cols
    }
}

/// The phases of x's images `imgs` in `sc.split`'s buffer (its padding reused when the layout
/// is the last one's); give the buffer back with `sc.split = ph.data`.
fn split_in_scratch(x: &[f32], e: Extents, g: ConvGeom, imgs: Range<usize>, sc: &mut Scratch) -> Phases {
    split_reusing(x, e, g, imgs, &mut sc.split, &mut sc.split_layout)
}

/// The phases of x's images `imgs` in `buf`, whose zero padding is that of `layout`'s last
/// value, reused when the layout is the same.
fn split_reusing(
    x: &[f32],
    e: Extents,
    g: ConvGeom,
    imgs: Range<usize>,
    buf: &mut Vec<f32>,
    layout: &mut Option<(usize, usize, usize, usize)>,
) -> Phases {
    let this = (e.h, e.w, g.stride, g.pad);
    if *layout != Some(this) {
        buf.clear();
        *layout = Some(this);
    }
    Phases::split(x, e, g, imgs, std::mem::take(buf))
}

/// cols[(c, kh, kw), (b, oh, ow)] = x[c, b, oh*s + kh - p, ow*s + kw - p] (0 outside), for the
/// images `imgs` only, into `sc.cols`.
fn im2col(x: &[f32], e: Extents, g: ConvGeom, imgs: Range<usize>, sc: &mut Scratch) {
    if covers_input(e, g) {
        // Row (c, t), column i is x[c, i, t]: per channel, the chunk's planes transposed.
        let (hw, m) = (e.h * e.w, imgs.len());
        let cols = sc.cols(e.c * hw * m);
        for c in 0..e.c {
            transpose(&x[(c * e.n + imgs.start) * hw..], hw, m, hw, &mut cols[c * hw * m..], m);
        }
        return;
    }
    let mut ph = split_in_scratch(x, e, g, imgs.clone(), sc);
    let (px, wq) = (e.ho * e.wo, ph.wq);
    let row = imgs.len() * px;
    let cols = sc.cols(e.c * g.k * g.k * row);
    let mut data = std::mem::take(&mut ph.data);
    let span = (e.ho - 1) * wq + e.wo;
    ph.for_each_window(e, g, |r, i, src| {
        window(WindowOp::Copy, e.wo, &mut cols[r * row + i * px..][..px], &mut data[src..src + span], wq);
    });
    sc.split = data;
}

/// Whether the kernel covers the whole unpadded input, so that each image has one output
/// pixel and each input element is in one im2col row: the linear state's 4x4 maps to and
/// from its vector. Its im2col is then a transpose per channel; by windows it was a copy call
/// per element, 0.35 ms of a 0.5 ms forward.
fn covers_input(e: Extents, g: ConvGeom) -> bool {
    g.pad == 0 && g.k == e.h && g.k == e.w
}

/// offsets[i * terms + r]: where image i's window of im2col row r starts in the phases `ph`.
fn window_offsets(ph: &Phases, e: Extents, g: ConvGeom, offsets: &mut Vec<usize>) {
    let terms = e.c * g.k * g.k;
    offsets.resize(ph.n * terms, 0);
    ph.for_each_window(e, g, |r, i, at| offsets[i * terms + r] = at);
}

/// out[p * rows + c] = m[c * ld + j0 + p] for the `cols` columns from j0 of the `rows` rows of
/// `m` (row stride `ld`).
fn transpose_columns(m: &[f32], rows: usize, ld: usize, j0: usize, cols: usize, out: &mut Vec<f32>) {
    out.resize(rows * cols, 0.0);
    transpose(&m[j0..], ld, rows, cols, out, rows);
}

/// dst[j * dst_ld + i] = src[i * src_ld + j] for i < rows, j < cols, in tiles of 16 x 16, so
/// that both sides touch a few cache lines at a time where a row-by-row pass writes each
/// element to another line. Whole tiles go through 8 x 8 blocks of fixed size (vector
/// shuffles): the scalar loop was 1.6% of a training step with AVX2.
fn transpose(src: &[f32], src_ld: usize, rows: usize, cols: usize, dst: &mut [f32], dst_ld: usize) {
    const T: usize = 16;
    for i0 in (0..rows).step_by(T) {
        for j0 in (0..cols).step_by(T) {
            if i0 + T <= rows && j0 + T <= cols {
                // A whole tile through registers: sixteen rows in, sixteen columns out, in
                // blocks of a known size that compile to vector shuffles.
                for bi in (0..T).step_by(8) {
                    for bj in (0..T).step_by(8) {
                        let mut t = [[0f32; 8]; 8];
                        for (r, row) in t.iter_mut().enumerate() {
                            let at = (i0 + bi + r) * src_ld + j0 + bj;
                            row.copy_from_slice(&src[at..at + 8]);
                        }
                        for c in 0..8 {
                            let at = (j0 + bj + c) * dst_ld + i0 + bi;
                            let out: &mut [f32; 8] = (&mut dst[at..at + 8]).try_into().expect("8 floats");
                            *out = t.map(|row| row[c]);
                        }
                    }
                }
                continue;
            }
            for i in i0..(i0 + T).min(rows) {
                for j in j0..(j0 + T).min(cols) {
                    dst[j * dst_ld + i] = src[i * src_ld + j];
                }
            }
        }
    }
}

/// W (cout x cin*k*k) times the im2col matrix of x's images `imgs`, read from their phases
/// where they lie ([`direct`]) and summed in blocks of `kc` terms, into the columns at `out`
/// (row stride `out_rs`): with gemm's block depth for the chunk, the values of im2col then
/// gemm, bit for bit.
///
/// # Safety
/// `kernel` is what [`direct::kernel`] chose for this layer, and `out` is valid for the cout
/// rows of these images' columns, which no other task writes.
#[allow(clippy::too_many_arguments)]
unsafe fn direct_product(
    kernel: direct::Kernel,
    kc: usize,
    x: &[f32],
    e: Extents,
    g: ConvGeom,
    imgs: Range<usize>,
    sc: &mut Scratch,
    w: &[f32],
    cout: usize,
    out: *mut f32,
    out_rs: usize,
) {
    let ph = split_in_scratch(x, e, g, imgs, sc);
    window_offsets(&ph, e, g, &mut sc.offsets);
    // SAFETY: the caller's contract.
    unsafe { direct_product_from(kernel, kc, &ph, e, g, &sc.offsets, w, cout, out, out_rs) };
    sc.split = ph.data;
}

/// [`direct_product`] over the images whose phases `ph` holds, their windows at `offsets`
/// ([`window_offsets`]).
///
/// # Safety
/// As [`direct_product`].
#[allow(clippy::too_many_arguments)]
unsafe fn direct_product_from(
    kernel: direct::Kernel,
    kc: usize,
    ph: &Phases,
    e: Extents,
    g: ConvGeom,
    offsets: &[usize],
    w: &[f32],
    cout: usize,
    out: *mut f32,
    out_rs: usize,
) {
    let (terms, px) = (e.c * g.k * g.k, e.ho * e.wo);
    super::gemm::count_flops(cout * terms * ph.n * px);
    for (i, offsets) in offsets.chunks_exact(terms).enumerate() {
        let win = direct::Windows { data: &ph.data, offsets, ho: e.ho, wo: e.wo, wq: ph.wq };
        // SAFETY: the caller's contract; image i's output columns start i * px along.
        unsafe { direct::forward(kernel, &win, kc, w, cout, out.add(i * px), out_rs) };
    }
}

/// A transposed convolution's output split by stride phase, for its direct product: phase
/// (a, b) of the output, y[c, i, s*u + a, s*v + b], sums the taps (kh, kw) that reach it, each
/// W[:, c, kh, kw]^T times x shifted by (dh, dw), so it is a stride-1 convolution of x with
/// those taps. In im2col + gemm + col2im, each tap's value is gemm's chain over the input
/// channels and col2im adds the taps in order of (kh, kw); here each tap is one block of the
/// direct product's sum (a chain from +0, added to the taps before), in the same order, over x
/// zero-padded by `pad`: a tap that falls off x adds a chain of +0, which changes no sum. So
/// the bits are the same.
struct TransposedPhases {
    /// Per output phase (a * s + b): its taps as (dh, dw) shifts into x, in (kh, kw) order.
    shifts: Vec<Vec<(isize, isize)>>,
    /// Per output phase: its weights, (cout, taps * cin) row-major, tap by tap.
    weights: Vec<Vec<f32>>,
    /// x's zero padding, enough for every shift.
    pad: usize,
}

impl TransposedPhases {
    /// The taps of output phase `a` along one axis: (kernel index, input shift), ascending.
    fn axis_taps(g: ConvGeom, a: usize) -> Vec<(usize, isize)> {
        let s = g.stride as isize;
        (0..g.k)
            .filter_map(|kh| {
                let num = (a + g.pad) as isize - kh as isize;
                (num.rem_euclid(s) == 0).then_some((kh, num.div_euclid(s)))
            })
            .collect()
    }

    /// The phases of a transposed convolution from `h` x `wd` to `ho` x `wo` with weights `w`
    /// (cin, cout, k, k), for a layer [`transposed_kernel`] took (every phase of one size and
    /// number of taps).
    fn new(
        g: ConvGeom,
        (h, wd): (usize, usize),
        (ho, wo): (usize, usize),
        w: &[f32],
        (cin, cout): (usize, usize),
    ) -> Self {
        let s = g.stride;
        assert!(phases_fit(g, ho, wo), "transposed phases of {g:?} to {ho}x{wo} differ in size");
        let (k, (ph, pw)) = (g.k, (ho / s, wo / s));
        let axis: Vec<Vec<(usize, isize)>> = (0..s).map(|a| Self::axis_taps(g, a)).collect();
        // Rows u + d for u < ph (and columns v + d for v < pw) must lie in x padded by `pad`.
        let mut pad = 0isize;
        for &(_, d) in axis.iter().flatten() {
            pad = pad.max(-d).max(ph as isize - 1 + d - (h as isize - 1)).max(pw as isize - 1 + d - (wd as isize - 1));
        }
        let (mut shifts, mut weights) = (Vec::new(), Vec::new());
        for a in 0..s {
            for b in 0..s {
                let taps: Vec<(usize, usize, isize, isize)> = axis[a]
                    .iter()
                    .flat_map(|&(kh, dh)| axis[b].iter().map(move |&(kw, dw)| (kh, kw, dh, dw)))
                    .collect();
                let terms = taps.len() * cin;
                let mut wp = vec![0f32; cout * terms];
                for c in 0..cout {
                    for (j, &(kh, kw, _, _)) in taps.iter().enumerate() {
                        for ci in 0..cin {
                            wp[c * terms + j * cin + ci] = w[((ci * cout + c) * k + kh) * k + kw];
                        }
                    }
                }
                shifts.push(taps.iter().map(|&(_, _, dh, dw)| (dh, dw)).collect());
                weights.push(wp);
            }
        }
        TransposedPhases { shifts, weights, pad: pad as usize }
    }
}

/// Whether every output phase of a transposed convolution to `ho` x `wo` has the same size and
/// number of taps.
fn phases_fit(g: ConvGeom, ho: usize, wo: usize) -> bool {
    g.k.is_multiple_of(g.stride) && ho.is_multiple_of(g.stride) && wo.is_multiple_of(g.stride)
}

/// The kernel a transposed convolution from `cin` to `cout` channels, output `ho` x `wo`,
/// takes directly by phase ([`TransposedPhases`]), if any: its phases must fit, their rows fill
/// vectors ([`direct::kernel`]), and gemm's block depth for the product it replaces on each
/// chunk of `groups` (cout*k*k rows of `cin` terms, `px` columns an image) must hold all input
/// channels, so that gemm sums each tap in one chain, as the direct product does.
fn transposed_kernel(
    isa: Isa,
    g: ConvGeom,
    (cin, cout): (usize, usize),
    (ho, wo): (usize, usize),
    groups: &[Vec<Range<usize>>],
    px: usize,
) -> Option<direct::Kernel> {
    // The product gemm would run has cout*k*k rows; two or more, and more than two terms.
    let rows = cout * g.k * g.k;
    transposed_fits(isa, g, (cin, cout), (ho, wo), groups, px)
        .then(|| direct::kernel(isa, ho / g.stride, wo / g.stride, rows, cin))
        .flatten()
}

/// Whether a transposed convolution's product by phase gives gemm then col2im's values and
/// does not spend most of its time on padding ([`transposed_kernel`] without the kernel).
fn transposed_fits(
    isa: Isa,
    g: ConvGeom,
    (cin, cout): (usize, usize),
    (ho, wo): (usize, usize),
    groups: &[Vec<Range<usize>>],
    px: usize,
) -> bool {
    let rows = cout * g.k * g.k;
    let depth_holds = |imgs: &Range<usize>| direct::gemm_depth(isa, imgs.len() * px, rows, cin) >= cin;
    phases_fit(g, ho, wo)
        && meets_input(g, g.out(ho), ho)
        && meets_input(g, g.out(wo), wo)
        && groups.iter().flatten().all(depth_holds)
}

/// Whether at least half of the multiply-adds of a transposed convolution's phases along one
/// axis (input `h`, output `ho`) meet the input rather than its zero padding: each output
/// sums k / s taps, of which those off the input multiply zeros. The linear state's 4x4 map
/// from its 1x1 vector (and its 4x4 convolution's input gradient) meets it in one tap of 4 a
/// side, a sixteenth of the work: the direct product took five times gemm's.
fn meets_input(g: ConvGeom, h: usize, ho: usize) -> bool {
    let on_input = (0..h)
        .flat_map(|i| (0..g.k).map(move |t| (i * g.stride + t) as isize - g.pad as isize))
        .filter(|&o| (0..ho as isize).contains(&o))
        .count();
    2 * on_input >= ho * (g.k / g.stride)
}

/// conv_transpose(x, w) for x's images `imgs`, read from x's zero-padded planes where they lie
/// ([`TransposedPhases`]): each output phase by the direct product, into `sc.cols`, then
/// interleaved into the images' planes of `y` (cout, n, ho, wo), or added to them
/// (`accumulate`, as col2im adds a convolution's input gradient to what it holds).
///
/// # Safety
/// `set` is what [`transposed_kernel`] chose for this layer (or another kernel that suits its
/// phases and that the CPU runs), and no other task writes these images of `y`.
#[allow(clippy::too_many_arguments)]
unsafe fn direct_transposed_product(
    set: direct::Kernel,
    x: &[f32],
    ex: Extents,
    phases: &TransposedPhases,
    cout: usize,
    s: usize,
    imgs: Range<usize>,
    sc: &mut Scratch,
    y: &SharedMut<'_>,
    (ho, wo): (usize, usize),
    accumulate: bool,
) {
    let (cin, m) = (ex.c, imgs.len());
    let ph = split_reusing(x, ex, ConvGeom::new(1, 1, phases.pad), imgs.clone(), &mut sc.padded, &mut sc.padded_layout);
    let (pad, wq) = (phases.pad as isize, ph.wq);
    let (hp, wp) = (ho / s, wo / s);
    let ppx = hp * wp;
    let tmp = sc.cols(cout * m * ho * wo).as_mut_ptr();
    for (p, (shifts, w)) in phases.shifts.iter().zip(&phases.weights).enumerate() {
        let terms = shifts.len() * cin;
        sc.offsets.resize(m * terms, 0);
        for i in 0..m {
            for (j, &(dh, dw)) in shifts.iter().enumerate() {
                let at = ((pad + dh) * wq as isize + pad + dw) as usize;
                for ci in 0..cin {
                    sc.offsets[i * terms + j * cin + ci] = ph.plane_at(ci, i, 0, 0) + at;
                }
            }
        }
        super::gemm::count_flops(cout * terms * m * ppx);
        let out = tmp.wrapping_add(p * cout * m * ppx);
        for (i, offsets) in sc.offsets.chunks_exact(terms).enumerate() {
            let win = direct::Windows { data: &ph.data, offsets, ho: hp, wo: wp, wq };
            // SAFETY: the caller's contract; phase p's rows of image i lie in `cols`, which
            // holds s*s phases of cout x m x ppx.
            unsafe { direct::forward(set, &win, cin, w, cout, out.add(i * ppx), m * ppx) };
        }
    }
    let cols = &sc.cols[..cout * m * ho * wo];
    let set = super::isa::isa();
    for c in 0..cout {
        for i in 0..m {
            // SAFETY: this task alone writes the images `imgs`.
            let plane = unsafe { image_plane(y, c, imgs.start + i, ex.n, ho * wo) };
            let at = OutputPhases { s, wp, phase_len: cout * m * ppx, base: (c * m + i) * ppx };
            interleave_phases(set, plane, cols, at, accumulate);
        }
    }
    sc.padded = ph.data;
}

/// Where one output plane's phases lie in a direct transposed product's `cols`: phase
/// (a, b)'s row u at (a * s + b) * phase_len + base + u * wp.
#[derive(Clone, Copy)]
struct OutputPhases {
    s: usize,
    wp: usize,
    phase_len: usize,
    base: usize,
}

super::isa::vectorized_fn! {
    /// [`interleave_phases_loops`] at the width of `set`.
    fn interleave_phases = interleave_phases_loops(plane: &mut [f32], cols: &[f32], at: OutputPhases, accumulate: bool)
}

/// Writes (or, with `accumulate`, adds) an output plane's phases into it, interleaved: output
/// row oh = s * u + a takes row u of phases (a, 0..s), element by element in turn. Rows of
/// a known width become vector shuffles; a general loop per row was a third of the direct
/// transposed product's time outside its kernel.
#[inline(always)]
fn interleave_phases_loops(plane: &mut [f32], cols: &[f32], at: OutputPhases, accumulate: bool) {
    match (at.s, at.wp, accumulate) {
        (1, _, false) => plane.copy_from_slice(&cols[at.base..][..plane.len()]),
        (1, _, true) => plane.iter_mut().zip(&cols[at.base..]).for_each(|(d, v)| *d += v),
        (2, 4, false) => interleave_rows::<4, false>(plane, cols, at),
        (2, 4, true) => interleave_rows::<4, true>(plane, cols, at),
        (2, 8, false) => interleave_rows::<8, false>(plane, cols, at),
        (2, 8, true) => interleave_rows::<8, true>(plane, cols, at),
        (2, 16, false) => interleave_rows::<16, false>(plane, cols, at),
        (2, 16, true) => interleave_rows::<16, true>(plane, cols, at),
        (2, 32, false) => interleave_rows::<32, false>(plane, cols, at),
        (2, 32, true) => interleave_rows::<32, true>(plane, cols, at),
        (s, wp, _) => {
            for (oh, row) in plane.chunks_exact_mut(s * wp).enumerate() {
                let (a, u) = (oh % s, oh / s);
                for b in 0..s {
                    let part = &cols[(a * s + b) * at.phase_len + at.base + u * wp..][..wp];
                    let dst = row[b..].iter_mut().step_by(s).zip(part);
                    if accumulate {
                        dst.for_each(|(d, v)| *d += v);
                    } else {
                        dst.for_each(|(d, v)| *d = *v);
                    }
                }
            }
        }
    }
}

/// [`interleave_phases_loops`] for stride 2 and phase rows of `WP`.
#[inline(always)]
fn interleave_rows<const WP: usize, const ACCUMULATE: bool>(plane: &mut [f32], cols: &[f32], at: OutputPhases) {
    for (oh, row) in plane.chunks_exact_mut(2 * WP).enumerate() {
        let (a, u) = (oh % 2, oh / 2);
        let part = |b: usize| -> &[f32; WP] {
            cols[(a * 2 + b) * at.phase_len + at.base + u * WP..][..WP].try_into().unwrap()
        };
        let (p0, p1) = (part(0), part(1));
        for ((pair, v0), v1) in row.chunks_exact_mut(2).zip(p0).zip(p1) {
            if ACCUMULATE {
                pair[0] += v0;
                pair[1] += v1;
            } else {
                pair[0] = *v0;
                pair[1] = *v1;
            }
        }
    }
}

/// The adjoint of im2col for the images `imgs`, with `sc.cols` as cols:
/// x[c, b, ih, iw] += cols[(c, kh, kw), (b, oh, ow)].
fn col2im(e: Extents, g: ConvGeom, imgs: Range<usize>, sc: &mut Scratch, x: SharedMut<'_>) {
    if covers_input(e, g) {
        // The transpose of im2col's, added; each element takes one term, added to zero first
        // as the accumulating phases do (so that -0.0 arrives as +0.0, with the same bits).
        let (hw, m) = (e.h * e.w, imgs.len());
        sc.acc.resize(m * hw, 0.0);
        for c in 0..e.c {
            transpose(&sc.cols[c * hw * m..], m, hw, m, &mut sc.acc, hw);
            // SAFETY: this task alone owns the images `imgs`, whose planes of channel c follow
            // one another.
            let planes = unsafe { x.part((c * e.n + imgs.start) * hw, m * hw) };
            planes.iter_mut().zip(&sc.acc).for_each(|(d, v)| *d += 0.0 + v);
        }
        return;
    }
    let mut ph = Phases::in_buffer(e, g, imgs.len(), std::mem::take(&mut sc.acc), true);
    let (px, wq) = (e.ho * e.wo, ph.wq);
    let row = imgs.len() * px;
    let mut data = std::mem::take(&mut ph.data);
    let span = (e.ho - 1) * wq + e.wo;
    let cols = &mut sc.cols;
    ph.for_each_window(e, g, |r, i, dst| {
        window(WindowOp::Add, e.wo, &mut cols[r * row + i * px..][..px], &mut data[dst..dst + span], wq);
    });
    ph.data = data;
    ph.add_into(e, g, imgs, x);
    sc.acc = ph.data;
}

/// Adds the per-group partial weight gradients into `dw`, in group order.
fn add_partials(dw: &mut [f32], partials: Vec<Vec<f32>>) {
    for p in partials {
        super::ops::add_into(dw, &p);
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

/// What a convolution does to its product before it is done: act(affine(z + bias)), per
/// output channel. Applied to each chunk's outputs as soon as they are final, while they are
/// still in cache, instead of in a pass over the whole output after (with the same arithmetic
/// per element, so the same bits).
#[derive(Clone, Copy)]
struct Epilogue<'a> {
    bias: &'a [f32],
    affine: Option<&'a ChannelAffine>,
    act: Act,
}

impl Epilogue<'_> {
    /// Applies it to elements `start..start + len` of each of the `channels` planes of
    /// `plane_len` in `y`.
    fn apply(&self, y: &SharedMut<'_>, channels: usize, plane_len: usize, start: usize, len: usize) {
        for c in 0..channels {
            // SAFETY: the caller's task alone owns these elements of every channel.
            let run = unsafe { y.part(c * plane_len + start, len) };
            bias_affine_act_channel(run, c, Some(self.bias), self.affine, self.act);
        }
    }
}

/// conv(x, w) then `ep`, (Cout, N, Ho, Wo) as a flat buffer. Each task writes the output
/// columns of its own images.
fn conv2d_product(x: &T4, w: &T4, g: ConvGeom, ep: Epilogue<'_>) -> (Vec<f32>, [usize; 4]) {
    let [cin, n, h, wd] = dims(x);
    let [cout, wcin, k, k2] = dims(w);
    assert!(wcin == cin && k == g.k && k2 == g.k, "conv2d: weight {:?} for input {:?} and {g:?}", dims(w), dims(x));
    let (ho, wo) = (g.out(h), g.out(wd));
    if g.pointwise() {
        // The input is already its own im2col matrix.
        // One product for the whole batch, so the output pass is the shared (parallel) one.
        let mut y = matmul_new(cout, n * h * wd, cin, data(w), false, data(x), false);
        bias_affine_act(&mut y, Some(ep.bias), ep.affine, n * h * wd, ep.act);
        return (y, [cout, n, h, wd]);
    }
    let e = Extents { c: cin, n, h, w: wd, ho, wo };
    let (px, npx, ckk) = (ho * wo, n * ho * wo, cin * k * k);
    let groups = image_groups(n, ckk * px);
    let isa = super::isa::isa();
    let direct = direct::kernel(isa, ho, wo, cout, ckk);
    let mut y: Vec<f32> = Vec::with_capacity(cout * npx);
    // SAFETY: y's capacity holds cout * npx elements, and the tasks write each once (below).
    let out = unsafe { SharedMut::from_raw(y.as_mut_ptr(), cout * npx) };
    each_group(&groups, cout * npx * ckk, |chunks| {
        with_scratch(|sc| {
            for imgs in chunks {
                let (j0, nc) = (imgs.start * px, imgs.len() * px);
                let dst = columns(&out, cout, npx, j0, nc);
                if let Some(set) = direct {
                    let kc = direct::gemm_depth(isa, nc, cout, ckk);
                    // SAFETY: the kernel set suits the layer; each task writes the output
                    // columns of its own images only.
                    unsafe { direct_product(set, kc, data(x), e, g, imgs.clone(), sc, data(w), cout, dst, npx) };
                } else {
                    im2col(data(x), e, g, imgs.clone(), sc);
                    let (wm, cm) = (Strided::rows(data(w), cout, ckk), Strided::rows(&sc.cols, ckk, nc));
                    // SAFETY: each task writes the output columns of its own images only.
                    unsafe { matmul_serial(cout, nc, ckk, wm, cm, dst, npx, false) };
                }
                ep.apply(&out, cout, npx, j0, nc);
            }
        })
    });
    // SAFETY: the chunks cover every image, so the products wrote all cout * npx elements
    // (a product without accumulation reads none of them first).
    unsafe { y.set_len(cout * npx) };
    (y, [cout, n, ho, wo])
}

/// How [`conv2d`]'s forward product runs for `cin` -> `cout` channels, geometry `g` and `ho`
/// output rows of `wo` on this CPU, for `fisx bench --ops`: straight from the input's phases
/// ([`direct`]) or through im2col and gemm.
pub fn forward_path(cin: usize, cout: usize, g: ConvGeom, ho: usize, wo: usize) -> String {
    if g.pointwise() {
        return "gemm".into();
    }
    match direct::kernel(super::isa::isa(), ho, wo, cout, cin * g.k * g.k) {
        Some(k) => format!("direct, {}", k.describe()),
        None => "im2col + gemm".into(),
    }
}

/// The lanes of the direct weight gradient for a convolution to `cout` channels over `ckk`
/// im2col rows and output rows of `wo`, chunked into `groups` of images of `px` pixels, if it
/// takes the layer on this CPU ([`direct::weight_grad_lanes`]).
fn weight_grad_lanes(cout: usize, ckk: usize, wo: usize, groups: &[Vec<Range<usize>>], px: usize) -> Option<usize> {
    let pixels: Vec<usize> = groups.iter().flatten().map(|imgs| imgs.len() * px).collect();
    direct::weight_grad_lanes(super::isa::isa(), cout, ckk, wo, &pixels, ABT_MIN_K)
}

/// dW += A cols^T for one chunk: A is columns `cols` of the `rows` rows of `a` (row stride
/// `ld`; dZ's channels, or a transposed convolution's input channels), cols the im2col rows
/// that `win` gives of the chunk's `images`, read where they lie. By the direct weight gradient
/// on `lanes` (A transposed into `dzt` first, dW held transposed: terms rows of `rows`), or
/// else by the A B^T product over the windows ([`abt_reads_windows`]; dW `rows` rows of terms).
fn weight_grad_over_windows(
    lanes: Option<usize>,
    (a, rows, ld): (&[f32], usize, usize),
    cols: Range<usize>,
    win: &direct::Windows<'_>,
    images: usize,
    dzt: &mut Vec<f32>,
    dw: &mut [f32],
) {
    let (j0, nc) = (cols.start, cols.len());
    let terms = win.offsets.len() / images.max(1);
    match lanes {
        Some(lanes) => {
            transpose_columns(a, rows, ld, j0, nc, dzt);
            super::gemm::count_flops(rows * terms * nc);
            // SAFETY: weight_grad_lanes chose the lanes; the windows lie in the phases, dzt
            // holds the chunk's nc rows of `rows`, dw terms rows of `rows`.
            unsafe { direct::weight_grad(lanes, win, images, dzt, rows, dw) };
        }
        None => matmul_abt_windows(rows, &a[j0..], ld, win, images, dw, terms),
    }
}

/// How [`conv2d`]'s weight gradient runs for `cin` -> `cout` channels over `n` images of `h` x
/// `w` on this CPU, for `fisx bench --ops`: straight from the input's phases ([`direct`]),
/// through the A B^T product reading its rows from the phases' windows, or through im2col
/// and that product.
pub fn weight_grad_path(cin: usize, cout: usize, g: ConvGeom, n: usize, h: usize, w: usize) -> &'static str {
    let (ho, wo) = (g.out(h), g.out(w));
    let ckk = cin * g.k * g.k;
    let groups = image_groups(n, ckk * ho * wo);
    if g.pointwise() {
        // The input is its own im2col matrix.
        return "product";
    }
    if weight_grad_lanes(cout, ckk, wo, &groups, ho * wo).is_some() {
        return "direct";
    }
    over_windows_path(cout, &groups, ho * wo, wo)
}

/// How a weight gradient's product of `m` rows takes chunks of images of `px` pixels in rows
/// of `wo`: reading its rows from the windows ([`abt_reads_windows`]) or from im2col.
fn over_windows_path(m: usize, groups: &[Vec<Range<usize>>], px: usize, wo: usize) -> &'static str {
    let over_windows: Vec<bool> =
        groups.iter().flatten().map(|imgs| abt_reads_windows(m, imgs.len() * px, wo)).collect();
    match (over_windows.iter().all(|&b| b), over_windows.iter().any(|&b| b)) {
        (true, _) => "product over windows",
        (false, true) => "product over windows or im2col",
        (false, false) => "im2col + product",
    }
}

/// How [`conv2d`]'s input gradient runs for `cin` -> `cout` channels over `n` images of `h`
/// x `w` on this CPU, for `fisx bench --ops`: by the direct transposed product, by phase, or
/// through the product and col2im.
pub fn input_grad_path(cin: usize, cout: usize, g: ConvGeom, n: usize, h: usize, w: usize) -> String {
    let (ho, wo) = (g.out(h), g.out(w));
    let px = ho * wo;
    let groups = image_groups(n, cin * g.k * g.k * px);
    if g.pointwise() {
        return "product".into();
    }
    match transposed_kernel(super::isa::isa(), g, (cout, cin), (h, w), &groups, px) {
        Some(k) => format!("direct by phase, {}", k.describe()),
        None => "product + col2im".into(),
    }
}

/// act(affine(conv(x, w) + b)) without a tape: an eval-mode BatchNorm (`affine`, see
/// [`super::norm::running_affine`]) folded into the convolution's output pass. The values of
/// [`conv2d`] then [`super::norm::batch_norm`] with running statistics, bit for bit, with one
/// pass over the output and one buffer where those take two.
pub fn conv2d_affine(x: &T4, w: &T4, b: &T4, g: ConvGeom, affine: &ChannelAffine, act: Act) -> T4 {
    let (y, d) = conv2d_product(x, w, g, Epilogue { bias: data(b), affine: Some(affine), act });
    tensor(x.device(), y, d)
}

/// y = act(conv(x, w) + b). `x` is (Cin, N, H, W), `w` (Cout, Cin, K, K) as PyTorch stores it,
/// `b` (Cout, 1, 1, 1). With `input_grad` false the backward skips dL/dx (first layers,
/// whose input is data).
pub fn conv2d<T: Tape<f32, Cpu>>(x: T4<T>, w: &T4, b: &T4, g: ConvGeom, act: Act, input_grad: bool) -> T4<T> {
    let (x, mut tape) = split(x);
    let (y, [cout, n, ho, wo]) = conv2d_product(&x, w, g, Epilogue { bias: data(b), affine: None, act });
    if g.pointwise() {
        return pointwise_conv(x, tape, w, b, y, act, input_grad);
    }
    let [cin, _, h, wd] = dims(&x);
    let k = g.k;
    let e = Extents { c: cin, n, h, w: wd, ho, wo };
    let (px, npx, ckk) = (ho * wo, n * ho * wo, cin * k * k);
    let groups = image_groups(n, ckk * px);
    let y = tensor(x.device(), y, [cout, n, ho, wo]);
    if T::OWNS_TAPE {
        let (w, b, y) = (w.clone(), b.clone(), y.clone());
        tape.add_backward_op(move |grads| {
            let dz = output_grad(grads, &y, &b, act, npx);
            // dX is the transposed convolution of dZ with W (its (cout, cin, k, k) is the
            // transposed convolution's (in, out, k, k)): directly by phase where it can be.
            let dx_direct = input_grad
                .then(|| transposed_kernel(super::isa::isa(), g, (cout, cin), (h, wd), &groups, px))
                .flatten()
                .map(|set| (set, TransposedPhases::new(g, (ho, wo), (h, wd), data(&w), (cout, cin))));
            // Added to the gradient x has, or written where it has none and the direct product
            // writes every element (col2im only adds).
            let dx_len = cin * n * h * wd;
            let prior = if input_grad { remove_grad(grads, &x) } else { None };
            let accumulate = prior.is_some() || dx_direct.is_none();
            let mut dx = input_grad.then(|| match prior {
                Some(prior) => prior,
                None if accumulate => vec![0f32; dx_len],
                None => Vec::with_capacity(dx_len),
            });
            // SAFETY: the buffer's capacity holds dx_len elements; the tasks write or add to
            // each before it is read (below).
            let dx_out = dx.as_mut().map(|v| unsafe { SharedMut::from_raw(v.as_mut_ptr(), dx_len) });
            let ez = Extents { c: cout, n, h: ho, w: wo, ho, wo };
            // dW straight from x's phases where the kernels take the layer, else from im2col.
            let dw_lanes = weight_grad_lanes(cout, ckk, wo, &groups, px);
            // Per group: dW += dZ cols^T over its images, and dX += col2im(W^T dZ).
            let partials = each_group(&groups, 2 * cout * npx * ckk, |chunks| {
                // Transposed (ckk x cout) on the direct path, until the group's last chunk.
                let mut dw = vec![0f32; cout * ckk];
                with_scratch(|sc| {
                    for imgs in chunks {
                        let (j0, nc) = (imgs.start * px, imgs.len() * px);
                        if dw_lanes.is_some() || abt_reads_windows(cout, nc, wo) {
                            let ph = split_in_scratch(data(&x), e, g, imgs.clone(), sc);
                            window_offsets(&ph, e, g, &mut sc.offsets);
                            let win =
                                direct::Windows { data: &ph.data, offsets: &sc.offsets, ho: e.ho, wo: e.wo, wq: ph.wq };
                            let a = (&dz[..], cout, npx);
                            weight_grad_over_windows(dw_lanes, a, j0..j0 + nc, &win, imgs.len(), &mut sc.dzt, &mut dw);
                            sc.split = ph.data;
                        } else {
                            im2col(data(&x), e, g, imgs.clone(), sc);
                            matmul_abt_into(cout, ckk, nc, &dz[j0..], npx, &sc.cols, nc, &mut dw, ckk);
                        }
                        let dzm = Strided::columns(&dz, cout, npx, j0, nc);
                        if let (Some(dx_out), Some((set, phases))) = (dx_out, &dx_direct) {
                            // SAFETY: the kernel set suits the layer; this task owns the dX of
                            // its images.
                            unsafe {
                                direct_transposed_product(
                                    *set,
                                    &dz,
                                    ez,
                                    phases,
                                    cin,
                                    g.stride,
                                    imgs.clone(),
                                    sc,
                                    &dx_out,
                                    (h, wd),
                                    accumulate,
                                )
                            };
                        } else if let Some(dx_out) = dx_out {
                            // dcols = W^T dZ, in place of the columns (no longer needed).
                            let wt = Strided::rows(data(&w), cout, ckk).t();
                            let dcols = sc.cols(ckk * nc).as_mut_ptr();
                            // SAFETY: the columns buffer holds ckk x nc elements, all written.
                            unsafe { matmul_serial(ckk, nc, cout, wt, dzm, dcols, nc, false) };
                            col2im(e, g, imgs.clone(), sc, dx_out);
                        }
                    }
                });
                if dw_lanes.is_some() {
                    let mut out = vec![0f32; cout * ckk];
                    transpose(&dw, cout, ckk, cout, &mut out, ckk);
                    dw = out;
                }
                dw
            });
            add_partials(grad_mut(grads, &w), partials);
            if let Some(mut dx) = dx {
                // SAFETY: every element was written (the direct product) or was initialised.
                unsafe { dx.set_len(dx_len) };
                grads.insert(&x, dx);
            }
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// A 1x1 convolution's backward, given its output `y` (the input is already its own im2col
/// matrix, so [`conv2d_product`] is one matrix product).
fn pointwise_conv<T: Tape<f32, Cpu>>(
    x: T4,
    mut tape: T,
    w: &T4,
    b: &T4,
    y: Vec<f32>,
    act: Act,
    input_grad: bool,
) -> T4<T> {
    let [cin, n, h, wd] = dims(&x);
    let cout = dims(w)[0];
    let npx = n * h * wd;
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

/// conv_transpose(x, w) then `ep`, (Cout, N, Ho, Wo) as a flat buffer.
fn conv_transpose2d_product(x: &T4, w: &T4, g: ConvGeom, ep: Epilogue<'_>) -> (Vec<f32>, [usize; 4]) {
    let [cin, n, h, wd] = dims(x);
    let [wcin, cout, k, k2] = dims(w);
    assert!(wcin == cin && k == g.k && k2 == g.k, "conv_transpose2d: weight {:?} for input {:?}", dims(w), dims(x));
    let (ho, wo) = (g.transposed_out(h), g.transposed_out(wd));
    // The transposed conv is the adjoint of the conv from y's extents to x's.
    let e = Extents { c: cout, n, h: ho, w: wo, ho: h, wo: wd };
    assert_eq!((g.out(ho), g.out(wo)), (h, wd), "conv_transpose2d: geometry does not invert");
    let (px, nin, ckk) = (h * wd, n * h * wd, cout * k * k);
    let groups = image_groups(n, ckk * px);
    let direct = transposed_kernel(super::isa::isa(), g, (cin, cout), (ho, wo), &groups, px)
        .map(|set| (set, TransposedPhases::new(g, (h, wd), (ho, wo), data(w), (cin, cout))));
    // The direct product writes every output once; col2im adds into zeros.
    let mut y = if direct.is_some() { Vec::with_capacity(cout * n * ho * wo) } else { vec![0f32; cout * n * ho * wo] };
    // SAFETY: y's capacity holds cout * n * ho * wo elements; the tasks write each (below).
    let out = unsafe { SharedMut::from_raw(y.as_mut_ptr(), cout * n * ho * wo) };
    let ex = Extents { c: cin, n, h, w: wd, ho: h, wo: wd };
    // Per chunk of images: cols = W^T x, scattered into the output by col2im, or the direct
    // product of each output phase.
    each_group(&groups, cout * nin * ckk, |chunks| {
        with_scratch(|sc| {
            for imgs in chunks {
                if let Some((set, phases)) = &direct {
                    // SAFETY: the kernel set suits the layer; each task writes its own images.
                    unsafe {
                        direct_transposed_product(
                            *set,
                            data(x),
                            ex,
                            phases,
                            cout,
                            g.stride,
                            imgs.clone(),
                            sc,
                            &out,
                            (ho, wo),
                            false,
                        )
                    };
                } else {
                    let (j0, nc) = (imgs.start * px, imgs.len() * px);
                    let (wt, xm) = (Strided::rows(data(w), cin, ckk).t(), Strided::columns(data(x), cin, nin, j0, nc));
                    let cols = sc.cols(ckk * nc).as_mut_ptr();
                    // SAFETY: the columns buffer holds ckk x nc elements, all of which the product writes.
                    unsafe { matmul_serial(ckk, nc, cin, wt, xm, cols, nc, false) };
                    col2im(e, g, imgs.clone(), sc, out);
                }
                // The chunk's images are final: each is the plane of one image in every channel.
                let plane = ho * wo;
                ep.apply(&out, cout, n * plane, imgs.start * plane, imgs.len() * plane);
            }
        })
    });
    // SAFETY: zeroed, or the chunks cover every image and the direct product wrote all of
    // their outputs.
    unsafe { y.set_len(cout * n * ho * wo) };
    (y, [cout, n, ho, wo])
}

/// How [`conv_transpose2d`]'s forward product runs for `cin` -> `cout` channels over `n`
/// images of `h` x `w`, geometry `g`, on this CPU, for `fisx bench --ops`.
pub fn transposed_forward_path(cin: usize, cout: usize, g: ConvGeom, n: usize, h: usize, w: usize) -> String {
    let (ho, wo) = (g.transposed_out(h), g.transposed_out(w));
    let px = h * w;
    let groups = image_groups(n, cout * g.k * g.k * px);
    match transposed_kernel(super::isa::isa(), g, (cin, cout), (ho, wo), &groups, px) {
        Some(k) => format!("direct by phase, {}", k.describe()),
        None => "im2col + gemm".into(),
    }
}

/// How [`conv_transpose2d`]'s backward runs on kernel set `isa` for `cin` input channels
/// (of `h` x `w`), `ckk` = cout * k * k im2col rows of dZ and these chunks: dX, the
/// convolution of dZ with W, by the direct product from dZ's phases where x has no gradient
/// yet (`accumulate` false: the direct product writes, gemm can add), and with it dW from the
/// same phases, by the direct weight gradient where it takes the layer (its lanes) or else by
/// the product reading the windows where it takes a chunk ([`abt_reads_windows`]); otherwise
/// both from im2col(dZ).
fn transposed_backward_plan(
    isa: Isa,
    cin: usize,
    ckk: usize,
    (h, w): (usize, usize),
    groups: &[Vec<Range<usize>>],
    px: usize,
    accumulate: bool,
) -> (Option<direct::Kernel>, Option<usize>) {
    let dx = (!accumulate).then(|| direct::kernel(isa, h, w, cin, ckk)).flatten();
    (dx, dx.and(weight_grad_lanes(cin, ckk, w, groups, px)))
}

/// How [`conv_transpose2d`]'s backward runs for `cin` -> `cout` channels over `n` images of
/// `h` x `w` (where x has no other gradient) on this CPU, for `fisx bench --ops`: (dX, dW).
pub fn transposed_backward_path(
    cin: usize,
    cout: usize,
    g: ConvGeom,
    n: usize,
    h: usize,
    w: usize,
) -> (String, &'static str) {
    let ckk = cout * g.k * g.k;
    let groups = image_groups(n, ckk * h * w);
    match transposed_backward_plan(super::isa::isa(), cin, ckk, (h, w), &groups, h * w, false) {
        (Some(k), Some(_)) => (format!("direct, {}", k.describe()), "direct"),
        (Some(k), None) => (format!("direct, {}", k.describe()), over_windows_path(cin, &groups, h * w, w)),
        (None, _) => ("im2col + product".into(), "im2col + product"),
    }
}

/// act(affine(conv_transpose(x, w) + b)) without a tape: an eval-mode BatchNorm folded into
/// the output pass, as [`conv2d_affine`].
pub fn conv_transpose2d_affine(x: &T4, w: &T4, b: &T4, g: ConvGeom, affine: &ChannelAffine, act: Act) -> T4 {
    let (y, d) = conv_transpose2d_product(x, w, g, Epilogue { bias: data(b), affine: Some(affine), act });
    tensor(x.device(), y, d)
}

/// y = act(conv_transpose(x, w) + b). `x` is (Cin, N, H, W), `w` (Cin, Cout, K, K) as PyTorch
/// stores it; the output is (Cout, N, (H-1)s - 2p + K, ...).
pub fn conv_transpose2d<T: Tape<f32, Cpu>>(x: T4<T>, w: &T4, b: &T4, g: ConvGeom, act: Act) -> T4<T> {
    let (x, mut tape) = split(x);
    let (y, [cout, n, ho, wo]) = conv_transpose2d_product(&x, w, g, Epilogue { bias: data(b), affine: None, act });
    let [cin, _, h, wd] = dims(&x);
    let k = g.k;
    let e = Extents { c: cout, n, h: ho, w: wo, ho: h, wo: wd };
    let (px, nin, ckk) = (h * wd, n * h * wd, cout * k * k);
    let groups = image_groups(n, ckk * px);
    let y = tensor(x.device(), y, [cout, n, ho, wo]);
    if T::OWNS_TAPE {
        let (w, b, y) = (w.clone(), b.clone(), y.clone());
        tape.add_backward_op(move |grads| {
            let dz = output_grad(grads, &y, &b, act, n * ho * wo);
            // Added to the gradient x has, or written by the products where it has none.
            let prior = remove_grad(grads, &x);
            let accumulate = prior.is_some();
            let mut dx: Vec<f32> = prior.unwrap_or_else(|| Vec::with_capacity(cin * nin));
            // SAFETY: the capacity holds cin * nin elements; the chunks' products write or
            // add to every one of them.
            let dx_out = unsafe { SharedMut::from_raw(dx.as_mut_ptr(), cin * nin) };
            // dW is transposed on the direct path until the group's last chunk, as in conv2d.
            let isa = super::isa::isa();
            let (dx_direct, dw_lanes) = transposed_backward_plan(isa, cin, ckk, (h, wd), &groups, px, accumulate);
            // Per group, over its images: dX += W cols and dW += x cols^T, where cols =
            // im2col(dZ).
            let partials = each_group(&groups, 2 * cout * nin * ckk, |chunks| {
                let mut dw = vec![0f32; cin * ckk];
                with_scratch(|sc| {
                    for imgs in chunks {
                        let (j0, nc) = (imgs.start * px, imgs.len() * px);
                        let dst = columns(&dx_out, cin, nin, j0, nc);
                        match dx_direct {
                            // Both products read the columns where they lie, in dZ's phases.
                            Some(kernel) if dw_lanes.is_some() || abt_reads_windows(cin, nc, wd) => {
                                let ph = split_in_scratch(&dz, e, g, imgs.clone(), sc);
                                window_offsets(&ph, e, g, &mut sc.offsets);
                                let kc = direct::gemm_depth(isa, nc, cin, ckk);
                                // SAFETY: the kernel suits the layer; this task owns the dX
                                // columns of its images.
                                unsafe {
                                    direct_product_from(kernel, kc, &ph, e, g, &sc.offsets, data(&w), cin, dst, nin)
                                };
                                let win =
                                    direct::Windows { data: &ph.data, offsets: &sc.offsets, ho: h, wo: wd, wq: ph.wq };
                                let a = (data(&x), cin, nin);
                                weight_grad_over_windows(
                                    dw_lanes,
                                    a,
                                    j0..j0 + nc,
                                    &win,
                                    imgs.len(),
                                    &mut sc.dzt,
                                    &mut dw,
                                );
                                sc.split = ph.data;
                            }
                            _ => {
                                im2col(&dz, e, g, imgs.clone(), sc);
                                let (colsm, wm) = (Strided::rows(&sc.cols, ckk, nc), Strided::rows(data(&w), cin, ckk));
                                // SAFETY: this task owns the dX columns of its images.
                                unsafe { matmul_serial(cin, nc, ckk, wm, colsm, dst, nin, accumulate) };
                                matmul_abt_into(cin, ckk, nc, &data(&x)[j0..], nin, &sc.cols, nc, &mut dw, ckk);
                            }
                        }
                    }
                });
                if dw_lanes.is_some() {
                    let mut out = vec![0f32; cin * ckk];
                    transpose(&dw, cin, ckk, cin, &mut out, ckk);
                    dw = out;
                }
                dw
            });
            add_partials(grad_mut(grads, &w), partials);
            // SAFETY: every element was written or was initialised.
            unsafe { dx.set_len(cin * nin) };
            grads.insert(&x, dx);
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
mod tests {
    use super::*;
    use rand::{rngs::StdRng, Rng, SeedableRng};

    /// The direct product gives im2col then gemm's values bit for bit with every kernel set up
    /// to the one in use (gemm's FMA chains are the same at both widths; its portable kernel,
    /// under `FISX_ISA=portable`, rounds each product apart, and the direct one is not used),
    /// on the layers it takes: the first two of the encoder and the critic (4x4, stride 2), a
    /// 3x3 at stride 1, channel counts off the block sizes, rows of one vector and of 4, and sums gemm
    /// takes in one block, in two unequal ones (a small product: 512 terms, then the rest) and in
    /// the blocks of its cache rule (the encoder head's, the ConvLSTM gates' and Mix's shapes),
    /// with one image a chunk and several.
    #[test]
    fn the_direct_product_is_im2col_then_gemm_bit_for_bit() {
        let mut rng = StdRng::seed_from_u64(7);
        let mut taken = 0;
        for (cin, cout, hw, g, n) in [
            (3, 16, 64, ConvGeom::new(4, 2, 1), 2),
            (16, 32, 32, ConvGeom::new(4, 2, 1), 3),
            (3, 5, 64, ConvGeom::new(4, 2, 1), 1),
            (16, 13, 32, ConvGeom::new(4, 2, 1), 2),
            (8, 9, 16, ConvGeom::new(3, 1, 1), 2),
            (32, 7, 16, ConvGeom::new(4, 2, 1), 2),
            (40, 32, 8, ConvGeom::new(3, 1, 1), 3),
            (64, 32, 8, ConvGeom::new(3, 1, 1), 1),
            (64, 32, 8, ConvGeom::new(3, 1, 1), 3),
            (64, 128, 8, ConvGeom::new(3, 1, 1), 2),
            (128, 64, 8, ConvGeom::new(3, 1, 1), 2),
            // Rows of 4: the linear state's e4 and the critic's last layer (8x8 -> 4x4), and a
            // 3x3 on 4x4 with channels off the block sizes.
            (64, 128, 8, ConvGeom::new(4, 2, 1), 2),
            (64, 128, 8, ConvGeom::new(4, 2, 1), 1),
            (10, 21, 4, ConvGeom::new(3, 1, 1), 3),
        ] {
            let (ho, wo) = (g.out(hw), g.out(hw));
            let e = Extents { c: cin, n, h: hw, w: hw, ho, wo };
            let (terms, npx) = (cin * g.k * g.k, n * ho * wo);
            let x: Vec<f32> = (0..cin * n * hw * hw).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let w: Vec<f32> = (0..cout * terms).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let mut sc = Scratch::default();
            im2col(&x, e, g, 0..n, &mut sc);
            let mut want = vec![0f32; cout * npx];
            let (wm, cm) = (Strided::rows(&w, cout, terms), Strided::rows(&sc.cols, terms, npx));
            // SAFETY: want holds the cout x npx product.
            unsafe { matmul_serial(cout, npx, terms, wm, cm, want.as_mut_ptr(), npx, false) };
            // gemm's block depth is that of the kernels gemm runs, whichever width the direct
            // product reads with.
            let in_use = super::super::isa::isa();
            let kc = direct::gemm_depth(in_use, npx, cout, terms);
            for kernel in direct::Kernel::ALL {
                if kernel.isa() > in_use || !kernel.suits(ho, wo, cout, terms) {
                    continue;
                }
                taken += 1;
                let mut got = vec![f32::NAN; cout * npx];
                // SAFETY: the CPU runs the kernel, it suits the layer, and got holds every output.
                unsafe { direct_product(kernel, kc, &x, e, g, 0..n, &mut sc, &w, cout, got.as_mut_ptr(), npx) };
                let differ = got.iter().zip(&want).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
                assert_eq!(
                    differ,
                    0,
                    "{kernel:?}, {cin}->{cout} at {hw}x{hw}, {g:?}, blocks of {kc}: {differ} of {} outputs differ",
                    got.len()
                );
            }
        }
        match super::super::isa::isa() {
            // Every case with rows of 8 or more on 8 lanes, those with rows of 16 or more on 16
            // too, the six with rows of 8 in pairs, and the three with rows of 4 in pairs.
            Isa::Avx512 => {
                assert_eq!(taken, 11 + 5 + 6 + 3, "the direct product took only {taken} runs of the cases")
            }
            Isa::Avx2 => assert_eq!(taken, 11 + 3, "the direct product took only {taken} of the cases"),
            Isa::Portable => {}
        }
    }

    /// A weight gradient to check: random x (all of `e`'s images) and dZ, the dW they are added
    /// to, and the reference, dW0 + dZ cols^T through im2col and the A B^T product.
    struct WeightGradCase {
        x: Vec<f32>,
        dz: Vec<f32>,
        dw0: Vec<f32>,
        want: Vec<f32>,
        sc: Scratch,
    }

    impl WeightGradCase {
        fn new(rng: &mut StdRng, e: Extents, g: ConvGeom, cout: usize) -> WeightGradCase {
            let (terms, nc) = (e.c * g.k * g.k, e.n * e.ho * e.wo);
            let x: Vec<f32> = (0..e.c * e.n * e.h * e.w).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let dz: Vec<f32> = (0..cout * nc).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let dw0: Vec<f32> = (0..cout * terms).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let mut sc = Scratch::default();
            im2col(&x, e, g, 0..e.n, &mut sc);
            let mut want = dw0.clone();
            matmul_abt_into(cout, terms, nc, &dz, nc, &sc.cols, nc, &mut want, terms);
            WeightGradCase { x, dz, dw0, want, sc }
        }
    }

    /// The direct weight gradient gives im2col then the A B^T product's values bit for bit,
    /// added to what dW held, with each width the CPU runs where that width's rule takes the
    /// layer: on the layers whose chunks sum fewer than 256 pixels (e3 at two images a chunk,
    /// the encoder head, Mix, the critic's 8x8 layer, d3's transposed weight gradient, the
    /// ConvLSTM gates), with one image a chunk and several, and channel counts of one vector
    /// and several.
    #[test]
    fn the_direct_weight_gradient_is_im2col_then_the_product_bit_for_bit() {
        let mut rng = StdRng::seed_from_u64(13);
        let mut taken = 0;
        for (cin, cout, hw, g, n) in [
            (32, 64, 16, ConvGeom::new(4, 2, 1), 2),
            (64, 32, 8, ConvGeom::new(3, 1, 1), 3),
            (96, 64, 8, ConvGeom::new(3, 1, 1), 2),
            (128, 64, 8, ConvGeom::new(3, 1, 1), 1),
            (32, 64, 16, ConvGeom::new(4, 2, 1), 1),
            (5, 16, 8, ConvGeom::new(3, 1, 1), 3),
            (7, 48, 16, ConvGeom::new(4, 2, 1), 2),
            // d3's transposed weight gradient: dZ's 32 channels at 16x16 against 96.
            (32, 96, 16, ConvGeom::new(4, 2, 1), 2),
            // The ConvLSTM gates' 128 channels (8 lanes only).
            (64, 128, 8, ConvGeom::new(3, 1, 1), 1),
        ] {
            let (ho, wo) = (g.out(hw), g.out(hw));
            let e = Extents { c: cin, n, h: hw, w: hw, ho, wo };
            let (terms, nc) = (cin * g.k * g.k, n * ho * wo);
            let WeightGradCase { x, dz, dw0, want, mut sc } = WeightGradCase::new(&mut rng, e, g, cout);
            let in_use = super::super::isa::isa();
            for isa in [Isa::Avx2, Isa::Avx512] {
                if isa > in_use {
                    continue;
                }
                // Each width where its own rule takes the layer and the gemm in use sums each
                // weight in one chain: the narrower width sums in the same order (gemm's
                // chains are those of both).
                let Some(lanes) = direct::weight_grad_lanes(isa, cout, terms, wo, &[nc], ABT_MIN_K) else {
                    continue;
                };
                if direct::gemm_depth(in_use, terms, cout, nc) < nc {
                    continue;
                }
                taken += 1;
                let ph = split_in_scratch(&x, e, g, 0..n, &mut sc);
                window_offsets(&ph, e, g, &mut sc.offsets);
                transpose_columns(&dz, cout, nc, 0, nc, &mut sc.dzt);
                let mut got: Vec<f32> = (0..terms)
                    .flat_map(|r| (0..cout).map(move |co| (r, co)))
                    .map(|(r, co)| dw0[co * terms + r])
                    .collect();
                let win = direct::Windows { data: &ph.data, offsets: &sc.offsets, ho, wo, wq: ph.wq };
                // SAFETY: the CPU runs these lanes and cout is a multiple of them; the buffers
                // hold the operands.
                unsafe { direct::weight_grad(lanes, &win, n, &sc.dzt, cout, &mut got) };
                sc.split = ph.data;
                let differ = (0..cout * terms)
                    .filter(|&i| got[(i % terms) * cout + i / terms].to_bits() != want[i].to_bits())
                    .count();
                assert_eq!(
                    differ,
                    0,
                    "{lanes} lanes, {cin}->{cout} at {hw}x{hw}, {g:?}, {n} images: {differ} of {} weights differ",
                    want.len()
                );
            }
        }
        match super::super::isa::isa() {
            // Every case on 8 lanes, all but the gates' 128 channels on 16.
            Isa::Avx512 => assert_eq!(taken, 9 + 8, "the direct weight gradient took only {taken} runs of the cases"),
            Isa::Avx2 => assert_eq!(taken, 9, "the direct weight gradient took only {taken} of the cases"),
            Isa::Portable => {}
        }
    }

    /// The weight gradient's product reading im2col's rows from the phases' windows gives
    /// im2col then the product's values bit for bit, on the layers it takes on this CPU: 4x4 at
    /// stride 2 with rows of 32 and 16 (e1's input with 32 channels out, e2), the ConvLSTM
    /// gates' 3x3 (rows of 8, with AVX2 only) with chunks of 256 pixels and more, and a padded
    /// 3x3 at stride 1 on 16x16.
    #[test]
    fn the_product_over_windows_is_im2col_then_the_product_bit_for_bit() {
        let mut rng = StdRng::seed_from_u64(17);
        let mut taken = 0;
        for (cin, cout, hw, g, n) in [
            (3, 32, 64, ConvGeom::new(4, 2, 1), 1),
            (16, 32, 32, ConvGeom::new(4, 2, 1), 2),
            (64, 128, 8, ConvGeom::new(3, 1, 1), 4),
            (5, 37, 16, ConvGeom::new(3, 1, 1), 2),
        ] {
            let (ho, wo) = (g.out(hw), g.out(hw));
            let e = Extents { c: cin, n, h: hw, w: hw, ho, wo };
            let (terms, nc) = (cin * g.k * g.k, n * ho * wo);
            if !abt_reads_windows(cout, nc, wo) {
                continue;
            }
            taken += 1;
            let WeightGradCase { x, dz, dw0, want, mut sc } = WeightGradCase::new(&mut rng, e, g, cout);
            let ph = split_in_scratch(&x, e, g, 0..n, &mut sc);
            window_offsets(&ph, e, g, &mut sc.offsets);
            let win = direct::Windows { data: &ph.data, offsets: &sc.offsets, ho, wo, wq: ph.wq };
            let mut got = dw0.clone();
            matmul_abt_windows(cout, &dz, nc, &win, n, &mut got, terms);
            let differ = got.iter().zip(&want).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
            assert_eq!(
                differ,
                0,
                "{cin}->{cout} at {hw}x{hw}, {g:?}, {n} images: {differ} of {} weights differ",
                want.len()
            );
        }
        match super::super::isa::isa() {
            Isa::Avx512 => assert_eq!(taken, 3, "the product over windows took only {taken} of the cases"),
            Isa::Avx2 => assert_eq!(taken, 4, "the product over windows took only {taken} of the cases"),
            Isa::Portable => assert_eq!(taken, 0),
        }
    }

    /// Whether the direct transposed product can take the transposed convolution of `src`
    /// (cin, n, h, h) with `w` (cin, cout, k, k) to (cout, n, ho, ho) on this CPU (with any
    /// kernel it runs, chosen or not); where it can, asserts that each gives gemm then col2im's
    /// values bit for bit, into fresh outputs (every one written) or added to `init`
    /// (`accumulate`, as a convolution's input gradient is).
    #[allow(clippy::too_many_arguments)]
    fn direct_transposed_matches_col2im(
        g: ConvGeom,
        (cin, cout): (usize, usize),
        (h, ho): (usize, usize),
        n: usize,
        src: &[f32],
        w: &[f32],
        init: &[f32],
        accumulate: bool,
    ) -> bool {
        let (px, rows) = (h * h, cout * g.k * g.k);
        let mut sc = Scratch::default();
        let mut want = init.to_vec();
        let (wt, xm) = (Strided::rows(w, cin, rows).t(), Strided::rows(src, cin, n * px));
        let cols = sc.cols(rows * n * px).as_mut_ptr();
        // SAFETY: the columns buffer holds rows x (n * px) elements.
        unsafe { matmul_serial(rows, n * px, cin, wt, xm, cols, n * px, false) };
        col2im(Extents { c: cout, n, h: ho, w: ho, ho: h, wo: h }, g, 0..n, &mut sc, SharedMut::new(&mut want));
        let isa = super::super::isa::isa();
        // The whole batch as one chunk.
        let one_chunk: Vec<Range<usize>> = std::iter::once(0..n).collect();
        if !transposed_fits(isa, g, (cin, cout), (ho, ho), &[one_chunk], px) {
            return false;
        }
        let phases = TransposedPhases::new(g, (h, h), (ho, ho), w, (cin, cout));
        let ex = Extents { c: cin, n, h, w: h, ho: h, wo: h };
        let hp = ho / g.stride;
        // Every kernel the CPU runs that suits the phases, not only the one chosen.
        let mut any = false;
        for set in direct::Kernel::ALL.into_iter().filter(|k| k.isa() <= isa && k.suits(hp, hp, rows, cin)) {
            any = true;
            let mut got = if accumulate { init.to_vec() } else { vec![f32::NAN; init.len()] };
            // SAFETY: the kernel suits the layer and the CPU runs it, and got holds every output.
            unsafe {
                direct_transposed_product(
                    set,
                    src,
                    ex,
                    &phases,
                    cout,
                    g.stride,
                    0..n,
                    &mut sc,
                    &SharedMut::new(&mut got),
                    (ho, ho),
                    accumulate,
                )
            };
            let differ = got.iter().zip(&want).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
            assert_eq!(differ, 0, "{set:?}, {cin}->{cout} at {h}x{h}, {g:?}: {differ} of {} outputs differ", got.len());
        }
        any
    }

    /// The tiled transpose moves every element to its place, in whole tiles and in the edges
    /// past them, between strided rows, and writes nothing else.
    #[test]
    fn transpose_moves_each_element_to_its_place() {
        for (rows, cols) in [(64, 128), (16, 16), (37, 21), (5, 40), (1, 1)] {
            let (src_ld, dst_ld) = (cols + 3, rows + 2);
            let src: Vec<f32> = (0..rows * src_ld).map(|i| i as f32).collect();
            let mut dst = vec![-1f32; cols * dst_ld];
            transpose(&src, src_ld, rows, cols, &mut dst, dst_ld);
            for j in 0..cols {
                for i in 0..dst_ld {
                    let want = if i < rows { src[i * src_ld + j] } else { -1.0 };
                    assert_eq!(dst[j * dst_ld + i], want, "{rows}x{cols}: ({i}, {j})");
                }
            }
        }
    }

    /// Splitting by phase puts xpad[c, i, s*u + a, s*v + a2] at (u, v) of plane (c, i, a, a2)
    /// and zero everywhere else, for a chunk of images past the first, on the row widths that
    /// have loops of their own (8 to 64, strides 1 and 2) and on others (odd, short, stride 3).
    #[test]
    fn splitting_by_phase_puts_each_element_in_its_place() {
        for (h, w, s, p) in
            [(3, 8, 1, 1), (4, 16, 2, 1), (2, 32, 2, 1), (3, 64, 2, 0), (5, 7, 2, 1), (4, 9, 3, 2), (2, 1, 2, 1)]
        {
            let (c, n, imgs) = (3, 4, 1..3);
            let e = Extents { c, n, h, w, ho: 1, wo: 1 };
            let x: Vec<f32> = (0..c * n * h * w).map(|i| i as f32 + 1.0).collect();
            let ph = Phases::split(&x, e, ConvGeom::new(1, s, p), imgs.clone(), Vec::new());
            let mut want = vec![0f32; ph.data.len()];
            for ci in 0..c {
                for (i, b) in imgs.clone().enumerate() {
                    for ih in 0..h {
                        for iw in 0..w {
                            let (r, q) = (ih + p, iw + p);
                            let at = ph.plane_at(ci, i, r % s, q % s) + (r / s) * ph.wq + q / s;
                            want[at] = x[((ci * n + b) * h + ih) * w + iw];
                        }
                    }
                }
            }
            assert_eq!(ph.data, want, "{h}x{w} stride {s} pad {p}");
        }
    }

    /// The product by phase is left to gemm where most of its work would meet padding: the
    /// linear state's 1x1 -> 4x4 map (a tap of 4 a side on the input), not the decoder's.
    #[test]
    fn a_transposed_product_by_phase_must_mostly_meet_its_input() {
        let (up, valid4) = (ConvGeom::new(4, 2, 1), ConvGeom::new(4, 1, 0));
        assert!(!meets_input(valid4, 1, 4));
        for (h, ho) in [(4, 8), (8, 16), (32, 64)] {
            assert!(meets_input(up, h, ho), "{h} -> {ho}");
        }
        assert!(meets_input(ConvGeom::new(3, 1, 1), 8, 8));
    }

    /// The direct transposed product gives gemm then col2im's values bit for bit, on the
    /// decoder's layers (d3, d2, d1 of both states, the linear state's up-convolution, and d1
    /// over a decision's candidates), on channel counts off the block sizes, at stride 1 and at
    /// a 2x2 stride-2 kernel, with one image a chunk and several.
    #[test]
    fn the_direct_transposed_product_is_gemm_then_col2im_bit_for_bit() {
        let mut rng = StdRng::seed_from_u64(11);
        let mut taken = 0;
        let up = ConvGeom::new(4, 2, 1);
        for (cin, cout, hw, g, n) in [
            (96, 32, 8, up, 3),
            (128, 32, 8, up, 2),
            (64, 16, 16, up, 2),
            (32, 3, 32, up, 1),
            (32, 3, 32, up, 2),
            (16, 3, 32, up, 3),
            (13, 7, 8, up, 2),
            (9, 5, 8, ConvGeom::new(3, 1, 1), 2),
            (6, 4, 8, ConvGeom::new(2, 2, 0), 2),
            // The linear state's up-convolution: phases of 4x4.
            (128, 64, 4, up, 2),
        ] {
            let ho = g.transposed_out(hw);
            let x: Vec<f32> = (0..cin * n * hw * hw).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let w: Vec<f32> = (0..cin * cout * g.k * g.k).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let zeros = vec![0f32; cout * n * ho * ho];
            taken += direct_transposed_matches_col2im(g, (cin, cout), (hw, ho), n, &x, &w, &zeros, false) as usize;
        }
        if super::super::isa::isa() >= Isa::Avx2 {
            assert_eq!(taken, 10, "the direct transposed product took only {taken} of the cases");
        }
    }

    /// A convolution's input gradient by the direct transposed product, added to what the
    /// gradient held, gives col2im(W^T dZ) added to it bit for bit: on e2, e3 (and the critic's
    /// second and third layers), the linear state's e4, the encoder head and the ConvLSTM gates
    /// (3x3), and channel counts off the block sizes. The convolution's weights (cout, cin, k, k) are the
    /// transposed convolution's (in, out, k, k).
    #[test]
    fn the_direct_input_gradient_is_gemm_then_col2im_bit_for_bit() {
        let mut rng = StdRng::seed_from_u64(12);
        let mut taken = 0;
        let down = ConvGeom::new(4, 2, 1);
        for (cin, cout, hw, g, n) in [
            (16, 32, 32, down, 2),
            (32, 64, 16, down, 3),
            (64, 32, 8, ConvGeom::new(3, 1, 1), 2),
            (64, 128, 8, ConvGeom::new(3, 1, 1), 1),
            (5, 9, 16, down, 2),
            // The linear state's e4: dX's phases are 4x4.
            (64, 128, 8, down, 2),
        ] {
            let ho = g.out(hw);
            let dz: Vec<f32> = (0..cout * n * ho * ho).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let w: Vec<f32> = (0..cout * cin * g.k * g.k).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let dx0: Vec<f32> = (0..cin * n * hw * hw).map(|_| rng.gen_range(-1.0..1.0)).collect();
            taken += direct_transposed_matches_col2im(g, (cout, cin), (ho, hw), n, &dz, &w, &dx0, true) as usize;
        }
        if super::super::isa::isa() >= Isa::Avx2 {
            assert_eq!(taken, 6, "the direct input gradient took only {taken} of the cases");
        }
    }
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
