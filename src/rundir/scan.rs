//! Reading a runs folder: its runs (from their config.toml and status.json, in plan order when
//! the sweep wrote its plan), their loss curves and log tails. Works for any folder, whoever
//! fills it.

use super::config::{Kind, RunConfig};
use super::job::JobRecord;
use super::plan::Plan;
use super::status::{RunState, Status};
use crate::train::MetricSplit;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub struct RunView {
    pub id: String,
    pub dir: PathBuf,
    pub name: String,
    pub kind: Kind,
    /// The model key of the paper's tables (`bc`, `det-conv`, ...).
    pub model: String,
    pub dataset: String,
    pub seed: u64,
    pub config: RunConfig,
    pub status: Option<Status>,
    /// The cluster job that executes it, when a launcher submitted one.
    pub job: Option<JobRecord>,
}

impl RunView {
    /// What status.json says (a run whose process died is interrupted), or pending when the
    /// run has not started.
    pub fn state(&self) -> RunState {
        self.status.as_ref().map(|s| s.state_with_job(self.job.as_ref())).unwrap_or(RunState::Pending)
    }
}

/// The runs of a folder, in plan order when the sweep wrote its plan, else by name. Folders
/// whose config.toml cannot be read are left out.
pub fn scan(root: &Path) -> Vec<RunView> {
    let plan = Plan::read(root);
    let dirs: Vec<(String, PathBuf)> = match &plan {
        Some(p) => p.runs.iter().map(|r| (r.id.clone(), root.join(&r.id))).collect(),
        None => std::fs::read_dir(root)
            .map(|it| {
                it.flatten()
                    .map(|e| e.path())
                    .filter(|p| p.join(super::CONFIG).exists())
                    .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), p))
                    .collect()
            })
            .unwrap_or_default(),
    };
    let mut out: Vec<RunView> = dirs
        .into_iter()
        .filter_map(|(id, dir)| {
            let config = RunConfig::read(&dir).ok()?;
            Some(RunView {
                id,
                name: config.name.clone(),
                kind: config.kind(),
                model: config.model.clone(),
                dataset: config.dataset_name.clone(),
                seed: config.seed,
                status: Status::read(&dir),
                job: JobRecord::read(&dir),
                config,
                dir,
            })
        })
        .collect();
    if plan.is_none() {
        out.sort_by(|a, b| a.name.cmp(&b.name).then_with(|| a.id.cmp(&b.id)));
    }
    out
}

/// What a run folder says about a run: its state (a run whose process died is interrupted),
/// or pending when it has not started.
pub fn state_of(root: &Path, id: &str) -> RunState {
    let dir = root.join(id);
    Status::read(&dir).map(|s| s.state_with_job(JobRecord::read(&dir).as_ref())).unwrap_or(RunState::Pending)
}

/// Loss curves of one run: (step, loss) for the train and test splits.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Curves {
    pub train: Vec<(f64, f64)>,
    pub test: Vec<(f64, f64)>,
}

pub fn curves(dir: &Path) -> Curves {
    let mut c = Curves::default();
    for m in super::read_metrics(dir) {
        let point = (m.step as f64, m.loss);
        match m.split {
            MetricSplit::Train => c.train.push(point),
            MetricSplit::Test => c.test.push(point),
        }
    }
    c
}

/// One named term of the held-out rows over steps (e.g. a critic's `expert_top3`).
pub fn test_term(dir: &Path, term: &str) -> Vec<(f64, f64)> {
    super::read_metrics(dir)
        .into_iter()
        .filter(|m| m.split == MetricSplit::Test)
        .filter_map(|m| m.terms.get(term).map(|v| (m.step as f64, *v)))
        .collect()
}

/// The last `n` lines of a run's log.
pub fn log_tail(dir: &Path, n: usize) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join(super::LOG)).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].iter().map(|s| s.to_string()).collect()
}
