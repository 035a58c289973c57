//! Image and trajectory metrics: SSIM (Wang et al. 2004, and scikit-image's default
//! convention), PSNR, and exact dynamic time warping.

use serde::{Deserialize, Serialize};

/// How SSIM's local statistics are taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum SsimConvention {
    /// Wang et al. 2004: 11x11 Gaussian window, sigma 1.5, population statistics.
    Wang,
    /// scikit-image's `structural_similarity` defaults: 7x7 uniform window, sample covariance.
    Skimage,
}

const K1: f64 = 0.01;
const K2: f64 = 0.03;

fn window(conv: SsimConvention) -> (Vec<f64>, usize, f64) {
    match conv {
        SsimConvention::Wang => {
            let (n, sigma) = (11usize, 1.5f64);
            let c = (n / 2) as f64;
            let g: Vec<f64> = (0..n).map(|i| (-((i as f64 - c).powi(2)) / (2.0 * sigma * sigma)).exp()).collect();
            let s: f64 = g.iter().sum();
            (g.iter().map(|v| v / s).collect(), n, 1.0)
        }
        SsimConvention::Skimage => {
            let n = 7usize;
            let np = (n * n) as f64;
            (vec![1.0 / n as f64; n], n, np / (np - 1.0))
        }
    }
}

/// Mean SSIM of one channel (h x w, row-major) over the valid window positions.
fn ssim_channel(a: &[f64], b: &[f64], h: usize, w: usize, conv: SsimConvention, data_range: f64) -> f64 {
    let (g, n, cov_norm) = window(conv);
    assert!(h >= n && w >= n, "images of {h}x{w} are smaller than the {n}x{n} SSIM window");
    let (c1, c2) = ((K1 * data_range).powi(2), (K2 * data_range).powi(2));
    let (ho, wo) = (h - n + 1, w - n + 1);
    // Separable weighted sums of x, y, x^2, y^2, xy: rows first, then columns.
    let fields: [Box<dyn Fn(usize) -> f64>; 5] = [
        Box::new(|i| a[i]),
        Box::new(|i| b[i]),
        Box::new(|i| a[i] * a[i]),
        Box::new(|i| b[i] * b[i]),
        Box::new(|i| a[i] * b[i]),
    ];
    let mut filtered = Vec::with_capacity(5);
    for f in &fields {
        let mut rows = vec![0f64; h * wo];
        for y in 0..h {
            for x in 0..wo {
                rows[y * wo + x] = (0..n).map(|k| g[k] * f(y * w + x + k)).sum();
            }
        }
        let mut out = vec![0f64; ho * wo];
        for y in 0..ho {
            for x in 0..wo {
                out[y * wo + x] = (0..n).map(|k| g[k] * rows[(y + k) * wo + x]).sum();
            }
        }
        filtered.push(out);
    }
    let [fx, fy, fxx, fyy, fxy] = [&filtered[0], &filtered[1], &filtered[2], &filtered[3], &filtered[4]];
    let mut total = 0f64;
    for ((((&mx, &my), &xx), &yy), &xy) in fx.iter().zip(fy).zip(fxx).zip(fyy).zip(fxy) {
        let vx = cov_norm * (xx - mx * mx);
        let vy = cov_norm * (yy - my * my);
        let vxy = cov_norm * (xy - mx * my);
        total += ((2.0 * mx * my + c1) * (2.0 * vxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
    }
    total / (ho * wo) as f64
}

/// SSIM of two images given as planar channels in [0, data_range]: the mean over channels of
/// each channel's mean SSIM.
pub fn ssim(a: &[f64], b: &[f64], channels: usize, h: usize, w: usize, conv: SsimConvention, data_range: f64) -> f64 {
    assert_eq!(a.len(), channels * h * w);
    assert_eq!(b.len(), a.len());
    let p = h * w;
    (0..channels)
        .map(|c| ssim_channel(&a[c * p..(c + 1) * p], &b[c * p..(c + 1) * p], h, w, conv, data_range))
        .sum::<f64>()
        / channels as f64
}

/// PSNR in dB for images in [0, data_range]; infinite for identical images.
pub fn psnr(a: &[f64], b: &[f64], data_range: f64) -> f64 {
    let mse = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64;
    10.0 * (data_range * data_range / mse).log10()
}

/// Exact dynamic time warping between two 2-D paths with Euclidean point distance: the sum of
/// point distances along the optimal warping path (what `fastdtw.dtw(x, y, dist=euclidean)`
/// returns).
pub fn dtw(x: &[[f64; 2]], y: &[[f64; 2]]) -> f64 {
    if x.is_empty() || y.is_empty() {
        return f64::INFINITY;
    }
    let m = y.len();
    let mut prev = vec![f64::INFINITY; m + 1];
    let mut cur = vec![f64::INFINITY; m + 1];
    prev[0] = 0.0;
    for p in x {
        cur[0] = f64::INFINITY;
        for j in 1..=m {
            let d = ((p[0] - y[j - 1][0]).powi(2) + (p[1] - y[j - 1][1]).powi(2)).sqrt();
            cur[j] = d + prev[j].min(cur[j - 1]).min(prev[j - 1]);
        }
        std::mem::swap(&mut prev, &mut cur);
        prev[0] = f64::INFINITY;
    }
    prev[m]
}

/// Points every `spacing` metres of arc length along a polyline (both ends included), so that
/// paths recorded at different rates compare under DTW.
pub fn resample(path: &[[f64; 2]], spacing: f64) -> Vec<[f64; 2]> {
    if path.len() < 2 {
        return path.to_vec();
    }
    let mut out = vec![path[0]];
    let mut carry = 0.0;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let mut s = spacing - carry;
        while s <= len {
            let f = s / len;
            out.push([a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f]);
            s += spacing;
        }
        carry = len - (s - spacing);
    }
    let last = *path.last().unwrap();
    if out.last() != Some(&last) {
        out.push(last);
    }
    out
}

/// Wilson score interval (95%) for k successes in n trials.
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054f64;
    let (nf, p) = (n as f64, k as f64 / n as f64);
    let den = 1.0 + z * z / nf;
    let centre = (p + z * z / (2.0 * nf)) / den;
    let half = z * ((p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt()) / den;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The difference of two success rates measured on the same scenarios (paired), with its
/// 95% interval: Newcombe's (1998) method 10, the square-and-add of the two rates' Wilson
/// intervals with the pairs' correlation (continuity-corrected phi). `both`, `only_a`,
/// `only_b`, `neither` count the pairs by who succeeded. Returns (rate_a - rate_b, lo, hi).
pub fn paired_difference(both: usize, only_a: usize, only_b: usize, neither: usize) -> (f64, f64, f64) {
    let n = both + only_a + only_b + neither;
    if n == 0 {
        return (f64::NAN, -1.0, 1.0);
    }
    let nf = n as f64;
    let (ka, kb) = (both + only_a, both + only_b);
    let (pa, pb) = (ka as f64 / nf, kb as f64 / nf);
    let ((la, ua), (lb, ub)) = (wilson(ka, n), wilson(kb, n));
    // The margins' correlation; zero when a margin is empty, and shrunk towards zero by N/2.
    let margins = [ka, n - ka, kb, n - kb];
    let phi = if margins.contains(&0) {
        0.0
    } else {
        let a = both as f64 * neither as f64 - only_a as f64 * only_b as f64;
        let c = if a > nf / 2.0 {
            a - nf / 2.0
        } else if a >= 0.0 {
            0.0
        } else {
            a
        };
        c / margins.iter().map(|&m| m as f64).product::<f64>().sqrt()
    };
    let d = pa - pb;
    let down = ((pa - la).powi(2) + (ub - pb).powi(2) - 2.0 * phi * (pa - la) * (ub - pb)).max(0.0).sqrt();
    let up = ((pb - lb).powi(2) + (ua - pa).powi(2) - 2.0 * phi * (pb - lb) * (ua - pa)).max(0.0).sqrt();
    (d, (d - down).max(-1.0), (d + up).min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paired_difference_matches_the_published_example() {
        // Fagerland, Lydersen and Laake, "Statistical Analysis of Contingency Tables" (2017),
        // chapter 8 (Cavo et al. 2012): both 59, first only 6, second only 16, neither 80 ->
        // -0.0621 (95% CI -0.1186 to -0.0046).
        let (d, lo, hi) = paired_difference(59, 6, 16, 80);
        assert!((d + 0.0621).abs() < 5e-5 && (lo + 0.1186).abs() < 5e-5 && (hi + 0.0046).abs() < 5e-5, "{d} {lo} {hi}");
        // Swapping the two models negates the interval.
        let (d2, lo2, hi2) = paired_difference(59, 16, 6, 80);
        assert!((d2 + d).abs() < 1e-12 && (lo2 + hi).abs() < 1e-12 && (hi2 + lo).abs() < 1e-12);
        // Identical models: zero, with an interval that narrows as the pairs grow.
        let (d3, lo3, hi3) = paired_difference(10, 0, 0, 10);
        let (_, lo4, hi4) = paired_difference(100, 0, 0, 100);
        assert!(d3 == 0.0 && lo3 < 0.0 && hi3 > 0.0 && hi4 < hi3 && lo4 > lo3);
    }

    #[test]
    fn dtw_of_known_paths() {
        let a = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(dtw(&a, &a), 0.0);
        // A path one unit above: every aligned pair is 1 apart.
        let b = [[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]];
        assert!((dtw(&a, &b) - 3.0).abs() < 1e-12);
        // Repeated points warp onto one point at no extra cost.
        let c = [[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(dtw(&a, &c), 0.0);
    }

    #[test]
    fn ssim_of_identical_images_is_one() {
        let img: Vec<f64> = (0..3 * 16 * 16).map(|i| ((i * 7) % 13) as f64 / 13.0).collect();
        for conv in [SsimConvention::Wang, SsimConvention::Skimage] {
            assert!((ssim(&img, &img, 3, 16, 16, conv, 1.0) - 1.0).abs() < 1e-12);
        }
        assert!(psnr(&img, &img, 1.0).is_infinite());
    }

    #[test]
    fn wilson_interval() {
        let (lo, hi) = wilson(9, 18);
        assert!((lo - 0.2903).abs() < 1e-3 && (hi - 0.7097).abs() < 1e-3, "{lo} {hi}");
        assert_eq!(wilson(0, 10).0, 0.0);
    }

    #[test]
    fn resampling_keeps_ends_and_spacing() {
        let p = [[0.0, 0.0], [1.0, 0.0]];
        let r = resample(&p, 0.25);
        assert_eq!(r.len(), 5);
        assert_eq!(r[4], [1.0, 0.0]);
    }
}
