//! Row-major matrix products through the `gemm` crate, with transposes expressed as strides
//! (no transposed copies).

use super::direct::Windows;
use super::isa::Isa;
use super::shared::SharedMut;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicU64, Ordering};

static FLOPS: AtomicU64 = AtomicU64::new(0);

/// Parts a deep product's sum over k is split into (see [`matmul`]).
const K_PARTS: usize = 2;

/// Floating-point operations done by [`matmul`] since the process started (2 per
/// multiply-add), for benchmarks' GFLOP/s.
pub fn flops_done() -> u64 {
    FLOPS.load(Ordering::Relaxed)
}

/// Counts the work of a product done outside gemm (the direct convolution) with gemm's.
pub(super) fn count_flops(multiply_adds: usize) {
    FLOPS.fetch_add(2 * multiply_adds as u64, Ordering::Relaxed);
}

/// C (m x n) = op(A) (m x k) * op(B) (k x n), plus C when `accumulate`.
/// `a` is stored m x k (or k x m when `a_t`), `b` k x n (or n x k when `b_t`), all row-major.
#[allow(clippy::too_many_arguments)]
pub fn matmul(
    m: usize,
    n: usize,
    k: usize,
    a: &[f32],
    a_t: bool,
    b: &[f32],
    b_t: bool,
    c: &mut [f32],
    accumulate: bool,
) {
    assert!(a.len() >= m * k && b.len() >= k * n && c.len() >= m * n, "matmul {m}x{k} * {k}x{n}: buffers too small");
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            c[..m * n].fill(0.0);
        }
        return;
    }
    // SAFETY: c holds at least m*n elements (asserted above).
    unsafe { raw_matmul(m, n, k, a, a_t, b, b_t, c.as_mut_ptr(), accumulate) }
}

/// # Safety
/// `c` must be valid for m*n writes (and reads when `accumulate`); `a`, `b` must hold the
/// m*k and k*n operands.
#[allow(clippy::too_many_arguments)]
unsafe fn raw_matmul(
    m: usize,
    n: usize,
    k: usize,
    a: &[f32],
    a_t: bool,
    b: &[f32],
    b_t: bool,
    c: *mut f32,
    accumulate: bool,
) {
    FLOPS.fetch_add(2 * (m * n * k) as u64, Ordering::Relaxed);
    let (a_rs, a_cs) = if a_t { (1, m as isize) } else { (k as isize, 1) };
    let (b_rs, b_cs) = if b_t { (1, k as isize) } else { (n as isize, 1) };
    let threads = rayon::current_num_threads();
    let work = m * n * k;
    // Wide products (a conv's columns are batch x pixels) split best by column blocks, one
    // single-threaded gemm per core; measured here up to 1.5x faster than gemm's own
    // threading on the predictor's shapes. Deep, narrow ones (weight gradients) are left to gemm.
    if threads > 1 && n >= 1024 * threads && work >= 1 << 18 {
        let block = n.div_ceil(threads).div_ceil(16) * 16;
        // SAFETY: the caller's contract: c is valid for m*n elements and ours alone.
        let out = unsafe { SharedMut::from_raw(c, m * n) };
        rayon::scope(|s| {
            for j0 in (0..n).step_by(block) {
                let nb = block.min(n - j0);
                s.spawn(move |_| {
                    let b_off = if b_t { j0 * k } else { j0 };
                    let dst = out.ptr_at(j0, (m - 1) * n + nb);
                    // SAFETY: column blocks are disjoint; each stays inside c, a and b.
                    unsafe {
                        gemm_call(
                            m,
                            nb,
                            k,
                            dst,
                            n as isize,
                            accumulate,
                            a.as_ptr(),
                            a_cs,
                            a_rs,
                            b[b_off..].as_ptr(),
                            b_cs,
                            b_rs,
                            gemm::Parallelism::None,
                        )
                    }
                });
            }
        });
        return;
    }
    // Deep products with a small result (weight gradients: cout x cin*k*k summed over batch x
    // pixels) give gemm too few output blocks to share between cores; split the sum instead:
    // the first part accumulates into c, the others into scratch that is added after. The parts
    // are fixed by the shape, never by the thread count, so that one core and many give the same
    // sums (a run's numbers must not depend on how many cores the sweep gave it).
    if k >= 2048 * K_PARTS && m * n <= 256 * 256 && work >= 1 << 20 {
        let chunk = k.div_ceil(K_PARTS).div_ceil(64) * 64;
        let parts: Vec<(usize, usize)> = (0..k).step_by(chunk).map(|k0| (k0, chunk.min(k - k0))).collect();
        let mut scratch: Vec<Vec<f32>> = parts[1..].iter().map(|_| Vec::with_capacity(m * n)).collect();
        // The first chunk accumulates into c as asked; the others write their scratch whole.
        // SAFETY: c is valid for m*n elements (the caller's contract), and each scratch buffer
        // has that capacity; every destination belongs to one task.
        let dsts: Vec<(SharedMut<'_>, bool)> = unsafe {
            std::iter::once((SharedMut::from_raw(c, m * n), accumulate))
                .chain(scratch.iter_mut().map(|buf| (SharedMut::from_raw(buf.as_mut_ptr(), m * n), false)))
                .collect()
        };
        rayon::scope(|s| {
            for (&(dst, acc), &(k0, kn)) in dsts.iter().zip(&parts) {
                s.spawn(move |_| {
                    let a_off = if a_t { k0 * m } else { k0 };
                    let b_off = if b_t { k0 } else { k0 * n };
                    let (ap, bp) = (a[a_off..].as_ptr(), b[b_off..].as_ptr());
                    let none = gemm::Parallelism::None;
                    let dst = dst.ptr_at(0, m * n);
                    // SAFETY: the K-chunks stay inside a and b; each destination holds m*n
                    // elements and is written by this task only.
                    unsafe { gemm_call(m, n, kn, dst, n as isize, acc, ap, a_cs, a_rs, bp, b_cs, b_rs, none) }
                });
            }
        });
        drop(dsts);
        // SAFETY: c is valid for m*n reads and writes, and no task holds it any more.
        let c = unsafe { std::slice::from_raw_parts_mut(c, m * n) };
        for mut buf in scratch {
            // SAFETY: the product wrote all m*n elements of the scratch buffer (no accumulation).
            unsafe { buf.set_len(m * n) };
            super::ops::add_into(c, &buf);
        }
        return;
    }
    let par =
        if threads > 1 && work >= 32 * 32 * 32 { gemm::Parallelism::Rayon(threads) } else { gemm::Parallelism::None };
    // SAFETY: the caller's contract covers c; a and b hold their operands (asserted by callers).
    unsafe { gemm_call(m, n, k, c, n as isize, accumulate, a.as_ptr(), a_cs, a_rs, b.as_ptr(), b_cs, b_rs, par) }
}

/// dst (row stride `dst_rs`, unit column stride) = lhs * rhs (+ dst when `accumulate`).
///
/// # Safety
/// All pointers must be valid for the m x n, m x k and k x n operands at these strides.
#[allow(clippy::too_many_arguments)]
unsafe fn gemm_call(
    m: usize,
    n: usize,
    k: usize,
    dst: *mut f32,
    dst_rs: isize,
    accumulate: bool,
    lhs: *const f32,
    lhs_cs: isize,
    lhs_rs: isize,
    rhs: *const f32,
    rhs_cs: isize,
    rhs_rs: isize,
    par: gemm::Parallelism,
) {
    // Caps gemm's kernel choice (FISX_ISA) before its first product picks one.
    super::isa::isa();
    // SAFETY: the caller's contract: every operand is valid at these strides.
    unsafe {
        gemm::gemm(
            m, n, k, dst, 1, dst_rs, accumulate, lhs, lhs_cs, lhs_rs, rhs, rhs_cs, rhs_rs, 1.0, 1.0, false, false,
            false, par,
        );
    }
}

/// A strided matrix operand: element (i, j) is at `ptr + i*rs + j*cs`. It lets a product
/// read a block of a larger row-major matrix (a conv's columns for a few images) in place,
/// transposed or not, without a copy.
/// It borrows the matrix it views, so it cannot outlive it.
#[derive(Clone, Copy, Debug)]
pub struct Strided<'a> {
    ptr: *const f32,
    rs: isize,
    cs: isize,
    _data: PhantomData<&'a [f32]>,
}

impl<'a> Strided<'a> {
    /// Columns `j0..j0 + cols` of the row-major `rows` x `row_len` matrix in `data`.
    pub fn columns(data: &'a [f32], rows: usize, row_len: usize, j0: usize, cols: usize) -> Strided<'a> {
        assert!(data.len() >= rows * row_len && j0 + cols <= row_len, "block outside its {rows}x{row_len} matrix");
        Strided { ptr: data[j0..].as_ptr(), rs: row_len as isize, cs: 1, _data: PhantomData }
    }
    /// The whole row-major matrix with rows of `row_len`.
    pub fn rows(data: &'a [f32], rows: usize, row_len: usize) -> Strided<'a> {
        Strided::columns(data, rows, row_len, 0, row_len)
    }
    /// `rows` x `cols` with rows `ld` apart (`ld >= cols`), the last row ending inside `data`.
    pub fn with_row_stride(data: &'a [f32], rows: usize, cols: usize, ld: usize) -> Strided<'a> {
        assert!(ld >= cols && (rows == 0 || data.len() >= (rows - 1) * ld + cols), "block outside its buffer");
        Strided { ptr: data.as_ptr(), rs: ld as isize, cs: 1, _data: PhantomData }
    }
    /// The transpose, as a view of the same memory.
    pub fn t(self) -> Strided<'a> {
        Strided { ptr: self.ptr, rs: self.cs, cs: self.rs, _data: PhantomData }
    }
}

/// C (m x n, row stride `c_rs`) = A (m x k) B (k x n), plus C when `accumulate`, on the
/// calling thread: for callers that already share the work out between cores.
///
/// # Safety
/// `a`, `b` must be valid for their m x k and k x n elements, `c` for the m x n block at row
/// stride `c_rs` (read too when `accumulate`), and no other thread may touch that block.
#[allow(clippy::too_many_arguments)]
pub unsafe fn matmul_serial(
    m: usize,
    n: usize,
    k: usize,
    a: Strided<'_>,
    b: Strided<'_>,
    c: *mut f32,
    c_rs: usize,
    accumulate: bool,
) {
    if m == 0 || n == 0 {
        return;
    }
    FLOPS.fetch_add(2 * (m * n * k) as u64, Ordering::Relaxed);
    if k == 0 {
        if !accumulate {
            for i in 0..m {
                // SAFETY: row i of the m x n block at stride c_rs (the caller's contract).
                unsafe { std::slice::from_raw_parts_mut(c.add(i * c_rs), n).fill(0.0) };
            }
        }
        return;
    }
    let none = gemm::Parallelism::None;
    // SAFETY: the caller's contract; a and b are views of live borrowed matrices.
    unsafe { gemm_call(m, n, k, c, c_rs as isize, accumulate, a.ptr, a.cs, a.rs, b.ptr, b.cs, b.rs, none) }
}

/// C (m x n, row stride `ldc`) += A B^T, where A is m x k and B is n x k, both with
/// contiguous rows (row strides `lda`, `ldb`): every output is a dot product of two rows.
///
/// This is the shape of a weight gradient (dZ times the im2col matrix transposed: a small
/// result summed over a run of pixels). There gemm's packing transposes both operands and,
/// for thin layers, reaches a third of its usual rate (measured here: 33 GFLOP/s on one
/// core for 16 x 48 over 1,024 pixels). With AVX2 and FMA (or AVX-512), and sums of at least
/// [`ABT_MIN_K`] terms, each block of 4 x 3 outputs keeps twelve 8-lane (16-lane) sums in
/// registers instead (98 GFLOP/s on that shape with AVX2); shorter sums go to gemm, which is
/// faster on them.
#[allow(clippy::too_many_arguments)]
pub fn matmul_abt_into(
    m: usize,
    n: usize,
    k: usize,
    a: &[f32],
    lda: usize,
    b: &[f32],
    ldb: usize,
    c: &mut [f32],
    ldc: usize,
) {
    abt(m, n, k, a, lda, b, ldb, c, ldc, k >= ABT_MIN_K)
}

/// Shortest sum [`matmul_abt_into`] takes its own kernel for (measured: at 128 terms gemm
/// is faster, at 256 the kernel).
pub const ABT_MIN_K: usize = 256;

#[allow(clippy::too_many_arguments)]
fn abt(
    m: usize,
    n: usize,
    k: usize,
    a: &[f32],
    lda: usize,
    b: &[f32],
    ldb: usize,
    c: &mut [f32],
    ldc: usize,
    own: bool,
) {
    if m == 0 || n == 0 || k == 0 {
        return;
    }
    assert!(
        a.len() >= (m - 1) * lda + k && b.len() >= (n - 1) * ldb + k && c.len() >= (m - 1) * ldc + n,
        "matmul_abt_into {m}x{k} * ({n}x{k})^T: buffers too small"
    );
    #[cfg(target_arch = "x86_64")]
    if own {
        let isa = super::isa::isa();
        if isa >= Isa::Avx2 {
            FLOPS.fetch_add(2 * (m * n * k) as u64, Ordering::Relaxed);
            let (a, b, c) = (a.as_ptr(), RowsOfB::Contiguous { b: b.as_ptr(), ldb }, c.as_mut_ptr());
            // SAFETY: isa() never exceeds what the CPU has; the bounds were asserted above.
            unsafe {
                match isa {
                    Isa::Avx512 => abt_avx512::run(m, n, k, a, lda, b, c, ldc),
                    _ => abt_avx2::run(m, n, k, a, lda, b, c, ldc),
                }
            }
            return;
        }
    }
    let _ = own;
    let (am, bm) = (Strided::with_row_stride(a, m, k, lda), Strided::with_row_stride(b, n, k, ldb));
    // SAFETY: bounds asserted above; c is exclusively borrowed.
    unsafe { matmul_serial(m, n, k, am, bm.t(), c.as_mut_ptr(), ldc, true) }
}

/// Whether [`matmul_abt_windows`] takes a product of `m` rows of A over `k` terms from
/// windows with rows of `wo`: where [`matmul_abt_into`] takes fisx's kernel on this CPU and a
/// vector never straddles two rows of a window (so the kernel reads the same values in the
/// same order), for 32 rows or more. Measured on a Zen 5 EPYC, one thread: e2's weight
/// gradient (32 rows) 7% faster than through im2col, d2's and d1's 6-13%, but e1's (16 rows,
/// over an im2col of only 48) 10% slower; it keeps im2col.
pub(super) fn abt_reads_windows(m: usize, k: usize, wo: usize) -> bool {
    let lanes = match super::isa::isa() {
        Isa::Avx512 => 16,
        Isa::Avx2 => 8,
        Isa::Portable => return false,
    };
    cfg!(target_arch = "x86_64") && m >= 32 && k >= ABT_MIN_K && wo.is_multiple_of(lanes)
}

/// C (m x terms, row stride `ldc`) += A B^T, where A is m x k (row stride `lda`) and B is
/// the im2col matrix of `images` whose windows `win` gives (row r of image i at
/// `win.offsets[i * terms + r]`), read where it lies instead of copied out first: the values
/// of [`matmul_abt_into`] on the im2col matrix, bit for bit, where [`abt_reads_windows`].
pub(super) fn matmul_abt_windows(
    m: usize,
    a: &[f32],
    lda: usize,
    win: &Windows<'_>,
    images: usize,
    c: &mut [f32],
    ldc: usize,
) {
    let terms = win.offsets.len() / images.max(1);
    let k = images * win.ho * win.wo;
    assert!(abt_reads_windows(m, k, win.wo), "matmul_abt_windows: {m} x {k} over rows of {} does not suit", win.wo);
    if terms == 0 {
        return;
    }
    let span = (win.ho - 1) * win.wq + win.wo;
    assert!(
        win.offsets.len() == images * terms
            && win.offsets.iter().all(|&o| o + span <= win.data.len())
            && a.len() >= (m - 1) * lda + k
            && c.len() >= (m - 1) * ldc + terms,
        "matmul_abt_windows {m}x{k} * ({terms}x{k})^T: buffers too small"
    );
    FLOPS.fetch_add(2 * (m * terms * k) as u64, Ordering::Relaxed);
    let b = RowsOfB::Windows { win, images, terms };
    #[cfg(target_arch = "x86_64")]
    // SAFETY: abt_reads_windows() checked that the CPU runs the kernel and that its vectors
    // tile the windows' rows; the bounds were asserted above.
    unsafe {
        match super::isa::isa() {
            Isa::Avx512 => abt_avx512::run(m, terms, k, a.as_ptr(), lda, b, c.as_mut_ptr(), ldc),
            _ => abt_avx2::run(m, terms, k, a.as_ptr(), lda, b, c.as_mut_ptr(), ldc),
        }
    }
}

/// Where fisx's A B^T kernel reads B's n rows of k: contiguous rows, or the windows of a
/// convolution's input phases (the im2col rows where they lie, each k = images x ho x wo
/// terms long, image by image and row by row).
#[derive(Clone, Copy)]
enum RowsOfB<'a> {
    Contiguous { b: *const f32, ldb: usize },
    Windows { win: &'a Windows<'a>, images: usize, terms: usize },
}

/// fisx's A B^T kernel for one vector width: `$feature` the target features, `$lanes` floats
/// per vector, and the intrinsics for that width.
macro_rules! abt_kernel {
    ($name:ident, $feature:literal, $lanes:literal, $zero:ident, $load:ident, $fmadd:ident, $hsum:path) => {
        #[cfg(target_arch = "x86_64")]
        mod $name {
            use std::arch::x86_64::*;

            use super::RowsOfB;

            /// Dot products of MI rows of A with the NJ rows of B from row `j0`, added into C:
            /// each a chain of vector multiply-adds over the terms in order, a tree of adds
            /// over its lanes, then the terms past the last whole vector.
            ///
            /// # Safety
            /// The target features present; `a` holds MI rows of `k` at stride `lda`, `b` rows
            /// j0..j0 + NJ of `k` terms, `c` MI rows of NJ at stride `ldc`.
            #[target_feature(enable = $feature)]
            unsafe fn block<const MI: usize, const NJ: usize>(
                k: usize,
                a: *const f32,
                lda: usize,
                b: RowsOfB<'_>,
                j0: usize,
                c: *mut f32,
                ldc: usize,
            ) {
                // SAFETY: every load and store stays inside the rows the caller vouches for; the
                // vector loads read $lanes of the k elements only while p + $lanes <= k.
                unsafe {
                    let mut acc = [[$zero(); NJ]; MI];
                    let mut p = 0;
                    match b {
                        RowsOfB::Contiguous { b, ldb } => {
                            while p + $lanes <= k {
                                let bv: [_; NJ] = std::array::from_fn(|j| $load(b.add((j0 + j) * ldb + p)));
                                for (i, row) in acc.iter_mut().enumerate() {
                                    let av = $load(a.add(i * lda + p));
                                    for (j, sum) in row.iter_mut().enumerate() {
                                        *sum = $fmadd(av, bv[j], *sum);
                                    }
                                }
                                p += $lanes;
                            }
                        }
                        // The same terms in the same order: image by image, row by row of
                        // the window, whose rows hold whole vectors.
                        RowsOfB::Windows { win, images, terms } => {
                            for img in 0..images {
                                let base: [*const f32; NJ] =
                                    std::array::from_fn(|j| win.data.as_ptr().add(win.offsets[img * terms + j0 + j]));
                                for oh in 0..win.ho {
                                    let row = oh * win.wq;
                                    for ow in (0..win.wo).step_by($lanes) {
                                        let bv: [_; NJ] = std::array::from_fn(|j| $load(base[j].add(row + ow)));
                                        for (i, sums) in acc.iter_mut().enumerate() {
                                            let av = $load(a.add(i * lda + p));
                                            for (j, sum) in sums.iter_mut().enumerate() {
                                                *sum = $fmadd(av, bv[j], *sum);
                                            }
                                        }
                                        p += $lanes;
                                    }
                                }
                            }
                        }
                    }
                    for (i, row) in acc.iter().enumerate() {
                        for (j, sum) in row.iter().enumerate() {
                            // A tree of vector adds: the sums are as short as 256 terms, so a
                            // lane-by-lane scalar reduction took as long as the products.
                            let mut t = $hsum(*sum);
                            // Windows hold whole vectors (matmul_abt_windows): no tail.
                            if let RowsOfB::Contiguous { b, ldb } = b {
                                for q in p..k {
                                    t += *a.add(i * lda + q) * *b.add((j0 + j) * ldb + q);
                                }
                            }
                            *c.add(i * ldc + j) += t;
                        }
                    }
                }
            }

            /// # Safety
            /// The target features present; a, b, c hold their m x k, n x k and m x n operands at these strides.
            #[target_feature(enable = $feature)]
            #[allow(clippy::too_many_arguments)]
            pub unsafe fn run(
                m: usize,
                n: usize,
                k: usize,
                a: *const f32,
                lda: usize,
                b: RowsOfB<'_>,
                c: *mut f32,
                ldc: usize,
            ) {
                // SAFETY: blocks of at most 4 x 3 tile the m x n result; each reads its rows of a and
                // b and writes its block of c, all inside the operands the caller vouches for.
                unsafe {
                    let mut i = 0;
                    while i < m {
                        let rows = (m - i).min(4);
                        let mut j = 0;
                        while j < n {
                            let cols = (n - j).min(3);
                            let (ap, cp) = (a.add(i * lda), c.add(i * ldc + j));
                            match (rows, cols) {
                                (4, 3) => block::<4, 3>(k, ap, lda, b, j, cp, ldc),
                                (4, 2) => block::<4, 2>(k, ap, lda, b, j, cp, ldc),
                                (4, 1) => block::<4, 1>(k, ap, lda, b, j, cp, ldc),
                                (_, 3) => (0..rows)
                                    .for_each(|r| block::<1, 3>(k, ap.add(r * lda), lda, b, j, cp.add(r * ldc), ldc)),
                                (_, 2) => (0..rows)
                                    .for_each(|r| block::<1, 2>(k, ap.add(r * lda), lda, b, j, cp.add(r * ldc), ldc)),
                                _ => (0..rows)
                                    .for_each(|r| block::<1, 1>(k, ap.add(r * lda), lda, b, j, cp.add(r * ldc), ldc)),
                            }
                            j += cols;
                        }
                        i += rows;
                    }
                }
            }
        }
    };
}

abt_kernel!(abt_avx2, "avx2,fma", 8, _mm256_setzero_ps, _mm256_loadu_ps, _mm256_fmadd_ps, super::hsum256);
abt_kernel!(abt_avx512, "avx512f", 16, _mm512_setzero_ps, _mm512_loadu_ps, _mm512_fmadd_ps, _mm512_reduce_add_ps);

/// The sum of an AVX vector's 8 lanes: halves added, then pairs (a fixed order).
///
/// # Safety
/// AVX present.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn hsum256(v: std::arch::x86_64::__m256) -> f32 {
    use std::arch::x86_64::*;
    let s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
    let s = _mm_add_ps(s, _mm_movehl_ps(s, s));
    _mm_cvtss_f32(_mm_add_ss(s, _mm_shuffle_ps::<1>(s, s)))
}

/// A fresh m x n product op(A) op(B), without zero-filling the buffer first: gemm writes
/// every element when it does not read the destination.
pub fn matmul_new(m: usize, n: usize, k: usize, a: &[f32], a_t: bool, b: &[f32], b_t: bool) -> Vec<f32> {
    assert!(a.len() >= m * k && b.len() >= k * n, "matmul {m}x{k} * {k}x{n}: buffers too small");
    if k == 0 || m == 0 || n == 0 {
        return vec![0.0; m * n];
    }
    let mut c: Vec<f32> = Vec::with_capacity(m * n);
    // SAFETY: gemm without accumulation writes all m*n elements through the raw pointer and
    // reads none; only then is the length set, so no uninitialised value is ever read.
    unsafe {
        raw_matmul(m, n, k, a, a_t, b, b_t, c.as_mut_ptr(), false);
        c.set_len(m * n);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(m: usize, n: usize, k: usize, a: &[f32], a_t: bool, b: &[f32], b_t: bool) -> Vec<f32> {
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                for p in 0..k {
                    let av = if a_t { a[p * m + i] } else { a[i * k + p] };
                    let bv = if b_t { b[j * k + p] } else { b[p * n + j] };
                    c[i * n + j] += av * bv;
                }
            }
        }
        c
    }

    /// Deep products with a small result take the split-K path: each core sums part of K.
    #[test]
    fn split_k_products_match_the_naive_sum() {
        let (m, n, k) = (24, 40, 13_001);
        let a: Vec<f32> = (0..m * k).map(|i| ((i % 97) as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..k * n).map(|i| ((i % 89) as f32 * 0.11).cos()).collect();
        for threads in [2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            for a_t in [false, true] {
                for b_t in [false, true] {
                    let want = naive(m, n, k, &a, a_t, &b, b_t);
                    let mut c = vec![1.0; m * n];
                    pool.install(|| matmul(m, n, k, &a, a_t, &b, b_t, &mut c, true));
                    let fresh = pool.install(|| matmul_new(m, n, k, &a, a_t, &b, b_t));
                    for ((x, f), y) in c.iter().zip(&fresh).zip(&want) {
                        assert!((x - 1.0 - y).abs() < 1e-2 && (f - y).abs() < 1e-2, "{x} {f} vs {y}");
                    }
                }
            }
        }
    }

    /// Every path (column blocks, split K, gemm's own threading) gives the same bits on one
    /// core as on several: a sweep splits the cores between runs, and a run's numbers must not
    /// follow.
    #[test]
    fn products_do_not_depend_on_the_thread_count() {
        for &(m, n, k) in &[(16, 5000, 200), (24, 40, 13_001), (64, 96, 300)] {
            let a: Vec<f32> = (0..m * k).map(|i| ((i % 97) as f32 * 0.37).sin()).collect();
            let b: Vec<f32> = (0..k * n).map(|i| ((i % 89) as f32 * 0.11).cos()).collect();
            let on = |threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                pool.install(|| matmul_new(m, n, k, &a, false, &b, false))
            };
            let one = on(1);
            for threads in [2, 3] {
                let many = on(threads);
                assert!(
                    one.iter().zip(&many).all(|(x, y)| x.to_bits() == y.to_bits()),
                    "{m}x{n}x{k}: 1 thread and {threads} differ"
                );
            }
        }
    }

    /// The A B^T product by each of fisx's kernels this CPU can run and by gemm, on shapes
    /// with every edge block (tails of each vector width included).
    fn contiguous(b: &[f32], ldb: usize) -> RowsOfB<'_> {
        RowsOfB::Contiguous { b: b.as_ptr(), ldb }
    }

    #[test]
    fn abt_products_match_the_naive_sum() {
        type Kernel = fn(usize, usize, usize, &[f32], usize, &[f32], usize, &mut [f32], usize);
        let mut kernels: Vec<(&str, Kernel)> =
            vec![("gemm", |m, n, k, a, lda, b, ldb, c, ldc| abt(m, n, k, a, lda, b, ldb, c, ldc, false))];
        #[cfg(target_arch = "x86_64")]
        {
            if super::super::isa::detected() >= Isa::Avx2 {
                kernels.push(("avx2", |m, n, k, a, lda, b, ldb, c, ldc| {
                    // SAFETY: pushed only where the CPU has the features; the test's buffers
                    // hold the operands at these strides.
                    unsafe { abt_avx2::run(m, n, k, a.as_ptr(), lda, contiguous(b, ldb), c.as_mut_ptr(), ldc) }
                }));
            }
            if super::super::isa::detected() >= Isa::Avx512 {
                kernels.push(("avx512", |m, n, k, a, lda, b, ldb, c, ldc| {
                    // SAFETY: as above.
                    unsafe { abt_avx512::run(m, n, k, a.as_ptr(), lda, contiguous(b, ldb), c.as_mut_ptr(), ldc) }
                }));
            }
        }
        let shapes = [(1, 1, 1), (5, 7, 37), (16, 48, 300), (9, 4, 8), (4, 3, 7), (6, 5, 15), (3, 2, 16), (4, 3, 33)];
        for &(m, n, k) in &shapes {
            let (lda, ldb, ldc) = (k + 3, k + 1, n + 2);
            let a: Vec<f32> = (0..m * lda).map(|i| ((i % 97) as f32 * 0.37).sin()).collect();
            let b: Vec<f32> = (0..n * ldb).map(|i| ((i % 89) as f32 * 0.11).cos()).collect();
            for (name, kernel) in &kernels {
                let mut c = vec![0.5f32; m * ldc];
                kernel(m, n, k, &a, lda, &b, ldb, &mut c, ldc);
                for i in 0..m {
                    for j in 0..n {
                        let want: f32 = 0.5 + (0..k).map(|p| a[i * lda + p] * b[j * ldb + p]).sum::<f32>();
                        assert!((c[i * ldc + j] - want).abs() < 1e-3, "{name}: ({i}, {j}) of {m}x{n}x{k}");
                    }
                    assert!(c[i * ldc + n..(i + 1) * ldc].iter().all(|&v| v == 0.5), "{name}: padding written");
                }
            }
        }
        println!("A B^T kernels checked: {:?}", kernels.iter().map(|k| k.0).collect::<Vec<_>>());
    }

    /// fisx's A B^T kernel reading B's rows from windows gives the bits it gives on a copy of
    /// them (the im2col matrix), with each width the CPU runs: windows of one vector a row and
    /// of several, one image and three, edge blocks of rows and columns, rows at a stride
    /// past their end and windows that overlap.
    #[test]
    fn abt_over_windows_is_abt_over_their_copy_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        {
            type Kernel = unsafe fn(usize, usize, usize, *const f32, usize, RowsOfB<'_>, *mut f32, usize);
            let mut kernels: Vec<(usize, Kernel)> = Vec::new();
            if super::super::isa::detected() >= Isa::Avx2 {
                kernels.push((8, abt_avx2::run));
            }
            if super::super::isa::detected() >= Isa::Avx512 {
                kernels.push((16, abt_avx512::run));
            }
            let mut taken = 0;
            for &(m, terms, images, ho, wo, wq) in
                &[(5, 7, 1, 3, 16, 19), (4, 6, 3, 2, 32, 32), (9, 4, 2, 5, 8, 11), (1, 1, 1, 1, 16, 16)]
            {
                let data: Vec<f32> = (0..900).map(|i| ((i % 83) as f32 * 0.29).sin()).collect();
                let span = (ho - 1) * wq + wo;
                let offsets: Vec<usize> = (0..images * terms).map(|i| (i * 37) % (data.len() - span)).collect();
                let win = Windows { data: &data, offsets: &offsets, ho, wo, wq };
                let k = images * ho * wo;
                // B's rows copied out: row r is image 0's window r, then image 1's, ...
                let b: Vec<f32> = (0..terms)
                    .flat_map(|r| (0..images).map(move |i| (r, i)))
                    .flat_map(|(r, i)| (0..ho).flat_map(move |oh| (0..wo).map(move |ow| (r, i, oh, ow))))
                    .map(|(r, i, oh, ow)| data[offsets[i * terms + r] + oh * wq + ow])
                    .collect();
                let lda = k + 5;
                let a: Vec<f32> = (0..m * lda).map(|i| ((i % 97) as f32 * 0.37).cos()).collect();
                for &(lanes, kernel) in &kernels {
                    if wo % lanes != 0 {
                        continue;
                    }
                    taken += 1;
                    let (mut want, mut got) = (vec![0.25f32; m * terms], vec![0.25f32; m * terms]);
                    // SAFETY: the CPU runs the kernel; the operands hold m x k, terms x k and m x
                    // terms at these strides, and the windows' rows hold whole vectors.
                    unsafe {
                        kernel(
                            m,
                            terms,
                            k,
                            a.as_ptr(),
                            lda,
                            RowsOfB::Contiguous { b: b.as_ptr(), ldb: k },
                            want.as_mut_ptr(),
                            terms,
                        );
                        kernel(
                            m,
                            terms,
                            k,
                            a.as_ptr(),
                            lda,
                            RowsOfB::Windows { win: &win, images, terms },
                            got.as_mut_ptr(),
                            terms,
                        );
                    }
                    let differ = got.iter().zip(&want).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
                    assert_eq!(
                        differ, 0,
                        "{lanes} lanes, {m}x{terms} over {images} windows of {ho}x{wo}: {differ} differ"
                    );
                    let naive: Vec<f32> = (0..m * terms)
                        .map(|o| 0.25 + (0..k).map(|p| a[o / terms * lda + p] * b[o % terms * k + p]).sum::<f32>())
                        .collect();
                    assert!(got.iter().zip(&naive).all(|(x, y)| (x - y).abs() < 1e-3), "{lanes} lanes: not the sum");
                }
            }
            let want_taken = match super::super::isa::detected() {
                Isa::Avx512 => 4 + 3,
                Isa::Avx2 => 4,
                Isa::Portable => 0,
            };
            assert_eq!(taken, want_taken, "the windowed kernels ran on {taken} of the cases");
        }
    }

    #[test]
    fn all_transpose_combinations() {
        let (m, n, k) = (7, 5, 11);
        let a: Vec<f32> = (0..m * k).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..k * n).map(|i| (i as f32 * 0.11).cos()).collect();
        for a_t in [false, true] {
            for b_t in [false, true] {
                let mut c = vec![1.0; m * n];
                matmul(m, n, k, &a, a_t, &b, b_t, &mut c, true);
                let want = naive(m, n, k, &a, a_t, &b, b_t);
                for (x, y) in c.iter().zip(&want) {
                    assert!((x - 1.0 - y).abs() < 1e-4);
                }
            }
        }
    }
}
