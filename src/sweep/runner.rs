//! Executes a plan: every run as a child process `fisx run RUN_DIR`, several at once when the
//! cores allow (see [`Packing`]), in dependency order, the run with the longest chain of work
//! behind it first. Finished runs are skipped, stopped or interrupted ones resume, failed ones
//! are retried only on request.

use crate::rundir::control::Action;
use crate::rundir::{self, exit, format_duration, state_of, Inputs, Plan, RunConfig, RunState, Status};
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

/// A run of the plan whose folder holds work that no longer matches it.
#[derive(Clone, Debug, PartialEq)]
pub struct Changed {
    pub id: String,
    pub name: String,
    pub why: Vec<String>,
}

/// The runs whose folders must not be reused as they are: a config.toml that differs from the
/// plan (edited in place), inputs that changed since the run started (a dataset regenerated
/// at its path, a predictor trained again), or a dependency that is itself changed.
pub fn changed_runs(plan: &Plan, root: &Path) -> Vec<Changed> {
    let mut out: Vec<Changed> = Vec::new();
    for r in &plan.runs {
        let dir = root.join(&r.id);
        if !dir.join(rundir::CONFIG).exists() {
            continue;
        }
        let Some(planned) = &r.config else { continue };
        let mut why = Vec::new();
        match RunConfig::read(&dir) {
            Err(e) => why.push(format!("{e}")),
            Ok(c) if &c != planned => {
                let (on_disk, plan_text) = (c.to_toml(), planned.to_toml());
                let plan_lines: Vec<&str> = plan_text.lines().collect();
                let edited: Vec<&str> = on_disk.lines().filter(|l| !plan_lines.contains(l)).take(3).collect();
                why.push(format!("its config.toml differs from the plan (edited in place?): {}", edited.join(", ")));
            }
            Ok(_) => {}
        }
        if let Some(was) = Inputs::read(&dir) {
            why.extend(was.changes(&Inputs::now(&dir, planned)));
        }
        for d in &r.deps {
            if let Some(dep) = out.iter().find(|c| &c.id == d) {
                why.push(format!("it builds on {}, which is changed", dep.name));
            }
        }
        if !why.is_empty() {
            out.push(Changed { id: r.id.clone(), name: r.name.clone(), why });
        }
    }
    out
}

/// Moves changed runs' folders to `root/.replaced/<id>-<unix time>/`, so that they run again
/// from scratch and nothing they held is lost. Returns where each went.
pub fn set_aside(changed: &[Changed], root: &Path) -> Result<Vec<PathBuf>> {
    let stamp = crate::rundir::status::now_s() as u64;
    let base = root.join(".replaced");
    std::fs::create_dir_all(&base).with_context(|| format!("cannot create {}", base.display()))?;
    let mut moved = Vec::new();
    for c in changed {
        let to = base.join(format!("{}-{stamp}", c.id));
        std::fs::rename(root.join(&c.id), &to).with_context(|| format!("cannot move {} aside", c.id))?;
        moved.push(to);
    }
    Ok(moved)
}

#[derive(Clone, Debug)]
pub enum Event {
    Started {
        id: String,
        name: String,
    },
    Finished {
        id: String,
        name: String,
        state: RunState,
        seconds: f64,
        message: String,
    },
    Blocked {
        id: String,
        name: String,
        because: String,
    },
    /// Another live process runs it (an earlier sweep's child, or someone's `fisx run`).
    Held {
        id: String,
        name: String,
        pid: u32,
    },
    /// Submitted to the cluster as `job`, to start after the jobs `after`.
    Submitted {
        id: String,
        name: String,
        job: String,
        after: Vec<String>,
    },
    /// Already on the cluster from an earlier submission: not submitted again.
    Queued {
        id: String,
        name: String,
        job: String,
        state: String,
    },
    /// Nothing is running and nothing can start: every run is done, failed, blocked or held
    /// back (only with `keep_alive`).
    Idle,
    Note(String),
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Event::Started { id, name } => write!(f, "started  {name} ({id})"),
            Event::Finished { name, state, seconds, message, .. } => {
                write!(f, "{:<8} {name} after {}: {message}", state.name(), format_duration(*seconds))
            }
            Event::Blocked { name, because, .. } => {
                write!(f, "blocked  {name}: its dependency {because} failed or is held elsewhere")
            }
            Event::Held { name, pid, .. } => write!(
                f,
                "held     {name}: process {pid} is running it; not started (wait for it, or stop that process)"
            ),
            Event::Submitted { name, job, after, .. } if after.is_empty() => {
                write!(f, "queued   {name}: Slurm job {job}")
            }
            Event::Submitted { name, job, after, .. } => {
                write!(f, "queued   {name}: Slurm job {job}, after job {}", after.join(", "))
            }
            Event::Queued { name, job, state, .. } => {
                write!(f, "queued   {name}: already Slurm job {job}, {state}; left to it")
            }
            Event::Idle => f.write_str("idle: nothing left to run (retry, resume or restart runs, or leave)"),
            Event::Note(s) => f.write_str(s),
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct Summary {
    pub already_done: usize,
    pub done: usize,
    /// Failed runs: name and why.
    pub failed: Vec<(String, String)>,
    /// Runs another live process was running.
    pub held: usize,
    pub stopped: usize,
    pub blocked: usize,
    /// Runs never started because the sweep was stopped first.
    pub not_started: usize,
    /// Jobs left on the cluster when the launcher stopped following them.
    pub queued: usize,
    pub seconds: f64,
}

impl Summary {
    pub fn ok(&self) -> bool {
        self.failed.is_empty() && self.blocked == 0 && self.held == 0 && self.stopped == 0 && self.not_started == 0
    }
}

/// How the cores are shared between runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Packing {
    /// At most this many runs at once, the cores split evenly between them (`--jobs N`).
    Jobs(usize),
    /// One core per run while enough runs are ready; a run that is ready alone takes every free
    /// core. Training scales sublinearly with threads (in the ablation on a 2-core Xeon, two
    /// runs on one core each got through 1.15-1.3x the work of one run on two), and a run's
    /// numbers do not depend on its thread count, so this is the fastest safe default.
    Auto,
}

impl Packing {
    /// Cores for the next run to start, with `running` runs holding `busy` of `total` cores and
    /// `ready` runs (this one included) waiting; `None` when it has to wait.
    fn threads_for(self, total: usize, running: usize, busy: usize, ready: usize) -> Option<usize> {
        let total = total.max(1);
        match self {
            Packing::Jobs(n) if running >= n.max(1) => None,
            Packing::Jobs(n) => Some((total / n.max(1)).max(1)),
            Packing::Auto if busy >= total => None,
            Packing::Auto => Some(((total - busy) / ready.max(1)).max(1)),
        }
    }
}

pub struct RunnerOptions {
    pub packing: Packing,
    /// Cores to use in all.
    pub threads: usize,
    pub retry_failed: bool,
    pub exe: PathBuf,
    /// Stay up when nothing is left to do (a dashboard is open and may retry, resume or
    /// restart runs); report [`Event::Idle`] instead of returning. `stop` ends it.
    pub keep_alive: bool,
}

struct Running {
    child: Child,
    /// Cores given to it.
    threads: usize,
    started: Instant,
    /// Wall clock at the start, to tell this attempt's status from an earlier one's.
    started_s: f64,
    name: String,
}

/// The child gets SIGUSR1 (checkpoint and stop) when the sweep dies, however it dies: no run
/// goes on as an orphan holding its folder. Not SIGTERM: Linux sends the signal again each
/// time a thread the child gets re-parented to exits, and a second SIGTERM means "exit now".
fn die_with_parent(cmd: &mut Command) {
    let parent = std::process::id();
    // SAFETY: between fork and exec the closure calls only async-signal-safe functions
    // (prctl, getppid) and allocates nothing on success.
    unsafe {
        std::os::unix::process::CommandExt::pre_exec(cmd, move || {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGUSR1) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            // The sweep may have died before the signal was armed.
            if libc::getppid() as u32 != parent {
                return Err(std::io::Error::other("the sweep is gone"));
            }
            Ok(())
        });
    }
}

fn signal_name(sig: i32) -> String {
    match sig {
        libc::SIGKILL => "SIGKILL".into(),
        libc::SIGTERM => "SIGTERM".into(),
        libc::SIGINT => "SIGINT".into(),
        libc::SIGABRT => "SIGABRT".into(),
        libc::SIGSEGV => "SIGSEGV".into(),
        libc::SIGBUS => "SIGBUS".into(),
        _ => format!("signal {sig}"),
    }
}

/// Why a run's process ended as it did, in one line: its own status message when this attempt
/// wrote one, else what killed it, else the last error line of its console.txt.
fn ended_message(dir: &Path, code: std::process::ExitStatus, st: Option<&Status>, started_s: f64) -> String {
    use std::os::unix::process::ExitStatusExt;
    let fresh = st.filter(|s| s.updated_s >= started_s - 1.0 && !s.message.is_empty());
    if code.success() || code.code() == Some(exit::STOPPED) {
        return fresh.or(st).map(|s| s.message.clone()).unwrap_or_else(|| "no status written".into());
    }
    let console = std::fs::read_to_string(dir.join(rundir::CONSOLE)).unwrap_or_default();
    let last_error = console.lines().rev().find(|l| l.starts_with("error:")).map(|l| l.trim().to_string());
    if let Some(sig) = code.signal() {
        return format!("killed by {} (status.json was not updated)", signal_name(sig));
    }
    match (fresh.filter(|s| s.state == RunState::Failed), last_error) {
        (Some(s), _) => s.message.clone(),
        (None, Some(e)) => e.trim_start_matches("error:").trim().to_string(),
        (None, None) => format!(
            "exited with code {} and no message (see {})",
            code.code().unwrap_or(-1),
            dir.join(rundir::CONSOLE).display()
        ),
    }
}

fn terminate(pid: u32) {
    // SAFETY: sending a signal to a child we spawned.
    unsafe {
        libc::kill(pid as i32, libc::SIGTERM);
    }
}

/// The runs built on `id`, directly or through others, in plan order.
fn dependents(plan: &Plan, id: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in &plan.runs {
        if r.deps.iter().any(|d| d == id || out.contains(d)) {
            out.push(r.id.clone());
        }
    }
    out
}

/// Runs the plan until every run is done, failed or blocked, or `stop` is set (then the
/// children are asked to checkpoint and stop, and waited for). Requests in the sweep's
/// control file (from a dashboard) stop, resume, retry or restart runs on the way.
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
        if s == RunState::Failed && opts.retry_failed {
            s = RunState::Pending;
        }
        state.insert(r.id.clone(), s);
    }
    let priority = super::plan::critical_paths(plan);
    let mut running: HashMap<String, Running> = HashMap::new();
    let mut started: HashSet<String> = HashSet::new();
    let mut blocked: HashSet<String> = HashSet::new();
    // Runs held back on request: not started until resumed.
    let mut paused: HashSet<String> = HashSet::new();
    // Why each run that failed in this sweep failed.
    let mut failures: HashMap<String, String> = HashMap::new();
    let mut inbox = rundir::control::Inbox::open(root);
    let mut idle = false;
    // Runs a live process outside this sweep is running: never started here.
    let mut held: HashSet<String> = HashSet::new();
    // Runs a Slurm job of an earlier sweep holds: never started here as well.
    if plan.runs.iter().any(|r| root.join(&r.id).join(rundir::JOB).exists()) && super::slurm::available() {
        for (id, (job, q)) in super::slurm::live_jobs(plan, root)? {
            let name = plan.runs.iter().find(|r| r.id == id).map(|r| r.name.clone()).unwrap_or_default();
            if held.insert(id.clone()) {
                let _ = events.send(Event::Queued { id, name, job, state: q.describe() });
            }
        }
    }
    for r in &plan.runs {
        if state[&r.id] == RunState::Running && !held.contains(&r.id) {
            let pid = Status::read(&root.join(&r.id)).map(|s| s.pid).unwrap_or(0);
            held.insert(r.id.clone());
            let _ = events.send(Event::Held { id: r.id.clone(), name: r.name.clone(), pid });
        }
    }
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
                let st = Status::read(&root.join(&id));
                let s = match (code.code(), st.as_ref().map(|s| s.state)) {
                    (Some(exit::DONE), _) => RunState::Done,
                    (Some(exit::STOPPED), _) => RunState::Stopped,
                    (_, Some(RunState::Stopped)) => RunState::Stopped,
                    _ => RunState::Failed,
                };
                let message = ended_message(&root.join(&id), code, st.as_ref(), r.started_s);
                if s == RunState::Failed {
                    failures.insert(id.clone(), message.clone());
                }
                state.insert(id.clone(), s);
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
        for req in inbox.take(root) {
            let note = |s: String| {
                let _ = events.send(Event::Note(s));
            };
            let Some(r) = plan.runs.iter().find(|r| r.id == req.run) else {
                note(format!("ignored a request to {} run {}: not in this sweep", req.action.name(), req.run));
                continue;
            };
            let (id, name, now) = (r.id.clone(), r.name.clone(), state[&r.id]);
            // A run that can go again: its dependents blocked on it may go too.
            let release = |id: &str, blocked: &mut HashSet<String>, started: &mut HashSet<String>| {
                started.remove(id);
                for d in dependents(plan, id) {
                    blocked.remove(&d);
                }
            };
            match req.action {
                Action::Stop if running.contains_key(&id) => {
                    terminate(running[&id].child.id());
                    paused.insert(id);
                    note(format!("stopping {name} on request: it checkpoints, and waits until resumed"));
                }
                Action::Stop if held.contains(&id) => {
                    note(format!("{name} is run by another process: stop that process"))
                }
                Action::Stop if now == RunState::Done => note(format!("{name} is done: nothing to stop")),
                Action::Stop => {
                    paused.insert(id);
                    note(format!("{name} is held back: it starts when resumed"));
                }
                Action::Resume
                    if matches!(now, RunState::Stopped | RunState::Interrupted | RunState::Pending)
                        && !running.contains_key(&id)
                        && !held.contains(&id) =>
                {
                    paused.remove(&id);
                    release(&id, &mut blocked, &mut started);
                    note(format!("resuming {name}"));
                }
                Action::Resume => note(format!("{name} is {now}: nothing to resume")),
                Action::Retry if now == RunState::Failed => {
                    state.insert(id.clone(), RunState::Pending);
                    failures.remove(&id);
                    paused.remove(&id);
                    release(&id, &mut blocked, &mut started);
                    note(format!("retrying {name} from its last checkpoint"));
                }
                Action::Retry => note(format!("{name} is {now}, not failed: nothing to retry")),
                Action::Restart => {
                    let mut victims = vec![id.clone()];
                    victims.extend(dependents(plan, &id));
                    if let Some(v) = victims.iter().find(|v| running.contains_key(*v) || held.contains(*v)) {
                        let busy = plan.runs.iter().find(|r| &r.id == v).map(|r| r.name.as_str()).unwrap_or(v);
                        note(format!("cannot restart {name}: {busy} is running; stop it first"));
                        continue;
                    }
                    let aside: Vec<Changed> = plan
                        .runs
                        .iter()
                        .filter(|r| victims.contains(&r.id) && root.join(&r.id).join(rundir::STATUS).exists())
                        .map(|r| Changed {
                            id: r.id.clone(),
                            name: r.name.clone(),
                            why: vec!["restarted on request".into()],
                        })
                        .collect();
                    set_aside(&aside, root)?;
                    prepare(plan, root)?;
                    for v in &victims {
                        state.insert(v.clone(), RunState::Pending);
                        failures.remove(v);
                        paused.remove(v);
                        blocked.remove(v);
                        started.remove(v);
                    }
                    note(format!(
                        "restarting {name} from scratch{}; the old folders are in {}",
                        match victims.len() - 1 {
                            0 => String::new(),
                            n => format!(" with the {n} run(s) built on it"),
                        },
                        root.join(".replaced").display()
                    ));
                }
            }
            idle = false;
        }
        // Block runs whose dependencies failed.
        for r in &plan.runs {
            if blocked.contains(&r.id) || held.contains(&r.id) || state[&r.id] == RunState::Done {
                continue;
            }
            let unusable = |d: &String| state[d] == RunState::Failed || blocked.contains(d) || held.contains(d);
            if let Some(d) = r.deps.iter().find(|d| unusable(d)) {
                blocked.insert(r.id.clone());
                let dep = plan.runs.iter().find(|x| &x.id == d).map(|x| x.name.clone()).unwrap_or_default();
                let _ = events.send(Event::Blocked { id: r.id.clone(), name: r.name.clone(), because: dep });
            }
        }
        // Start what is ready, the longest chain of work first.
        let mut ready: Vec<&crate::rundir::PlannedRun> = plan
            .runs
            .iter()
            .filter(|r| {
                matches!(state[&r.id], RunState::Pending | RunState::Interrupted | RunState::Stopped)
                    && !started.contains(&r.id)
                    && !blocked.contains(&r.id)
                    && !held.contains(&r.id)
                    && !paused.contains(&r.id)
                    && r.deps.iter().all(|d| state[d] == RunState::Done)
            })
            .collect();
        ready.sort_by(|a, b| priority[&b.id].total_cmp(&priority[&a.id]));
        for (i, r) in ready.iter().enumerate() {
            let busy: usize = running.values().map(|r| r.threads).sum();
            let Some(threads) = opts.packing.threads_for(opts.threads, running.len(), busy, ready.len() - i) else {
                break;
            };
            let dir = root.join(&r.id);
            let console = std::fs::OpenOptions::new().create(true).append(true).open(dir.join(rundir::CONSOLE))?;
            let mut cmd = Command::new(&opts.exe);
            cmd.arg("run").arg(&dir).arg("--threads").arg(threads.to_string());
            cmd.stdin(Stdio::null()).stdout(console.try_clone()?).stderr(console);
            // Own process group: a Ctrl-C at the terminal reaches the sweep only, which then
            // asks each child once to checkpoint (a second signal would kill it).
            std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
            die_with_parent(&mut cmd);
            let child = cmd.spawn().with_context(|| format!("cannot start {}", opts.exe.display()))?;
            started.insert(r.id.clone());
            idle = false;
            let _ = events.send(Event::Started { id: r.id.clone(), name: r.name.clone() });
            let started_s = crate::rundir::status::now_s();
            running.insert(
                r.id.clone(),
                Running { child, threads, started: Instant::now(), started_s, name: r.name.clone() },
            );
        }
        let pending = plan.runs.iter().any(|r| {
            !started.contains(&r.id)
                && !blocked.contains(&r.id)
                && !held.contains(&r.id)
                && !paused.contains(&r.id)
                && !matches!(state[&r.id], RunState::Done | RunState::Failed)
        });
        if running.is_empty() && !pending {
            if !opts.keep_alive {
                break;
            }
            if !idle {
                idle = true;
                let _ = events.send(Event::Idle);
            }
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    // The summary, from where each run ended.
    for r in &plan.runs {
        let (s, ran) = (state[&r.id], started.contains(&r.id));
        match s {
            RunState::Done if ran => summary.done += 1,
            RunState::Done => summary.already_done += 1,
            RunState::Stopped if ran => summary.stopped += 1,
            RunState::Failed => {
                let why = failures.get(&r.id).cloned().unwrap_or_else(|| {
                    let _ = events
                        .send(Event::Note(format!("{} failed earlier; pass --retry-failed to run it again", r.name)));
                    Status::read(&root.join(&r.id)).map(|s| s.message).unwrap_or_default()
                });
                summary.failed.push((r.name.clone(), why));
            }
            _ if held.contains(&r.id) => summary.held += 1,
            _ if blocked.contains(&r.id) => summary.blocked += 1,
            _ if !ran => summary.not_started += 1,
            _ => {}
        }
    }
    summary.seconds = t0.elapsed().as_secs_f64();
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_packing_gives_one_core_each_when_runs_queue_and_all_to_a_lone_run() {
        let auto = Packing::Auto;
        assert_eq!(auto.threads_for(2, 0, 0, 5), Some(1));
        assert_eq!(auto.threads_for(2, 1, 1, 4), Some(1));
        assert_eq!(auto.threads_for(2, 2, 2, 3), None);
        assert_eq!(auto.threads_for(2, 0, 0, 1), Some(2));
        assert_eq!(auto.threads_for(2, 1, 1, 1), Some(1));
        assert_eq!(auto.threads_for(8, 0, 0, 3), Some(2));
        let jobs = Packing::Jobs(2);
        assert_eq!(jobs.threads_for(4, 0, 0, 1), Some(2));
        assert_eq!(jobs.threads_for(4, 2, 4, 1), None);
    }
}
