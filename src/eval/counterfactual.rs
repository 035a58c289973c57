//! Counterfactual quality: how well a predictor's futures for actions other than the
//! expert's match what the simulator renders for them. Test SSIM (paper Table 1) only scores
//! the expert's action; a critic ranks candidates, so what it depends on is whether the
//! predicted future of a 20 degree turn looks like a 20 degree turn. No recorded dataset can
//! measure that; fisx's simulator renders the truth for any action from any held-out state.
//!
//! Per heading change, on the same held-out states for every predictor of a dataset:
//! - SSIM and L1 of the prediction against the rendered truth, beside copy-the-current-frame
//!   (a predictor that beats "nothing moves" only on the expert's action has not learned turns);
//! - the horizontal image shift of the prediction and of the truth against the current frame
//!   (a turn pans the view: about a pixel per degree at 64 pixels over 60 degrees);
//! - action sensitivity, |I(+15) - I(-15)| per pixel, predicted and true;
//! - a control that only pans: the current frame moved by the true shift, its revealed edge
//!   filled with the edge column. It knows how far each turn pans and nothing the turn brings
//!   into view, so its sensitivity is what panning alone can reach.

use super::metrics::{ssim, SsimConvention};
use super::MeanStd;
use crate::data::{Dataset, Split};
use crate::models::futures::{
    expert_actions, hwc_into_planes, predicted_images, sample_states, CandidateSet, Candidates, Futures,
};
use crate::models::policy::{action_at, Geometry};
use crate::models::Predictor;
use crate::nn::params::ParamStore;
use anyhow::{bail, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Heading changes scored, degrees: the closed loop's range, +-15 for the sensitivity.
pub const OFFSETS_DEG: [f32; 11] = [-30.0, -20.0, -15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0, 30.0];
/// States sampled (the same for every predictor of a dataset).
pub const SEED: u64 = 0xc0f7_ac75;
/// Largest horizontal shift searched, pixels, and the fewest columns two images must share.
const MAX_SHIFT: i32 = 40;
const MIN_OVERLAP: i32 = 16;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OffsetQuality {
    pub offset_deg: f32,
    /// Prediction against the rendered truth (Wang et al. 2004).
    pub ssim: MeanStd,
    /// Mean absolute pixel difference in [0, 1].
    pub l1: MeanStd,
    /// The current frame against the rendered truth: the "nothing moves" baseline.
    pub copy_ssim: MeanStd,
    /// Horizontal shift (pixels, content moving right positive) from the current frame.
    pub shift_px: MeanStd,
    pub true_shift_px: MeanStd,
    /// The pan-only control against the rendered truth (absent from older runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pan_ssim: Option<MeanStd>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Counterfactual {
    pub split: String,
    pub states: usize,
    /// Candidates take the expert's step length over the pair with the heading change of
    /// each offset, moving along their final heading (the closed loop's geometry).
    pub offsets: Vec<OffsetQuality>,
    /// Mean |I(+15) - I(-15)| per pixel in [0, 1], predicted and rendered.
    pub sensitivity: MeanStd,
    pub true_sensitivity: MeanStd,
    /// The pan-only control's |I(+15) - I(-15)| (absent from older runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pan_sensitivity: Option<MeanStd>,
}

impl Counterfactual {
    /// Mean over offsets of the prediction's SSIM and of the copy baseline's.
    pub fn mean_ssim(&self) -> (f64, f64) {
        let n = self.offsets.len() as f64;
        let p = self.offsets.iter().map(|o| o.ssim.mean).sum::<f64>() / n;
        let c = self.offsets.iter().map(|o| o.copy_ssim.mean).sum::<f64>() / n;
        (p, c)
    }

    /// Mean over offsets of the pan-only control's SSIM; NaN for runs made before it.
    pub fn mean_pan_ssim(&self) -> f64 {
        let n = self.offsets.len() as f64;
        self.offsets.iter().map(|o| o.pan_ssim.as_ref().map_or(f64::NAN, |m| m.mean)).sum::<f64>() / n
    }

    /// Least-squares slope of the predicted shift on the true shift over the offsets: 1 when
    /// the predictor pans the view as far as the turn does, 0 when it does not pan at all.
    pub fn shift_slope(&self) -> f64 {
        let xs: Vec<f64> = self.offsets.iter().map(|o| o.true_shift_px.mean).collect();
        let ys: Vec<f64> = self.offsets.iter().map(|o| o.shift_px.mean).collect();
        let n = xs.len() as f64;
        let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
        let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
        let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
        if sxx > 0.0 {
            sxy / sxx
        } else {
            f64::NAN
        }
    }
}

/// Scores `futures` against the simulator's rendering on `states` held-out states (generated
/// datasets only: the simulator must rebuild each state's world).
pub fn evaluate(futures: &mut Futures, ds: &Dataset, skip: usize, states: usize) -> Result<Counterfactual> {
    let probe = Probe::new(ds, skip, states)?;
    let mut rng = StdRng::seed_from_u64(SEED ^ 0x2);
    let given = Candidates { k: probe.k, expert_first: false, actions: probe.truth.actions.clone() };
    let pred = CandidateSet::with_candidates(
        Some(futures),
        ds,
        probe.split,
        probe.truth.states.clone(),
        skip,
        given,
        &mut rng,
        &mut |_, _| {},
    )?;
    Ok(probe.score(&pred.images))
}

/// The held-out states, their candidates' rendered truths and current frames, fixed once so
/// that a predictor can be scored against them again and again (between training steps).
pub struct Probe {
    split: Split,
    k: usize,
    truth: CandidateSet,
    current: Vec<Vec<u8>>,
}

impl Probe {
    /// Samples `states` held-out states (the test split, else train) and renders the truth of
    /// every heading change of [`OFFSETS_DEG`] at the expert's step length from each.
    pub fn new(ds: &Dataset, skip: usize, states: usize) -> Result<Probe> {
        let split = if ds.test.is_empty() { Split::Train } else { Split::Test };
        let picked = sample_states(ds, split, skip, states, SEED);
        if picked.is_empty() {
            bail!("{}: no {} state has a frame {skip} later", ds.root.display(), split.name());
        }
        let k = OFFSETS_DEG.len();
        let actions: Vec<f32> = expert_actions(ds, split, &picked, skip)
            .into_iter()
            .flat_map(|e| {
                let r = (e[0] * e[0] + e[1] * e[1]).sqrt();
                OFFSETS_DEG.iter().flat_map(move |d| action_at(r, d.to_radians(), Geometry::Heading))
            })
            .collect();
        // The simulator draws nothing from the generator.
        let mut rng = StdRng::seed_from_u64(SEED ^ 0x2);
        let truth = CandidateSet::with_candidates(
            Some(&mut Futures::Simulated),
            ds,
            split,
            picked.clone(),
            skip,
            Candidates { k, expert_first: false, actions },
            &mut rng,
            &mut |_, _| {},
        )?;
        let px = ds.image_size() * ds.image_size();
        let current = picked
            .iter()
            .map(|&(ti, s)| {
                let mut planes = vec![0u8; 3 * px];
                hwc_into_planes(ds.split(split)[ti].frame(s, ds.image_size()), &mut planes, px);
                planes
            })
            .collect();
        Ok(Probe { split, k, truth, current })
    }

    /// `predictor`'s counterfactual quality now; `seed` draws the stochastic models' z.
    pub fn measure(&self, predictor: &Predictor, ps: &mut ParamStore, ds: &Dataset, seed: u64) -> Counterfactual {
        let mut rng = StdRng::seed_from_u64(seed);
        let t = &self.truth;
        let images =
            predicted_images(predictor, ps, ds, self.split, &t.states, &t.actions, self.k, &mut rng, &mut |_, _| {});
        self.score(&images)
    }

    /// Scores predicted images laid out as a [`CandidateSet`]'s against the truth.
    fn score(&self, pred: &[u8]) -> Counterfactual {
        let (k, size) = (self.k, self.truth.size);
        let states = self.truth.len();
        let px = size * size;
        let one = 3 * px;
        fn cut(images: &[u8], at: usize, one: usize) -> &[u8] {
            &images[at * one..(at + 1) * one]
        }
        let truth = &self.truth.images;
        // Per (state, offset): ssim, l1, copy ssim, predicted shift, true shift, pan-only ssim;
        // and the pan-only image.
        let (cells, panned): (Vec<[f64; 6]>, Vec<Vec<u8>>) = (0..states * k)
            .into_par_iter()
            .map(|c| {
                let i = c / k;
                let (p, t, cur) = (cut(pred, c, one), cut(truth, c, one), &self.current[i]);
                let true_shift = horizontal_shift(cur, t, size);
                let pan = panned_by(cur, true_shift, size);
                let row = [
                    ssim_u8(p, t, size),
                    mean_abs(p, t),
                    ssim_u8(cur, t, size),
                    horizontal_shift(cur, p, size) as f64,
                    true_shift as f64,
                    ssim_u8(&pan, t, size),
                ];
                (row, pan)
            })
            .unzip();
        let column = |j: usize, m: usize| MeanStd::of(&(0..states).map(|i| cells[i * k + j][m]).collect::<Vec<_>>());
        let offsets = (0..k)
            .map(|j| OffsetQuality {
                offset_deg: OFFSETS_DEG[j],
                ssim: column(j, 0),
                l1: column(j, 1),
                copy_ssim: column(j, 2),
                shift_px: column(j, 3),
                true_shift_px: column(j, 4),
                pan_ssim: Some(column(j, 5)),
            })
            .collect();
        let at = |d: f32| OFFSETS_DEG.iter().position(|&o| o == d).expect("+-15 is an offset");
        let (l, r) = (at(-15.0), at(15.0));
        Counterfactual {
            split: self.split.name().into(),
            states,
            offsets,
            sensitivity: sensitivity(states, |i, j| cut(pred, i * k + j, one), l, r),
            true_sensitivity: sensitivity(states, |i, j| cut(truth, i * k + j, one), l, r),
            pan_sensitivity: Some(sensitivity(states, |i, j| &panned[i * k + j], l, r)),
        }
    }
}

/// Mean |I(state, r) - I(state, l)| per pixel over the states, `image(state, offset)`.
fn sensitivity<'a>(states: usize, image: impl Fn(usize, usize) -> &'a [u8], l: usize, r: usize) -> MeanStd {
    MeanStd::of(&(0..states).map(|i| mean_abs(image(i, l), image(i, r))).collect::<Vec<_>>())
}

fn to_unit(planes: &[u8]) -> Vec<f64> {
    planes.iter().map(|&v| v as f64 / 255.0).collect()
}

fn ssim_u8(a: &[u8], b: &[u8], size: usize) -> f64 {
    ssim(&to_unit(a), &to_unit(b), 3, size, size, SsimConvention::Wang, 1.0)
}

fn mean_abs(a: &[u8], b: &[u8]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.abs_diff(*y) as f64).sum::<f64>() / (a.len() as f64 * 255.0)
}

/// `planes` (3 x size x size) moved `s` pixels right (`to(x + s) = from(x)`, as
/// [`horizontal_shift`] measures), the columns it reveals repeating the edge column.
pub fn panned_by(planes: &[u8], s: i32, size: usize) -> Vec<u8> {
    let w = size as i32;
    let mut out = vec![0u8; planes.len()];
    for (row_out, row_in) in out.chunks_exact_mut(size).zip(planes.chunks_exact(size)) {
        for (x, v) in row_out.iter_mut().enumerate() {
            *v = row_in[(x as i32 - s).clamp(0, w - 1) as usize];
        }
    }
    out
}

/// The horizontal shift `s` (pixels) that best maps `from` onto `to`, `to(x + s) ~ from(x)`
/// on the grey image, by the least mean absolute difference over the shared columns.
pub fn horizontal_shift(from: &[u8], to: &[u8], size: usize) -> i32 {
    let px = size * size;
    let grey = |p: &[u8]| -> Vec<f32> {
        (0..px).map(|i| (p[i] as f32 + p[px + i] as f32 + p[2 * px + i] as f32) / 3.0).collect()
    };
    let (a, b) = (grey(from), grey(to));
    let w = size as i32;
    let max = MAX_SHIFT.min(w - MIN_OVERLAP);
    // Smaller shifts first, and only a strictly better one replaces them: a flat image reads
    // as unmoved.
    let mut best = (f32::INFINITY, 0);
    for s in (0..=max).flat_map(|m| if m == 0 { vec![0] } else { vec![-m, m] }) {
        let (x0, x1) = (0.max(-s), w.min(w - s));
        let mut sum = 0f32;
        for y in 0..size {
            let row = y * size;
            for x in x0..x1 {
                sum += (a[row + x as usize] - b[row + (x + s) as usize]).abs();
            }
        }
        let cost = sum / ((x1 - x0) as f32 * size as f32);
        if cost < best.0 {
            best = (cost, s);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::generate::{generate, GenerateOptions};
    use crate::progress::Progress;
    use crate::sim::Preset;

    /// 3 planes of a size x size image whose columns carry a pattern, shifted by `s` columns.
    fn striped(size: usize, s: i32) -> Vec<u8> {
        let mut v = vec![0u8; 3 * size * size];
        for c in 0..3 {
            for y in 0..size {
                for x in 0..size {
                    let src = x as i32 - s;
                    let val = ((src * 37 + (src * src) % 23 + c as i32 * 11).rem_euclid(200)) as u8 + (y % 5) as u8;
                    v[c * size * size + y * size + x] = val;
                }
            }
        }
        v
    }

    #[test]
    fn the_shift_of_a_panned_image_is_recovered_with_its_sign() {
        for s in [-17, -5, 0, 3, 16, 30] {
            assert_eq!(horizontal_shift(&striped(64, 0), &striped(64, s), 64), s, "shift {s}");
        }
        let flat = vec![90u8; 3 * 64 * 64];
        assert_eq!(horizontal_shift(&flat, &flat, 64), 0);
    }

    /// Panning moves every row by the shift that `horizontal_shift` reads back, and the
    /// revealed columns repeat the edge column.
    #[test]
    fn a_panned_frame_moves_by_its_shift_and_repeats_its_edge() {
        let ramp: Vec<u8> = (0..3 * 64 * 64).map(|i| (i % 64 * 4) as u8).collect();
        for s in [-9, 0, 12] {
            let p = panned_by(&ramp, s, 64);
            assert_eq!(horizontal_shift(&striped(64, 0), &panned_by(&striped(64, 0), s, 64), 64), s);
            for (x, &v) in p[..64].iter().enumerate() {
                assert_eq!(v, ramp[(x as i32 - s).clamp(0, 63) as usize], "shift {s}, column {x}");
            }
        }
    }

    fn lab(dir: &std::path::Path) -> Dataset {
        let mut o = GenerateOptions::paper_defaults(Preset::Lab);
        (o.per_class, o.test_per_class, o.out) = (2, 1, dir.join("ds"));
        generate(&o, Progress::quiet()).unwrap();
        Dataset::load(&o.out).unwrap()
    }

    /// A probe scores a borrowed predictor exactly as the evaluation scores the same one owned,
    /// and measuring it leaves it unchanged (training calls it between steps).
    #[test]
    fn a_probe_measures_a_predictor_as_the_evaluation_does() {
        use crate::models::{Predictor, PredictorConfig, StateKind};
        let d = tempfile::tempdir().unwrap();
        let ds = lab(d.path());
        let cfg = PredictorConfig::variant(StateKind::Conv, true);
        let mut ps = ParamStore::new(7);
        let predictor = Predictor::new(&mut ps.scope("pred"), &cfg);
        let probe = Probe::new(&ds, 8, 6).unwrap();
        let first = probe.measure(&predictor, &mut ps, &ds, SEED ^ 0x2);
        assert_eq!(probe.measure(&predictor, &mut ps, &ds, SEED ^ 0x2), first);
        let owned = evaluate(&mut Futures::Predicted { predictor, ps }, &ds, 8, 6).unwrap();
        assert_eq!(owned, first);
        assert!(first.true_sensitivity.mean > 0.05 && first.states == 6, "{first:?}");
    }

    /// The simulator as its own predictor matches the truth exactly, and its turns pan the
    /// view the way the camera says: about a pixel per degree, left turns moving content right.
    #[test]
    fn true_futures_score_perfectly_and_turns_pan_the_view() {
        let d = tempfile::tempdir().unwrap();
        let ds = lab(d.path());
        let c = evaluate(&mut Futures::Simulated, &ds, 8, 24).unwrap();
        assert_eq!((c.split.as_str(), c.states, c.offsets.len()), ("test", 24, OFFSETS_DEG.len()));
        for o in &c.offsets {
            assert!((o.ssim.mean - 1.0).abs() < 1e-9 && o.l1.mean == 0.0, "{o:?}");
            assert_eq!(o.shift_px, o.true_shift_px);
        }
        let shift = |d: f32| c.offsets.iter().find(|o| o.offset_deg == d).unwrap().true_shift_px.mean;
        assert!(shift(20.0) > 12.0 && shift(-20.0) < -12.0, "{} {}", shift(20.0), shift(-20.0));
        assert!((c.shift_slope() - 1.0).abs() < 1e-9);
        assert_eq!(c.sensitivity, c.true_sensitivity);
        assert!(c.true_sensitivity.mean > 0.05, "{:?}", c.true_sensitivity);
        // Copying the current frame is worse than the truth at every offset, most at +-30.
        let copy = |d: f32| c.offsets.iter().find(|o| o.offset_deg == d).unwrap().copy_ssim.mean;
        assert!(copy(30.0) < copy(0.0) && copy(-30.0) < copy(0.0) && copy(0.0) < 1.0);
        // Panning alone recovers much of a turn, not what it brings into view.
        let pan = |d: f32| c.offsets.iter().find(|o| o.offset_deg == d).unwrap().pan_ssim.as_ref().unwrap().mean;
        // (here: SSIM about 0.5 at +-20 against copying's 0.26, and 88% of the true sensitivity).
        assert!(pan(20.0) > copy(20.0) + 0.1 && pan(-20.0) > copy(-20.0) + 0.1 && pan(20.0) < 0.9);
        let pan_sens = c.pan_sensitivity.as_ref().unwrap().mean;
        assert!(pan_sens > 0.5 * c.true_sensitivity.mean && pan_sens < c.true_sensitivity.mean);
    }
}
