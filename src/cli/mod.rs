//! The `fisx` command line: argument parsing and dispatch only; the work lives in the
//! library modules each subcommand names.

mod bench;
mod dataset;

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
    /// Time the hot paths on this machine (the renderer now).
    Bench(bench::BenchArgs),
}

/// Entry point of the binary; returns the process exit code.
pub fn main() -> i32 {
    let cli = Cli::parse();
    crate::nn::tune_allocator();
    let result = match cli.command {
        Command::Dataset(c) => dataset::run(c),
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
