//! Executes a plan: every run as a child process `fisx run RUN_DIR`, up to `jobs` at once,
//! each with its share of the cores, in dependency order. Finished runs are skipped, stopped
//! or interrupted ones resume, failed ones are retried only on request.

use crate::rundir::{self, exit, format_duration, state_of, Plan, RunState};
use anyhow::{Context, Result};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Takes runs/<sweep>/.sweep.lock: one sweep at a time per runs folder.
pub fn lock(root: &Path) -> Result<crate::atomic::PidLock> {
    std::fs::create_dir_all(root).with_context(|| format!("cannot create {}", root.display()))?;
    crate::atomic::PidLock::take(&root.join(rundir::SWEEP_LOCK), |pid| {
        format!(
            "another sweep (process {pid}) is running in {}; watch it with `fisx watch {}` or stop it first",
            root.display(),
            root.display()
        )
    })
}

/// Writes every run's config.toml (new runs only) and the plan file.
pub fn prepare(plan: &Plan, root: &Path) -> Result<()> {
    for r in &plan.runs {
        let dir = root.join(&r.id);
        let cfg_path = dir.join(rundir::CONFIG);
        if !cfg_path.exists() {
            std::fs::create_dir_all(&dir)?;
            let header = format!("# fisx run `{}`: written by `fisx sweep {}`\n", r.name, plan.spec_file.display());
            crate::atomic::write_file(
                &cfg_path,
                format!("{header}{}", r.config.as_ref().unwrap().to_toml()).as_bytes(),
            )?;
        }
    }
    plan.write(root)
}

#[derive(Clone, Debug)]
pub enum Event {
    Started { id: String, name: String },
    Finished { id: String, name: String, state: RunState, seconds: f64, message: String },
    Blocked { id: String, name: String, because: String },
    Note(String),
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Event::Started { id, name } => write!(f, "started  {name} ({id})"),
            Event::Finished { name, state, seconds, message, .. } => {
                let state = format!("{state:?}").to_lowercase();
                write!(f, "{state:<8} {name} after {}: {message}", format_duration(*seconds))
            }
            Event::Blocked { name, because, .. } => write!(f, "blocked  {name}: its dependency {because} failed"),
            Event::Note(s) => f.write_str(s),
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct Summary {
    pub already_done: usize,
    pub done: usize,
    pub failed: Vec<String>,
    pub stopped: usize,
    pub blocked: usize,
    /// Runs never started because the sweep was stopped first.
    pub not_started: usize,
    pub seconds: f64,
}

impl Summary {
    pub fn ok(&self) -> bool {
        self.failed.is_empty() && self.blocked == 0 && self.stopped == 0 && self.not_started == 0
    }
}

pub struct RunnerOptions {
    pub jobs: usize,
    pub threads: usize,
    pub retry_failed: bool,
    pub exe: PathBuf,
}

struct Running {
    child: Child,
    started: Instant,
    name: String,
}

fn terminate(pid: u32) {
    // SAFETY: sending a signal to a child we spawned.
    unsafe {
        libc::kill(pid as i32, libc::SIGTERM);
    }
}

/// Runs the plan until every run is done, failed or blocked, or `stop` is set (then the
/// children are asked to checkpoint and stop, and waited for).
pub fn run(
    plan: &Plan,
    root: &Path,
    opts: &RunnerOptions,
    events: &Sender<Event>,
    stop: &Arc<AtomicBool>,
) -> Result<Summary> {
    let t0 = Instant::now();
    let mut summary = Summary::default();
    let mut state: HashMap<String, RunState> = HashMap::new();
    for r in &plan.runs {
        let mut s = state_of(root, &r.id);
        if s == RunState::Done {
            summary.already_done += 1;
        } else if s == RunState::Failed && opts.retry_failed {
            s = RunState::Pending;
        }
        state.insert(r.id.clone(), s);
    }
    let threads = (opts.threads / opts.jobs.max(1)).max(1);
    let mut running: HashMap<String, Running> = HashMap::new();
    let mut started: HashSet<String> = HashSet::new();
    let mut blocked: HashSet<String> = HashSet::new();
    let mut stopping = false;
    loop {
        if stop.load(Ordering::Relaxed) && !stopping {
            stopping = true;
            let _ = events.send(Event::Note(format!("stopping: asking {} run(s) to checkpoint", running.len())));
            for r in running.values() {
                terminate(r.child.id());
            }
        }
        // Reap finished children.
        let ids: Vec<String> = running.keys().cloned().collect();
        for id in ids {
            let r = running.get_mut(&id).unwrap();
            if let Some(code) = r.child.try_wait()? {
                let r = running.remove(&id).unwrap();
                let st = crate::rundir::Status::read(&root.join(&id));
                let s = match (code.code(), st.as_ref().map(|s| s.state)) {
                    (Some(exit::DONE), _) => RunState::Done,
                    (Some(exit::STOPPED), _) => RunState::Stopped,
                    (_, Some(RunState::Stopped)) => RunState::Stopped,
                    _ => RunState::Failed,
                };
                match s {
                    RunState::Done => summary.done += 1,
                    RunState::Stopped => summary.stopped += 1,
                    _ => summary.failed.push(r.name.clone()),
                }
                state.insert(id.clone(), s);
                let message = st.map(|s| s.message).unwrap_or_else(|| format!("exited with {code}"));
                let _ = events.send(Event::Finished {
                    id,
                    name: r.name,
                    state: s,
                    seconds: r.started.elapsed().as_secs_f64(),
                    message,
                });
            }
        }
        if stopping {
            if running.is_empty() {
                break;
            }
            std::thread::sleep(Duration::from_millis(100));
            continue;
        }
        // Block runs whose dependencies failed.
        for r in &plan.runs {
            if blocked.contains(&r.id) || state[&r.id] == RunState::Done {
                continue;
            }
            if let Some(d) = r.deps.iter().find(|d| state[*d] == RunState::Failed || blocked.contains(*d)) {
                blocked.insert(r.id.clone());
                summary.blocked += 1;
                let dep = plan.runs.iter().find(|x| &x.id == d).map(|x| x.name.clone()).unwrap_or_default();
                let _ = events.send(Event::Blocked { id: r.id.clone(), name: r.name.clone(), because: dep });
            }
        }
        // Start what is ready.
        for r in &plan.runs {
            if running.len() >= opts.jobs.max(1) {
                break;
            }
            let s = state[&r.id];
            let ready = matches!(s, RunState::Pending | RunState::Running | RunState::Stopped)
                && !started.contains(&r.id)
                && !blocked.contains(&r.id)
                && r.deps.iter().all(|d| state[d] == RunState::Done);
            if !ready {
                continue;
            }
            let dir = root.join(&r.id);
            let console = std::fs::OpenOptions::new().create(true).append(true).open(dir.join(rundir::CONSOLE))?;
            let mut cmd = Command::new(&opts.exe);
            cmd.arg("run").arg(&dir).arg("--threads").arg(threads.to_string());
            cmd.stdin(Stdio::null()).stdout(console.try_clone()?).stderr(console);
            // Own process group: a Ctrl-C at the terminal reaches the sweep only, which then
            // asks each child once to checkpoint (a second signal would kill it).
            std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
            let child = cmd.spawn().with_context(|| format!("cannot start {}", opts.exe.display()))?;
            started.insert(r.id.clone());
            let _ = events.send(Event::Started { id: r.id.clone(), name: r.name.clone() });
            running.insert(r.id.clone(), Running { child, started: Instant::now(), name: r.name.clone() });
        }
        let pending = plan.runs.iter().any(|r| {
            !started.contains(&r.id)
                && !blocked.contains(&r.id)
                && !matches!(state[&r.id], RunState::Done | RunState::Failed)
        });
        if running.is_empty() && !pending {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    for r in &plan.runs {
        if state[&r.id] == RunState::Failed && !started.contains(&r.id) && !summary.failed.contains(&r.name) {
            summary.failed.push(r.name.clone());
            let _ = events.send(Event::Note(format!("{} failed earlier; pass --retry-failed to run it again", r.name)));
        }
    }
    if stopping {
        summary.not_started = plan
            .runs
            .iter()
            .filter(|r| {
                !started.contains(&r.id)
                    && !blocked.contains(&r.id)
                    && !matches!(state[&r.id], RunState::Done | RunState::Failed)
            })
            .count();
    }
    summary.seconds = t0.elapsed().as_secs_f64();
    Ok(summary)
}
