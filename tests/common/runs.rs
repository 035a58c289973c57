//! Building run folders for tests from the library's own defaults.

#![allow(dead_code)]

use fisx::data::generate::{generate, GenerateOptions};
use fisx::eval::EvalConfig;
use fisx::models::TrunkConfig;
use fisx::progress::Progress;
use fisx::rundir::config::TrunkRun;
use fisx::rundir::{KindConfig, RunConfig};
use fisx::sim::Preset;
use fisx::train::TrainConfig;
use std::path::Path;

/// A small lab dataset at `dir` (2 trajectories per target, 1 of them test).
pub fn small_lab(dir: &Path) {
    let mut o = GenerateOptions::paper_defaults(Preset::Lab);
    o.per_class = 2;
    o.test_per_class = 1;
    o.out = dir.to_path_buf();
    generate(&o, Progress::quiet()).unwrap();
}

/// A BC run config on `dataset` with `steps` steps and tiny evaluation.
pub fn bc_config(dataset: &Path, steps: u64, lr: f32) -> RunConfig {
    let mut train = TrainConfig::paper(Preset::Lab);
    train.steps = steps;
    train.batch = 8;
    train.lr = lr;
    train.log_every = 5;
    train.eval_every = 50;
    train.eval_batches = 1;
    train.checkpoint_every = 10;
    let mut eval = EvalConfig::paper(Preset::Lab);
    eval.trials_per_class = 1;
    eval.classes = vec!["cone".into()];
    eval.dtw_placements = 1;
    eval.distractor_placements = 0;
    eval.candidates.count = 4;
    let spec = KindConfig::Bc(TrunkRun {
        dataset: dataset.to_path_buf(),
        trunk: TrunkConfig { nf: 8, ..Default::default() },
        train,
        eval,
    });
    RunConfig::new("lab/bc/seed1".into(), 1, "lab", "bc", spec)
}

pub fn write_run(dir: &Path, cfg: &RunConfig) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("config.toml"), cfg.to_toml()).unwrap();
}
