//! The paper's networks: the future image predictor (four ablation variants), and later the
//! critic, the baselines and the policies that use them.

pub mod predictor;

pub use predictor::{Predictor, PredictorConfig, StateKind};
