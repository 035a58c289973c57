//! Datasets: the native on-disk format, generation from the simulator, import of the paper's
//! layout, integrity checks, a picture for people, and the in-memory loader for training.

pub mod check;
pub mod format;
pub mod generate;
pub mod import;
pub mod loader;
pub mod show;
pub mod truth;

pub use loader::{Dataset, SequenceBatch, SequenceSampler, Split};
