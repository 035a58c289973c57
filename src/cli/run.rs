//! `fisx run RUN_DIR` and `fisx metrics ...`.

use crate::eval::metrics::{self, SsimConvention};
use crate::rundir::{exit, RunDir, RunState};
use crate::train::Sink;
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Args, Debug)]
#[command(after_help = exit::HELP)]
pub struct RunArgs {
    /// A run folder holding config.toml (as written by `fisx sweep`, a script or a scheduler).
    pub dir: PathBuf,
    /// Worker threads [default: all cores]
    #[arg(long)]
    pub threads: Option<usize>,
    /// In a Slurm job: at SIGUSR2 (the warning Slurm sends before the time limit, see
    /// `signal_s`), checkpoint and ask Slurm to requeue this job ($SLURM_JOB_ID), which then
    /// resumes from the checkpoint. Without it SIGUSR2 only checkpoints and stops.
    #[arg(long)]
    pub requeue: bool,
}

pub fn run(a: RunArgs) -> Result<i32> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // SIGINT and SIGTERM ask the run to checkpoint and exit; a second one kills.
    ctrlc::set_handler(move || {
        if flag.swap(true, Ordering::SeqCst) {
            eprintln!("second stop request: exiting without a checkpoint");
            std::process::exit(130);
        }
        eprintln!("stop requested: checkpointing");
    })
    .context("cannot install the signal handler")?;
    // A sweep arms SIGUSR1 as its children's parent-death signal (see sweep/runner.rs). It
    // can arrive more than once (once per exiting thread of the sweep), so it only ever asks
    // for the checkpoint, never for the immediate exit a second Ctrl-C means.
    signal_hook::flag::register(signal_hook::consts::SIGUSR1, stop.clone())
        .context("cannot install the parent-death handler")?;
    // Slurm's time-limit warning: checkpoint and stop (and, with --requeue, come back).
    let warned = Arc::new(AtomicBool::new(false));
    signal_hook::flag::register(signal_hook::consts::SIGUSR2, warned.clone())
        .context("cannot install the time-limit handler")?;
    signal_hook::flag::register(signal_hook::consts::SIGUSR2, stop.clone())
        .context("cannot install the time-limit handler")?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(a.threads.unwrap_or(0)).build()?;
    let state = pool.install(|| crate::kinds::execute(&a.dir, stop))?;
    if state == RunState::Stopped && warned.load(Ordering::SeqCst) {
        at_time_limit(&a.dir, a.requeue);
    }
    Ok(exit::code(state))
}

/// After the checkpoint at Slurm's time-limit warning: say so in the run's log and status,
/// and with `requeue` ask Slurm to put the job back in the queue. The words come first:
/// Slurm kills the job as it requeues it.
fn at_time_limit(dir: &Path, requeue: bool) {
    let run = RunDir::new(dir, Arc::new(AtomicBool::new(true)));
    let say = |message: String| {
        run.log(&message);
        let _ = run.update_status(|st| st.message = message.clone());
    };
    let job = std::env::var("SLURM_JOB_ID").ok().filter(|j| !j.is_empty());
    match (requeue, job) {
        (true, Some(job)) => {
            say(format!("checkpointed at the time-limit warning; Slurm requeues job {job}, which resumes from here"));
            let failed = match std::process::Command::new("scontrol").args(["requeue", &job]).output() {
                Ok(o) if o.status.success() => None,
                Ok(o) => Some(String::from_utf8_lossy(&o.stderr).trim().to_string()),
                Err(e) => Some(e.to_string()),
            };
            if let Some(why) = failed {
                say(format!(
                    "checkpointed at the time-limit warning; `scontrol requeue {job}` failed ({why}): run the sweep \
                     again to resume"
                ));
            }
        }
        (true, None) => say("checkpointed at SIGUSR2; no SLURM_JOB_ID to requeue: run it again to resume".into()),
        (false, _) => say("checkpointed at the time-limit warning (SIGUSR2): run it again to resume".into()),
    }
}

#[derive(Subcommand, Debug)]
pub enum MetricsCommand {
    /// SSIM between two images of the same size (any format the image crate reads).
    Ssim {
        a: PathBuf,
        b: PathBuf,
        #[arg(long, value_enum, default_value = "wang")]
        convention: SsimConvention,
        /// The images' data range (pixels are read into [0, 1]); 2 reproduces what old
        /// scikit-image `compare_ssim` assumed for float images, as SVG's evaluation used it.
        #[arg(long, default_value_t = 1.0)]
        data_range: f64,
    },
    /// DTW distance between two 2-D paths given as CSV with an `x,y` header.
    Dtw { a: PathBuf, b: PathBuf },
}

fn read_image(p: &Path) -> Result<(Vec<f64>, usize, usize)> {
    let img = image::open(p).with_context(|| format!("cannot read image {}", p.display()))?.to_rgb8();
    let (w, h) = (img.width() as usize, img.height() as usize);
    let mut planar = vec![0f64; 3 * w * h];
    for (i, px) in img.pixels().enumerate() {
        for c in 0..3 {
            planar[c * w * h + i] = px.0[c] as f64 / 255.0;
        }
    }
    Ok((planar, w, h))
}

pub fn read_path_csv(p: &Path) -> Result<Vec<[f64; 2]>> {
    let text = std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or("");
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let (xi, yi) = match (cols.iter().position(|c| *c == "x"), cols.iter().position(|c| *c == "y")) {
        (Some(x), Some(y)) => (x, y),
        _ => bail!("{}:1: expected a header naming columns `x` and `y`, found `{header}`", p.display()),
    };
    let mut out = Vec::new();
    for (i, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |k: usize, name: &str| -> Result<f64> {
            let s = f.get(k).copied().unwrap_or("");
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| anyhow::anyhow!("{}:{}: {name} `{s}` is not a finite number", p.display(), i + 2))
        };
        out.push([get(xi, "x")?, get(yi, "y")?]);
    }
    if out.is_empty() {
        bail!("{}: no points", p.display());
    }
    Ok(out)
}

pub fn metrics(cmd: MetricsCommand) -> Result<i32> {
    match cmd {
        MetricsCommand::Ssim { a, b, convention, data_range } => {
            if !(data_range.is_finite() && data_range > 0.0) {
                bail!("--data-range {data_range}: give a positive number (1 for images in [0, 1])");
            }
            let (x, w, h) = read_image(&a)?;
            let (y, w2, h2) = read_image(&b)?;
            if (w, h) != (w2, h2) {
                bail!("{} is {w}x{h} but {} is {w2}x{h2}: SSIM needs images of one size", a.display(), b.display());
            }
            println!("{:.10}", metrics::ssim(&x, &y, 3, h, w, convention, data_range));
        }
        MetricsCommand::Dtw { a, b } => {
            println!("{:.10}", metrics::dtw(&read_path_csv(&a)?, &read_path_csv(&b)?));
        }
    }
    Ok(0)
}
