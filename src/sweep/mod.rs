//! Sweeps: the TOML spec, the plan of runs it expands to (run identity by config hash), and
//! the scheduler that executes runs as child processes (`fisx run RUN_DIR`).
//!
//! Inside: `parser` (positions and strict resolution) <- `spec` (the file's shape) <- `plan`
//! (spec to runs) <- `runner` (runs to local processes) or `slurm` (runs to cluster jobs);
//! `launcher` parses the spec's `[launcher]` table.

pub mod launcher;
pub mod parser;
pub mod plan;
pub mod runner;
pub mod slurm;
pub mod spec;

pub use crate::rundir::{Plan, PlannedRun};
pub use parser::SpecError;
pub use spec::SweepSpec;
