//! fisx: model-based behavioral cloning with future image similarity learning, as a
//! terminal-driven experiment manager. See the README for the tour.

// Every unsafe operation sits in its own block with a SAFETY comment saying why it holds.
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod atomic;
pub mod cli;
pub mod data;
pub mod eval;
pub mod kinds;
pub mod models;
pub mod nn;
pub mod plot;
pub mod process;
pub mod progress;
pub mod report;
pub mod rundir;
pub mod sim;
pub mod sweep;
pub mod train;
pub mod tui;
