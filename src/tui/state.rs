//! What the dashboard shows, read from a runs folder only (status.json, metrics.jsonl,
//! log.txt of each run, and the sweep's plan when present), so it works for any folder,
//! whoever fills it.

use crate::rundir::{self, RunConfig, Status};
use crate::sweep::runner::PLAN_FILE;
use crate::sweep::Plan;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub struct RunView {
    pub id: String,
    pub dir: PathBuf,
    pub name: String,
    pub kind: String,
    pub model: String,
    pub dataset: String,
    pub seed: u64,
    pub status: Option<Status>,
}

/// The runs of a folder, in plan order when the sweep wrote its plan, else by name.
pub fn scan(root: &Path) -> Vec<RunView> {
    let plan: Option<Plan> =
        std::fs::read_to_string(root.join(PLAN_FILE)).ok().and_then(|t| serde_json::from_str(&t).ok());
    let mut dirs: Vec<(String, PathBuf)> = match &plan {
        Some(p) => p.runs.iter().map(|r| (r.id.clone(), root.join(&r.id))).collect(),
        None => std::fs::read_dir(root)
            .map(|it| {
                it.flatten()
                    .map(|e| e.path())
                    .filter(|p| p.join(rundir::CONFIG).exists())
                    .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), p))
                    .collect()
            })
            .unwrap_or_default(),
    };
    if plan.is_none() {
        dirs.sort();
    }
    let mut out: Vec<RunView> = dirs
        .into_iter()
        .filter_map(|(id, dir)| {
            let cfg = RunConfig::read(&dir).ok()?;
            let mut parts = cfg.name.splitn(3, '/');
            let dataset = parts.next().unwrap_or("").to_string();
            let model = parts.next().unwrap_or("").to_string();
            Some(RunView {
                id,
                name: cfg.name.clone(),
                kind: cfg.kind.name().into(),
                model,
                dataset,
                seed: cfg.seed,
                status: Status::read(&dir),
                dir,
            })
        })
        .collect();
    if plan.is_none() {
        out.sort_by(|a, b| a.name.cmp(&b.name));
    }
    out
}

/// Loss curves of one run: (step, loss) for the train and test splits.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Curves {
    pub train: Vec<(f64, f64)>,
    pub test: Vec<(f64, f64)>,
}

pub fn curves(dir: &Path) -> Curves {
    let mut c = Curves::default();
    for m in rundir::read_metrics(dir) {
        let (Some(step), Some(loss)) = (m["step"].as_f64(), m["loss"].as_f64()) else { continue };
        match m["split"].as_str() {
            Some("train") => c.train.push((step, loss)),
            Some("test") => c.test.push((step, loss)),
            _ => {}
        }
    }
    c
}

/// The last `n` lines of a run's log.
pub fn log_tail(dir: &Path, n: usize) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join(rundir::LOG)).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].iter().map(|s| s.to_string()).collect()
}
