//! `fisx sweep FILE` and `fisx watch DIR`.

use crate::rundir::{format_duration as fmt_secs, state_of, Plan, RunState, Status};
use crate::sweep::launcher::LauncherKind;
use crate::sweep::plan::{estimate_s, plan};
use crate::sweep::runner::{self, Changed, Event, Packing, RunnerOptions, Summary};
use crate::sweep::slurm;
use crate::sweep::SweepSpec;
use anyhow::{Context, Result};
use clap::Args;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

#[derive(Args, Debug)]
pub struct SweepArgs {
    /// The sweep definition (see experiments/).
    pub file: PathBuf,
    /// Print the plan (runs, ids, what is done, estimated cost) and exit.
    #[arg(long)]
    pub dry_run: bool,
    /// Where the runs execute [default: the spec's `[launcher] kind`, else local]. With
    /// `slurm`, each run is one `sbatch` job (see the README's "Sweeps on a cluster").
    #[arg(long, value_enum)]
    pub launcher: Option<LauncherKind>,
    /// Slurm: submit the jobs and return instead of following them to the end (then
    /// `fisx watch` follows them, and the sweep run again writes the report).
    #[arg(long)]
    pub no_wait: bool,
    /// Slurm: cancel this sweep's queued and running jobs (the runs checkpoint) and wait for
    /// them to end.
    #[arg(long)]
    pub cancel: bool,
    /// Local: at most N runs at once, the cores split evenly between them [default: one core
    /// per run while enough runs are ready, all free cores for a run ready alone]. A run's
    /// numbers do not depend on how many cores it gets.
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Local: cores to use in all [default: all]
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run failed runs again (otherwise they are reported and left alone).
    #[arg(long)]
    pub retry_failed: bool,
    /// Move runs whose config or inputs changed since they ran aside (into .replaced/) and run
    /// them again (otherwise the sweep refuses to start and lists them).
    #[arg(long)]
    pub rerun_changed: bool,
    /// Plain progress lines instead of the dashboard.
    #[arg(long)]
    pub no_tui: bool,
    /// Run these seeds instead of the spec's `seeds` (e.g. `--seeds 1,2,3`).
    #[arg(long, value_delimiter = ',')]
    pub seeds: Option<Vec<u64>>,
    /// Name the sweep this instead of the spec's `name`: its runs go to runs/NAME and its
    /// report to reports/NAME (e.g. the ablation with more seeds beside the one-seed one).
    #[arg(long)]
    pub name: Option<String>,
    /// Parent folder of the sweep's runs folder.
    #[arg(long, default_value = "runs")]
    pub runs: PathBuf,
    /// Do not write the report at the end.
    #[arg(long)]
    pub no_report: bool,
}

/// The plan as lines: a title, a header, a line per run (id, kind, name, state, estimate,
/// what it needs), and the time estimate of what is not done.
pub fn plan_lines(plan: &Plan, root: &Path, changed: &[Changed]) -> Vec<String> {
    let mut out = vec![
        format!("sweep `{}`: {} runs in {}", plan.name, plan.runs.len(), root.display()),
        format!("{:<13} {:<20} {:<40} {:<11} {:>9}  needs", "id", "kind", "name", "state", "estimate"),
    ];
    let mut todo = 0.0;
    for r in &plan.runs {
        let st = state_of(root, &r.id);
        let is_changed = changed.iter().any(|c| c.id == r.id);
        let est = estimate_s(r);
        if st != RunState::Done || is_changed {
            todo += est;
        }
        let state = if is_changed { "changed".to_string() } else { st.to_string() };
        out.push(format!(
            "{:<13} {:<20} {:<40} {:<11} {:>9}  {}",
            r.id,
            r.kind.name(),
            r.name,
            state,
            fmt_secs(est),
            r.deps.join(" ")
        ));
    }
    out.push(format!(
        "estimated time for what is not done: {} on a 2-core machine (a rough estimate from measured rates)",
        fmt_secs(todo)
    ));
    out
}

pub fn print_plan(plan: &Plan, root: &Path, changed: &[Changed]) {
    for l in plan_lines(plan, root, changed) {
        println!("{l}");
    }
}

pub fn sweep(a: SweepArgs) -> Result<i32> {
    let mut spec = SweepSpec::read(&a.file)?;
    if let Some(seeds) = &a.seeds {
        anyhow::ensure!(!seeds.is_empty(), "--seeds needs at least one seed");
        spec.seeds = seeds.clone();
    }
    if let Some(name) = &a.name {
        anyhow::ensure!(
            crate::sweep::spec::valid_name(name),
            "--name `{name}` must be letters, digits, `-` and `_` (it names runs/<name>/ and reports/<name>/)"
        );
        spec.name = name.clone();
    }
    let plan = plan(&spec)?;
    let root = a.runs.join(&plan.name);
    let launcher = a.launcher.unwrap_or(spec.launcher.kind);
    match launcher {
        LauncherKind::Slurm if a.jobs.is_some() || a.threads.is_some() => anyhow::bail!(
            "--jobs and --threads are for the local launcher: on Slurm every run is a job of its own, with \
             `cpus_per_task` threads (set it in the spec's [launcher] table)"
        ),
        LauncherKind::Local if a.no_wait || a.cancel => {
            anyhow::bail!("--no-wait and --cancel are for the slurm launcher (pass --launcher slurm)")
        }
        _ => {}
    }
    if a.dry_run {
        let changed = runner::changed_runs(&plan, &root);
        print_plan(&plan, &root, &changed);
        for c in &changed {
            println!("changed: {}: {}", c.name, c.why.join("; "));
        }
        return Ok(0);
    }
    let _lock = runner::lock(&root)?;
    let changed = runner::changed_runs(&plan, &root);
    if !changed.is_empty() {
        if !a.rerun_changed {
            let lines: Vec<String> =
                changed.iter().map(|c| format!("  {} ({}): {}", c.name, c.id, c.why.join("; "))).collect();
            anyhow::bail!(
                "{} run(s) in {} no longer match what they were run with:\n{}\nnothing was run; pass --rerun-changed to \
                 move them aside (into {}/.replaced/) and run them again",
                changed.len(),
                root.display(),
                lines.join("\n"),
                root.display()
            );
        }
        for (c, to) in changed.iter().zip(runner::set_aside(&changed, &root)?) {
            println!("{} ({}) is changed ({}); its folder moved to {}", c.name, c.id, c.why.join("; "), to.display());
        }
    }
    let tui = !a.no_tui && !a.no_wait && !a.cancel && std::io::stdout().is_terminal();
    if tui && !crate::tui::confirm_plan(&plan_lines(&plan, &root, &[]), launcher.name())? {
        println!("nothing started (the plan is printed by `fisx sweep {} --dry-run`)", a.file.display());
        return Ok(0);
    }
    runner::prepare(&plan, &root)?;
    let stop = Arc::new(AtomicBool::new(false));
    let detach = Arc::new(AtomicBool::new(false));
    // The scheduler's events reach the dashboard (or the lines) through a relay that writes
    // the report the moment the sweep goes idle under a dashboard, and says where it is.
    let (tx, rx) = mpsc::channel();
    let (worker_tx, worker_rx) = mpsc::channel::<Event>();
    let report_written = Arc::new(AtomicBool::new(false));
    let relay = {
        let (root, written, no_report) = (root.clone(), report_written.clone(), a.no_report);
        std::thread::spawn(move || {
            for ev in worker_rx {
                let idle = matches!(ev, Event::Idle);
                let _ = tx.send(ev);
                if idle && !no_report {
                    let note = match crate::report::write(&root, &crate::report::default_out(&root), false) {
                        Ok(p) => {
                            written.store(true, Ordering::SeqCst);
                            format!("report: {}", p.display())
                        }
                        Err(e) => format!("report not written: {e:#}"),
                    };
                    let _ = tx.send(Event::Note(note));
                }
            }
        })
    };
    let tx = worker_tx;
    if !tui {
        let flag = stop.clone();
        ctrlc::set_handler(move || {
            match launcher {
                LauncherKind::Local => {
                    eprintln!("stop requested: runs checkpoint and stop; run the sweep again to resume")
                }
                LauncherKind::Slurm => eprintln!(
                    "stop requested: cancelling the sweep's Slurm jobs (runs checkpoint); run the sweep again to resume"
                ),
            }
            flag.store(true, Ordering::SeqCst);
        })
        .context("cannot install the signal handler")?;
    }
    let worker = {
        let (plan, root, stop, detach) = (plan.clone(), root.clone(), stop.clone(), detach.clone());
        let exe = std::env::current_exe()?;
        let retry_failed = a.retry_failed;
        match launcher {
            LauncherKind::Local => {
                let threads =
                    a.threads.unwrap_or_else(|| std::thread::available_parallelism().map(|n| n.get()).unwrap_or(2));
                let opts = RunnerOptions {
                    packing: a.jobs.map_or(Packing::Auto, Packing::Jobs),
                    threads,
                    retry_failed,
                    exe,
                    keep_alive: tui,
                };
                std::thread::spawn(move || runner::run(&plan, &root, &opts, &tx, &stop))
            }
            LauncherKind::Slurm => {
                let (spec_launcher, wait, cancel) = (spec.launcher.clone(), !a.no_wait, a.cancel);
                std::thread::spawn(move || {
                    let opts =
                        slurm::SlurmOptions { launcher: &spec_launcher, exe, retry_failed, wait, cancel, poll_s: 2.0 };
                    slurm::run(&plan, &root, &opts, &tx, &stop, &detach)
                })
            }
        }
    };
    let exit = if tui {
        let cluster = (launcher == LauncherKind::Slurm).then(|| detach.clone());
        let exit = crate::tui::run_sweep(&plan, &root, rx, stop.clone(), cluster);
        if launcher == LauncherKind::Local {
            // Leaving an idle dashboard ends its scheduler too (it stayed up for it).
            stop.store(true, Ordering::SeqCst);
        }
        exit?
    } else {
        plain(&plan, &root, &rx, &worker);
        crate::tui::Exit::Quit
    };
    let summary = worker.join().map_err(|_| anyhow::anyhow!("the scheduler panicked"))??;
    let _ = relay.join();
    let quit_when_idle = tui && exit == crate::tui::Exit::Quit;
    if launcher == LauncherKind::Slurm && summary.queued > 0 {
        print_summary(&summary);
        println!(
            "{} Slurm job(s) stay on the cluster: follow them with `fisx watch {}`; run the sweep again once they \
             ended to write the report (it submits nothing twice)",
            summary.queued,
            root.display()
        );
        return Ok(if summary.failed.is_empty() && summary.blocked == 0 { 0 } else { 1 });
    }
    if exit == crate::tui::Exit::Background && launcher == LauncherKind::Local {
        // The runs have checkpointed; a detached sweep without a dashboard picks them up.
        drop(_lock);
        let log = root.join("sweep.log");
        let out = std::fs::OpenOptions::new().create(true).append(true).open(&log)?;
        let mut cmd = std::process::Command::new(std::env::current_exe()?);
        cmd.arg("sweep").arg(&a.file).arg("--no-tui").arg("--runs").arg(&a.runs);
        if let Some(j) = a.jobs {
            cmd.arg("--jobs").arg(j.to_string());
        }
        if let Some(seeds) = &a.seeds {
            cmd.arg("--seeds").arg(seeds.iter().map(u64::to_string).collect::<Vec<_>>().join(","));
        }
        if let Some(name) = &a.name {
            cmd.arg("--name").arg(name);
        }
        if let Some(t) = a.threads {
            cmd.arg("--threads").arg(t.to_string());
        }
        if a.retry_failed {
            cmd.arg("--retry-failed");
        }
        if a.rerun_changed {
            cmd.arg("--rerun-changed");
        }
        if a.no_report {
            cmd.arg("--no-report");
        }
        cmd.stdin(std::process::Stdio::null()).stdout(out.try_clone()?).stderr(out);
        std::os::unix::process::CommandExt::process_group(&mut cmd, 0);
        let child = cmd.spawn()?;
        println!(
            "the sweep continues in the background (process {}, log {}); watch it with `fisx watch {}`",
            child.id(),
            log.display(),
            root.display()
        );
        return Ok(0);
    }
    print_summary(&summary);
    if report_written.load(Ordering::SeqCst) {
        println!("report: {}", crate::report::default_out(&root).join("report.md").display());
    }
    let stopped = stop.load(Ordering::Relaxed) && !quit_when_idle;
    if !a.no_report && !stopped && !a.cancel && !report_written.load(Ordering::SeqCst) {
        match crate::report::write(&root, &crate::report::default_out(&root), false) {
            Ok(p) => println!("report: {}", p.display()),
            Err(e) => eprintln!("report not written: {e:#}"),
        }
    }
    Ok(if summary.ok() { 0 } else { 1 })
}

fn print_summary(s: &Summary) {
    println!(
        "sweep finished in {}: {} run(s) done now, {} done before, {} stopped, {} failed, {} blocked by a failed dependency",
        fmt_secs(s.seconds),
        s.done,
        s.already_done,
        s.stopped,
        s.failed.len(),
        s.blocked
    );
    if s.not_started > 0 {
        println!("  stopped before {} run(s) started; run the sweep again to continue", s.not_started);
    }
    if s.held > 0 {
        println!("  {} run(s) held by another live process were not started", s.held);
    }
    for (name, why) in &s.failed {
        println!("  failed: {name}: {why}");
    }
}

/// One line per event and a progress line per running run every few seconds.
fn plain(plan: &Plan, root: &Path, rx: &mpsc::Receiver<Event>, worker: &std::thread::JoinHandle<Result<Summary>>) {
    let mut last = Instant::now();
    let mut running: Vec<(String, String)> = Vec::new();
    loop {
        match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(ev) => {
                println!("{ev}");
                match ev {
                    Event::Started { id, name } => running.push((id, name)),
                    Event::Finished { id, .. } => running.retain(|(i, _)| *i != id),
                    _ => {}
                }
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
        }
        if last.elapsed() >= Duration::from_secs(5) {
            last = Instant::now();
            for (id, name) in &running {
                if let Some(st) = Status::read(&root.join(id)) {
                    println!("  {}", st.progress_line(name));
                }
            }
        }
        if worker.is_finished() && running.is_empty() {
            while let Ok(ev) = rx.try_recv() {
                println!("{ev}");
            }
            break;
        }
    }
    let _ = plan;
}

#[derive(Args, Debug)]
pub struct WatchArgs {
    /// A sweep's runs folder (runs/<sweep>), filled by this machine or another.
    pub dir: PathBuf,
    /// Print one progress line per run and exit, instead of the dashboard.
    #[arg(long)]
    pub no_tui: bool,
}

pub fn watch(a: WatchArgs) -> Result<i32> {
    if !a.dir.is_dir() {
        anyhow::bail!("{} is not a runs folder", a.dir.display());
    }
    if crate::rundir::scan(&a.dir).is_empty() {
        anyhow::bail!(
            "{} holds no runs (no sub-folder with a readable config.toml); a sweep's runs folder is runs/<sweep>",
            a.dir.display()
        );
    }
    if !a.no_tui && std::io::stdout().is_terminal() {
        crate::tui::watch(&a.dir)?;
    } else {
        let runs = crate::rundir::scan(&a.dir);
        let open: Vec<String> = runs
            .iter()
            .filter_map(|r| r.job.as_ref())
            .filter(|j| j.ended.is_none())
            .map(|j| j.job_id.clone())
            .collect();
        let queue = if open.is_empty() { Default::default() } else { slurm::query(&open)? };
        for run in runs {
            match &run.status {
                Some(st) => println!("{:<13} {}", run.id, st.progress_line(&run.name)),
                None => println!("{:<13} {}: pending", run.id, run.name),
            }
            if let Some(job) = &run.job {
                let live = if job.ended.is_none() { queue.get(&job.job_id) } else { None };
                match live {
                    Some(q) => println!("{:<13}   Slurm job {}: {}", "", job.job_id, q.describe()),
                    None => println!("{:<13}   Slurm {}", "", job.describe()),
                }
            }
            match crate::rundir::Results::read(&run.dir) {
                Ok(Some(res)) => res.summary().iter().for_each(|l| println!("{:<13}   {l}", "")),
                Ok(None) => {}
                Err(e) => println!("{:<13}   {e}", ""),
            }
        }
    }
    Ok(0)
}
