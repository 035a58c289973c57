//! The run folder protocol: the contract between whoever starts a run (the sweep runner, a
//! cluster scheduler, a person) and whoever watches or reports it (the dashboard, `watch`,
//! the report writer). They meet only here, through these files and types.
//!
//! ```text
//! RUN/config.toml       the resolved configuration, every value explicit (RunConfig)
//! RUN/inputs.json       fingerprints of the config, dataset and predictor it started from (Inputs)
//! RUN/status.json       state, stage, progress, last loss, ETA, pid; rewritten atomically (Status)
//! RUN/metrics.jsonl     append-only: one MetricRow per logged step or test evaluation
//! RUN/log.txt           what happened, for people
//! RUN/console.txt       the process's stdout and stderr when a sweep or a cluster job started it
//! RUN/job.json          the cluster job executing it, when a launcher submitted one (JobRecord)
//! RUN/.lock             pid of the process executing the run
//! RUN/checkpoints/      last.safetensors (and best.safetensors by test loss)
//! RUN/results.json      what the run measured (Results); RUN/trials.jsonl one Trial per line
//! RUN/dataset/          a dataset run's output
//! SWEEP/sweep.json      the plan of the sweep that filled the folder (Plan), when one did
//! SWEEP/.sweep.lock     pid of the sweep running in the folder
//! SWEEP/control.jsonl   requests to that sweep: stop, resume, retry or restart a run (control)
//! ```
//!
//! `fisx run RUN_DIR` exits with [`exit::DONE`], [`exit::FAILED`] or [`exit::STOPPED`].

pub mod config;
pub mod control;
pub mod inputs;
pub mod job;
pub mod machine;
pub mod plan;
pub mod results;
pub mod scan;
pub mod status;

pub use config::{Kind, KindConfig, RunConfig};
pub use inputs::Inputs;
pub use job::{JobEnd, JobRecord};
pub use machine::Machine;
pub use plan::{Plan, PlannedRun};
pub use results::{Measured, Results};
pub use scan::{curves, log_tail, scan, state_of, test_term, Curves, RunView};
pub use status::{format_duration, RunState, Status};

use crate::train::{MetricRow, Sink};
use anyhow::{Context, Result};
use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

pub const CONFIG: &str = "config.toml";
pub const INPUTS: &str = "inputs.json";
pub const STATUS: &str = "status.json";
pub const METRICS: &str = "metrics.jsonl";
pub const LOG: &str = "log.txt";
pub const CONSOLE: &str = "console.txt";
pub const JOB: &str = "job.json";
pub const LOCK: &str = ".lock";
pub const RESULTS: &str = "results.json";
pub const TRIALS: &str = "trials.jsonl";
pub const CHECKPOINTS: &str = "checkpoints";
pub const DATASET: &str = "dataset";
pub const PLAN_FILE: &str = "sweep.json";
pub const SWEEP_LOCK: &str = ".sweep.lock";
pub const CONTROL: &str = "control.jsonl";

/// Exit codes of `fisx run RUN_DIR`, what schedulers act on.
pub mod exit {
    use super::RunState;

    /// The run finished; results.json is written.
    pub const DONE: i32 = 0;
    /// The run failed; status.json's message says why.
    pub const FAILED: i32 = 1;
    /// The run stopped on request (SIGINT or SIGTERM) after checkpointing; running it again
    /// resumes from the checkpoint.
    pub const STOPPED: i32 = 3;

    /// The exit code for the state a run ended in.
    pub fn code(state: RunState) -> i32 {
        match state {
            RunState::Done => DONE,
            RunState::Stopped => STOPPED,
            _ => FAILED,
        }
    }

    /// The text `fisx run --help` lists.
    pub const HELP: &str = "Exit codes: 0 done (results.json written); 1 failed (status.json says why); \
                            3 stopped on request after checkpointing (run it again to resume).";
}

/// A run directory opened for writing by the process that executes it.
pub struct RunDir {
    pub path: PathBuf,
    stop: Arc<AtomicBool>,
    /// What status.json says, kept here so every update starts from the last one.
    status: Mutex<Status>,
    /// The system's processor time when this process took up the run (for the stolen share
    /// its results record).
    cpu_at_start: Option<machine::CpuTimes>,
}

impl RunDir {
    pub fn new(path: &Path, stop: Arc<AtomicBool>) -> Self {
        let status = Status::read(path).unwrap_or_else(|| Status::new("starting", 0));
        RunDir { path: path.to_path_buf(), stop, status: Mutex::new(status), cpu_at_start: machine::CpuTimes::now() }
    }

    /// Resolves a path from this run's config against its folder.
    pub fn resolve(&self, p: &Path) -> PathBuf {
        RunConfig::resolve(&self.path, p)
    }

    /// Changes status.json through `f` and writes it.
    pub fn update_status(&self, f: impl FnOnce(&mut Status)) -> Result<()> {
        let mut st = self.status.lock().unwrap();
        f(&mut st);
        st.updated_s = status::now_s();
        crate::atomic::write_file(&self.path.join(STATUS), serde_json::to_string_pretty(&*st)?.as_bytes())
    }

    /// Enters a stage (`train`, `evaluate`, `generate`) of `total` steps, running.
    pub fn begin_stage(&self, name: &str, total: u64) -> Result<()> {
        self.update_status(|st| {
            st.state = RunState::Running;
            st.stage = name.into();
            st.step = 0;
            st.total_steps = total;
            st.eta_s = None;
            st.pid = std::process::id();
            st.host = status::hostname();
            st.process = Some(crate::process::ProcessId::current());
        })
    }

    /// Writes a run's results with this process's peak memory (the run's, as each run is its own
    /// process), its machine, and the share of the machine's processor time the hypervisor took
    /// while it ran.
    pub fn write_results(&self, r: Results) -> Result<()> {
        let stolen = self.cpu_at_start.and_then(|t0| t0.stolen_share(&machine::CpuTimes::now()?));
        let r = r.with_peak_memory().with_machine().with_stolen_share(stolen);
        crate::atomic::write_file(&self.path.join(RESULTS), r.to_json().as_bytes())
    }

    pub fn write_trials(&self, lines: &str) -> Result<()> {
        crate::atomic::write_file(&self.path.join(TRIALS), lines.as_bytes())
    }
}

impl Sink for RunDir {
    /// A line to log.txt and stdout.
    fn log(&self, msg: &str) {
        println!("{msg}");
        let stamp = status::now_s();
        let _ = append_line(&self.path.join(LOG), &format!("[{stamp:.0}] {msg}"));
    }

    /// Appends one line to metrics.jsonl (an append of a short line is atomic enough for
    /// readers: they skip a trailing partial line).
    fn metric(&self, row: &MetricRow) -> Result<()> {
        // Through a Value: sorted keys, as every JSON file of the folder.
        append_line(&self.path.join(METRICS), &serde_json::to_value(row)?.to_string())
    }

    fn progress(&self, step: u64, total: u64, last_loss: Option<f64>, eta_s: Option<f64>) -> Result<()> {
        self.update_status(|st| {
            st.step = step;
            st.total_steps = total;
            if last_loss.is_some() {
                st.last_loss = last_loss;
            }
            st.eta_s = eta_s;
        })
    }

    fn stopped(&self, step: u64, message: &str) -> Result<()> {
        self.update_status(|st| {
            st.step = step;
            st.state = RunState::Stopped;
            st.message = message.into();
        })
    }

    fn checkpoint(&self, name: &str) -> PathBuf {
        self.path.join(CHECKPOINTS).join(format!("{name}.safetensors"))
    }

    /// True once a stop was requested (SIGINT or SIGTERM): checkpoint and exit.
    fn stop_requested(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    fn rewind_metrics(&self, step: u64) -> Result<f64> {
        let path = self.path.join(METRICS);
        if !path.exists() {
            return Ok(0.0);
        }
        let kept: Vec<MetricRow> = read_metrics(&self.path).into_iter().filter(|m| m.step <= step).collect();
        let mut text = String::new();
        for m in &kept {
            text.push_str(&serde_json::to_value(m)?.to_string());
            text.push('\n');
        }
        crate::atomic::write_file(&path, text.as_bytes())?;
        Ok(kept.iter().map(|m| m.time_s).fold(0.0, f64::max))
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

/// Reads metrics.jsonl, skipping a trailing partial line (a writer may be mid-append) and
/// rows that are not metrics.
pub fn read_metrics(run: &Path) -> Vec<MetricRow> {
    let text = std::fs::read_to_string(run.join(METRICS)).unwrap_or_default();
    text.lines().filter_map(|l| serde_json::from_str(l).ok()).collect()
}

/// The final weights of a finished run.
pub fn final_checkpoint(run: &Path) -> PathBuf {
    run.join(CHECKPOINTS).join("last.safetensors")
}
