//! Pointwise activations, fused into the ops that produce them (bias add, BatchNorm).
//! Each derivative is written in terms of the activation's *output*, so backward passes keep
//! only the output.

use super::isa::Isa;
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Act {
    Identity,
    LeakyRelu(f32),
    Tanh,
    Sigmoid,
}

impl Act {
    #[inline(always)]
    pub fn apply(self, z: f32) -> f32 {
        match self {
            Act::Identity => z,
            Act::LeakyRelu(a) => {
                if z > 0.0 {
                    z
                } else {
                    a * z
                }
            }
            Act::Tanh => tanh(z),
            Act::Sigmoid => sigmoid(z),
        }
    }

    /// d act / dz at the point whose output is `y`. Leaky ReLU with a positive slope keeps
    /// the sign, so the output tells which side of zero the input was on.
    #[inline(always)]
    pub fn grad_from_output(self, y: f32) -> f32 {
        match self {
            Act::Identity => 1.0,
            Act::LeakyRelu(a) => {
                if y > 0.0 {
                    1.0
                } else {
                    a
                }
            }
            Act::Tanh => 1.0 - y * y,
            Act::Sigmoid => y * (1.0 - y),
        }
    }
}

#[inline(always)]
pub fn sigmoid(z: f32) -> f32 {
    1.0 / (1.0 + exp(-z))
}

/// tanh through one exp: libm's tanhf is several times slower and this is on the hot path.
/// Absolute error below 1e-7; saturates cleanly for large |z|.
#[inline(always)]
pub fn tanh(z: f32) -> f32 {
    let z = z.clamp(-15.0, 15.0);
    1.0 - 2.0 / (exp(2.0 * z) + 1.0)
}

/// e^z for the activations: Cody-Waite reduction to r = z - n ln 2 with |r| <= ln 2 / 2 and
/// Cephes' degree-7 polynomial for e^r, scaled by 2^n through the exponent bits.
///
/// libm's expf is a call per element, so the loops of tanh and sigmoid did not vectorise
/// (a tenth of a closed-loop decision went to it). This is plain multiplies and adds, no
/// table, no branch and no fused multiply-add (Rust never contracts a*b+c), so those loops
/// vectorise at whatever width the compiler targets and give the same bits on every CPU.
/// Relative error under 1e-7 of e^z (within an ulp). z is clamped to [-87, 88], where e^z
/// stays a normal float (the activations saturate long before).
#[inline(always)]
pub fn exp(z: f32) -> f32 {
    // 1.5 * 2^23: adding it rounds to an integer held in the low bits of the mantissa.
    const ROUND: f32 = 12_582_912.0;
    // ln 2 split so that n * LN2_HI is exact for the n here (|n| <= 127).
    const LN2_HI: f32 = 0.693_359_4;
    const LN2_LO: f32 = -2.121_944_4e-4;
    let z = z.clamp(-87.0, 88.0);
    let shifted = z * std::f32::consts::LOG2_E + ROUND;
    let n = shifted - ROUND;
    let r = (z - n * LN2_HI) - n * LN2_LO;
    let p =
        ((((1.987_569_2e-4 * r + 1.398_2e-3) * r + 8.333_452e-3) * r + 4.166_579_6e-2) * r + 0.166_666_65) * r + 0.5;
    let e_r = p * (r * r) + r + 1.0;
    // 2^n: n + 127 in the exponent field (n is the low bits of `shifted`, as two's complement).
    let two_n = f32::from_bits((shifted.to_bits().wrapping_sub(ROUND.to_bits()).wrapping_add(127)) << 23);
    e_r * two_n
}

/// out[i] = act(pre(i)), with the match on the activation outside the loop so that each arm
/// compiles to its own vectorised loop.
#[inline(always)]
pub fn apply_into(out: &mut [f32], act: Act, pre: impl Fn(usize) -> f32) {
    match act {
        Act::Identity => out.iter_mut().enumerate().for_each(|(i, o)| *o = pre(i)),
        Act::LeakyRelu(a) => out.iter_mut().enumerate().for_each(|(i, o)| {
            let z = pre(i);
            *o = if z > 0.0 { z } else { a * z }
        }),
        Act::Tanh => out.iter_mut().enumerate().for_each(|(i, o)| *o = tanh(pre(i))),
        Act::Sigmoid => out.iter_mut().enumerate().for_each(|(i, o)| *o = sigmoid(pre(i))),
    }
}

/// Minimum elements per parallel task: below it, rayon's overhead outweighs the work.
pub const PAR_MIN: usize = 1 << 14;

/// y[c, :] = act(y[c, :] + b[c]) over planes of `plane` elements.
pub fn bias_act(y: &mut [f32], bias: Option<&[f32]>, plane: usize, act: Act) {
    bias_affine_act(y, bias, None, plane, act)
}

/// A per-channel affine map z -> z * scale[c] + shift[c]: an eval-mode BatchNorm.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelAffine {
    pub scale: Vec<f32>,
    pub shift: Vec<f32>,
}

/// y[c, :] = act((y[c, :] + b[c]) * scale[c] + shift[c]) over planes of `plane` elements (the
/// affine skipped where `affine` is None): the arithmetic of a bias pass and then a BatchNorm
/// pass, in one pass. Each case has its own loop, so that each vectorises and none computes
/// more than the separate passes did (the results are theirs bit for bit).
pub fn bias_affine_act(y: &mut [f32], bias: Option<&[f32]>, affine: Option<&ChannelAffine>, plane: usize, act: Act) {
    if bias.is_none() && affine.is_none() && act == Act::Identity {
        return;
    }
    let f = |(c, row): (usize, &mut [f32])| bias_affine_act_channel(row, c, bias, affine, act);
    if y.len() >= PAR_MIN {
        y.par_chunks_mut(plane).enumerate().for_each(f);
    } else {
        y.chunks_mut(plane).enumerate().for_each(f);
    }
}

/// [`bias_affine_act`] on elements of channel `c` only (any run of that channel's plane):
/// for ops that finish their output a piece at a time and pass over each piece while it is
/// still in cache.
pub fn bias_affine_act_channel(
    row: &mut [f32],
    c: usize,
    bias: Option<&[f32]>,
    affine: Option<&ChannelAffine>,
    act: Act,
) {
    let scale_shift = affine.map(|af| (af.scale[c], af.shift[c]));
    affine_act_on(super::isa::isa(), row, bias.map(|b| b[c]), scale_shift, act)
}

super::isa::vectorized_fn! {
    /// row = act(affine(row + b)) at the width of `set` (see [`affine_act`]).
    pub(crate) fn affine_act_on = affine_act(row: &mut [f32], b: Option<f32>, scale_shift: Option<(f32, f32)>, act: Act)
}

/// The loops of [`affine_act_on`]: act((row + b) * s + t), each part skipped where absent,
/// except that a missing bias is added as 0 without the affine, as the bias pass did.
#[inline(always)]
fn affine_act(row: &mut [f32], b: Option<f32>, scale_shift: Option<(f32, f32)>, act: Act) {
    match (scale_shift, b) {
        (None, b) => {
            let b = b.unwrap_or(0.0);
            apply_in_place(row, act, |v| v + b)
        }
        (Some((s, t)), Some(b)) => apply_in_place(row, act, |v| (v + b) * s + t),
        (Some((s, t)), None) => apply_in_place(row, act, |v| v * s + t),
    }
}

/// row[i] = act(pre(row[i])), one loop per activation.
#[inline(always)]
fn apply_in_place(row: &mut [f32], act: Act, pre: impl Fn(f32) -> f32) {
    match act {
        Act::Identity => row.iter_mut().for_each(|v| *v = pre(*v)),
        Act::LeakyRelu(a) => row.iter_mut().for_each(|v| {
            let z = pre(*v);
            *v = if z > 0.0 { z } else { a * z }
        }),
        Act::Tanh => row.iter_mut().for_each(|v| *v = tanh(pre(*v))),
        Act::Sigmoid => row.iter_mut().for_each(|v| *v = sigmoid(pre(*v))),
    }
}

/// dz = dy * act'(y), in place, on the calling thread. One loop per activation so that each
/// vectorises (inlined, at the width of its caller: see [`act_backward`]).
#[inline(always)]
pub fn act_backward_serial(d: &mut [f32], y: &[f32], act: Act) {
    match act {
        Act::Identity => {}
        Act::LeakyRelu(a) => d.iter_mut().zip(y).for_each(|(g, &o)| *g *= if o > 0.0 { 1.0 } else { a }),
        Act::Tanh => d.iter_mut().zip(y).for_each(|(g, &o)| *g *= 1.0 - o * o),
        Act::Sigmoid => d.iter_mut().zip(y).for_each(|(g, &o)| *g *= o * (1.0 - o)),
    }
}

/// dz = dy * act'(y), in place, shared between the cores when large.
pub fn act_backward(dy: &mut [f32], y: &[f32], act: Act) {
    if act == Act::Identity {
        return;
    }
    let set = super::isa::isa();
    if dy.len() >= PAR_MIN {
        dy.par_chunks_mut(PAR_MIN).zip(y.par_chunks(PAR_MIN)).for_each(|(d, y)| act_backward_on(set, d, y, act));
    } else {
        act_backward_on(set, dy, y, act);
    }
}

super::isa::vectorized_fn! {
    /// [`act_backward_serial`] at the width of `set`.
    fn act_backward_on = act_backward_serial(d: &mut [f32], y: &[f32], act: Act)
}

/// db[c] += sum of dz over channel c's plane.
pub fn bias_grad(db: &mut [f32], dz: &[f32], plane: usize) {
    debug_assert_eq!(dz.len(), db.len() * plane, "bias_grad: {} values for {} planes of {plane}", dz.len(), db.len());
    let set = super::isa::isa();
    let sums: Vec<f32> = if dz.len() >= PAR_MIN {
        dz.par_chunks(SUM_LANES * plane).flat_map_iter(|g| plane_sums(set, g, plane)).collect()
    } else {
        plane_sums(set, dz, plane)
    };
    for (d, s) in db.iter_mut().zip(sums) {
        *d += s;
    }
}

/// Most channels [`plane_sums`] adds up side by side.
const SUM_LANES: usize = 8;

/// Each `plane`-long run of `xs` summed front to back from -0.0, as `iter().sum()` does, so
/// with the same bits. A sum is a chain of dependent adds, each waiting for the one before;
/// [`SUM_LANES`] channels at a time keep that many chains in flight, with AVX2 in the lanes
/// of one vector ([`sums_of_eight_avx2`]).
fn plane_sums(set: Isa, xs: &[f32], plane: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(xs.len() / plane.max(1));
    if plane == 0 {
        return out;
    }
    let mut groups = xs.chunks_exact(SUM_LANES * plane);
    for g in &mut groups {
        #[cfg(target_arch = "x86_64")]
        if set >= Isa::Avx2 {
            // SAFETY: the CPU has AVX2 (no set beyond the CPU's is ever chosen).
            out.extend_from_slice(&unsafe { sums_of_eight_avx2(g, plane) });
            continue;
        }
        let _ = set;
        out.extend_from_slice(&sums_side_by_side::<SUM_LANES>(g, plane));
    }
    let rest = groups.remainder();
    match rest.len() / plane {
        0 => {}
        1 => out.push(rest.iter().sum::<f32>()),
        2 => out.extend_from_slice(&sums_side_by_side::<2>(rest, plane)),
        3 => out.extend_from_slice(&sums_side_by_side::<3>(rest, plane)),
        4 => out.extend_from_slice(&sums_side_by_side::<4>(rest, plane)),
        5 => out.extend_from_slice(&sums_side_by_side::<5>(rest, plane)),
        6 => out.extend_from_slice(&sums_side_by_side::<6>(rest, plane)),
        _ => out.extend_from_slice(&sums_side_by_side::<7>(rest, plane)),
    }
    out
}

/// The sums of the 8 runs of `plane` in `g`, each front to back from -0.0, with one vector
/// holding all eight: each block of 8 terms a run is loaded a row per run, transposed (so
/// that vector j holds every run's term j) and added in order. The scalar chains ran at
/// about half a term per cycle.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sums_of_eight_avx2(g: &[f32], plane: usize) -> [f32; 8] {
    use std::arch::x86_64::*;
    assert!(g.len() >= 8 * plane);
    let whole = plane / 8 * 8;
    let mut acc = _mm256_set1_ps(-0.0);
    for i0 in (0..whole).step_by(8) {
        // SAFETY: row c's terms i0..i0 + 8 lie inside g (asserted above).
        let r: [__m256; 8] = std::array::from_fn(|c| unsafe { _mm256_loadu_ps(g.as_ptr().add(c * plane + i0)) });
        let (t0, t1) = (_mm256_unpacklo_ps(r[0], r[1]), _mm256_unpackhi_ps(r[0], r[1]));
        let (t2, t3) = (_mm256_unpacklo_ps(r[2], r[3]), _mm256_unpackhi_ps(r[2], r[3]));
        let (t4, t5) = (_mm256_unpacklo_ps(r[4], r[5]), _mm256_unpackhi_ps(r[4], r[5]));
        let (t6, t7) = (_mm256_unpacklo_ps(r[6], r[7]), _mm256_unpackhi_ps(r[6], r[7]));
        let (u0, u1) = (_mm256_shuffle_ps::<0x44>(t0, t2), _mm256_shuffle_ps::<0xEE>(t0, t2));
        let (u2, u3) = (_mm256_shuffle_ps::<0x44>(t1, t3), _mm256_shuffle_ps::<0xEE>(t1, t3));
        let (u4, u5) = (_mm256_shuffle_ps::<0x44>(t4, t6), _mm256_shuffle_ps::<0xEE>(t4, t6));
        let (u6, u7) = (_mm256_shuffle_ps::<0x44>(t5, t7), _mm256_shuffle_ps::<0xEE>(t5, t7));
        // Term j of every run, j = 0..8 in order.
        let columns = [
            _mm256_permute2f128_ps::<0x20>(u0, u4),
            _mm256_permute2f128_ps::<0x20>(u1, u5),
            _mm256_permute2f128_ps::<0x20>(u2, u6),
            _mm256_permute2f128_ps::<0x20>(u3, u7),
            _mm256_permute2f128_ps::<0x31>(u0, u4),
            _mm256_permute2f128_ps::<0x31>(u1, u5),
            _mm256_permute2f128_ps::<0x31>(u2, u6),
            _mm256_permute2f128_ps::<0x31>(u3, u7),
        ];
        for col in columns {
            acc = _mm256_add_ps(acc, col);
        }
    }
    let mut sums = [0f32; 8];
    // SAFETY: sums holds 8 floats.
    unsafe { _mm256_storeu_ps(sums.as_mut_ptr(), acc) };
    for (c, s) in sums.iter_mut().enumerate() {
        for v in &g[c * plane + whole..(c + 1) * plane] {
            *s += v;
        }
    }
    sums
}

/// The sums of the `L` runs of `plane` in `g`, each front to back from -0.0.
fn sums_side_by_side<const L: usize>(g: &[f32], plane: usize) -> [f32; L] {
    let rows: [&[f32]; L] = std::array::from_fn(|c| &g[c * plane..(c + 1) * plane]);
    let mut acc = [-0.0f32; L];
    for i in 0..plane {
        for (a, r) in acc.iter_mut().zip(&rows) {
            *a += r[i];
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The channel sums taken side by side are `iter().sum()`'s, bit for bit, at every width
    /// the CPU has: one and several whole groups of 8 channels, a remainder, planes with and without
    /// whole blocks of 8 terms, the parallel path (17,000 values), a plane of negative zeros
    /// (where the starting value shows).
    #[test]
    fn side_by_side_channel_sums_are_the_plain_sums() {
        use crate::nn::isa::{detected, Isa};
        let mut state = 0x9e37_79b9_u32;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            (state as f32 / u32::MAX as f32 - 0.5) * 1e3
        };
        let shapes = [(1, 5), (3, 40), (8, 64), (11, 33), (15, 7), (19, 1), (16, 64), (31, 20), (40, 9), (17, 1000)];
        for (channels, plane) in shapes {
            let mut xs: Vec<f32> = (0..channels * plane).map(|_| next()).collect();
            xs[..plane].fill(-0.0);
            let want: Vec<u32> = xs.chunks(plane).map(|r| r.iter().sum::<f32>().to_bits()).collect();
            for set in [Isa::Portable, Isa::Avx2, Isa::Avx512].into_iter().filter(|&s| s <= detected()) {
                let got: Vec<u32> = plane_sums(set, &xs, plane).iter().map(|s| s.to_bits()).collect();
                assert_eq!(got, want, "{channels} channels of {plane} with {set:?}");
            }
            let mut db = vec![0.0; channels];
            bias_grad(&mut db, &xs, plane);
            let plain: Vec<f32> = xs.chunks(plane).map(|r| 0.0 + r.iter().sum::<f32>()).collect();
            assert_eq!(db, plain);
        }
    }

    /// Every 97th float bit pattern between two values (about a million points over [-87, 88]).
    fn grid(lo: f32, hi: f32) -> impl Iterator<Item = f32> {
        let span = |x: f32| if x < 0.0 { -(x.abs().to_bits() as i64) } else { x.to_bits() as i64 };
        (span(lo)..span(hi)).step_by(97).map(|b| {
            if b < 0 {
                -f32::from_bits((-b) as u32)
            } else {
                f32::from_bits(b as u32)
            }
        })
    }

    #[test]
    fn exp_is_within_an_ulp_over_its_range() {
        let mut worst = 0f64;
        for z in grid(-87.0, 88.0) {
            let truth = (z as f64).exp();
            worst = worst.max(((exp(z) as f64) - truth).abs() / truth);
        }
        assert!(worst < 1.2e-7, "largest relative error {worst:e}");
        assert_eq!(exp(0.0), 1.0);
        assert!(exp(-1e4) > 0.0 && exp(-1e4) < 1e-37, "clamped below, still a normal float");
        assert!(exp(1e4).is_finite() && exp(f32::NAN).is_nan());
    }

    #[test]
    fn tanh_and_sigmoid_match_f64_within_a_few_ulp_of_one() {
        let (mut t_err, mut s_err) = (0f64, 0f64);
        for z in grid(-40.0, 40.0) {
            let zd = z as f64;
            t_err = t_err.max((tanh(z) as f64 - zd.tanh()).abs());
            s_err = s_err.max((sigmoid(z) as f64 - 1.0 / (1.0 + (-zd).exp())).abs());
        }
        assert!(t_err < 3e-7 && s_err < 1.5e-7, "tanh {t_err:e}, sigmoid {s_err:e}");
        assert_eq!((tanh(100.0), tanh(-100.0), sigmoid(-200.0) < 1e-37), (1.0, -1.0, true));
    }

    #[test]
    fn vectorised_activation_loops_give_the_scalar_bits_at_every_width() {
        use crate::nn::isa::{detected, Isa};
        let zs: Vec<f32> = grid(-20.0, 20.0).collect();
        let sets = [Isa::Portable, Isa::Avx2, Isa::Avx512].into_iter().filter(|&s| s <= detected());
        for set in sets {
            for act in [Act::Tanh, Act::Sigmoid, Act::LeakyRelu(0.2)] {
                let mut out = zs.clone();
                affine_act_on(set, &mut out, Some(0.25), Some((1.5, -0.5)), act);
                for (z, o) in zs.iter().zip(&out) {
                    let want = act.apply(std::hint::black_box((z + 0.25) * 1.5 - 0.5));
                    assert_eq!(o.to_bits(), want.to_bits(), "{act:?} at {z} with {set:?}");
                }
            }
        }
    }
}
