//! Steering on the policy's own states: every closed-loop decision's heading change against the
//! one the privileged policy would take from the same pose (the candidate nearest the bearing
//! of where the expert steers). The ranking diagnostic scores a critic on the expert's states;
//! this scores it where it actually drives, so the two together say whether a critic that
//! ranks well offline fails because its states drift from the expert's.

use super::{MeanStd, Rate};
pub use crate::models::policy::Shadow;
use serde::{Deserialize, Serialize};

/// A decision is "on course" within this many degrees of the privileged choice (about the
/// spread of the expert's own noise over a step, see the ranking diagnostic's command row).
pub const ON_COURSE_DEG: f64 = 5.0;

/// One decision of a trial, in degrees in the robot's frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// The bearing of the point the expert steers toward (the target; on `sim` first the
    /// pass point beside the obstacle), before clamping to the candidates' range.
    pub aim_deg: f32,
    /// The heading change the policy chose.
    pub chosen_deg: f32,
    /// Whether the frame the policy decided on showed the target.
    pub target_in_view: bool,
    /// A critic on predicted futures deciding again from the same state on the rendered true
    /// futures (none for other policies and in trials recorded before it was measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shadow: Option<Shadow>,
}

impl Decision {
    /// |chosen - privileged|, where the privileged choice is the aim clamped to the candidates'
    /// `max_deg` (the candidates are dense enough that the nearest one is the clamp).
    pub fn error_deg(&self, max_deg: f32) -> f64 {
        self.error_of(self.chosen_deg, max_deg)
    }

    /// |`chosen_deg` - privileged|, for a choice made otherwise from the same pose.
    fn error_of(&self, chosen_deg: f32, max_deg: f32) -> f64 {
        (chosen_deg - self.aim_deg.clamp(-max_deg, max_deg)).abs() as f64
    }
}

/// Heading errors pooled over a set of decisions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SteeringError {
    pub decisions: usize,
    /// Mean |chosen - privileged| in degrees (NaN without decisions).
    #[serde(with = "super::nan_as_null")]
    pub mean_abs_deg: f64,
    /// Decisions within [`ON_COURSE_DEG`] of the privileged choice.
    pub on_course: Rate,
}

impl SteeringError {
    fn of(errors: &[f64]) -> SteeringError {
        let n = errors.len();
        let mean = if n == 0 { f64::NAN } else { errors.iter().sum::<f64>() / n as f64 };
        let k = errors.iter().filter(|&&e| e <= ON_COURSE_DEG).count();
        SteeringError { decisions: n, mean_abs_deg: mean, on_course: Rate::of(k, n) }
    }

    /// Several results pooled as if their decisions were one set (seeds of a model).
    pub fn pool<'a>(parts: impl IntoIterator<Item = &'a SteeringError>) -> SteeringError {
        let (mut n, mut sum, mut k) = (0usize, 0.0f64, 0usize);
        for p in parts {
            if p.decisions > 0 {
                n += p.decisions;
                sum += p.mean_abs_deg * p.decisions as f64;
                k += p.on_course.successes;
            }
        }
        SteeringError {
            decisions: n,
            mean_abs_deg: if n == 0 { f64::NAN } else { sum / n as f64 },
            on_course: Rate::of(k, n),
        }
    }
}

/// Steering over a protocol's trials: all decisions, and split by whether the target was in view.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Steering {
    pub all: SteeringError,
    pub target_in_view: SteeringError,
    pub target_out_of_view: SteeringError,
}

/// Trials in which the target left the view after the policy had seen it: when and where that
/// happens tells a wrong early turn (far from the target) from passing it by (close). Computed
/// from the per-trial records (trials.jsonl), like the paired comparisons.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LostTarget {
    /// Trials that lost the target, of those whose frames showed it at some decision.
    pub trials: Rate,
    /// Distance from the robot to the target's centre at the first decision that lost it, metres.
    pub distance_m: MeanStd,
    /// Which decision that was (0: the first of the trial).
    pub decision: MeanStd,
}

impl LostTarget {
    /// Over trials given as (decisions, poses before each decision, target centre).
    pub fn of<'a>(trials: impl IntoIterator<Item = (&'a [Decision], &'a [[f32; 3]], [f32; 2])>) -> LostTarget {
        let (mut seen, mut lost, mut dist, mut at) = (0, 0, Vec::new(), Vec::new());
        for (decisions, path, target) in trials {
            let Some(first_seen) = decisions.iter().position(|d| d.target_in_view) else { continue };
            seen += 1;
            if let Some(k) = decisions[first_seen..].iter().position(|d| !d.target_in_view) {
                let i = first_seen + k;
                lost += 1;
                let p = path[i.min(path.len() - 1)];
                dist.push(((target[0] - p[0]) as f64).hypot((target[1] - p[1]) as f64));
                at.push(i as f64);
            }
        }
        LostTarget { trials: Rate::of(lost, seen), distance_m: MeanStd::of(&dist), decision: MeanStd::of(&at) }
    }
}

impl Steering {
    /// Over every decision of `decisions`, against candidates spread over +-`max_deg`.
    pub fn of<'a>(decisions: impl IntoIterator<Item = &'a Decision>, max_deg: f32) -> Steering {
        let (mut all, mut seen, mut unseen) = (Vec::new(), Vec::new(), Vec::new());
        for d in decisions {
            let e = d.error_deg(max_deg);
            all.push(e);
            if d.target_in_view { &mut seen } else { &mut unseen }.push(e);
        }
        Steering {
            all: SteeringError::of(&all),
            target_in_view: SteeringError::of(&seen),
            target_out_of_view: SteeringError::of(&unseen),
        }
    }
}

/// A critic policy's decisions beside its shadow's on the same states (only decisions with a
/// [`Shadow`]): the steering error with the predicted futures it drove with, with the rendered
/// ones, and of the oracle on its predictions, and the predictor's quality on the states the
/// policy reached.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowSteering {
    pub predicted: Steering,
    pub rendered: Steering,
    pub oracle: Steering,
    /// Decisions whose rendered-futures choice is nearer the privileged one than the predicted
    /// futures' choice, and those where it is farther (ties, within 0.5 degrees, in neither).
    pub rendered_nearer: usize,
    pub rendered_farther: usize,
    pub l1: MeanStd,
    pub sensitivity: MeanStd,
    pub true_sensitivity: MeanStd,
}

impl ShadowSteering {
    /// None when no decision has a shadow.
    pub fn of<'a>(decisions: impl IntoIterator<Item = &'a Decision>, max_deg: f32) -> Option<ShadowSteering> {
        let with: Vec<(&Decision, Shadow)> = decisions.into_iter().filter_map(|d| Some((d, d.shadow?))).collect();
        if with.is_empty() {
            return None;
        }
        let rendered: Vec<Decision> = with.iter().map(|(d, s)| Decision { chosen_deg: s.chosen_deg, ..**d }).collect();
        let oracle: Vec<Decision> = with.iter().map(|(d, s)| Decision { chosen_deg: s.oracle_deg, ..**d }).collect();
        let (mut nearer, mut farther) = (0, 0);
        for (d, s) in &with {
            let gain = d.error_deg(max_deg) - d.error_of(s.chosen_deg, max_deg);
            if gain > 0.5 {
                nearer += 1;
            } else if gain < -0.5 {
                farther += 1;
            }
        }
        let stat = |f: fn(&Shadow) -> f32| MeanStd::of(&with.iter().map(|(_, s)| f(s) as f64).collect::<Vec<_>>());
        Some(ShadowSteering {
            predicted: Steering::of(with.iter().map(|(d, _)| *d), max_deg),
            rendered: Steering::of(&rendered, max_deg),
            oracle: Steering::of(&oracle, max_deg),
            rendered_nearer: nearer,
            rendered_farther: farther,
            l1: stat(|s| s.l1),
            sensitivity: stat(|s| s.sensitivity),
            true_sensitivity: stat(|s| s.true_sensitivity),
        })
    }
}

/// A turn to the edge of the candidates' range (within [`EDGE_DEG`] of +-max) that is more
/// than [`WRONG_DEG`] from the privileged choice, with the target in view: how a critic whose
/// scores are least reliable at the range's extremes picks one of them and turns away.
pub const EDGE_DEG: f32 = 1.0;
pub const WRONG_DEG: f64 = 20.0;

/// Trials with at least one wrong turn to the edge, of the trials given.
pub fn wrong_edge_turns<'a>(trials: impl IntoIterator<Item = &'a [Decision]>, max_deg: f32) -> Rate {
    let (mut n, mut k) = (0, 0);
    for decisions in trials {
        n += 1;
        let wrong = |d: &Decision| {
            d.target_in_view && d.chosen_deg.abs() >= max_deg - EDGE_DEG && d.error_deg(max_deg) > WRONG_DEG
        };
        if decisions.iter().any(wrong) {
            k += 1;
        }
    }
    Rate::of(k, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(aim: f32, chosen: f32, seen: bool) -> Decision {
        Decision { aim_deg: aim, chosen_deg: chosen, target_in_view: seen, shadow: None }
    }

    fn shadowed(aim: f32, chosen: f32, on_truth: f32, seen: bool) -> Decision {
        let shadow =
            Shadow { chosen_deg: on_truth, oracle_deg: aim, l1: 0.1, sensitivity: 0.02, true_sensitivity: 0.08 };
        Decision { shadow: Some(shadow), ..d(aim, chosen, seen) }
    }

    /// Golden values: the rendered futures' choices are scored against the same clamped aim,
    /// nearer and farther count differences beyond half a degree, and decisions without a
    /// shadow are left out of both.
    #[test]
    fn shadow_decisions_are_scored_against_the_same_privileged_choice() {
        let ds = [
            shadowed(10.0, 25.0, 12.0, true),
            shadowed(-40.0, 0.0, -30.0, false),
            shadowed(0.0, 4.0, -4.2, true),
            d(0.0, 30.0, true),
        ];
        let s = ShadowSteering::of(&ds, 30.0).unwrap();
        assert_eq!(s.predicted.all.decisions, 3);
        assert!((s.predicted.all.mean_abs_deg - (15.0 + 30.0 + 4.0) / 3.0).abs() < 1e-6);
        assert!((s.rendered.all.mean_abs_deg - (2.0 + 0.0 + 4.2) / 3.0).abs() < 1e-6);
        assert_eq!((s.rendered.all.on_course.successes, s.predicted.all.on_course.successes), (3, 1));
        assert_eq!((s.rendered_nearer, s.rendered_farther), (2, 0));
        // The oracle chose the unclamped aim: -40 is 10 degrees past the range's edge.
        assert!((s.oracle.all.mean_abs_deg - 10.0 / 3.0).abs() < 1e-6);
        assert_eq!(s.rendered.target_in_view.decisions, 2);
        assert!((s.l1.mean - 0.1).abs() < 1e-6 && (s.true_sensitivity.mean - 0.08).abs() < 1e-6);
        assert!(ShadowSteering::of(&ds[3..], 30.0).is_none());
    }

    /// Golden values: the aim is clamped to the candidates' range before the error is taken,
    /// and the split and the on-course count follow the definitions.
    #[test]
    fn steering_errors_are_measured_against_the_clamped_aim() {
        let ds = [d(10.0, 12.0, true), d(-50.0, -30.0, false), d(0.0, 20.0, true), d(40.0, 24.0, false)];
        let s = Steering::of(&ds, 30.0);
        assert_eq!(s.all.decisions, 4);
        assert!((s.all.mean_abs_deg - (2.0 + 0.0 + 20.0 + 6.0) / 4.0).abs() < 1e-9);
        assert_eq!(s.all.on_course.successes, 2);
        assert_eq!((s.target_in_view.decisions, s.target_out_of_view.decisions), (2, 2));
        assert!((s.target_in_view.mean_abs_deg - 11.0).abs() < 1e-9);
        assert!((s.target_out_of_view.mean_abs_deg - 3.0).abs() < 1e-9);
        assert_eq!(s.target_out_of_view.on_course.successes, 1);
    }

    /// The first decision after a sighting that does not show the target counts, once per
    /// trial; a trial that never sees it is left out.
    #[test]
    fn a_trial_loses_the_target_at_its_first_unseen_decision_after_a_sighting() {
        let path: Vec<[f32; 3]> = (0..4).map(|i| [i as f32, 0.0, 0.0]).collect();
        let a = [d(0.0, 0.0, false), d(0.0, 0.0, true), d(0.0, 0.0, false), d(0.0, 0.0, true)];
        let never = [d(0.0, 0.0, false), d(0.0, 0.0, false)];
        let kept = [d(0.0, 0.0, true), d(0.0, 0.0, true)];
        let l = LostTarget::of([
            (&a[..], &path[..], [5.0, 0.0]),
            (&never[..], &path[..], [5.0, 0.0]),
            (&kept[..], &path[..], [5.0, 0.0]),
        ]);
        assert_eq!((l.trials.successes, l.trials.trials), (1, 2));
        assert_eq!((l.distance_m.mean, l.decision.mean), (3.0, 2.0));
    }

    /// Only a turn to the range's edge, far from the privileged choice, with the target in
    /// view, counts; a trial counts once.
    #[test]
    fn wrong_turns_to_the_edge_are_counted_per_trial() {
        let edge_wrong = [d(0.0, 30.0, true), d(-5.0, -29.5, true)];
        let edge_right = [d(35.0, 30.0, true)];
        let unseen = [d(0.0, -30.0, false)];
        let inside = [d(0.0, 25.0, true)];
        let r = wrong_edge_turns([&edge_wrong[..], &edge_right[..], &unseen[..], &inside[..]], 30.0);
        assert_eq!((r.successes, r.trials), (1, 4));
    }

    /// Pooling weighs each part by its decisions, and an empty part changes nothing.
    #[test]
    fn pooled_steering_weighs_by_decisions() {
        let a = Steering::of(&[d(0.0, 1.0, true)], 30.0).all;
        let b = Steering::of(&[d(0.0, 10.0, true), d(0.0, 10.0, true), d(0.0, 10.0, true)], 30.0).all;
        let empty = Steering::of(&[], 30.0).all;
        assert!(empty.mean_abs_deg.is_nan());
        let p = SteeringError::pool([&a, &b, &empty]);
        assert_eq!(p.decisions, 4);
        assert!((p.mean_abs_deg - 31.0 / 4.0).abs() < 1e-9);
        assert_eq!(p.on_course.successes, 1);
    }
}
