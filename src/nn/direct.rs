//! A convolution's forward product read straight from its input's stride phases, without the
//! im2col matrix. im2col copies every window of the input into a matrix that the product then
//! reads once; for a decision's 60 images that copy was a fifth of the time. Here the product's
//! vector loads read the windows where they lie.
//!
//! A convolution's weight gradient, a sum over the pixels of dZ times the same windows, reads
//! them where they lie too ([`weight_grad`]), where im2col copied them for the product.
//!
//! The values are gemm's bit for bit, so which path a layer takes changes no number. gemm sums
//! each output over the im2col rows in blocks of its depth `kc`: a fused multiply-add chain from
//! +0 over each block in order, each block's chain then added to the sum so far. These kernels
//! build the same chains, with the block depth gemm would choose for the product
//! ([`gemm_depth`], its own rule and cache parameters). Layers whose output rows do not fill
//! whole vectors, and CPUs without FMA, keep im2col and gemm.

use super::isa::Isa;

/// A direct kernel: its vector width and how a vector's lanes lie on the output rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kernel {
    /// 16 lanes of one output row (AVX-512), for rows of a multiple of 16.
    Rows16,
    /// 16 lanes over two output rows of 8 (AVX-512), each vector loaded as two halves: on
    /// CPUs that run 512-bit FMAs at full width (Zen 5, Xeons) twice the FLOPs an instruction
    /// of [`Kernel::Rows8`], for the 8x8 maps of the encoder's third layer and head, the
    /// ConvLSTM gates, Mix and d3's phases.
    RowPairs8,
    /// 8 lanes of one output row (AVX2 with FMA), for rows of a multiple of 8.
    Rows8,
    /// 8 lanes over two output rows of 4 (AVX2 with FMA), loaded as two halves: the 4x4 maps
    /// of the linear state's fourth encoder layer (and its input gradient's phases), its
    /// up-convolution's phases and the critic's last layer, which took im2col and gemm.
    /// Taken only where the products run on AVX2 ([`Kernel::chosen_on`]).
    RowPairs4,
}

impl Kernel {
    /// Every kernel, in the order [`kernel`] prefers them.
    pub const ALL: [Kernel; 4] = [Kernel::Rows16, Kernel::RowPairs8, Kernel::Rows8, Kernel::RowPairs4];

    /// The kernel set whose instructions it runs.
    pub fn isa(self) -> Isa {
        match self {
            Kernel::Rows16 | Kernel::RowPairs8 => Isa::Avx512,
            Kernel::Rows8 | Kernel::RowPairs4 => Isa::Avx2,
        }
    }

    /// For `fisx bench --ops`.
    pub fn describe(self) -> &'static str {
        match self {
            Kernel::Rows16 => "16 lanes",
            Kernel::RowPairs8 => "16 lanes over pairs of rows",
            Kernel::Rows8 => "8 lanes",
            Kernel::RowPairs4 => "8 lanes over pairs of rows",
        }
    }

    /// Whether it covers `ho` output rows of `wo` in whole vectors, for a product of `cout`
    /// output channels over `terms` = cin * k * k. Products gemm routes to its matrix-vector
    /// paths (one output channel, or at most two terms), which sum otherwise, stay with gemm.
    pub fn suits(self, ho: usize, wo: usize, cout: usize, terms: usize) -> bool {
        let rows = match self {
            Kernel::Rows16 => wo.is_multiple_of(16),
            Kernel::RowPairs8 => wo == 8 && ho.is_multiple_of(2),
            Kernel::Rows8 => wo.is_multiple_of(8),
            Kernel::RowPairs4 => wo == 4 && ho.is_multiple_of(2),
        };
        rows && cout >= 2 && terms > 2
    }

    /// Whether [`kernel`] takes it where the products run on kernel set `isa`: every kernel
    /// that set runs, but rows of 4 in pairs only with AVX2. Measured on a Zen 5 EPYC, 8-lane
    /// pairs of rows of 4 were faster than im2col and gemm's 8-lane kernels (the linear
    /// state's e4 forward 2.69 -> 2.24 ms at 128 images, its up-convolution 3.52 -> 2.71) and
    /// slower than gemm's 16-lane ones (e4 1.66 -> 2.28, the up-convolution 1.81 -> 2.72);
    /// four rows of 4 in 16 lanes were slower too (1.95 and 2.34).
    fn chosen_on(self, isa: Isa) -> bool {
        self.isa() <= isa && !(self == Kernel::RowPairs4 && isa >= Isa::Avx512)
    }
}

/// The kernel [`forward`] takes a layer with when the products run on kernel set `isa`, if
/// any: the first of [`Kernel::ALL`] chosen on `isa` that suits the layer. Every CPU with
/// AVX-512 runs the 8-lane kernels too, and gemm's chains are the same at both widths.
pub(super) fn kernel(isa: Isa, ho: usize, wo: usize, cout: usize, terms: usize) -> Option<Kernel> {
    Kernel::ALL.into_iter().find(|k| k.chosen_on(isa) && k.suits(ho, wo, cout, terms))
}

/// The block depth gemm sums `terms` in for a product of `pixels` x `cout` outputs on kernel
/// set `isa` (fisx's products are row-major, so gemm sees the transpose: `pixels` rows of
/// `cout`). gemm-common's rule: small products take at most 512 terms a block, others what
/// `kernel_params` gives for the kernel's register block (MR x NR: 64 x 6 with AVX-512, 16 x 6
/// with FMA).
pub(super) fn gemm_depth(isa: Isa, pixels: usize, cout: usize, terms: usize) -> usize {
    let mr = if isa == Isa::Avx512 { 64 } else { 16 };
    if pixels <= 64 && cout <= 64 {
        terms.min(512)
    } else {
        gemm_common::cache::kernel_params(pixels, cout, terms, mr, 6, std::mem::size_of::<f32>()).kc
    }
}

/// Where one image's windows lie: `offsets[r]` is the start in `data` of im2col row r's window
/// (row r = (c, kh, kw)), each `ho` rows of `wo` at row stride `wq`.
pub(super) struct Windows<'a> {
    pub data: &'a [f32],
    pub offsets: &'a [usize],
    pub ho: usize,
    pub wo: usize,
    pub wq: usize,
}

/// out[co * out_rs + oh * wo + ow] = sum over r of w[co * terms + r] * window_r[oh * wq + ow],
/// for the `cout` output channels of one image, summed in blocks of `kc` terms ([`gemm_depth`]):
/// `w` is (cout, terms) row-major.
///
/// # Safety
/// The CPU runs `kernel`'s instructions and it suits the layer ([`Kernel::suits`]), every
/// window of `win` lies inside `win.data`, `w` holds cout * terms values, and `out` is valid
/// for writes of `cout` rows of ho * wo at stride `out_rs` that nothing else touches meanwhile.
pub(super) unsafe fn forward(
    kernel: Kernel,
    win: &Windows<'_>,
    kc: usize,
    w: &[f32],
    cout: usize,
    out: *mut f32,
    out_rs: usize,
) {
    let terms = win.offsets.len();
    assert!(w.len() >= cout * terms && terms > 0 && kc > 0, "direct conv: {} weights for {cout} x {terms}", w.len());
    // SAFETY: the caller's contract (the CPU runs the kernel's instructions).
    #[cfg(target_arch = "x86_64")]
    unsafe {
        match kernel {
            Kernel::Rows16 => rows16::run(win, kc, w, cout, out, out_rs),
            Kernel::RowPairs8 => row_pairs8::run(win, kc, w, cout, out, out_rs),
            Kernel::Rows8 => rows8::run(win, kc, w, cout, out, out_rs),
            Kernel::RowPairs4 => row_pairs4::run(win, kc, w, cout, out, out_rs),
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    unreachable!("direct conv with {kernel:?}: kernel() chooses none off x86_64")
}

/// The lanes [`weight_grad`] runs with on kernel set `isa` for a layer of `cout` output
/// channels, output rows of `wo` and chunks of `pixels` each, if it takes the layer: gemm's
/// route for the product dW += dZ cols^T it replaces must be one fused multiply-add chain a
/// weight over the chunk's pixels, in order, from +0, then added to dW (a product of fewer
/// than `abt_min` terms, one block deep), and the channels must fill whole vectors. Measured
/// on a Zen 5 EPYC, it is faster for up to 96 channels (the encoder head by a quarter, e3 and
/// Mix by a tenth, d3's transposed weight gradient over 96 input channels by 4-6% on one
/// thread), where gemm's product is narrow, and with AVX2 for 128 too (the ConvLSTM gates'
/// backward 3-7% faster); with AVX-512 gemm was as fast or faster on the gates (up to 6%).
/// On rows shorter than 8 the kernel spends its time on its loop (the linear state's 4x4
/// layers took twice gemm's): those stay with gemm.
pub(super) fn weight_grad_lanes(
    isa: Isa,
    cout: usize,
    terms: usize,
    wo: usize,
    pixels: &[usize],
    abt_min: usize,
) -> Option<usize> {
    let (lanes, most_channels) = match isa {
        Isa::Avx512 => (16, 96),
        Isa::Avx2 => (8, 128),
        Isa::Portable => return None,
    };
    let one_chain = |&nc: &usize| nc > 0 && nc < abt_min && gemm_depth(isa, terms, cout, nc) >= nc;
    // gemm's matrix-vector paths (one output row or column, or at most two terms) sum otherwise.
    (wo >= 8
        && cout <= most_channels
        && cout.is_multiple_of(lanes)
        && terms >= 2
        && pixels.iter().all(|nc| *nc > 2 && one_chain(nc)))
    .then_some(lanes)
}

/// dwt[r * cout + co] += (the chain over the chunk's pixels p of dzt[p * cout + co] *
/// window_r(p)), for every im2col row r = (c, kh, kw) of the `images` whose windows `win`
/// gives (`win.offsets` holds each image's `terms` offsets in turn): the weight gradient of a
/// chunk, transposed, with gemm's bits ([`weight_grad_lanes`]). `dzt` is the chunk's dZ
/// transposed (pixels x cout), so that a vector holds one pixel's channels.
///
/// # Safety
/// `lanes` is what [`weight_grad_lanes`] chose (so the CPU has the instructions and `cout` is a
/// multiple of it), every window lies inside `win.data`, `dzt` holds images * ho * wo rows of
/// `cout`, and `dwt` holds `terms` rows of `cout`.
pub(super) unsafe fn weight_grad(
    lanes: usize,
    win: &Windows<'_>,
    images: usize,
    dzt: &[f32],
    cout: usize,
    dwt: &mut [f32],
) {
    let terms = win.offsets.len() / images.max(1);
    assert!(
        win.offsets.len() == images * terms
            && dzt.len() >= images * win.ho * win.wo * cout
            && dwt.len() >= terms * cout,
        "direct weight gradient: operands too small"
    );
    // SAFETY: the caller's contract (the CPU runs the lanes' instructions).
    #[cfg(target_arch = "x86_64")]
    unsafe {
        match lanes {
            16 => wgrad16::run(win, images, terms, dzt, cout, dwt),
            8 => wgrad8::run(win, images, terms, dzt, cout, dwt),
            _ => unreachable!("weight gradient on {lanes} lanes"),
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    unreachable!("direct weight gradient on {lanes} lanes: weight_grad_lanes() chooses none off x86_64")
}

/// One width of [`weight_grad`]: `$lanes` channels a vector, two vectors and up to `$nj`
/// im2col rows a block, or four by four where `$wide` (32 vector registers).
macro_rules! weight_grad_kernel {
    ($name:ident, $feature:literal, $lanes:literal, $nj:literal, $wide:literal, $vec:ty, $zero:ident, $load:ident, $set1:ident, $fmadd:ident, $add:ident, $store:ident) => {
        #[cfg(target_arch = "x86_64")]
        mod $name {
            use super::Windows;
            use std::arch::x86_64::*;

            /// What every block of one chunk reads and writes: the `images`' windows (`terms`
            /// rows each), dZ transposed (a row of `cout` channels a pixel) and dW transposed.
            #[derive(Clone, Copy)]
            struct Operands<'a> {
                win: &'a Windows<'a>,
                images: usize,
                terms: usize,
                dzt: *const f32,
                cout: usize,
                dwt: *mut f32,
            }

            /// Rows r0..r0 + NJ of dwt, V vectors of channels from co0: one chain a weight over
            /// every pixel of the images in order (image, row, column), from +0, then added.
            ///
            /// # Safety
            /// The target features present; the windows, dzt and dwt hold what they index.
            #[target_feature(enable = $feature)]
            unsafe fn block<const V: usize, const NJ: usize>(op: Operands<'_>, r0: usize, co0: usize) {
                let Operands { win, images, terms, dzt, cout, dwt } = op;
                // SAFETY: the caller's contract covers every load and store.
                unsafe {
                    let mut acc: [[$vec; NJ]; V] = [[$zero(); NJ]; V];
                    let mut x = dzt.add(co0);
                    for i in 0..images {
                        let base: [*const f32; NJ] =
                            std::array::from_fn(|j| win.data.as_ptr().add(win.offsets[i * terms + r0 + j]));
                        for oh in 0..win.ho {
                            for ow in 0..win.wo {
                                let at = oh * win.wq + ow;
                                let xv: [$vec; V] = std::array::from_fn(|q| $load(x.add(q * $lanes)));
                                for j in 0..NJ {
                                    let wv = $set1(*base[j].add(at));
                                    for q in 0..V {
                                        acc[q][j] = $fmadd(xv[q], wv, acc[q][j]);
                                    }
                                }
                                x = x.add(cout);
                            }
                        }
                    }
                    for j in 0..NJ {
                        for q in 0..V {
                            let d = dwt.add((r0 + j) * cout + co0 + q * $lanes);
                            $store(d, $add($load(d), acc[q][j]));
                        }
                    }
                }
            }

            /// [`block`] for `nj` rows (1 to $nj).
            ///
            /// # Safety
            /// As [`block`].
            #[target_feature(enable = $feature)]
            unsafe fn rows<const V: usize>(nj: usize, op: Operands<'_>, r0: usize, co0: usize) {
                // SAFETY: the caller's contract.
                unsafe {
                    match nj {
                        1 => block::<V, 1>(op, r0, co0),
                        2 => block::<V, 2>(op, r0, co0),
                        3 => block::<V, 3>(op, r0, co0),
                        4 => block::<V, 4>(op, r0, co0),
                        5 => block::<V, 5>(op, r0, co0),
                        6 => block::<V, 6>(op, r0, co0),
                        7 => block::<V, 7>(op, r0, co0),
                        8 => block::<V, 8>(op, r0, co0),
                        _ => unreachable!("blocks of 1 to 8 rows"),
                    }
                }
            }

            /// Every block of rows and channels.
            ///
            /// # Safety
            /// As [`super::weight_grad`].
            #[target_feature(enable = $feature)]
            pub unsafe fn run(
                win: &Windows<'_>,
                images: usize,
                terms: usize,
                dzt: &[f32],
                cout: usize,
                dwt: &mut [f32],
            ) {
                let op = Operands { win, images, terms, dzt: dzt.as_ptr(), cout, dwt: dwt.as_mut_ptr() };
                // SAFETY: the caller's contract; each block stays inside its rows and channels.
                unsafe {
                    let mut co0 = 0;
                    while co0 < cout {
                        // The widest block of channels left: 4 vectors by 4 rows where there
                        // are registers for it, else 2 or 1 by up to $nj rows. A wider block
                        // reads each window value for more channels.
                        let v = if $wide && cout - co0 >= 4 * $lanes {
                            4
                        } else if cout - co0 >= 2 * $lanes {
                            2
                        } else {
                            1
                        };
                        let nj_max = if v == 4 { 4 } else { $nj };
                        let mut r0 = 0;
                        while r0 < terms {
                            let nj = (terms - r0).min(nj_max);
                            match v {
                                4 => rows::<4>(nj, op, r0, co0),
                                2 => rows::<2>(nj, op, r0, co0),
                                _ => rows::<1>(nj, op, r0, co0),
                            }
                            r0 += nj;
                        }
                        co0 += v * $lanes;
                    }
                }
            }
        }
    };
}

weight_grad_kernel!(
    wgrad16,
    "avx512f",
    16,
    8,
    true,
    __m512,
    _mm512_setzero_ps,
    _mm512_loadu_ps,
    _mm512_set1_ps,
    _mm512_fmadd_ps,
    _mm512_add_ps,
    _mm512_storeu_ps
);
weight_grad_kernel!(
    wgrad8,
    "avx2,fma",
    8,
    6,
    false,
    __m256,
    _mm256_setzero_ps,
    _mm256_loadu_ps,
    _mm256_set1_ps,
    _mm256_fmadd_ps,
    _mm256_add_ps,
    _mm256_storeu_ps
);

/// How a kernel loads a vector of `$lanes` pixels from a window: `p` its first pixel, `wq`
/// the window's row stride.
#[cfg(target_arch = "x86_64")]
mod loads {
    use std::arch::x86_64::*;

    /// 16 pixels of one row.
    ///
    /// # Safety
    /// AVX-512 F present; `p` valid for 16 reads.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub unsafe fn row16(p: *const f32, _wq: usize) -> __m512 {
        // SAFETY: the caller's contract.
        unsafe { _mm512_loadu_ps(p) }
    }

    /// 8 pixels of a row, then the 8 below them.
    ///
    /// # Safety
    /// AVX-512 F present; `p` and `p + wq` each valid for 8 reads.
    #[inline]
    #[target_feature(enable = "avx512f")]
    pub unsafe fn row_pair8(p: *const f32, wq: usize) -> __m512 {
        // SAFETY: the caller's contract.
        unsafe {
            let lo = _mm512_castps_pd(_mm512_castps256_ps512(_mm256_loadu_ps(p)));
            let hi = _mm256_castps_pd(_mm256_loadu_ps(p.add(wq)));
            _mm512_castpd_ps(_mm512_insertf64x4::<1>(lo, hi))
        }
    }

    /// 4 pixels of a row, then the 4 below them.
    ///
    /// # Safety
    /// AVX2 present; `p` and `p + wq` each valid for 4 reads.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn row_pair4(p: *const f32, wq: usize) -> __m256 {
        // SAFETY: the caller's contract.
        unsafe { _mm256_loadu2_m128(p.add(wq), p) }
    }

    /// 8 pixels of one row.
    ///
    /// # Safety
    /// AVX2 present; `p` valid for 8 reads.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn row8(p: *const f32, _wq: usize) -> __m256 {
        // SAFETY: the caller's contract.
        unsafe { _mm256_loadu_ps(p) }
    }
}

/// One kernel: `$lanes` floats a vector, loaded by `$load`, at most `$nj` output channels a
/// block (with two vectors of pixels, 2 * $nj sums stay in registers).
macro_rules! direct_kernel {
    ($name:ident, $feature:literal, $lanes:literal, $nj:literal, $vec:ty, $zero:ident, $load:path, $set1:ident, $fmadd:ident, $add:ident, $store:ident) => {
        #[cfg(target_arch = "x86_64")]
        mod $name {
            use super::Windows;
            use std::arch::x86_64::*;

            /// What every block of one image reads and writes: the windows (`offsets` into
            /// `data`, rows `wq` apart, summed in blocks of `kc`), the first of its channels' weight rows (`w`,
            /// rows of `terms`) and output rows (`out`, `out_rs` apart).
            #[derive(Clone, Copy)]
            struct Operands<'a> {
                data: *const f32,
                offsets: &'a [usize],
                wq: usize,
                kc: usize,
                w: *const f32,
                terms: usize,
                out: *mut f32,
                out_rs: usize,
            }

            /// V vectors of pixels (at `load[q]` within each window, stored at `store[q]`) for NJ
            /// output channels: over each block of `kc` windows a chain of fused multiply-adds
            /// from +0, in order, added to the blocks before: gemm's own sums.
            ///
            /// # Safety
            /// The target features present; the windows hold the loads, `w` NJ rows of
            /// `offsets.len()` at stride `terms`, `out` NJ rows at stride `out_rs` around `store`.
            #[target_feature(enable = $feature)]
            unsafe fn block<const V: usize, const NJ: usize>(op: Operands<'_>, load: [usize; V], store: [usize; V]) {
                let Operands { data, offsets, wq, kc, w, terms, out, out_rs } = op;
                // SAFETY: the caller's contract covers every load and store.
                unsafe {
                    let mut sum: [[$vec; NJ]; V] = [[$zero(); NJ]; V];
                    for (b, offsets) in offsets.chunks(kc).enumerate() {
                        let k0 = b * kc;
                        let mut acc: [[$vec; NJ]; V] = [[$zero(); NJ]; V];
                        for (r, &off) in offsets.iter().enumerate() {
                            let base = data.add(off);
                            let x: [$vec; V] = std::array::from_fn(|q| $load(base.add(load[q]), wq));
                            for j in 0..NJ {
                                let wv = $set1(*w.add(j * terms + k0 + r));
                                for q in 0..V {
                                    acc[q][j] = $fmadd(x[q], wv, acc[q][j]);
                                }
                            }
                        }
                        if b == 0 {
                            sum = acc;
                        } else {
                            for q in 0..V {
                                for j in 0..NJ {
                                    sum[q][j] = $add(sum[q][j], acc[q][j]);
                                }
                            }
                        }
                    }
                    for q in 0..V {
                        for j in 0..NJ {
                            $store(out.add(j * out_rs + store[q]), sum[q][j]);
                        }
                    }
                }
            }

            /// [`block`] for `nj` channels (1 to 8).
            ///
            /// # Safety
            /// As [`block`].
            #[target_feature(enable = $feature)]
            unsafe fn channels<const V: usize>(nj: usize, op: Operands<'_>, load: [usize; V], store: [usize; V]) {
                // SAFETY: the caller's contract.
                unsafe {
                    match nj {
                        1 => block::<V, 1>(op, load, store),
                        2 => block::<V, 2>(op, load, store),
                        3 => block::<V, 3>(op, load, store),
                        4 => block::<V, 4>(op, load, store),
                        5 => block::<V, 5>(op, load, store),
                        6 => block::<V, 6>(op, load, store),
                        7 => block::<V, 7>(op, load, store),
                        8 => block::<V, 8>(op, load, store),
                        _ => unreachable!("blocks of 1 to 8 channels"),
                    }
                }
            }

            /// Every vector position of the image in pairs, each pair over the channels in
            /// blocks of up to $nj.
            ///
            /// # Safety
            /// As [`super::forward`].
            #[target_feature(enable = $feature)]
            pub unsafe fn run(win: &Windows<'_>, kc: usize, w: &[f32], cout: usize, out: *mut f32, out_rs: usize) {
                let (terms, wo, wq) = (win.offsets.len(), win.wo, win.wq);
                let vectors = win.ho * wo / $lanes;
                // Vector v of the image: where its pixels are in a window (with rows of 8 or 4
                // in pairs, where its first row's are) and in the output.
                let at = |v: usize| {
                    let p = v * $lanes;
                    ((p / wo) * wq + p % wo, p)
                };
                let image = Operands {
                    data: win.data.as_ptr(),
                    offsets: win.offsets,
                    wq,
                    kc,
                    w: w.as_ptr(),
                    terms,
                    out,
                    out_rs,
                };
                // SAFETY: the caller's contract; each block stays inside its channels and pixels.
                unsafe {
                    let mut v = 0;
                    while v < vectors {
                        let mut co = 0;
                        while co < cout {
                            let nj = (cout - co).min($nj);
                            let op = Operands { w: image.w.add(co * terms), out: out.add(co * out_rs), ..image };
                            if vectors - v >= 2 {
                                let ((l0, s0), (l1, s1)) = (at(v), at(v + 1));
                                channels::<2>(nj, op, [l0, l1], [s0, s1]);
                            } else {
                                let (l0, s0) = at(v);
                                channels::<1>(nj, op, [l0], [s0]);
                            }
                            co += nj;
                        }
                        v += 2;
                    }
                }
            }
        }
    };
}

direct_kernel!(
    rows16,
    "avx512f",
    16,
    8,
    __m512,
    _mm512_setzero_ps,
    super::loads::row16,
    _mm512_set1_ps,
    _mm512_fmadd_ps,
    _mm512_add_ps,
    _mm512_storeu_ps
);
direct_kernel!(
    row_pairs8,
    "avx512f",
    16,
    8,
    __m512,
    _mm512_setzero_ps,
    super::loads::row_pair8,
    _mm512_set1_ps,
    _mm512_fmadd_ps,
    _mm512_add_ps,
    _mm512_storeu_ps
);
direct_kernel!(
    rows8,
    "avx2,fma",
    8,
    6,
    __m256,
    _mm256_setzero_ps,
    super::loads::row8,
    _mm256_set1_ps,
    _mm256_fmadd_ps,
    _mm256_add_ps,
    _mm256_storeu_ps
);
direct_kernel!(
    row_pairs4,
    "avx2,fma",
    8,
    6,
    __m256,
    _mm256_setzero_ps,
    super::loads::row_pair4,
    _mm256_set1_ps,
    _mm256_fmadd_ps,
    _mm256_add_ps,
    _mm256_storeu_ps
);

#[cfg(test)]
mod tests {
    use super::*;

    /// Each layer takes the widest kernel that covers its rows: 16 lanes of a row where rows
    /// fill them, rows of 8 in pairs where there is an even number of them, else 8 lanes; rows
    /// of 4 in pairs with AVX2 (gemm where there is AVX-512); none for products gemm sums as
    /// matrix-vector products, on odd rows, or without AVX2.
    #[test]
    fn a_layer_takes_the_widest_kernel_that_covers_its_rows() {
        let (cout, terms) = (32, 576);
        assert_eq!(kernel(Isa::Avx512, 32, 32, cout, terms), Some(Kernel::Rows16));
        assert_eq!(kernel(Isa::Avx512, 8, 8, cout, terms), Some(Kernel::RowPairs8));
        assert_eq!(kernel(Isa::Avx512, 7, 8, cout, terms), Some(Kernel::Rows8));
        assert_eq!(kernel(Isa::Avx512, 8, 24, cout, terms), Some(Kernel::Rows8));
        assert_eq!(kernel(Isa::Avx2, 8, 8, cout, terms), Some(Kernel::Rows8));
        assert_eq!(kernel(Isa::Avx2, 32, 32, cout, terms), Some(Kernel::Rows8));
        assert_eq!(kernel(Isa::Avx2, 4, 4, cout, terms), Some(Kernel::RowPairs4));
        assert_eq!(kernel(Isa::Avx512, 4, 4, cout, terms), None);
        assert_eq!(kernel(Isa::Avx2, 3, 4, cout, terms), None);
        assert_eq!(kernel(Isa::Avx2, 4, 2, cout, terms), None);
        assert_eq!(kernel(Isa::Avx512, 8, 8, 1, terms), None);
        assert_eq!(kernel(Isa::Avx512, 8, 8, cout, 2), None);
        assert_eq!(kernel(Isa::Portable, 32, 32, cout, terms), None);
    }
}
