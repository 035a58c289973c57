//! Sweeps: the TOML spec, the plan of runs it expands to (run identity by config hash), and
//! the scheduler that executes runs as child processes (`fisx run RUN_DIR`).

pub mod plan;
pub mod runner;
pub mod spec;

pub use plan::{Plan, PlannedRun};
pub use spec::SweepSpec;
