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

/// A row of the report's model tables: a model and, when a sweep ran several variants of it
/// (settings side by side), which one.
#[derive(Clone, Debug)]
pub struct Row {
    pub model: &'static str,
    pub variant: Option<String>,
    pub label: String,
}

impl Row {
    pub fn holds(&self, r: &Record) -> bool {
        r.model == self.model && self.variant.as_ref().is_none_or(|v| *v == r.variant)
    }
}

/// The rows of the closed-loop tables: the paper's seven models always (a model without runs
/// says "no data"), the controls only where the sweep ran them; a model driven by several
/// variants gets a row per variant, labelled with the variant's name.
pub fn rows(recs: &[&Record]) -> Vec<Row> {
    let mut out = Vec::new();
    for (model, label) in MODELS {
        let control = is_control(model);
        let mut variants: Vec<&str> =
            recs.iter().filter(|r| r.model == model && r.kind.drives()).map(|r| r.variant.as_str()).collect();
        variants.sort_unstable();
        variants.dedup();
        match variants.len() {
            0 if control => {}
            0 | 1 => out.push(Row { model, variant: None, label: label.to_string() }),
            _ => out.extend(variants.iter().map(|v| Row {
                model,
                variant: Some(v.to_string()),
                label: format!("{label}: {v}"),
            })),
        }
    }
    out
}

/// The rows of the predictor tables: the paper's four predictors always; a model trained
/// under several names (a predictor variant, or a critic's predictor with its own settings)
/// gets a row per name, so that different settings are never averaged as if they were seeds.
pub fn predictor_rows(recs: &[&Record]) -> Vec<Row> {
    let mut out = Vec::new();
    for (model, label) in PREDICTORS {
        let mut names: Vec<&str> =
            recs.iter().filter(|r| r.model == model && r.kind == Kind::Predictor).map(|r| r.variant.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        match names.len() {
            0 | 1 => out.push(Row { model, variant: None, label: label.to_string() }),
            _ => out.extend(names.iter().map(|v| Row {
                model,
                variant: Some(v.to_string()),
                label: format!("{label}: {}", v.strip_prefix("predictor-").unwrap_or(v)),
            })),
        }
    }
    out
}

/// fisx's controls, shown only where a sweep ran them.
fn is_control(model: &str) -> bool {
    model == crate::rundir::config::SIMULATOR
        || crate::eval::reference::ReferencePolicy::ALL.iter().any(|r| r.name() == model)
}

#[derive(Clone, Debug)]
pub struct Record {
    pub id: String,
    pub dir: PathBuf,
    pub kind: Kind,
    /// Canonical model key (see [`MODELS`]).
    pub model: String,
    pub dataset: String,
    /// The sweep variant it belongs to (the middle part of `<dataset>/<variant>/seed<n>`).
    pub variant: String,
    /// `lab` or `sim` once known (a dataset run's config, a finished run's results).
    pub preset: String,
    pub seed: u64,
    pub state: RunState,
    pub config: RunConfig,
    pub results: Option<Results>,
    pub status: Option<Status>,
}

impl Record {
    /// The run's closed-loop trials of `protocol` that count towards its success rate (not the
    /// distractor placements), from trials.jsonl; none where it has not written them.
    pub fn trials(&self, protocol: crate::sim::TrialProtocol) -> Vec<crate::eval::Trial> {
        let text = std::fs::read_to_string(self.dir.join(crate::rundir::TRIALS)).unwrap_or_default();
        text.lines()
            .filter_map(|l| serde_json::from_str::<crate::eval::Trial>(l).ok())
            .filter(|t| !t.distractor && t.protocol == protocol)
            .collect()
    }
}

#[cfg(test)]
impl Record {
    /// A finished seed-1 run without results, for unit tests: `kind` of `model` in folder `dir`,
    /// named `<dataset>/dataset` or `<dataset>/<variant>/seed1`, with `spec` as its config.
    pub(crate) fn finished(
        dir: PathBuf,
        kind: Kind,
        model: &str,
        dataset: &str,
        variant: &str,
        spec: KindConfig,
    ) -> Record {
        let name =
            if kind == Kind::Dataset { format!("{dataset}/dataset") } else { format!("{dataset}/{variant}/seed1") };
        Record {
            id: name.clone(),
            dir,
            kind,
            model: model.into(),
            dataset: dataset.into(),
            variant: variant.into(),
            preset: "lab".into(),
            seed: 1,
            state: RunState::Done,
            config: RunConfig::new(name, 1, dataset, model, spec),
            results: None,
            status: None,
        }
    }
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
        let variant = v.config.name.split('/').nth(1).unwrap_or_default().to_string();
        out.push(Record {
            variant,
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
