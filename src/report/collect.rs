//! Reads a runs folder into what the report tabulates: one record per finished run, keyed by
//! model, dataset and seed.

use crate::rundir::{self, Kind, RunConfig, RunState, Status};
use crate::tui::state::scan;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The seven models of the paper's tables, in their order.
pub const MODELS: [(&str, &str); 7] = [
    ("bc", "Behavioral Cloning"),
    ("forward-consistency", "Forward Consistency"),
    ("handcrafted", "Critic Learning-Hand"),
    ("det-linear", "Det. Linear State"),
    ("det-conv", "Det. Conv State"),
    ("stoch-linear", "Stoch. Linear State"),
    ("stoch-conv", "Stoch. Conv State"),
];

pub const PREDICTORS: [(&str, &str); 4] = [
    ("det-linear", "Det Linear State"),
    ("det-conv", "Det Conv State"),
    ("stoch-linear", "Stoch Linear State"),
    ("stoch-conv", "Stoch Conv State"),
];

#[derive(Clone, Debug)]
pub struct Record {
    pub id: String,
    pub dir: PathBuf,
    pub kind: Kind,
    /// Canonical model key (see [`MODELS`]); predictor runs use their variant name.
    pub model: String,
    pub dataset: String,
    pub preset: String,
    pub seed: u64,
    pub state: RunState,
    pub config: RunConfig,
    pub results: Option<Value>,
    pub status: Option<Status>,
}

pub fn collect(root: &Path) -> Vec<Record> {
    let mut out = Vec::new();
    for v in scan(root) {
        let Ok(config) = RunConfig::read(&v.dir) else { continue };
        let results: Option<Value> =
            std::fs::read_to_string(v.dir.join(rundir::RESULTS)).ok().and_then(|t| serde_json::from_str(&t).ok());
        let model = match config.kind {
            Kind::Predictor => config.predictor.as_ref().map(|p| p.name()).unwrap_or_default(),
            Kind::Critic => results.as_ref().and_then(|r| r["model"].as_str().map(String::from)).unwrap_or_else(|| {
                // Not finished: name it from its predictor run's config.
                config
                    .predictor_run
                    .as_ref()
                    .and_then(|p| RunConfig::read(&RunConfig::resolve(&v.dir, p)).ok())
                    .and_then(|c| c.predictor.map(|p| p.name()))
                    .unwrap_or_else(|| "critic".into())
            }),
            k => k.name().to_string(),
        };
        let preset = results
            .as_ref()
            .and_then(|r| r["preset"].as_str().map(String::from))
            .or_else(|| config.generate.as_ref().map(|g| g.preset.name().to_string()))
            .unwrap_or_default();
        out.push(Record {
            id: v.id.clone(),
            dir: v.dir.clone(),
            kind: config.kind,
            model,
            dataset: v.dataset.clone(),
            preset,
            seed: config.seed,
            state: v.status.as_ref().map(|s| s.state).unwrap_or(RunState::Pending),
            config,
            results,
            status: v.status,
        });
    }
    out
}
