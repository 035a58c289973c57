//! A convolution's forward product read straight from its input's stride phases, without the
//! im2col matrix. im2col copies every window of the input into a matrix that the product then
//! reads once; for a decision's 60 images that copy was a fifth of the time. Here the product's
//! vector loads read the windows where they lie.
//!
//! The values are gemm's bit for bit, so which path a layer takes changes no number. gemm sums
//! each output over the im2col rows in blocks of its depth `kc`: a fused multiply-add chain from
//! +0 over each block in order, each block's chain then added to the sum so far. These kernels
//! build the same chains, with the block depth gemm would choose for the product
//! ([`gemm_depth`], its own rule and cache parameters). Layers whose output rows do not fill
//! whole vectors, and CPUs without FMA, keep im2col and gemm.

use super::isa::Isa;

/// The kernel set [`forward`] takes a layer with when the products run on kernel set `isa`,
/// if any: `wo` is the output rows' length, `cout` its channels, `terms` = cin * k * k.
/// 16-lane vectors where rows fill them, else 8 (AVX2's width: every CPU with AVX-512 runs it,
/// and gemm's AVX-512 chains are the same). Products gemm routes to its matrix-vector paths
/// (one output channel, or at most two terms), which sum otherwise, stay with gemm.
pub(super) fn kernel(isa: Isa, wo: usize, cout: usize, terms: usize) -> Option<Isa> {
    if cout < 2 || terms <= 2 {
        return None;
    }
    match isa {
        Isa::Avx512 if wo.is_multiple_of(16) => Some(Isa::Avx512),
        Isa::Avx512 | Isa::Avx2 if wo.is_multiple_of(8) => Some(Isa::Avx2),
        _ => None,
    }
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
/// `isa` is what [`kernel`] chose (so the CPU has its instructions), every window of `win` lies
/// inside `win.data`, `w` holds cout * terms values, and `out` is valid for writes of `cout`
/// rows of ho * wo at stride `out_rs` that nothing else touches meanwhile.
pub(super) unsafe fn forward(
    isa: Isa,
    win: &Windows<'_>,
    kc: usize,
    w: &[f32],
    cout: usize,
    out: *mut f32,
    out_rs: usize,
) {
    let terms = win.offsets.len();
    assert!(w.len() >= cout * terms && terms > 0 && kc > 0, "direct conv: {} weights for {cout} x {terms}", w.len());
    // SAFETY: the caller's contract (kernel() chose a set the CPU has).
    unsafe {
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => avx512::run(win, kc, w, cout, out, out_rs),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => avx2::run(win, kc, w, cout, out, out_rs),
            _ => unreachable!("direct conv on {isa:?}: kernel() never chooses it"),
        }
    }
}

/// One kernel set: `$lanes` floats a vector, at most `$nj` output channels a block (with two
/// vectors of pixels, 2 * $nj sums stay in registers).
macro_rules! direct_kernel {
    ($name:ident, $feature:literal, $lanes:literal, $nj:literal, $vec:ty, $zero:ident, $load:ident, $set1:ident, $fmadd:ident, $add:ident, $store:ident) => {
        #[cfg(target_arch = "x86_64")]
        mod $name {
            use super::Windows;
            use std::arch::x86_64::*;

            /// What every block of one image reads and writes: the windows (`offsets` into
            /// `data`, summed in blocks of `kc`), the first of its channels' weight rows (`w`,
            /// rows of `terms`) and output rows (`out`, `out_rs` apart).
            #[derive(Clone, Copy)]
            struct Operands<'a> {
                data: *const f32,
                offsets: &'a [usize],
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
                let Operands { data, offsets, kc, w, terms, out, out_rs } = op;
                // SAFETY: the caller's contract covers every load and store.
                unsafe {
                    let mut sum: [[$vec; NJ]; V] = [[$zero(); NJ]; V];
                    for (b, offsets) in offsets.chunks(kc).enumerate() {
                        let k0 = b * kc;
                        let mut acc: [[$vec; NJ]; V] = [[$zero(); NJ]; V];
                        for (r, &off) in offsets.iter().enumerate() {
                            let base = data.add(off);
                            let x: [$vec; V] = std::array::from_fn(|q| $load(base.add(load[q])));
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
                // Vector v of the image: where its pixels are in a window and in the output.
                let at = |v: usize| {
                    let p = v * $lanes;
                    ((p / wo) * wq + p % wo, p)
                };
                let image =
                    Operands { data: win.data.as_ptr(), offsets: win.offsets, kc, w: w.as_ptr(), terms, out, out_rs };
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
    avx512,
    "avx512f",
    16,
    8,
    __m512,
    _mm512_setzero_ps,
    _mm512_loadu_ps,
    _mm512_set1_ps,
    _mm512_fmadd_ps,
    _mm512_add_ps,
    _mm512_storeu_ps
);
direct_kernel!(
    avx2,
    "avx2,fma",
    8,
    6,
    __m256,
    _mm256_setzero_ps,
    _mm256_loadu_ps,
    _mm256_set1_ps,
    _mm256_fmadd_ps,
    _mm256_add_ps,
    _mm256_storeu_ps
);
