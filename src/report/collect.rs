//! Reads a runs folder into what the report tabulates: one record per finished run, keyed by
//! model, dataset and seed.

use crate::rundir::Results;
use crate::rundir::{scan, Kind, KindConfig, RunConfig, RunState, Status};
use std::path::{Path, PathBuf};

/// The seven models of the paper's tables, in their order, then fisx's controls: the critic on
/// the simulator's true futures, the floors a learned policy must beat, and the privileged
/// ceiling of the action interface.
pub const MODELS: [(&str, &str); 11] = [
    ("bc", "Behavioral Cloning"),
    ("forward-consistency", "Forward Consistency"),
    ("handcrafted", "Critic Learning-Hand"),
    ("det-linear", "Det. Linear State"),
    ("det-conv", "Det. Conv State"),
    ("stoch-linear", "Stoch. Linear State"),
    ("stoch-conv", "Stoch. Conv State"),
    ("simulator", "Critic on true futures (control)"),
    ("straight-ahead", "Straight ahead (floor)"),
    ("random-candidate", "Random candidate (floor)"),
    ("privileged-heading", "Privileged heading (ceiling)"),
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
    /// Canonical model key (see [`MODELS`]).
    pub model: String,
    pub dataset: String,
    /// `lab` or `sim` once known (a dataset run's config, a finished run's results).
    pub preset: String,
    pub seed: u64,
    pub state: RunState,
    pub config: RunConfig,
    pub results: Option<Results>,
    pub status: Option<Status>,
}

/// Every run of the folder with its results, where it has written readable ones; a
/// results.json that cannot be read is reported as a warning and counts as no data.
pub fn collect(root: &Path) -> Vec<Record> {
    let mut out = Vec::new();
    for v in scan(root) {
        let results = match Results::read(&v.dir) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("warning: {e}");
                None
            }
        };
        let preset = match (&results, &v.config.spec) {
            (Some(r), _) if r.policy().is_some() => r.policy().map(|p| p.preset.name().to_string()),
            (Some(r), _) if r.predictor().is_some() => r.predictor().map(|p| p.preset.name().to_string()),
            (_, KindConfig::Dataset(d)) => Some(d.generate.preset.name().to_string()),
            _ => None,
        }
        .unwrap_or_default();
        let state = v.state();
        out.push(Record {
            id: v.id,
            dir: v.dir,
            kind: v.kind,
            model: v.model,
            dataset: v.dataset,
            preset,
            seed: v.seed,
            state,
            config: v.config,
            results,
            status: v.status,
        });
    }
    out
}
