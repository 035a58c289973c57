//! Does a trained policy prefer the expert's action? On held-out expert states, the expert's
//! action and `k - 1` candidates drawn as in training (none within `exclude_deg` of the
//! expert's heading change, so no near-twin competes) are scored; the expert's rank is read
//! against three references on the same states and candidates:
//!
//! - chance, `top / k`;
//! - the oracle, which ranks each candidate's future by its true distance to the next frame
//!   (what V_hat regresses): at chance, the futures do not tell the actions apart;
//! - the noise-free command, which ranks candidates by closeness to the heading that faces
//!   where the expert steers (known to the simulator): the expert is noisy on purpose, so a
//!   critic that knows only the task's ideal direction reaches this rate and no more. It is not
//!   a bound for a policy that sees the image: the expert's noise is correlated over time and
//!   shows in the view (a robot already turned aside keeps turning), which BC can learn.
//!
//! Beside the rates, the heading error of each ranking's choice against the expert's heading
//! change, and per state the correlation of the scores with the true distance; and, for a
//! critic that ranks below chance, what its scores follow instead ([`ScoreCues`]).

use super::{MeanStd, Rate};
use crate::data::Split;
use crate::models::futures::{CandidateMode, CandidateSet};
use serde::{Deserialize, Serialize};

/// States and candidates of the diagnostic; fixed, so every model of a dataset is scored on
/// the same states.
pub const STATES: usize = 256;
pub const CANDIDATES: usize = 16;
pub const TOP: usize = 3;
pub const EXCLUDE_DEG: f32 = 1.0;
pub const SEED: u64 = 0xd1a6_0057;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ranking {
    /// Which split the states come from (`test`, or `train` when the dataset has no test).
    pub split: String,
    pub states: usize,
    /// Candidates per state, the expert's first, and how the others were drawn.
    pub candidates: usize,
    pub candidate_mode: CandidateMode,
    pub max_deg: f32,
    pub exclude_deg: f32,
    /// "Top" means among the `top` lowest scores; ties count against the expert.
    pub top: usize,
    #[serde(with = "super::nan_as_null")]
    pub chance: f64,
    /// The model's own scores rank the expert in the top.
    pub model: Rate,
    /// The true distance of each future to the next frame does (policies with futures).
    pub oracle: Option<Rate>,
    /// Closeness to the expert's noise-free command does (generated data).
    #[serde(alias = "ceiling")]
    pub command: Option<Rate>,
    /// |heading change of the choice - the expert's|, degrees.
    pub heading_error_deg: HeadingErrors,
    /// Per state, the correlation of the scores with the true distance, over states.
    pub within_state_correlation: Option<MeanStd>,
    /// The rates again over the states whose current frame shows the target and over those
    /// that do not (generated data): without the target in view an image-only critic has
    /// little to tell it where the expert steers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub by_target_view: Option<ByTargetView>,
    /// What the scores follow besides the true distance (policies with futures).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cues: Option<ScoreCues>,
}

/// The control for a critic that ranks the expert's future below chance. V_hat sees one image
/// and regresses its distance to a frame it does not see. If most of that distance's variance
/// lies between states (some views are harder to predict than others), the regression is won
/// by reading a view's difficulty, and what orders a state's candidates is whatever else the
/// futures carry. One such cue is blur: a predictor's futures of different actions can differ
/// in sharpness far more than the rendered ones do. Each correlation is taken within a state and
/// averaged over states; sharpness is an image's mean absolute difference between adjacent
/// pixels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScoreCues {
    /// Share of the true distance's variance over all candidates that lies between the
    /// states' means.
    #[serde(with = "super::nan_as_null")]
    pub distance_between_states: f64,
    /// The same for the scores.
    #[serde(with = "super::nan_as_null")]
    pub score_between_states: f64,
    /// Across states, corr(a state's mean score, its mean true distance): how closely the
    /// critic follows its target where most of the target's variance lies (NaN in results
    /// from before it was measured).
    #[serde(default = "f64_nan", with = "super::nan_as_null")]
    pub score_vs_distance_across_states: f64,
    /// Across states, corr(the expert's future's true distance, its sharpness): positive
    /// when detailed views are harder to predict.
    #[serde(with = "super::nan_as_null")]
    pub distance_vs_sharpness_across_states: f64,
    /// corr(score, sharpness) within a state.
    pub score_vs_sharpness: MeanStd,
    /// corr(true distance, sharpness) within a state.
    pub distance_vs_sharpness: MeanStd,
    /// corr(sharpness, |heading change - the expert's|) within a state: nonzero when the
    /// predictor's futures of actions far from the expert's are blurrier or sharper than its
    /// futures of familiar ones (rendered futures show a little of it: read it against a
    /// critic on true futures).
    pub sharpness_vs_offset: MeanStd,
    /// The ranking rate of the blurriest future first: how much blur alone tells which
    /// future is the expert's (below chance on the presets' rendered futures, whose far turns
    /// are slightly blurrier).
    pub blurriest_first: Rate,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ByTargetView {
    pub in_view: ViewRates,
    pub out_of_view: ViewRates,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ViewRates {
    pub model: Rate,
    pub oracle: Option<Rate>,
    pub command: Option<Rate>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeadingErrors {
    pub model: MeanStd,
    pub oracle: Option<MeanStd>,
    #[serde(alias = "ceiling")]
    pub command: Option<MeanStd>,
    /// A candidate picked at random (the mean over a state's candidates).
    pub random: MeanStd,
}

/// The share of states whose expert is in the top by `scores` (lower is better).
fn rate_of(set: &CandidateSet, scores: &[f32]) -> Rate {
    rate_over(set, scores, |_| true)
}

/// The same over the states `keep` selects.
fn rate_over(set: &CandidateSet, scores: &[f32], keep: impl Fn(usize) -> bool) -> Rate {
    let k = set.k;
    let kept: Vec<usize> = (0..set.len()).filter(|&s| keep(s)).collect();
    let hits = kept.iter().filter(|&&s| in_top(&scores[s * k..(s + 1) * k], TOP)).count();
    Rate::of(hits, kept.len())
}

/// The expert (candidate 0) is among the `top` lowest; ties count against it.
pub fn in_top(scores: &[f32], top: usize) -> bool {
    scores[1..].iter().filter(|&&o| o <= scores[0]).count() < top
}

/// The error of the choice by `scores`; a tie for the best is a choice among the tied (their
/// mean error), so that identical futures do not pick the expert's action by its position.
fn heading_error(set: &CandidateSet, scores: &[f32]) -> MeanStd {
    let k = set.k;
    let errs: Vec<f64> = (0..set.len())
        .map(|s| {
            let v = &scores[s * k..(s + 1) * k];
            let best = v.iter().copied().fold(f32::INFINITY, f32::min);
            let tied: Vec<usize> = (0..k).filter(|&j| v[j] == best).collect();
            tied.iter()
                .map(|&j| (set.actions[(s * k + j) * 3 + 2] - set.expert[s][2]).abs().to_degrees() as f64)
                .sum::<f64>()
                / tied.len().max(1) as f64
        })
        .collect();
    MeanStd::of(&errs)
}

/// Per candidate, its heading's distance to the expert's aim (None without replays).
fn aim_scores(set: &CandidateSet) -> Option<Vec<f32>> {
    if set.aim.iter().any(|a| !a.is_finite()) {
        return None;
    }
    let k = set.k;
    Some((0..set.len() * k).map(|i| (set.actions[i * 3 + 2] - set.aim[i / k]).abs()).collect())
}

/// The diagnostic for `scores` (lower is better) on `set`, whose candidate 0 is the expert's.
pub fn diagnose(set: &CandidateSet, split: Split, mode: CandidateMode, max_deg: f32, scores: &[f32]) -> Ranking {
    assert!(set.expert_first, "the ranking diagnostic needs the expert's action as candidate 0");
    let k = set.k;
    let has_futures = set.to_next.iter().all(|d| d.is_finite());
    let aim = aim_scores(set);
    let random: Vec<f64> = (0..set.len())
        .map(|s| {
            (0..k).map(|j| (set.actions[(s * k + j) * 3 + 2] - set.expert[s][2]).abs().to_degrees() as f64).sum::<f64>()
                / k as f64
        })
        .collect();
    let corr = has_futures.then(|| within_state_correlation(scores, &set.to_next, k));
    let by_target_view = set.target_in_view.as_ref().map(|seen| {
        let rates = |want: bool| {
            let keep = |s: usize| seen[s] == want;
            ViewRates {
                model: rate_over(set, scores, keep),
                oracle: has_futures.then(|| rate_over(set, &set.to_next, keep)),
                command: aim.as_ref().map(|a| rate_over(set, a, keep)),
            }
        };
        ByTargetView { in_view: rates(true), out_of_view: rates(false) }
    });
    Ranking {
        split: split.name().to_string(),
        states: set.len(),
        candidates: k,
        candidate_mode: mode,
        max_deg,
        exclude_deg: EXCLUDE_DEG,
        top: TOP,
        chance: TOP as f64 / k as f64,
        model: rate_of(set, scores),
        oracle: has_futures.then(|| rate_of(set, &set.to_next)),
        command: aim.as_ref().map(|a| rate_of(set, a)),
        heading_error_deg: HeadingErrors {
            model: heading_error(set, scores),
            oracle: has_futures.then(|| heading_error(set, &set.to_next)),
            command: aim.as_ref().map(|a| heading_error(set, a)),
            random: MeanStd::of(&random),
        },
        within_state_correlation: corr,
        by_target_view,
        cues: has_futures.then(|| score_cues(set, scores)).flatten(),
    }
}

/// Mean absolute difference between horizontally and vertically adjacent pixels of an image
/// of 3 planes of `size * size` bytes, in [0, 1].
pub fn sharpness(img: &[u8], size: usize) -> f32 {
    let mut sum = 0u64;
    for plane in img.chunks_exact(size * size) {
        for y in 0..size {
            let row = &plane[y * size..(y + 1) * size];
            sum += row.windows(2).map(|w| w[0].abs_diff(w[1]) as u64).sum::<u64>();
            if y + 1 < size {
                let below = &plane[(y + 1) * size..(y + 2) * size];
                sum += row.iter().zip(below).map(|(a, b)| a.abs_diff(*b) as u64).sum::<u64>();
            }
        }
    }
    let pairs = 3 * 2 * size * size.saturating_sub(1);
    sum as f32 / (255.0 * pairs.max(1) as f32)
}

/// Share of the variance of `v` (states of `k` values) that lies between the states' means.
fn between_state_share(v: &[f32], k: usize) -> f64 {
    let n = v.len() as f64;
    let mean = v.iter().map(|&x| x as f64).sum::<f64>() / n;
    let total: f64 = v.iter().map(|&x| (x as f64 - mean).powi(2)).sum();
    let between: f64 = v
        .chunks_exact(k)
        .map(|s| (s.iter().map(|&x| x as f64).sum::<f64>() / k as f64 - mean).powi(2) * k as f64)
        .sum();
    if total > 0.0 {
        between / total
    } else {
        f64::NAN
    }
}

fn f64_nan() -> f64 {
    f64::NAN
}

/// Per state, the mean of its `k` values.
fn state_means(v: &[f32], k: usize) -> Vec<f32> {
    v.chunks_exact(k).map(|s| s.iter().sum::<f32>() / k as f32).collect()
}

/// [`ScoreCues`] of `scores` on `set`; None when the set keeps no images.
fn score_cues(set: &CandidateSet, scores: &[f32]) -> Option<ScoreCues> {
    let (k, px) = (set.k, 3 * set.size * set.size);
    if set.images.len() != set.len() * k * px || set.is_empty() {
        return None;
    }
    let sharp: Vec<f32> = set.images.chunks_exact(px).map(|img| sharpness(img, set.size)).collect();
    let offset: Vec<f32> = (0..set.len() * k).map(|i| (set.actions[i * 3 + 2] - set.expert[i / k][2]).abs()).collect();
    let within = |a: &[f32], b: &[f32]| within_state_correlation(a, b, k);
    let expert_of = |v: &[f32]| -> Vec<f32> { v.iter().step_by(k).copied().collect() };
    Some(ScoreCues {
        distance_between_states: between_state_share(&set.to_next, k),
        score_between_states: between_state_share(scores, k),
        score_vs_distance_across_states: correlation(&state_means(scores, k), &state_means(&set.to_next, k)),
        distance_vs_sharpness_across_states: correlation(&expert_of(&set.to_next), &expert_of(&sharp)),
        score_vs_sharpness: within(scores, &sharp),
        distance_vs_sharpness: within(&set.to_next, &sharp),
        sharpness_vs_offset: within(&sharp, &offset),
        blurriest_first: rate_of(set, &sharp),
    })
}

/// Mean |predicted - expert| heading change in degrees, for a policy that outputs actions.
pub fn action_heading_error(expert: &[[f32; 3]], predicted: &[[f32; 3]]) -> MeanStd {
    let e: Vec<f64> = expert.iter().zip(predicted).map(|(e, p)| (p[2] - e[2]).abs().to_degrees() as f64).collect();
    MeanStd::of(&e)
}

/// Over the states `picks` of `set` scored by `v` (lower is better): the share with the
/// expert in the top, and the mean within-state correlation with the true distance.
pub fn batch_terms(set: &CandidateSet, picks: &[usize], v: &[f32]) -> (f32, f32) {
    let k = set.k;
    let mut hits = 0;
    let mut corr = 0.0;
    for (b, &s) in picks.iter().enumerate() {
        let scores = &v[b * k..(b + 1) * k];
        hits += in_top(scores, TOP) as usize;
        corr += correlation(scores, &set.to_next[s * k..(s + 1) * k]);
    }
    let n = picks.len().max(1) as f64;
    (hits as f32 / n as f32, (corr / n) as f32)
}

/// Per state (runs of `k` values), the correlation of `a` with `b`, over states.
fn within_state_correlation(a: &[f32], b: &[f32], k: usize) -> MeanStd {
    let c: Vec<f64> = a.chunks_exact(k).zip(b.chunks_exact(k)).map(|(x, y)| correlation(x, y)).collect();
    MeanStd::of(&c)
}

/// Pearson correlation; 0 when either side is constant.
pub fn correlation(a: &[f32], b: &[f32]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().map(|&x| x as f64).sum::<f64>() / n, b.iter().map(|&x| x as f64).sum::<f64>() / n);
    let (mut cov, mut va, mut vb) = (0.0, 0.0, 0.0);
    for (&x, &y) in a.iter().zip(b) {
        let (dx, dy) = (x as f64 - ma, y as f64 - mb);
        cov += dx * dy;
        va += dx * dx;
        vb += dy * dy;
    }
    if va == 0.0 || vb == 0.0 || !cov.is_finite() {
        0.0
    } else {
        cov / (va * vb).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correlation_of_known_series() {
        assert!((correlation(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]) - 1.0).abs() < 1e-12);
        assert!((correlation(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
        assert_eq!(correlation(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), 0.0);
    }

    #[test]
    fn ties_count_against_the_expert() {
        assert!(in_top(&[0.1, 0.2, 0.3, 0.4], 1));
        assert!(!in_top(&[0.1, 0.1, 0.3, 0.4], 1));
        assert!(in_top(&[0.3, 0.1, 0.2, 0.4], 3));
        assert!(!in_top(&[0.4, 0.1, 0.2, 0.3], 3));
    }

    /// Two states of four candidates, each future a 2 x 2 image of vertical stripes whose
    /// contrast `a` gives it sharpness a / 510: rising in state 0, falling in state 1.
    fn known_set() -> CandidateSet {
        let deg = |d: f32| d.to_radians();
        let contrast = [10u8, 20, 30, 40, 40, 30, 20, 10];
        CandidateSet {
            k: 4,
            size: 2,
            expert_first: true,
            states: vec![(0, 0), (0, 1)],
            expert: vec![[0.2, 0.0, deg(0.0)], [0.2, 0.0, deg(10.0)]],
            aim: vec![deg(1.0), deg(-20.0)],
            target_in_view: Some(vec![true, false]),
            actions: [0.0, 10.0, -10.0, 20.0, 10.0, 0.0, 20.0, -20.0]
                .iter()
                .flat_map(|&d| [0.2, 0.0, deg(d)])
                .collect(),
            images: contrast.iter().flat_map(|&a| [0, a, 0, a].repeat(3)).collect(),
            to_next: vec![0.0, 0.1, 0.1, 0.2, 0.0, 0.1, 0.1, 0.3],
            to_expert: vec![f32::NAN; 8],
        }
    }

    #[test]
    fn sharpness_of_stripes() {
        let stripes = [0, 255, 0, 255].repeat(3);
        assert!((sharpness(&stripes, 2) - 0.5).abs() < 1e-6);
        assert_eq!(sharpness(&[7; 12], 2), 0.0);
    }

    /// Golden values on the hand-made set.
    #[test]
    fn diagnosis_of_a_known_set() {
        let set = known_set();
        // The model prefers the expert in state 0 and the last candidate in state 1.
        let scores = [0.1, 0.2, 0.3, 0.4, 0.5, 0.4, 0.3, 0.0];
        let r = diagnose(&set, Split::Test, CandidateMode::Uniform, 30.0, &scores);
        assert_eq!((r.model.successes, r.model.trials), (1, 2));
        assert_eq!(r.oracle.as_ref().unwrap().successes, 2);
        // Aim 1 deg: the expert (0) is nearest; aim -20: the expert (10) is third of four.
        assert_eq!(r.command.as_ref().unwrap().successes, 2);
        let h = &r.heading_error_deg;
        assert!((h.model.mean - 15.0).abs() < 1e-4, "{:?}", h.model); // 0 and 30 degrees
        assert!((h.command.as_ref().unwrap().mean - 15.0).abs() < 1e-4); // 0 and 30
        assert!((h.random.mean - 11.25).abs() < 1e-4); // (0+10+10+20)/4 and (0+10+10+30)/4
                                                       // Per state +0.949 and -0.981.
        let c = r.within_state_correlation.unwrap();
        assert!((c.mean + 0.0162).abs() < 1e-3 && c.n == 2, "{c:?}");
        // State 0 shows the target, state 1 does not.
        let v = r.by_target_view.as_ref().unwrap();
        assert_eq!((v.in_view.model.successes, v.in_view.model.trials), (1, 1));
        assert_eq!((v.out_of_view.model.successes, v.out_of_view.model.trials), (0, 1));
        assert_eq!(v.out_of_view.command.as_ref().unwrap().successes, 1);
        // Scores that cannot tell the candidates apart choose at random, not the expert.
        let flat = diagnose(&set, Split::Test, CandidateMode::Uniform, 30.0, &[0.5; 8]);
        assert_eq!(flat.model.successes, 0);
        assert!((flat.heading_error_deg.model.mean - h.random.mean).abs() < 1e-4);
    }

    /// The cues of the hand-made set's scores, worked by hand.
    #[test]
    fn cues_of_a_known_set() {
        let set = known_set();
        let scores = [0.1, 0.2, 0.3, 0.4, 0.5, 0.4, 0.3, 0.0];
        let c = diagnose(&set, Split::Test, CandidateMode::Uniform, 30.0, &scores).cues.unwrap();
        // State means 0.1 and 0.125 about 0.1125: 4 * 2 * 0.0125^2 of a total 0.06875.
        assert!((c.distance_between_states - 0.00125 / 0.06875).abs() < 1e-6, "{c:?}");
        // Scores: state means 0.25 and 0.3 about 0.275, 4 * 2 * 0.025^2 of a total 0.195.
        assert!((c.score_between_states - 0.005 / 0.195).abs() < 1e-6, "{c:?}");
        // Two states: their mean scores (0.25, 0.3) and distances (0.1, 0.125) rise together.
        assert!((c.score_vs_distance_across_states - 1.0).abs() < 1e-6, "{c:?}");
        // Both experts' futures are 0 from the truth: a constant has no correlation.
        assert_eq!(c.distance_vs_sharpness_across_states, 0.0);
        // Sharpness rises with the scores in both states: +1 in state 0, and +0.956 in state 1,
        // whose scores 0.5, 0.4, 0.3, 0.0 meet contrasts 40, 30, 20, 10.
        assert!((c.score_vs_sharpness.mean - (1.0 + 0.9562) / 2.0).abs() < 1e-3, "{c:?}");
        // Against |offset| 0, 10, 10, 20 (+0.949) and 0, 10, 10, 30 (-0.923).
        assert!((c.sharpness_vs_offset.mean - (0.9487 - 0.9234) / 2.0).abs() < 1e-3, "{c:?}");
        // The blurriest future is the expert's in state 0 and its sharpest in state 1.
        assert_eq!((c.blurriest_first.successes, c.blurriest_first.trials), (1, 2));
        // Without images there is nothing to read.
        let bare = CandidateSet { images: vec![], ..known_set() };
        assert!(diagnose(&bare, Split::Test, CandidateMode::Uniform, 30.0, &scores).cues.is_none());
    }
}
