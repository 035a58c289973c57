//! The embedded robot simulator: worlds built from analytic primitives, a ray-casting camera,
//! the task's rules, the scripted expert that produces demonstrations, and the closed-loop
//! environment. Inside: `world`, `render` <- `task` <- `expert`, `env`.

pub mod env;
pub mod expert;
pub mod geom;
pub mod raycast;
pub mod render;
pub mod seeds;
pub mod task;
pub mod texture;
pub mod world;

pub use env::Env;
pub use expert::{demonstrate, Demonstration};
pub use render::{Frame, Renderer};
pub use task::Outcome;
pub use world::{
    ExpertStyle, ObstacleKind, Pose, Preset, Scenario, ScenarioSpec, TargetKind, TaskArea, TrialProtocol, World,
};
