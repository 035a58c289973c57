//! status.json: what a run is doing now, for watchers.

use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunState {
    Pending,
    Running,
    /// Stopped on request; resumes from its last checkpoint when run again.
    Stopped,
    Failed,
    Done,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Status {
    pub state: RunState,
    /// `train`, `evaluate`, `generate`, ...
    pub stage: String,
    pub step: u64,
    pub total_steps: u64,
    pub last_loss: Option<f64>,
    pub eta_s: Option<f64>,
    pub started_s: f64,
    pub updated_s: f64,
    pub pid: u32,
    pub host: String,
    pub message: String,
}

pub fn now_s() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0)
}

pub fn hostname() -> String {
    std::fs::read_to_string("/etc/hostname").map(|s| s.trim().to_string()).unwrap_or_else(|_| "unknown".into())
}

impl Status {
    pub fn new(stage: &str, total: u64) -> Self {
        let now = now_s();
        Status {
            state: RunState::Running,
            stage: stage.into(),
            step: 0,
            total_steps: total,
            last_loss: None,
            eta_s: None,
            started_s: now,
            updated_s: now,
            pid: std::process::id(),
            host: hostname(),
            message: String::new(),
        }
    }

    /// Reads a run's status; a run without status.json is pending.
    pub fn read(run: &Path) -> Option<Status> {
        let text = std::fs::read_to_string(run.join(super::STATUS)).ok()?;
        serde_json::from_str(&text).ok()
    }
}
