//! The paper's networks: the future image predictor (four ablation variants), the critic
//! V_hat, the baselines (behavioral cloning, handcrafted critic, forward consistency), and
//! the policies that drive the robot with them.

pub mod futures;
pub mod policy;
pub mod predictor;
pub mod trunk;

pub use policy::{CandidateConfig, Policy};
pub use predictor::{Predictor, PredictorConfig, StateKind};
pub use trunk::TrunkConfig;
