//! Executes a plan on a Slurm cluster: every run becomes one `sbatch` job running
//! `fisx run RUN_DIR`, with `afterok` dependencies that mirror the plan's stages, and the
//! launcher then follows the jobs through `squeue` until they end.
//!
//! The run folder stays the contract: the job id goes to RUN/job.json, the run writes its own
//! status, and the job's output goes to RUN/console.txt. Nothing from the spec reaches a
//! shell: the job script is a constant `exec "$@"`, and run names, paths and settings travel
//! as `sbatch` arguments and as the script's arguments.
//!
//! Slurm's time-limit warning is SIGUSR2 (`--signal=B:USR2@signal_s`); `fisx run --requeue`
//! answers it by checkpointing and asking Slurm to requeue the job, which then resumes.

use super::launcher::LauncherSpec;
use super::runner::{Event, Summary};
use crate::rundir::{self, JobEnd, JobRecord, Plan, PlannedRun, RunState, Status};
use anyhow::{bail, Context, Result};
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

pub const LAUNCHER: &str = "slurm";

/// The job script, the same for every run; written to SWEEP/.slurm-job.sh.
pub const SCRIPT_FILE: &str = ".slurm-job.sh";
const SCRIPT: &str = "#!/bin/sh\n\
# fisx: one run of a sweep as a Slurm job. The command arrives as this script's arguments\n\
# (never as script text), so no run name or path is ever parsed by a shell.\n\
exec \"$@\"\n";

/// What `squeue` says about one job.
#[derive(Clone, Debug, PartialEq)]
pub struct QueueEntry {
    /// `PENDING`, `RUNNING`, `COMPLETED`, `FAILED`, `TIMEOUT`, `CANCELLED`, ...
    pub state: String,
    /// `None`, `Dependency`, `Priority`, `BeginTime`, `NonZeroExitCode`, ...
    pub reason: String,
}

impl QueueEntry {
    /// Not yet ended: it holds its run (and may still run it).
    pub fn active(&self) -> bool {
        matches!(
            self.state.as_str(),
            "PENDING"
                | "RUNNING"
                | "CONFIGURING"
                | "COMPLETING"
                | "REQUEUED"
                | "REQUEUE_FED"
                | "REQUEUE_HOLD"
                | "RESIZING"
                | "SUSPENDED"
                | "STOPPED"
                | "SIGNALING"
                | "STAGE_OUT"
                | "SPECIAL_EXIT"
        )
    }

    /// `PENDING (Dependency)`, or the state alone when Slurm gives no reason.
    pub fn describe(&self) -> String {
        if self.reason.is_empty() || self.reason == "None" {
            self.state.clone()
        } else {
            format!("{} ({})", self.state, self.reason)
        }
    }
}

fn tool(name: &str) -> Command {
    Command::new(name)
}

fn run_tool(cmd: &mut Command, what: &str) -> Result<std::process::Output> {
    cmd.output().map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            anyhow::anyhow!(
                "`{what}` was not found: the slurm launcher needs Slurm's client commands (sbatch, squeue, scancel) \
                 on PATH, on a machine that can reach the cluster"
            )
        } else {
            anyhow::anyhow!("cannot run `{what}`: {e}")
        }
    })
}

/// Slurm's tools end with the line that says what went wrong (`fatal: ...`).
fn last_line(text: &str) -> &str {
    text.lines().rev().map(str::trim).find(|l| !l.is_empty()).unwrap_or("no message")
}

/// Whether Slurm's client commands are here at all (a local sweep asks before it looks for
/// jobs of an earlier Slurm sweep).
pub fn available() -> bool {
    tool("squeue").arg("--version").output().map(|o| o.status.success()).unwrap_or(false)
}

/// The queue's word on `ids`; ids Slurm no longer knows (ended long ago) are absent.
pub fn query(ids: &[String]) -> Result<HashMap<String, QueueEntry>> {
    let mut out = HashMap::new();
    for chunk in ids.chunks(200) {
        let o = run_tool(
            tool("squeue").args(["--states=all", "--noheader", "--format=%i|%T|%r", "--jobs"]).arg(chunk.join(",")),
            "squeue",
        )?;
        let text = String::from_utf8_lossy(&o.stdout);
        if !o.status.success() {
            let err = String::from_utf8_lossy(&o.stderr);
            // Every id of the chunk is unknown: they ended long enough ago to be forgotten.
            if err.contains("Invalid job id") {
                continue;
            }
            bail!("squeue failed: {}", last_line(&err));
        }
        for line in text.lines() {
            let f: Vec<&str> = line.trim().splitn(3, '|').collect();
            if let [id, state, reason] = f[..] {
                // A requeued job can be listed as `123` and `123+0`-style entries; keep the plain id.
                out.insert(id.to_string(), QueueEntry { state: state.into(), reason: reason.into() });
            }
        }
    }
    Ok(out)
}

/// Cancels jobs: Slurm sends SIGTERM, the runs checkpoint and stop.
pub fn cancel(ids: &[String]) -> Result<()> {
    if ids.is_empty() {
        return Ok(());
    }
    let o = run_tool(tool("scancel").args(ids), "scancel")?;
    if !o.status.success() {
        bail!("scancel failed: {}", last_line(&String::from_utf8_lossy(&o.stderr)));
    }
    Ok(())
}

/// `--output` takes a filename pattern (`%j` is the job id); a backslash anywhere turns the
/// substitution off, so a path with `%` is passed with each `%` escaped.
fn output_pattern(path: &Path) -> Result<String> {
    let s =
        path.to_str().with_context(|| format!("{} is not valid UTF-8, which sbatch cannot take", path.display()))?;
    if s.contains('\\') {
        bail!("{s} contains a backslash, which Slurm's --output removes; use a runs folder without one");
    }
    Ok(s.replace('%', "\\%"))
}

/// The `sbatch` argument vector for one run (no shell ever sees it).
pub fn sbatch_args(
    run: &PlannedRun,
    sweep: &str,
    dir: &Path,
    script: &Path,
    exe: &Path,
    launcher: &LauncherSpec,
    after: &[String],
) -> Result<Vec<String>> {
    let o = launcher.slurm_for(run.kind);
    let mut a = vec![
        "--parsable".to_string(),
        format!("--job-name={sweep}/{}", run.name),
        format!("--output={}", output_pattern(&dir.join(rundir::CONSOLE))?),
        "--open-mode=append".into(),
        format!("--cpus-per-task={}", o.cpus()),
        "--ntasks=1".into(),
    ];
    let opt = |a: &mut Vec<String>, flag: &str, v: &Option<String>| {
        if let Some(v) = v {
            a.push(format!("--{flag}={v}"));
        }
    };
    opt(&mut a, "partition", &o.partition);
    opt(&mut a, "time", &o.time.as_ref().map(|t| t.text.clone()));
    opt(&mut a, "mem", &o.mem);
    opt(&mut a, "account", &o.account);
    opt(&mut a, "qos", &o.qos);
    a.push(if o.requeues() { "--requeue".into() } else { "--no-requeue".into() });
    if o.time.is_some() {
        a.push(format!("--signal=B:USR2@{}", o.signal()));
    }
    if !after.is_empty() {
        a.push(format!("--dependency=afterok:{}", after.join(":")));
        a.push("--kill-on-invalid-dep=yes".into());
    }
    a.extend(o.extra_args.clone().unwrap_or_default());
    let path = |p: &Path| p.to_str().map(String::from).with_context(|| format!("{} is not valid UTF-8", p.display()));
    a.push(path(script)?);
    a.push(path(exe)?);
    a.extend(["run".into(), path(dir)?, "--threads".into(), o.cpus().to_string()]);
    if o.requeues() {
        a.push("--requeue".into());
    }
    Ok(a)
}

fn submit(args: &[String]) -> Result<String> {
    let o = run_tool(tool("sbatch").args(args), "sbatch")?;
    if !o.status.success() {
        bail!("sbatch refused the job: {}", last_line(&String::from_utf8_lossy(&o.stderr)));
    }
    // `--parsable` prints `id` or `id;cluster`.
    let text = String::from_utf8_lossy(&o.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!("sbatch printed no job id (it printed `{}`)", text.trim());
    }
    Ok(id)
}

pub struct SlurmOptions<'a> {
    pub launcher: &'a LauncherSpec,
    pub exe: PathBuf,
    pub retry_failed: bool,
    /// Follow the jobs until they end (otherwise submit and return).
    pub wait: bool,
    /// Cancel the sweep's jobs instead of submitting.
    pub cancel: bool,
    /// Seconds between `squeue` calls.
    pub poll_s: f64,
}

/// A job this sweep follows.
struct Tracked {
    job: String,
    name: String,
    /// The state last seen.
    last: Option<QueueEntry>,
    /// When this sweep first saw it running.
    started: Option<Instant>,
}

/// Records that a job ended (so watchers know after Slurm forgot it); returns the record.
fn record_end(dir: &Path, end: JobEnd) -> Option<JobRecord> {
    let mut rec = JobRecord::read(dir)?;
    if rec.ended.is_none() {
        rec.ended = Some(end);
        let _ = rec.write(dir);
    }
    Some(rec)
}

fn end_of(q: Option<&QueueEntry>) -> JobEnd {
    match q {
        Some(q) => JobEnd { state: q.state.clone(), reason: q.reason.clone(), seen_s: rundir::status::now_s() },
        None => JobEnd {
            state: "UNKNOWN".into(),
            reason: "no longer known to Slurm".into(),
            seen_s: rundir::status::now_s(),
        },
    }
}

/// The jobs of earlier submissions that still hold their runs: run id -> (job id, entry).
/// Records of jobs that ended get their end written.
pub fn live_jobs(plan: &Plan, root: &Path) -> Result<HashMap<String, (String, QueueEntry)>> {
    let records: Vec<(String, JobRecord)> = plan
        .runs
        .iter()
        .filter_map(|r| JobRecord::read(&root.join(&r.id)).map(|j| (r.id.clone(), j)))
        .filter(|(_, j)| j.ended.is_none() && j.launcher == LAUNCHER)
        .collect();
    if records.is_empty() {
        return Ok(HashMap::new());
    }
    let ids: Vec<String> = records.iter().map(|(_, j)| j.job_id.clone()).collect();
    let queue = query(&ids)?;
    let mut live = HashMap::new();
    for (run, rec) in records {
        match queue.get(&rec.job_id) {
            Some(q) if q.active() => {
                live.insert(run, (rec.job_id.clone(), q.clone()));
            }
            q => {
                record_end(&root.join(&run), end_of(q));
            }
        }
    }
    Ok(live)
}

/// How a run came out once its job ended, from the run's own status and Slurm's word.
fn outcome(dir: &Path, job: &str, end: &JobEnd) -> (RunState, String) {
    let slurm = if end.reason.is_empty() || end.reason == "None" {
        end.state.clone()
    } else {
        format!("{} ({})", end.state, end.reason)
    };
    match Status::read(dir) {
        None => (RunState::Pending, format!("Slurm job {job} ended {slurm} before the run started")),
        Some(st) => match st.state {
            RunState::Done => (RunState::Done, st.message),
            RunState::Stopped => (RunState::Stopped, format!("{} (Slurm job {job}: {slurm})", st.message)),
            RunState::Failed => (RunState::Failed, st.message),
            _ => (
                RunState::Interrupted,
                format!(
                    "Slurm ended job {job} as {slurm} while the run was at {} {}/{} without a word from it; it resumes \
                     from its last checkpoint when the sweep is run again",
                    st.stage, st.step, st.total_steps
                ),
            ),
        },
    }
}

/// Submits the plan's runs that are neither done nor already queued (each after the jobs of
/// the runs it reads) and, with `wait`, follows them until every job ended. `stop` cancels
/// the jobs (the runs checkpoint); `detach` leaves them queued.
pub fn run(
    plan: &Plan,
    root: &Path,
    opts: &SlurmOptions,
    events: &Sender<Event>,
    stop: &AtomicBool,
    detach: &AtomicBool,
) -> Result<Summary> {
    let t0 = Instant::now();
    let mut summary = Summary::default();
    let script = root.join(SCRIPT_FILE);
    crate::atomic::write_file(&script, SCRIPT.as_bytes())?;
    std::fs::set_permissions(&script, std::os::unix::fs::PermissionsExt::from_mode(0o755))?;
    let script = std::fs::canonicalize(&script)?;
    let root_abs = std::fs::canonicalize(root)?;
    let live = live_jobs(plan, root)?;
    let mut tracked: HashMap<String, Tracked> = HashMap::new();
    let mut blocked: HashSet<String> = HashSet::new();
    // Slurm starts a user's jobs in submission order: the longest chains of work go first.
    for r in super::plan::submission_order(plan) {
        let dir = root_abs.join(&r.id);
        let state = rundir::state_of(root, &r.id);
        if let Some((job, q)) = live.get(&r.id) {
            let _ = events.send(Event::Queued {
                id: r.id.clone(),
                name: r.name.clone(),
                job: job.clone(),
                state: q.describe(),
            });
            let started = (q.state == "RUNNING").then(Instant::now);
            tracked.insert(
                r.id.clone(),
                Tracked { job: job.clone(), name: r.name.clone(), last: Some(q.clone()), started },
            );
            continue;
        }
        if opts.cancel {
            continue;
        }
        match state {
            RunState::Done => {
                summary.already_done += 1;
                continue;
            }
            RunState::Running => {
                let pid = Status::read(&dir).map(|s| s.pid).unwrap_or(0);
                summary.held += 1;
                blocked.insert(r.id.clone());
                let _ = events.send(Event::Held { id: r.id.clone(), name: r.name.clone(), pid });
                continue;
            }
            RunState::Failed if !opts.retry_failed => {
                let why = Status::read(&dir).map(|s| s.message).unwrap_or_default();
                summary.failed.push((r.name.clone(), why));
                blocked.insert(r.id.clone());
                let _ =
                    events.send(Event::Note(format!("{} failed earlier; pass --retry-failed to run it again", r.name)));
                continue;
            }
            _ => {}
        }
        let mut after = Vec::new();
        let mut unusable = None;
        for d in &r.deps {
            if let Some(t) = tracked.get(d) {
                after.push(t.job.clone());
            } else if rundir::state_of(root, d) != RunState::Done {
                unusable = Some(d.clone());
            }
        }
        if let Some(d) = unusable {
            blocked.insert(r.id.clone());
            summary.blocked += 1;
            let because = plan.runs.iter().find(|x| x.id == d).map(|x| x.name.clone()).unwrap_or(d);
            let _ = events.send(Event::Blocked { id: r.id.clone(), name: r.name.clone(), because });
            continue;
        }
        let args = sbatch_args(r, &plan.name, &dir, &script, &opts.exe, opts.launcher, &after)?;
        let job = submit(&args).with_context(|| format!("submitting {}", r.name))?;
        JobRecord::new(LAUNCHER, &job, after.clone()).write(&dir)?;
        let _ = events.send(Event::Submitted { id: r.id.clone(), name: r.name.clone(), job: job.clone(), after });
        tracked.insert(r.id.clone(), Tracked { job, name: r.name.clone(), last: None, started: None });
    }
    if opts.cancel {
        stop.store(true, Ordering::SeqCst);
    } else if !opts.wait {
        summary.queued = tracked.len();
        summary.seconds = t0.elapsed().as_secs_f64();
        return Ok(summary);
    }
    follow(plan, root, &mut tracked, &mut summary, opts.poll_s, events, stop, detach)?;
    summary.seconds = t0.elapsed().as_secs_f64();
    Ok(summary)
}

/// Follows the tracked jobs until each ended (or `detach`), reporting what happens to them.
#[allow(clippy::too_many_arguments)]
fn follow(
    plan: &Plan,
    root: &Path,
    tracked: &mut HashMap<String, Tracked>,
    summary: &mut Summary,
    poll_s: f64,
    events: &Sender<Event>,
    stop: &AtomicBool,
    detach: &AtomicBool,
) -> Result<()> {
    let mut cancelled = false;
    let mut failed_names: HashMap<String, String> = HashMap::new();
    while !tracked.is_empty() {
        if detach.load(Ordering::Relaxed) {
            summary.queued = tracked.len();
            let _ = events.send(Event::Note(format!(
                "{} job(s) stay on the cluster; follow them with `fisx watch {}`",
                tracked.len(),
                root.display()
            )));
            return Ok(());
        }
        if stop.load(Ordering::Relaxed) && !cancelled {
            cancelled = true;
            let ids: Vec<String> = tracked.values().map(|t| t.job.clone()).collect();
            let _ = events.send(Event::Note(format!("cancelling {} job(s); running runs checkpoint", ids.len())));
            cancel(&ids)?;
        }
        let ids: Vec<String> = tracked.values().map(|t| t.job.clone()).collect();
        let queue = query(&ids)?;
        // In plan order, so that a failed dependency is reported before its dependents.
        for r in &plan.runs {
            let Some(t) = tracked.get_mut(&r.id) else { continue };
            let q = queue.get(&t.job);
            let running = q.is_some_and(|q| q.state == "RUNNING");
            let was_running = t.last.as_ref().is_some_and(|l| l.state == "RUNNING");
            if running && !was_running {
                t.started.get_or_insert_with(Instant::now);
                let _ = events.send(Event::Started { id: r.id.clone(), name: t.name.clone() });
            } else if was_running && q.is_some_and(|q| q.active() && q.state != "RUNNING" && q.state != "COMPLETING") {
                let why = Status::read(&root.join(&r.id)).map(|s| s.message).unwrap_or_default();
                let _ = events.send(Event::Note(format!(
                    "requeued {} (job {}): {why}; it resumes from its checkpoint",
                    t.name, t.job
                )));
            }
            if q.is_some_and(|q| q.active()) {
                t.last = q.cloned();
                continue;
            }
            // Ended.
            let t = tracked.remove(&r.id).unwrap();
            let dir = root.join(&r.id);
            let end = end_of(q);
            record_end(&dir, end.clone());
            let (state, message) = outcome(&dir, &t.job, &end);
            // The run's own clock: a short job can start and end between two looks at the queue.
            let seconds = Status::read(&dir)
                .map(|s| s.updated_s - s.started_s)
                .filter(|s| *s >= 0.0)
                .or(t.started.map(|s| s.elapsed().as_secs_f64()))
                .unwrap_or(0.0);
            match state {
                RunState::Pending if end.reason.contains("Dependency") => {
                    summary.blocked += 1;
                    let because = r
                        .deps
                        .iter()
                        .find_map(|d| failed_names.get(d).cloned())
                        .unwrap_or_else(|| "a dependency".into());
                    failed_names.insert(r.id.clone(), r.name.clone());
                    let _ = events.send(Event::Blocked { id: r.id.clone(), name: r.name.clone(), because });
                    continue;
                }
                RunState::Pending => {
                    summary.not_started += 1;
                    let _ = events.send(Event::Note(format!("{}: {message}", r.name)));
                    failed_names.insert(r.id.clone(), r.name.clone());
                    continue;
                }
                RunState::Done => summary.done += 1,
                RunState::Stopped => summary.stopped += 1,
                _ => summary.failed.push((r.name.clone(), message.clone())),
            }
            if state != RunState::Done {
                failed_names.insert(r.id.clone(), r.name.clone());
            }
            let _ = events.send(Event::Finished { id: r.id.clone(), name: t.name, state, seconds, message });
        }
        if !tracked.is_empty() {
            std::thread::sleep(Duration::from_secs_f64(poll_s));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rundir::Kind;

    fn planned(name: &str) -> PlannedRun {
        PlannedRun {
            id: "abc".into(),
            name: name.into(),
            kind: Kind::Bc,
            variants: vec![],
            dataset: "lab".into(),
            seed: 1,
            deps: vec![],
            config: None,
        }
    }

    #[test]
    fn spec_values_are_arguments_never_script_text() {
        let text =
            "[launcher]\nkind = \"slurm\"\ntime = \"10\"\nsignal_s = 60\nextra_args = [\"--comment=$(touch x)\"]\n";
        let p = super::super::parser::Parser::new(Path::new("s.toml"), text).unwrap();
        let root: toml::Table = toml::from_str(text).unwrap();
        let l = LauncherSpec::parse(&p, root.get("launcher").and_then(|v| v.as_table())).unwrap();
        let dir = Path::new("/runs/with space/it's \"q\" 100%/abc");
        let a = sbatch_args(
            &planned("lab/x$(touch pwned)/seed1"),
            "s",
            dir,
            Path::new("/s.sh"),
            Path::new("/bin/fisx"),
            &l,
            &["7".into()],
        )
        .unwrap();
        assert!(a.contains(&"--job-name=s/lab/x$(touch pwned)/seed1".to_string()), "{a:?}");
        assert!(a.contains(&"--output=/runs/with space/it's \"q\" 100\\%/abc/console.txt".to_string()), "{a:?}");
        assert!(a.contains(&"--signal=B:USR2@60".to_string()) && a.contains(&"--time=10".to_string()));
        assert!(a.contains(&"--dependency=afterok:7".to_string()));
        let tail: Vec<&str> = a[a.len() - 7..].iter().map(String::as_str).collect();
        assert_eq!(tail, ["/s.sh", "/bin/fisx", "run", dir.to_str().unwrap(), "--threads", "2", "--requeue"]);
        assert!(SCRIPT.contains("exec \"$@\"") && !SCRIPT.contains("$1"));
    }

    #[test]
    fn queue_states_that_hold_a_run() {
        let q = |s: &str, r: &str| QueueEntry { state: s.into(), reason: r.into() };
        assert!(q("PENDING", "Dependency").active() && q("RUNNING", "None").active());
        assert!(!q("COMPLETED", "None").active() && !q("TIMEOUT", "TimeLimit").active());
        assert_eq!(q("PENDING", "Dependency").describe(), "PENDING (Dependency)");
        assert_eq!(q("RUNNING", "None").describe(), "RUNNING");
    }
}
