//! The embedded robot simulator: worlds built from analytic primitives, a ray-casting camera,
//! the scripted expert that produces demonstrations, and the closed-loop environment.

pub mod env;
pub mod expert;
pub mod geom;
pub mod render;
pub mod seeds;
pub mod texture;
pub mod world;

pub use env::{Env, Outcome};
pub use expert::{demonstrate, Demonstration};
pub use render::{Frame, Renderer};
pub use world::{ObstacleKind, Pose, Preset, Scenario, ScenarioSpec, TargetKind, World};
