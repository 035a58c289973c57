//! results.json: what a finished run measured, typed per run kind. The run writes it once at
//! the end; the dashboard, `watch`, the report and any external tool read it through these
//! types. Keys are written sorted (a canonical form that diffs well).

use crate::data::format::Manifest;
use crate::eval::ranking::Ranking;
use crate::eval::{ClosedLoopResult, SsimResult};
use crate::sim::Preset;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Bumped when a field changes meaning or disappears.
pub const RESULTS_FORMAT_VERSION: u32 = 1;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Results {
    pub format_version: u32,
    /// The run's name (as in its config).
    pub name: String,
    #[serde(flatten)]
    pub measured: Measured,
}

/// One shape per run kind; the kinds that drive share [`PolicyResults`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Measured {
    Dataset(DatasetResults),
    Predictor(PredictorResults),
    Critic(PolicyResults),
    Bc(PolicyResults),
    Handcrafted(PolicyResults),
    ForwardConsistency(PolicyResults),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetResults {
    pub manifest: Manifest,
    /// Generation wall time.
    pub seconds: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PredictorResults {
    pub model: String,
    pub preset: Preset,
    pub params: usize,
    pub ssim: SsimResult,
    pub train_s: f64,
    pub eval_s: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyResults {
    pub model: String,
    pub preset: Preset,
    pub params: usize,
    pub closed_loop: ClosedLoopResult,
    /// Critics only: does V_hat prefer the expert's action?
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ranking: Option<Ranking>,
    pub train_s: f64,
    pub eval_s: f64,
}

/// Why a results.json cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: {source}")]
    Invalid { path: PathBuf, source: serde_json::Error },
    #[error("{path}: results format_version {found} is not {RESULTS_FORMAT_VERSION}; run it again with this fisx")]
    Version { path: PathBuf, found: u32 },
}

impl Results {
    pub fn new(name: &str, measured: Measured) -> Results {
        Results { format_version: RESULTS_FORMAT_VERSION, name: name.into(), measured }
    }

    /// Seconds spent training and evaluating (zero for what a kind does not do).
    pub fn wall_time(&self) -> (f64, f64) {
        match &self.measured {
            Measured::Dataset(d) => (d.seconds, 0.0),
            Measured::Predictor(p) => (p.train_s, p.eval_s),
            Measured::Critic(p) | Measured::Bc(p) | Measured::Handcrafted(p) | Measured::ForwardConsistency(p) => {
                (p.train_s, p.eval_s)
            }
        }
    }

    pub fn predictor(&self) -> Option<&PredictorResults> {
        match &self.measured {
            Measured::Predictor(p) => Some(p),
            _ => None,
        }
    }

    /// The closed-loop results of a kind that drives.
    pub fn policy(&self) -> Option<&PolicyResults> {
        match &self.measured {
            Measured::Critic(p) | Measured::Bc(p) | Measured::Handcrafted(p) | Measured::ForwardConsistency(p) => {
                Some(p)
            }
            _ => None,
        }
    }

    pub fn dataset(&self) -> Option<&DatasetResults> {
        match &self.measured {
            Measured::Dataset(d) => Some(d),
            _ => None,
        }
    }

    pub fn to_json(&self) -> String {
        // Through a Value, whose maps are sorted: one canonical text for one result.
        let v = serde_json::to_value(self).expect("results serialise");
        serde_json::to_string_pretty(&v).expect("results serialise")
    }

    /// The run's results, or `None` when it has written none (not finished).
    pub fn read(run: &Path) -> Result<Option<Results>, ResultsError> {
        let path = run.join(super::RESULTS);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(source) => return Err(ResultsError::Read { path, source }),
        };
        #[derive(Deserialize)]
        struct Version {
            format_version: u32,
        }
        let v: Version =
            serde_json::from_str(&text).map_err(|source| ResultsError::Invalid { path: path.clone(), source })?;
        if v.format_version != RESULTS_FORMAT_VERSION {
            return Err(ResultsError::Version { path, found: v.format_version });
        }
        serde_json::from_str(&text).map(Some).map_err(|source| ResultsError::Invalid { path, source })
    }
}
