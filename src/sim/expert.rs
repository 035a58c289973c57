//! The scripted expert that demonstrates each task, with human-like imperfection: temporally
//! correlated heading noise, a varying speed and occasional over- or under-steering (and, in
//! the `recovering` style, swerves it recovers from). It drives a unicycle at video rate, so a
//! dataset holds several frames per 0.2 m of travel and training can sample frames `skip`
//! apart as the paper's code does.

use super::geom::wrap_angle;
use super::render::{Frame, Renderer};
use super::task::{failure_at, is_success, target_gap, target_in_view, Outcome};
use super::world::{ExpertStyle, Pose, Preset, Scenario, ROBOT_RADIUS};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;

/// Driving parameters per preset.
#[derive(Clone, Copy, Debug)]
pub struct ExpertConfig {
    /// Seconds per recorded frame.
    pub dt: f32,
    /// Nominal forward speed, m/s.
    pub speed: f32,
    pub max_turn_rate: f32,
    pub steer_gain: f32,
    /// Standard deviation (radians) and correlation time (s) of the heading noise.
    pub heading_noise: f32,
    pub heading_tau: f32,
    /// Swerves: a person glances aside and corrects. Rate per second, size (radians) and
    /// decay time (s) of the heading offset each one adds. They make the demonstrations turn
    /// by more than the smooth pursuit would, so that a predictor sees a range of actions.
    pub swerve_rate: f32,
    pub swerve_size: f32,
    pub swerve_tau: f32,
    pub max_frames: usize,
}

impl ExpertConfig {
    pub fn new(preset: Preset, style: ExpertStyle) -> Self {
        let recovering = Self::recovering(preset);
        match style {
            ExpertStyle::Recovering => recovering,
            // No swerves, and about half the heading noise: a person keeps the target in view.
            ExpertStyle::Human => {
                ExpertConfig { heading_noise: recovering.heading_noise * 0.5, swerve_rate: 0.0, ..recovering }
            }
        }
    }

    fn recovering(preset: Preset) -> Self {
        match preset {
            // About 2.5 cm a frame: ~100 frames for the lab approach.
            Preset::Lab => ExpertConfig {
                dt: 0.1,
                speed: 0.25,
                max_turn_rate: 0.9,
                steer_gain: 1.4,
                heading_noise: 7f32.to_radians(),
                heading_tau: 1.2,
                swerve_rate: 0.5,
                swerve_size: 45f32.to_radians(),
                swerve_tau: 0.7,
                max_frames: 600,
            },
            // About 1.2 cm a frame: ~400 frames around the obstacle.
            Preset::Sim => ExpertConfig {
                dt: 1.0 / 30.0,
                speed: 0.35,
                max_turn_rate: 0.9,
                steer_gain: 1.6,
                heading_noise: 5f32.to_radians(),
                heading_tau: 1.2,
                swerve_rate: 0.3,
                swerve_size: 30f32.to_radians(),
                swerve_tau: 0.7,
                max_frames: 2000,
            },
        }
    }
}

/// One demonstration: poses at video rate, and frames when asked to render.
#[derive(Clone, Debug)]
pub struct Demonstration {
    pub poses: Vec<Pose>,
    /// Per pose, the point the expert steers toward from it (the obstacle's pass point, then
    /// the target): its noise-free command is to face it.
    pub aims: Vec<(f32, f32)>,
    pub frames: Vec<Frame>,
    pub outcome: Outcome,
}

/// Ornstein-Uhlenbeck step with stationary deviation `sigma` and correlation time `tau`.
fn ou(x: f32, sigma: f32, tau: f32, dt: f32, rng: &mut StdRng) -> f32 {
    let n: f32 = rng.sample(StandardNormal);
    x - x / tau * dt + sigma * (2.0 * dt / tau).sqrt() * n
}

/// Where the expert steers: on `sim` a pass point beside the obstacle until it is level with
/// the obstacle (or near the point), then the target. Shared by the expert and the privileged
/// reference policy, so the ceiling drives the expert's route without its noise.
#[derive(Clone, Copy, Debug)]
pub struct Route {
    start: (f32, f32),
    /// Unit vector from the start toward the target.
    dir: (f32, f32),
    target: (f32, f32),
    /// The pass point and how far along `dir` the obstacle is.
    pass: Option<((f32, f32), f32)>,
}

impl Route {
    /// Draws the pass side and clearance from the expert's stream (see [`expert_plan`]).
    fn plan(scn: &Scenario, rng: &mut StdRng) -> Route {
        let target = scn.target_footprint.center();
        let (sx, sy) = (scn.start.x, scn.start.y);
        let dist = ((target.0 - sx).powi(2) + (target.1 - sy).powi(2)).sqrt();
        let (ux, uy) = ((target.0 - sx) / dist, (target.1 - sy) / dist);
        let pass = scn.obstacle.map(|(_, fp)| {
            let (ox, oy) = fp.center();
            let lat = -(ox - sx) * uy + (oy - sy) * ux;
            // Mostly pass on the side away from the obstacle's offset, like a person would.
            let away = if lat > 0.0 { -1.0 } else { 1.0 };
            let side = if rng.gen::<f32>() < 0.75 { away } else { -away };
            let clear = fp.bounding_radius() + ROBOT_RADIUS + rng.gen_range(0.35..0.5);
            ((ox - uy * clear * side, oy + ux * clear * side), (ox - sx) * ux + (oy - sy) * uy)
        });
        Route { start: (sx, sy), dir: (ux, uy), target, pass }
    }

    /// The point to steer toward from `pose`. `passed` latches once the pass point is done
    /// with (level with the obstacle, or within 0.3 m of the point): start a route with false.
    pub fn aim(&self, pose: Pose, passed: &mut bool) -> (f32, f32) {
        if let (Some(((wx, wy), pass_along)), false) = (self.pass, *passed) {
            let along = (pose.x - self.start.0) * self.dir.0 + (pose.y - self.start.1) * self.dir.1;
            if along > pass_along || (wx - pose.x).hypot(wy - pose.y) < 0.3 {
                *passed = true;
            } else {
                return (wx, wy);
            }
        }
        self.target
    }
}

/// The start of the expert's random stream: its stop gap, then its route. The rest of the
/// stream drives its imperfection.
fn expert_plan(scn: &Scenario, seed: u64) -> (StdRng, f32, Route) {
    let mut rng = StdRng::seed_from_u64(seed ^ 0x5eed_e4be);
    let stop_gap: f32 = rng.gen_range(0.38..0.46);
    let route = Route::plan(scn, &mut rng);
    (rng, stop_gap, route)
}

/// Drives the expert from the scenario's start. `seed` drives its imperfection; `render`
/// chooses whether frames are produced (DTW and goal poses need only the path).
pub fn demonstrate(scn: &Scenario, seed: u64, render: bool) -> Demonstration {
    let cfg = ExpertConfig::new(scn.preset, scn.expert);
    let (mut rng, stop_gap, route) = expert_plan(scn, seed);
    let mut renderer = Renderer::new();
    let (tx, ty) = scn.target_footprint.center();
    let mut passed = false;
    let mut pose = scn.start;
    let mut poses = vec![pose];
    let mut aims = Vec::new();
    let mut frames = Vec::new();
    if render {
        frames.push(renderer.render(&scn.world, pose, 0));
    }
    let (mut noise, mut speed_f, mut gain, mut swerve) = (0.0f32, 0.0f32, 1.0f32, 0.0f32);
    let mut aligning = false;
    let mut outcome = Outcome::Timeout;
    for i in 1..cfg.max_frames {
        noise = ou(noise, cfg.heading_noise, cfg.heading_tau, cfg.dt, &mut rng);
        speed_f = ou(speed_f, 0.15, 2.0, cfg.dt, &mut rng);
        if rng.gen::<f32>() < cfg.dt / 2.5 {
            gain = (rng.gen_range(-0.5f32..0.5)).exp(); // over- or under-steer for a while
        }
        swerve *= (-cfg.dt / cfg.swerve_tau).exp();
        if rng.gen::<f32>() < cfg.dt * cfg.swerve_rate {
            swerve += cfg.swerve_size * rng.gen_range(0.5f32..1.0) * if rng.gen::<bool>() { 1.0 } else { -1.0 };
        }
        let (gx, gy) = route.aim(pose, &mut passed);
        aims.push((gx, gy));
        let gap = target_gap(scn, pose);
        let to_target = pose.bearing_to((tx, ty));
        let (v, w);
        if aligning || gap <= stop_gap {
            aligning = true;
            if to_target.abs() < 3f32.to_radians() {
                poses.push(pose);
                if render {
                    frames.push(renderer.render(&scn.world, pose, i as u32));
                }
                // Without frames only the distance can be checked.
                let in_view = !render || target_in_view(frames.last().unwrap());
                outcome = if is_success(scn, pose, in_view) { Outcome::Success } else { Outcome::Timeout };
                break;
            }
            v = 0.0;
            w = (1.5 * to_target).clamp(-0.6, 0.6);
        } else {
            // Swerves fade out near the goal, where a person concentrates on stopping.
            let focus = ((gap - stop_gap) / 0.8).clamp(0.0, 1.0);
            let e = pose.bearing_to((gx, gy)) + noise + swerve * focus;
            w = (cfg.steer_gain * gain * e).clamp(-cfg.max_turn_rate, cfg.max_turn_rate);
            let slow = ((gap - stop_gap) / 0.5 + 0.3).min(1.0);
            v = cfg.speed * (1.0 + speed_f).clamp(0.6, 1.4) * e.cos().max(0.15) * slow;
        }
        // Unicycle integration at the midpoint heading.
        let mid = pose.theta + 0.5 * w * cfg.dt;
        pose = Pose::new(
            pose.x + v * cfg.dt * mid.cos(),
            pose.y + v * cfg.dt * mid.sin(),
            wrap_angle(pose.theta + w * cfg.dt),
        );
        poses.push(pose);
        if render {
            frames.push(renderer.render(&scn.world, pose, i as u32));
        }
        if let Some(o) = failure_at(scn, pose) {
            outcome = o;
            break;
        }
    }
    let last = aims.last().copied().unwrap_or((tx, ty));
    aims.resize(poses.len(), last);
    Demonstration { poses, aims, frames, outcome }
}

impl Scenario {
    /// The expert's demonstration from this scenario's start (for DTW and the goal pose).
    pub fn expert_rollout(&self) -> Demonstration {
        demonstrate(self, self.seed, false)
    }

    /// The route the expert of [`Scenario::expert_rollout`] steers along.
    pub fn expert_route(&self) -> Route {
        expert_plan(self, self.seed).2
    }

    /// Where the task is complete: the expert's final pose when it succeeds, otherwise the
    /// pose facing the target at 0.42 m on the straight line from the start.
    pub fn goal_pose(&self) -> Pose {
        let demo = self.expert_rollout();
        if demo.outcome == Outcome::Success {
            return *demo.poses.last().unwrap();
        }
        let (tx, ty) = self.target_footprint.center();
        let (sx, sy) = (self.start.x, self.start.y);
        let d = ((tx - sx).powi(2) + (ty - sy).powi(2)).sqrt();
        let back = self.target_footprint.bounding_radius() + 0.42;
        let theta = (ty - sy).atan2(tx - sx);
        Pose::new(tx - (tx - sx) / d * back, ty - (ty - sy) / d * back, theta)
    }

    /// The view from the goal pose (the forward-consistency baseline's goal image).
    pub fn goal_image(&self) -> Frame {
        Renderer::new().render(&self.world, self.goal_pose(), 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::world::ScenarioSpec;

    #[test]
    fn expert_succeeds_on_most_scenarios() {
        for (preset, expert) in [Preset::Lab, Preset::Sim].into_iter().flat_map(|p| ExpertStyle::ALL.map(|e| (p, e))) {
            let n = 40;
            let ok = (0..n)
                .filter(|&s| {
                    let scn = Scenario::generate(preset, 1000 + s, ScenarioSpec { expert, ..Default::default() });
                    demonstrate(&scn, s, true).outcome == Outcome::Success
                })
                .count();
            assert!(ok as f32 >= 0.95 * n as f32, "{preset:?}, {expert:?}: expert succeeded {ok}/{n}");
        }
    }

    /// Mean |heading - bearing to the aim| in degrees over the driving part of 30 lab
    /// demonstrations: how far the expert strays from its noise-free command.
    fn mean_stray_deg(expert: ExpertStyle) -> f32 {
        let mut sum = 0.0;
        let mut n = 0;
        for s in 0..30 {
            let scn = Scenario::generate(Preset::Lab, 2000 + s, ScenarioSpec { expert, ..Default::default() });
            let demo = demonstrate(&scn, s, false);
            // The last fifth is the stop and the turn to face the target.
            let driving = demo.poses.len() * 4 / 5;
            for (p, &(ax, ay)) in demo.poses.iter().zip(&demo.aims).take(driving) {
                sum += p.bearing_to((ax, ay)).abs().to_degrees();
                n += 1;
            }
        }
        sum / n as f32
    }

    #[test]
    fn the_human_expert_strays_far_less_than_the_recovering_one() {
        let (human, recovering) = (mean_stray_deg(ExpertStyle::Human), mean_stray_deg(ExpertStyle::Recovering));
        eprintln!("mean stray from the aim: human {human:.1} deg, recovering {recovering:.1} deg");
        assert!(human < 0.6 * recovering, "human {human:.1} deg against recovering {recovering:.1} deg");
    }

    #[test]
    fn demonstrations_are_deterministic() {
        let scn = Scenario::generate(Preset::Sim, 7, ScenarioSpec::default());
        let a = demonstrate(&scn, 3, false);
        let b = demonstrate(&scn, 3, false);
        assert_eq!(a.poses, b.poses);
        assert!(a.poses.len() > 100, "sim demonstrations run at video rate: {}", a.poses.len());
    }
}
