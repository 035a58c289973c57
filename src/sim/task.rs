//! The task's rules, shared by the closed-loop environment and the expert: how an episode
//! ends (success, collision, out of bounds, timeout) and the thresholds that decide it.

use super::render::Frame;
use super::world::{MaskId, Pose, Scenario, ROBOT_RADIUS};
use serde::{Deserialize, Serialize};

/// Success radius: robot centre to the target's surface, metres.
pub const SUCCESS_DISTANCE: f32 = 0.5;
/// Pixels of the target that must be in view (of 64x64) to count it as seen.
pub const MIN_TARGET_PIXELS: usize = 16;
/// Steps a policy gets before the trial is a timeout.
pub const MAX_STEPS: usize = 30;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    Success,
    Collision,
    OutOfBounds,
    Timeout,
}

/// Distance from the robot centre to the target's surface.
pub fn target_gap(scn: &Scenario, pose: Pose) -> f32 {
    scn.target_footprint.distance(pose.x, pose.y)
}

/// Inside the room and the scenario's task area.
pub fn in_arena(scn: &Scenario, pose: Pose) -> bool {
    let [x0, y0, x1, y1] = scn.arena;
    scn.world.inside(pose.x, pose.y) && pose.x >= x0 && pose.y >= y0 && pose.x <= x1 && pose.y <= y1
}

/// The outcome that ends an episode at `pose` before any success: leaving the task area,
/// then touching anything.
pub fn failure_at(scn: &Scenario, pose: Pose) -> Option<Outcome> {
    if !in_arena(scn, pose) {
        Some(Outcome::OutOfBounds)
    } else if scn.world.clearance(pose.x, pose.y, &[]) < ROBOT_RADIUS {
        Some(Outcome::Collision)
    } else {
        None
    }
}

/// The camera sees enough of the target to count it as in view.
pub fn target_in_view(frame: &Frame) -> bool {
    in_view(frame, MaskId::Target)
}

/// The camera sees at least [`MIN_TARGET_PIXELS`] of the object `id`.
pub fn in_view(frame: &Frame, id: MaskId) -> bool {
    frame.mask_count(id) >= MIN_TARGET_PIXELS
}

/// Success: within [`SUCCESS_DISTANCE`] of the target's surface with the target in view.
pub fn is_success(scn: &Scenario, pose: Pose, in_view: bool) -> bool {
    target_gap(scn, pose) <= SUCCESS_DISTANCE && in_view
}
