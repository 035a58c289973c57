//! sweep.json: the plan of the sweep that filled a runs folder, so that watchers list its
//! runs in plan order and know which variants each serves. `sweep` writes it.

use super::config::{Kind, RunConfig};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlannedRun {
    pub id: String,
    pub name: String,
    pub kind: Kind,
    /// The variant(s) and dataset this run serves, for tables and the dashboard.
    pub variants: Vec<String>,
    pub dataset: String,
    pub seed: u64,
    /// Ids of the runs this one reads (its dataset, its predictor).
    pub deps: Vec<String>,
    /// The resolved config (in memory only: the run folder holds it as config.toml).
    #[serde(skip)]
    pub config: Option<RunConfig>,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Plan {
    pub name: String,
    pub spec_file: PathBuf,
    pub runs: Vec<PlannedRun>,
}

impl Plan {
    /// The plan a sweep wrote into `root`, if any.
    pub fn read(root: &Path) -> Option<Plan> {
        std::fs::read_to_string(root.join(super::PLAN_FILE)).ok().and_then(|t| serde_json::from_str(&t).ok())
    }

    pub fn write(&self, root: &Path) -> anyhow::Result<()> {
        crate::atomic::write_file(&root.join(super::PLAN_FILE), serde_json::to_string_pretty(self)?.as_bytes())
    }
}
