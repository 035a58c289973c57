//! From a spec to runs: the grid variants x datasets x seeds, expanded into stages
//! (dataset -> predictor -> critic; dataset -> baseline), each a run identified by the hash
//! of its resolved config. A stage shared by several variants is one run.

use super::spec::{base_eval, base_predictor, base_train, base_trunk, DatasetSource, Parser, SpecError, SweepSpec};
use crate::models::predictor::Architecture;
use crate::models::{PredictorConfig, StateKind};
use crate::rundir::config::{GenerateSpec, RUN_FORMAT_VERSION};
use crate::rundir::{Kind, RunConfig, RunState, Status};
use crate::sim::Preset;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PlannedRun {
    pub id: String,
    pub name: String,
    pub kind: Kind,
    /// The variant(s) and dataset this run serves, for tables and the TUI.
    pub variants: Vec<String>,
    pub dataset: String,
    pub seed: u64,
    pub deps: Vec<String>,
    #[serde(skip)]
    pub config: Option<RunConfig>,
}

/// The plan of a sweep, also written to runs/<sweep>/sweep.json for watchers and reports.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Plan {
    pub name: String,
    pub spec_file: PathBuf,
    pub runs: Vec<PlannedRun>,
}

struct Builder {
    runs: Vec<PlannedRun>,
    index: HashMap<String, usize>,
}

impl Builder {
    /// Adds a run (or notes another variant on an existing one); returns its id.
    fn add(&mut self, cfg: RunConfig, variant: &str, dataset: &str, deps: Vec<String>) -> String {
        let id = cfg.id();
        if let Some(&i) = self.index.get(&id) {
            if !self.runs[i].variants.iter().any(|v| v == variant) {
                self.runs[i].variants.push(variant.to_string());
            }
            return id;
        }
        self.index.insert(id.clone(), self.runs.len());
        self.runs.push(PlannedRun {
            id: id.clone(),
            name: cfg.name.clone(),
            kind: cfg.kind,
            variants: vec![variant.to_string()],
            dataset: dataset.to_string(),
            seed: cfg.seed,
            deps,
            config: Some(cfg),
        });
        id
    }
}

fn base(kind: Kind, name: String, seed: u64) -> RunConfig {
    RunConfig {
        format_version: RUN_FORMAT_VERSION,
        kind,
        name,
        seed,
        dataset: None,
        predictor_run: None,
        generate: None,
        predictor: None,
        trunk: None,
        train: None,
        eval: None,
    }
}

/// Resolves the whole grid; every value error is reported with its position in the spec.
pub fn resolve_all(spec: &SweepSpec, p: &Parser) -> Result<Vec<PlannedRun>, SpecError> {
    let mut b = Builder { runs: Vec::new(), index: HashMap::new() };
    let empty = toml::Table::new();
    let d = |k: &str| spec.defaults.get(k).unwrap_or(&empty);
    for ds in &spec.datasets {
        // The dataset stage (generated) or the folder (imported), and its preset.
        let (dataset_id, dataset_ref, preset) = match &ds.source {
            DatasetSource::Generate { preset, per_class, test_per_class, seed, distractor } => {
                let mut c = base(Kind::Dataset, format!("{}/dataset", ds.name), *seed);
                c.generate = Some(GenerateSpec {
                    preset: *preset,
                    seed: *seed,
                    per_class: *per_class,
                    test_per_class: *test_per_class,
                    distractor: *distractor,
                });
                let id = b.add(c, "dataset", &ds.name, vec![]);
                (Some(id.clone()), PathBuf::from(format!("../{id}/dataset")), *preset)
            }
            DatasetSource::Path(path) => {
                let m = crate::data::format::Manifest::read(path)
                    .map_err(|e| p.err(&["datasets", &ds.name, "path"], format!("{e:#}")))?;
                let preset = Preset::parse(&m.preset).ok_or_else(|| {
                    p.err(
                        &["datasets", &ds.name, "path"],
                        format!("dataset preset `{}` is neither lab nor sim", m.preset),
                    )
                })?;
                let abs = std::fs::canonicalize(path).unwrap_or(path.clone());
                (None, abs, preset)
            }
        };
        let ds_deps: Vec<String> = dataset_id.iter().cloned().collect();
        for v in &spec.variants {
            if v.datasets.as_ref().is_some_and(|only| !only.contains(&ds.name)) {
                continue;
            }
            let vp = |k: &'static str| vec!["variants", v.name.as_str(), k];
            let eval =
                p.resolve(&base_eval(preset), &[(d("eval"), vec!["defaults", "eval"]), (&v.eval, vp("eval"))])?;
            for &seed in &spec.seeds {
                let name = format!("{}/{}/seed{seed}", ds.name, v.name);
                let mut c = base(v.kind, name, seed);
                c.dataset = Some(dataset_ref.clone());
                c.eval = Some(eval.clone());
                let mut deps = ds_deps.clone();
                match v.kind {
                    Kind::Critic | Kind::Predictor => {
                        let pc = p.resolve(
                            &base_predictor(),
                            &[(d("predictor"), vec!["defaults", "predictor"]), (&v.predictor, vp("predictor"))],
                        )?;
                        let (train_table, train_path) = if v.kind == Kind::Critic {
                            (&v.predictor_train, vp("predictor_train"))
                        } else {
                            (&v.train, vp("train"))
                        };
                        let layers =
                            [(d("predictor_train"), vec!["defaults", "predictor_train"]), (train_table, train_path)];
                        let pt = p.resolve(&base_train(Kind::Predictor, preset), &layers)?;
                        // A predictor variant is named after itself; a critic's predictor after its
                        // widths (one predictor can serve several critics).
                        let pname =
                            if v.kind == Kind::Predictor { v.name.clone() } else { format!("predictor-{}", pc.name()) };
                        let mut pcfg = base(Kind::Predictor, format!("{}/{pname}/seed{seed}", ds.name), seed);
                        pcfg.dataset = Some(dataset_ref.clone());
                        pcfg.predictor = Some(pc);
                        pcfg.train = Some(pt);
                        pcfg.eval = Some(eval.clone());
                        let pid = b.add(pcfg, &v.name, &ds.name, ds_deps.clone());
                        if v.kind == Kind::Predictor {
                            continue;
                        }
                        c.predictor_run = Some(PathBuf::from(format!("../{pid}")));
                        c.trunk = Some(p.resolve(
                            &base_trunk(),
                            &[(d("trunk"), vec!["defaults", "trunk"]), (&v.trunk, vp("trunk"))],
                        )?);
                        deps.push(pid);
                    }
                    Kind::Bc | Kind::Handcrafted | Kind::ForwardConsistency => {
                        c.trunk = Some(p.resolve(
                            &base_trunk(),
                            &[(d("trunk"), vec!["defaults", "trunk"]), (&v.trunk, vp("trunk"))],
                        )?);
                        if v.kind == Kind::ForwardConsistency {
                            let det_linear = PredictorConfig::variant(StateKind::Linear, false);
                            c.predictor = Some(p.resolve(&det_linear, &[(&v.predictor, vp("predictor"))])?);
                        }
                    }
                    Kind::Dataset => unreachable!("datasets are not variants"),
                }
                c.train = Some(p.resolve(
                    &base_train(v.kind, preset),
                    &[(d("train"), vec!["defaults", "train"]), (&v.train, vp("train"))],
                )?);
                b.add(c, &v.name, &ds.name, deps);
            }
        }
    }
    Ok(b.runs)
}

/// The plan for `spec`.
pub fn plan(spec: &SweepSpec) -> anyhow::Result<Plan> {
    let runs = spec.with_parser(|p| resolve_all(spec, p))?;
    Ok(Plan { name: spec.name.clone(), spec_file: spec.file.clone(), runs })
}

/// What a run folder says about a run: its state, or pending when it has not started.
pub fn state_of(root: &Path, id: &str) -> RunState {
    Status::read(&root.join(id)).map(|s| s.state).unwrap_or(RunState::Pending)
}

/// A rough cost estimate of a run in seconds on this 2-core machine (rates measured in the
/// ablation sweep's runs at the reference widths; paper-arch from `fisx bench`); labelled
/// an estimate wherever shown.
pub fn estimate_s(r: &PlannedRun) -> f64 {
    let Some(c) = &r.config else { return 0.0 };
    let eval = c.eval.as_ref();
    let trials = eval.map(|e| e.classes.len() * e.trials_per_class + e.distractor_placements).unwrap_or(0) as f64;
    let per_trial_decisions = 20.0;
    match c.kind {
        Kind::Dataset => {
            let g = c.generate.as_ref().unwrap();
            let frames_per = if g.preset == Preset::Lab { 85.0 } else { 310.0 };
            let classes = if g.preset == Preset::Lab { 7.0 } else { 2.0 };
            g.per_class as f64 * classes * frames_per / 2000.0
        }
        Kind::Predictor => {
            let t = c.train.as_ref().unwrap();
            let pc = c.predictor.as_ref().unwrap();
            // Seconds per sequence step at the reference widths (ablation runs, 2 threads);
            // convolution work grows with the square of the width.
            let (per_step, width) = match (pc.arch, pc.state, pc.stochastic) {
                (Architecture::PaperArch, _, _) => (0.25, pc.vgg.width as f64 / 64.0),
                (_, StateKind::Conv, false) => (0.00118, pc.nf as f64 / 16.0),
                (_, StateKind::Conv, true) => (0.00225, pc.nf as f64 / 16.0),
                (_, StateKind::Linear, false) => (0.00146, pc.nf as f64 / 16.0),
                (_, StateKind::Linear, true) => (0.00189, pc.nf as f64 / 16.0),
            };
            let per_seq = per_step * width * width * (t.seq_len as f64 - 1.0);
            t.steps as f64 * t.batch as f64 * per_seq + eval.map(|e| e.ssim_pairs as f64 * 0.002).unwrap_or(0.0)
        }
        Kind::Critic => {
            let t = c.train.as_ref().unwrap();
            t.steps as f64 * (t.batch * t.candidates) as f64 * 0.0009 + trials * per_trial_decisions * 0.02
        }
        Kind::Bc | Kind::Handcrafted => {
            let t = c.train.as_ref().unwrap();
            let k = if c.kind == Kind::Handcrafted { 1.6 } else { 1.0 };
            t.steps as f64 * t.batch as f64 * 0.00067 * k + trials * per_trial_decisions * 0.001
        }
        Kind::ForwardConsistency => {
            let t = c.train.as_ref().unwrap();
            t.steps as f64 * t.batch as f64 * 0.0041 + trials * per_trial_decisions * 0.001
        }
    }
}
