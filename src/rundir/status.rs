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

/// `42s`, `3m05s`, `1h02m`; `-` for what is not a time.
pub fn format_duration(s: f64) -> String {
    if !s.is_finite() {
        return "-".into();
    }
    let s = s.round() as u64;
    if s >= 3600 {
        format!("{}h{:02}m", s / 3600, (s % 3600) / 60)
    } else if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s}s")
    }
}

impl Status {
    /// `lab/bc/seed1: train 120/300 (40%) loss 0.1234 eta 1m05s`.
    pub fn progress_line(&self, name: &str) -> String {
        let frac = if self.total_steps > 0 { self.step as f64 / self.total_steps as f64 } else { 0.0 };
        format!(
            "{name}: {} {}/{} ({:.0}%) loss {} eta {}",
            self.stage,
            self.step,
            self.total_steps,
            100.0 * frac,
            self.last_loss.map(|l| format!("{l:.4}")).unwrap_or_else(|| "-".into()),
            self.eta_s.map(format_duration).unwrap_or_else(|| "-".into())
        )
    }
}
