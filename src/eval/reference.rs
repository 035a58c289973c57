//! Reference policies: floors a learned policy must beat and a ceiling that shows what the
//! action interface allows, driven through the same closed-loop trials as every model.
//!
//! - straight ahead: 0.2 m forward every step;
//! - random candidate: one of the run-time candidates, uniformly (seeded);
//! - privileged heading: the candidate whose heading is closest to the bearing of where the
//!   expert steers (the target; on `sim` first the pass point beside the obstacle), read from
//!   the simulator's state (no learned policy has it).

use crate::models::{CandidateConfig, Policy};
use crate::sim::expert::Route;
use crate::sim::Env;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReferencePolicy {
    StraightAhead,
    RandomCandidate,
    PrivilegedHeading,
}

impl ReferencePolicy {
    pub const ALL: [ReferencePolicy; 3] =
        [ReferencePolicy::StraightAhead, ReferencePolicy::RandomCandidate, ReferencePolicy::PrivilegedHeading];

    pub fn name(self) -> &'static str {
        match self {
            ReferencePolicy::StraightAhead => "straight-ahead",
            ReferencePolicy::RandomCandidate => "random-candidate",
            ReferencePolicy::PrivilegedHeading => "privileged-heading",
        }
    }

    /// The policy over `candidates`, random choices seeded by `seed`.
    pub fn build(self, candidates: CandidateConfig, seed: u64) -> Box<dyn Policy> {
        match self {
            ReferencePolicy::StraightAhead => Box::new(StraightAhead),
            ReferencePolicy::RandomCandidate => {
                Box::new(RandomCandidate { actions: candidates.actions(), rng: StdRng::seed_from_u64(seed) })
            }
            ReferencePolicy::PrivilegedHeading => {
                Box::new(PrivilegedHeading { actions: candidates.actions(), bearing: 0.0, route: None })
            }
        }
    }
}

/// Always 0.2 m straight ahead: the floor any learned policy should clear, and a fixed policy
/// for testing the evaluation itself.
pub struct StraightAhead;

impl Policy for StraightAhead {
    fn act(&mut self, _frame: &[u8], _goal: Option<&[u8]>) -> [f32; 3] {
        [0.2, 0.0, 0.0]
    }
}

/// A candidate drawn uniformly: what a critic that ranks at chance does.
pub struct RandomCandidate {
    actions: Vec<f32>,
    rng: StdRng,
}

impl Policy for RandomCandidate {
    fn act(&mut self, _frame: &[u8], _goal: Option<&[u8]>) -> [f32; 3] {
        let j = self.rng.gen_range(0..self.actions.len() / 3);
        [self.actions[3 * j], self.actions[3 * j + 1], self.actions[3 * j + 2]]
    }
}

/// The candidate whose heading is closest to the bearing, from the robot, of the point the
/// expert steers toward: the ceiling of the action interface on the expert's own route (a
/// ceiling that drove straight at the target would hit every obstacle of `sim`).
pub struct PrivilegedHeading {
    actions: Vec<f32>,
    /// Bearing of the aim in the robot frame, radians (set before each decision).
    bearing: f32,
    /// The current trial's route and whether its pass point is done with.
    route: Option<(Route, bool)>,
}

impl Policy for PrivilegedHeading {
    fn observe_state(&mut self, env: &Env) {
        if env.steps() == 0 || self.route.is_none() {
            self.route = Some((env.scenario.expert_route(), false));
        }
        let (route, passed) = self.route.as_mut().expect("set above");
        let p = env.pose();
        self.bearing = p.bearing_to(route.aim(p, passed));
    }

    fn act(&mut self, _frame: &[u8], _goal: Option<&[u8]>) -> [f32; 3] {
        let k = self.actions.len() / 3;
        let j = (0..k)
            .min_by(|&a, &b| {
                let (da, db) =
                    ((self.actions[3 * a + 2] - self.bearing).abs(), (self.actions[3 * b + 2] - self.bearing).abs());
                da.total_cmp(&db)
            })
            .unwrap_or(0);
        [self.actions[3 * j], self.actions[3 * j + 1], self.actions[3 * j + 2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Pose;

    #[test]
    fn the_privileged_policy_turns_towards_the_target_within_the_candidates() {
        let c = CandidateConfig::default();
        let mut p = PrivilegedHeading { actions: c.actions(), bearing: 0.0, route: None };
        // Target 45 degrees to the left: the widest left candidate (+30 degrees).
        p.bearing = Pose::new(0.0, 0.0, 0.0).bearing_to((1.0, 1.0));
        let a = p.act(&[], None);
        assert!((a[2] - 30f32.to_radians()).abs() < 1e-6, "{a:?}");
        // Straight ahead: the candidate nearest 0 (60 candidates over +-30 have none at 0).
        p.bearing = Pose::new(0.0, 0.0, 0.5).bearing_to((0.5f32.cos(), 0.5f32.sin()));
        let a = p.act(&[], None);
        assert!(a[2].abs() < 1.1f32.to_radians(), "{a:?}");
    }

    /// Successes of `policy` on 8 `sim` scenarios (4 per obstacle), each from a fresh start.
    fn sim_successes(policy: &mut dyn Policy) -> usize {
        use crate::sim::{ExpertStyle, ObstacleKind, Outcome, Preset, Scenario, ScenarioSpec};
        let mut ok = 0;
        for (ci, kind) in ObstacleKind::ALL.into_iter().enumerate() {
            for i in 0..4 {
                let spec = ScenarioSpec { obstacle: Some(kind), expert: ExpertStyle::Human, ..Default::default() };
                let mut env = Env::new(Scenario::generate(Preset::Sim, 1000 + 10 * ci as u64 + i, spec));
                let mut outcome = None;
                while outcome.is_none() {
                    policy.observe_state(&env);
                    outcome = env.step(policy.act(&env.observe().rgb, None));
                }
                ok += usize::from(outcome == Some(Outcome::Success));
            }
        }
        ok
    }

    #[test]
    fn the_privileged_policy_drives_the_experts_route_past_the_obstacle() {
        let c = CandidateConfig::default();
        let mut p = PrivilegedHeading { actions: c.actions(), bearing: 0.0, route: None };
        let along_route = sim_successes(&mut p);
        assert!(along_route >= 7, "{along_route}/8 along the expert's route");
        // Straight at the target instead: the obstacle is in the way.
        struct AtTarget(PrivilegedHeading);
        impl Policy for AtTarget {
            fn observe_state(&mut self, env: &Env) {
                let (p, t) = (env.pose(), env.scenario.target_footprint.center());
                self.0.bearing = p.bearing_to(t);
            }
            fn act(&mut self, frame: &[u8], goal: Option<&[u8]>) -> [f32; 3] {
                self.0.act(frame, goal)
            }
        }
        let at_target =
            sim_successes(&mut AtTarget(PrivilegedHeading { actions: c.actions(), bearing: 0.0, route: None }));
        assert!(at_target <= 3, "{at_target}/8 straight at the target");
    }

    #[test]
    fn the_random_candidate_is_seeded_and_spreads_over_the_candidates() {
        let c = CandidateConfig { count: 5, ..Default::default() };
        let draw = |seed| {
            let mut p = ReferencePolicy::RandomCandidate.build(c, seed);
            (0..200).map(|_| p.act(&[], None)[2]).collect::<Vec<f32>>()
        };
        assert_eq!(draw(3), draw(3));
        let a = draw(3);
        let distinct = c.actions().chunks(3).filter(|x| a.contains(&x[2])).count();
        assert_eq!(distinct, 5, "200 draws reach all 5 candidates");
    }
}
