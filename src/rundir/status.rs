//! status.json: what a run is doing now, for watchers.

use crate::process::ProcessId;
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
    /// status.json says running, but the process that ran it is gone (killed, or its machine
    /// restarted): resumable like a stopped run. Derived when read ([`Status::state_now`]),
    /// never written.
    Interrupted,
}

impl RunState {
    pub fn name(self) -> &'static str {
        match self {
            RunState::Pending => "pending",
            RunState::Running => "running",
            RunState::Stopped => "stopped",
            RunState::Failed => "failed",
            RunState::Done => "done",
            RunState::Interrupted => "interrupted",
        }
    }
}

impl std::fmt::Display for RunState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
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
    /// The process running it, to tell a live run from one whose process died.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub process: Option<ProcessId>,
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
            process: Some(ProcessId::current()),
        }
    }

    /// The state, with a run whose process is gone reported as [`RunState::Interrupted`].
    /// A run on another host is taken at its word (its process cannot be seen from here).
    pub fn state_now(&self) -> RunState {
        if self.state != RunState::Running || self.host != hostname() {
            return self.state;
        }
        let alive = match &self.process {
            Some(p) => p.is_alive(),
            None => Path::new(&format!("/proc/{}", self.pid)).exists(),
        };
        if alive {
            RunState::Running
        } else {
            RunState::Interrupted
        }
    }

    /// The state, also when a cluster job runs it: a run that says it is running while its job
    /// was seen ending after the run's last word was interrupted (its job was killed, timed out
    /// or lost its node), wherever it ran.
    pub fn state_with_job(&self, job: Option<&super::JobRecord>) -> RunState {
        let now = self.state_now();
        match job.and_then(|j| j.ended.as_ref()) {
            Some(end) if now == RunState::Running && self.updated_s <= end.seen_s => RunState::Interrupted,
            _ => now,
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
    /// `lab/bc/seed1: running train 120/300 (40%) loss 0.1234 eta 1m05s`; a run that is not
    /// running says where it ended and why.
    pub fn progress_line(&self, name: &str) -> String {
        let frac = if self.total_steps > 0 { self.step as f64 / self.total_steps as f64 } else { 0.0 };
        let at = format!("{} {}/{} ({:.0}%)", self.stage, self.step, self.total_steps, 100.0 * frac);
        let loss = self.last_loss.map(|l| format!("{l:.4}")).unwrap_or_else(|| "-".into());
        match self.state_now() {
            RunState::Running => {
                let eta = self.eta_s.map(format_duration).unwrap_or_else(|| "-".into());
                format!("{name}: running {at} loss {loss} eta {eta}")
            }
            RunState::Done => format!("{name}: done, {}", self.message),
            RunState::Interrupted => {
                format!("{name}: interrupted at {at} (process {} is gone); resumes when run again", self.pid)
            }
            s => format!("{name}: {s} at {at} loss {loss}: {}", self.message),
        }
    }
}
