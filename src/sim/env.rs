//! The closed-loop environment every policy is evaluated in: a scenario, the robot's pose and
//! its camera, stepped under the task's rules (`task.rs`).

use super::render::{Frame, Renderer};
use super::task::{failure_at, is_success, target_in_view, Outcome, MAX_STEPS};
use super::world::{ActuationNoise, Pose, Scenario};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Collision checks along a step happen at least every this many metres.
const SUBSTEP: f32 = 0.02;

/// One trial in progress.
pub struct Env {
    pub scenario: Scenario,
    pose: Pose,
    steps: usize,
    outcome: Option<Outcome>,
    path: Vec<Pose>,
    renderer: Renderer,
    frame: Frame,
    /// The scenario protocol's step errors, drawn from a stream seeded by the scenario: every
    /// model meets the same errors at the same step.
    actuation: Option<(ActuationNoise, StdRng)>,
}

impl Env {
    pub fn new(scenario: Scenario) -> Env {
        let mut renderer = Renderer::new();
        let frame = renderer.render(&scenario.world, scenario.start, 0);
        let pose = scenario.start;
        let actuation =
            scenario.protocol.actuation().map(|n| (n, StdRng::seed_from_u64(scenario.seed ^ 0xac7a_7e5e_ed00_0001)));
        Env { scenario, pose, steps: 0, outcome: None, path: vec![pose], renderer, frame, actuation }
    }

    pub fn pose(&self) -> Pose {
        self.pose
    }
    pub fn steps(&self) -> usize {
        self.steps
    }
    pub fn outcome(&self) -> Option<Outcome> {
        self.outcome
    }
    pub fn path(&self) -> &[Pose] {
        &self.path
    }

    /// The current camera frame.
    pub fn observe(&self) -> &Frame {
        &self.frame
    }

    /// Executes an action (dx forward, dy left, dtheta) in the robot frame, with the protocol's
    /// actuation errors if it has any. Returns the outcome once the trial has ended; stepping an
    /// ended trial changes nothing.
    pub fn step(&mut self, action: [f32; 3]) -> Option<Outcome> {
        if self.outcome.is_some() {
            return self.outcome;
        }
        self.steps += 1;
        let action = match &mut self.actuation {
            None => action,
            Some((noise, rng)) => {
                // Both draws every step, whatever the action, so the stream stays aligned.
                let scale = 1.0 + rng.gen_range(-noise.step_frac..=noise.step_frac);
                let turn = rng.gen_range(-noise.heading_deg..=noise.heading_deg).to_radians();
                [action[0] * scale, action[1] * scale, action[2] + turn]
            }
        };
        let start = self.pose;
        let end = start.apply(action);
        let len = (action[0].powi(2) + action[1].powi(2)).sqrt();
        let n = ((len / SUBSTEP).ceil() as usize).max(1);
        let mut outcome = None;
        for i in 1..=n {
            let f = i as f32 / n as f32;
            let p = start.apply([action[0] * f, action[1] * f, action[2] * f]);
            if let Some(o) = failure_at(&self.scenario, p) {
                self.pose = p;
                outcome = Some(o);
                break;
            }
        }
        if outcome.is_none() {
            self.pose = end;
        }
        self.path.push(self.pose);
        self.frame = self.renderer.render(&self.scenario.world, self.pose, self.steps as u32);
        if outcome.is_none() && is_success(&self.scenario, self.pose, target_in_view(&self.frame)) {
            outcome = Some(Outcome::Success);
        }
        if outcome.is_none() && self.steps >= MAX_STEPS {
            outcome = Some(Outcome::Timeout);
        }
        self.outcome = outcome;
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::task::MIN_TARGET_PIXELS;
    use crate::sim::world::{MaskId, Preset, ScenarioSpec, ROBOT_RADIUS};

    /// Standard trials execute actions exactly; hard ones perturb each step within the stated
    /// bounds, the same way every time the scenario is driven.
    #[test]
    fn hard_trials_perturb_each_step_the_same_way_every_time() {
        use crate::sim::world::{ActuationNoise, TrialProtocol};
        let drive = |protocol| {
            let spec = ScenarioSpec { protocol, ..Default::default() };
            let mut env = Env::new(Scenario::generate(Preset::Lab, 7, spec));
            for _ in 0..4 {
                env.step([0.2, 0.0, 0.1]);
            }
            env.path().to_vec()
        };
        let exact = drive(TrialProtocol::Standard);
        let (a, b) = (drive(TrialProtocol::Hard), drive(TrialProtocol::Hard));
        assert_eq!(a, b, "the errors are seeded by the scenario");
        let noise = ActuationNoise::HARD;
        let mut moved = 0;
        for (w, p) in [exact, a].iter().enumerate() {
            for s in p.windows(2) {
                let len = ((s[1].x - s[0].x).powi(2) + (s[1].y - s[0].y).powi(2)).sqrt();
                let turn = crate::sim::geom::wrap_angle(s[1].theta - s[0].theta).to_degrees() - 0.1f32.to_degrees();
                if w == 0 {
                    assert!((len - 0.2).abs() < 1e-5 && turn.abs() < 1e-3, "standard: {len} m, {turn} deg off");
                } else {
                    assert!((len - 0.2).abs() <= 0.2 * noise.step_frac + 1e-5, "{len}");
                    assert!(turn.abs() <= noise.heading_deg + 1e-3, "{turn}");
                    moved += usize::from((len - 0.2).abs() > 1e-3);
                }
            }
        }
        assert!(moved >= 3, "{moved} of 4 hard steps changed length");
    }

    #[test]
    fn driving_into_the_obstacle_is_a_collision() {
        let scn = Scenario::generate(Preset::Sim, 3, ScenarioSpec::default());
        let (ox, oy) = scn.obstacle.unwrap().1.center();
        let mut env = Env::new(scn);
        let p = env.pose();
        let heading = (oy - p.y).atan2(ox - p.x) - p.theta;
        env.step([0.0, 0.0, heading]);
        let mut outcome = None;
        for _ in 0..40 {
            outcome = env.step([0.2, 0.0, 0.0]);
            if outcome.is_some() {
                break;
            }
        }
        assert_eq!(outcome, Some(Outcome::Collision));
        // The robot stopped at the obstacle's surface, not inside it.
        let q = env.pose();
        let gap = env.scenario.obstacle.unwrap().1.distance(q.x, q.y);
        assert!(gap < ROBOT_RADIUS && gap > ROBOT_RADIUS - 0.03, "gap {gap}");
    }

    #[test]
    fn standing_still_times_out() {
        let scn = Scenario::generate(Preset::Lab, 5, ScenarioSpec::default());
        let mut env = Env::new(scn);
        let mut last = None;
        for _ in 0..MAX_STEPS {
            last = env.step([0.0, 0.0, 0.0]);
        }
        assert_eq!(last, Some(Outcome::Timeout));
        assert_eq!(env.steps(), MAX_STEPS);
    }

    #[test]
    fn following_the_expert_path_succeeds() {
        let scn = Scenario::generate(Preset::Lab, 11, ScenarioSpec::default());
        let demo = scn.expert_rollout();
        assert_eq!(demo.outcome, Outcome::Success);
        let mut env = Env::new(scn);
        // Replay the demonstration in 0.2 m chunks.
        let mut last = env.pose();
        let mut outcome = None;
        for p in demo.poses.iter().skip(1) {
            let a = last.action_to(*p);
            let far = (a[0].powi(2) + a[1].powi(2)).sqrt() >= 0.2;
            if far || p == demo.poses.last().unwrap() {
                outcome = env.step(env.pose().action_to(*p));
                last = *p;
                if outcome.is_some() {
                    break;
                }
            }
        }
        assert_eq!(outcome, Some(Outcome::Success));
    }

    #[test]
    fn goal_image_sees_the_target() {
        let scn = Scenario::generate(Preset::Lab, 2, ScenarioSpec::default());
        assert!(scn.goal_image().mask_count(MaskId::Target) >= MIN_TARGET_PIXELS);
    }
}
