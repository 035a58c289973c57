//! The run directory: the contract between whoever starts a run (the sweep runner, a cluster
//! scheduler, a person) and whoever watches or reports it (the TUI, the report writer).
//!
//! ```text
//! RUN/config.toml       the resolved configuration (what to do, every value explicit)
//! RUN/status.json       state, stage, progress, last loss; rewritten atomically
//! RUN/metrics.jsonl     append-only: one JSON object per logged step or evaluation
//! RUN/log.txt           human-readable log
//! RUN/checkpoints/      last.safetensors (and best.safetensors where kept)
//! RUN/results.json      evaluation results; RUN/trials.jsonl per-trial records
//! ```

pub mod config;
pub mod status;

pub use config::{Kind, RunConfig};
pub use status::{RunState, Status};

use anyhow::{Context, Result};
use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

pub const CONFIG: &str = "config.toml";
pub const STATUS: &str = "status.json";
pub const METRICS: &str = "metrics.jsonl";
pub const LOG: &str = "log.txt";
pub const RESULTS: &str = "results.json";
pub const TRIALS: &str = "trials.jsonl";
pub const CHECKPOINTS: &str = "checkpoints";

/// A run directory opened for writing by the process that executes it.
pub struct RunDir {
    pub path: PathBuf,
    stop: Arc<AtomicBool>,
}

impl RunDir {
    pub fn new(path: &Path, stop: Arc<AtomicBool>) -> Self {
        RunDir { path: path.to_path_buf(), stop }
    }

    pub fn checkpoint(&self, name: &str) -> PathBuf {
        self.path.join(CHECKPOINTS).join(format!("{name}.safetensors"))
    }

    /// True once a stop was requested (SIGINT or SIGTERM): checkpoint and exit.
    pub fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Appends one line to metrics.jsonl (an append of a short line is atomic enough for
    /// readers: they skip a trailing partial line).
    pub fn metric(&self, value: &serde_json::Value) -> Result<()> {
        append_line(&self.path.join(METRICS), &value.to_string())
    }

    /// A line to log.txt and stdout.
    pub fn log(&self, msg: &str) {
        println!("{msg}");
        let stamp = status::now_s();
        let _ = append_line(&self.path.join(LOG), &format!("[{stamp:.0}] {msg}"));
    }

    pub fn write_status(&self, st: &Status) -> Result<()> {
        crate::atomic::write_file(&self.path.join(STATUS), serde_json::to_string_pretty(st)?.as_bytes())
    }

    pub fn write_json(&self, name: &str, v: &impl serde::Serialize) -> Result<()> {
        crate::atomic::write_file(&self.path.join(name), serde_json::to_string_pretty(v)?.as_bytes())
    }
}

fn append_line(path: &Path, line: &str) -> Result<()> {
    let mut f = OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("cannot open {}", path.display()))?;
    f.write_all(format!("{line}\n").as_bytes()).with_context(|| format!("cannot append to {}", path.display()))
}

/// Reads metrics.jsonl, skipping a trailing partial line (a writer may be mid-append).
pub fn read_metrics(run: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(run.join(METRICS)).unwrap_or_default();
    text.lines().filter_map(|l| serde_json::from_str(l).ok()).collect()
}
