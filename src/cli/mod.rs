//! The `fisx` command line: arguments, dispatch, and how results reach the terminal (plans,
//! progress lines, summaries); the work lives in the library modules each subcommand names.

mod bench;
mod dataset;
mod run;
mod sweep;

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(
    name = "fisx",
    version,
    about = "Model-based behavioral cloning with future image similarity learning: datasets, training, \
             closed-loop trials, sweeps and reports",
    long_about = "fisx reproduces and extends the CoRL 2019 paper \"Model-based Behavioral Cloning with Future \
                  Image Similarity Learning\". It generates first-person robot datasets with an embedded \
                  simulator, trains the paper's predictors, critics and baselines on the CPU, runs closed-loop \
                  trials and writes the paper's tables and figures."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Generate, import, check and look at datasets.
    #[command(subcommand)]
    Dataset(dataset::DatasetCommand),
    /// Plan, run and monitor a sweep (experiments/*.toml), then write its report.
    Sweep(sweep::SweepArgs),
    /// Watch a runs folder without controlling it.
    Watch(sweep::WatchArgs),
    /// Write the report of a runs folder: Markdown tables beside the paper's, CSV, JSON and figures.
    Report {
        /// A sweep's runs folder (runs/<sweep>).
        runs: std::path::PathBuf,
        /// Output folder [default: reports/<sweep> beside the runs folder's parent, e.g.
        /// runs/ablation -> reports/ablation]
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Replace a report built from another runs folder or from more finished runs.
        #[arg(long)]
        force: bool,
    },
    /// Execute one run folder (train, then evaluate); resumes where it stopped.
    Run(run::RunArgs),
    /// Image and trajectory metrics on any files: SSIM, DTW.
    #[command(subcommand)]
    Metrics(run::MetricsCommand),
    /// Time the hot paths on this machine: a predictor training iteration, its layers, the renderer.
    Bench(bench::BenchArgs),
}

/// Entry point of the binary; returns the process exit code.
pub fn main() -> i32 {
    // A closed pipe ends fisx quietly, as it does any Unix tool (`fisx ... | head`), instead
    // of a panic on the next print; a sweep's runs get SIGTERM when it dies and checkpoint.
    // SAFETY: restoring a signal's default disposition before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    crate::nn::tune_allocator();
    if let Err(e) = crate::nn::isa::requested() {
        eprintln!("error: {e}");
        return 1;
    }
    let result = match cli.command {
        Command::Dataset(c) => dataset::run(c),
        Command::Sweep(a) => sweep::sweep(a),
        Command::Watch(a) => sweep::watch(a),
        Command::Run(a) => run::run(a),
        Command::Report { runs, out, force } => {
            let out = out.unwrap_or_else(|| crate::report::default_out(&runs));
            crate::report::write(&runs, &out, force).map(|p| {
                println!("wrote {}", p.display());
                0
            })
        }
        Command::Metrics(c) => run::metrics(c),
        Command::Bench(a) => bench::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            1
        }
    }
}
