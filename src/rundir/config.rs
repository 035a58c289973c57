//! config.toml: everything a run does, fully resolved (no value left to a default that could
//! change between fisx versions), so that its hash identifies the run.
//!
//! ```toml
//! format_version = 3
//! kind = "critic"              # selects the sections below; each kind has exactly its own
//! name = "lab/det-conv/seed1"
//! seed = 1
//! dataset_name = "lab"         # what tables group by (not a path)
//! model = "det-conv"           # the model key of the paper's tables
//! dataset = "../1a2b.../dataset"
//! predictor_run = "../3c4d..."
//! [trunk] ...  [train] ...  [eval] ...
//! ```

use crate::data::generate::GenerateSpec;
use crate::eval::reference::ReferencePolicy;
use crate::eval::EvalConfig;
use crate::models::{PredictorConfig, TrunkConfig};
use crate::train::TrainConfig;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Bumped when the meaning or layout of a resolved config changes; part of every run id.
pub const RUN_FORMAT_VERSION: u32 = 3;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// Generate a dataset into RUN/dataset.
    Dataset,
    /// Train a future image predictor, then measure SSIM of its predictions.
    Predictor,
    /// Train V_hat on a frozen predictor, then run closed-loop trials with both.
    Critic,
    /// Behavioral cloning, then closed-loop trials.
    Bc,
    /// The handcrafted critic Q_hat(I, a), then closed-loop trials.
    Handcrafted,
    /// Forward consistency (goal-conditioned policy plus a Det-Linear forward model).
    ForwardConsistency,
    /// A reference policy (a floor or the privileged ceiling) through the same trials.
    Reference,
}

impl Kind {
    pub const ALL: [Kind; 7] = [
        Kind::Dataset,
        Kind::Predictor,
        Kind::Critic,
        Kind::Bc,
        Kind::Handcrafted,
        Kind::ForwardConsistency,
        Kind::Reference,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Kind::Dataset => "dataset",
            Kind::Predictor => "predictor",
            Kind::Critic => "critic",
            Kind::Bc => "bc",
            Kind::Handcrafted => "handcrafted",
            Kind::ForwardConsistency => "forward-consistency",
            Kind::Reference => "reference",
        }
    }

    pub fn parse(s: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.name() == s)
    }

    /// Kinds that end in closed-loop trials.
    pub fn drives(self) -> bool {
        matches!(self, Kind::Critic | Kind::Bc | Kind::Handcrafted | Kind::ForwardConsistency | Kind::Reference)
    }
}

impl std::fmt::Display for Kind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A dataset run: what `fisx dataset generate` would be asked.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetRun {
    pub generate: GenerateSpec,
}

/// A future image predictor trained on `dataset`, then measured by SSIM.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PredictorRun {
    /// Dataset folder, relative to this run's folder (or absolute).
    pub dataset: PathBuf,
    pub predictor: PredictorConfig,
    pub train: TrainConfig,
    pub eval: EvalConfig,
}

/// The model name, and the sweep's `predictor = { arch = "simulator" }`, of a critic on the
/// simulator's true futures.
pub const SIMULATOR: &str = "simulator";

/// V_hat trained on the futures of the frozen predictor of `predictor_run`, or, without one,
/// on the true futures the simulator renders (`predictor = { arch = "simulator" }`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriticRun {
    pub dataset: PathBuf,
    /// The predictor run this critic builds on, relative to this run's folder; absent for
    /// true futures.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predictor_run: Option<PathBuf>,
    pub trunk: TrunkConfig,
    pub train: TrainConfig,
    pub eval: EvalConfig,
}

/// A policy model on the shared trunk (behavioral cloning, the handcrafted critic).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrunkRun {
    pub dataset: PathBuf,
    pub trunk: TrunkConfig,
    pub train: TrainConfig,
    pub eval: EvalConfig,
}

/// Forward consistency: a goal-conditioned policy and its forward model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForwardConsistencyRun {
    pub dataset: PathBuf,
    /// The forward model's widths (Det-Linear by default).
    pub predictor: PredictorConfig,
    pub trunk: TrunkConfig,
    pub train: TrainConfig,
    pub eval: EvalConfig,
}

/// A reference policy driven through the trials of `dataset`'s preset; nothing is trained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceRun {
    /// The dataset whose preset (and trials) it is compared on.
    pub dataset: PathBuf,
    pub policy: ReferencePolicy,
    pub eval: EvalConfig,
}

/// What a run does, one variant per kind with exactly that kind's sections.
#[derive(Clone, Debug, PartialEq)]
pub enum KindConfig {
    Dataset(DatasetRun),
    Predictor(PredictorRun),
    Critic(CriticRun),
    Bc(TrunkRun),
    Handcrafted(TrunkRun),
    ForwardConsistency(ForwardConsistencyRun),
    Reference(ReferenceRun),
}

impl KindConfig {
    pub fn kind(&self) -> Kind {
        match self {
            KindConfig::Dataset(_) => Kind::Dataset,
            KindConfig::Predictor(_) => Kind::Predictor,
            KindConfig::Critic(_) => Kind::Critic,
            KindConfig::Bc(_) => Kind::Bc,
            KindConfig::Handcrafted(_) => Kind::Handcrafted,
            KindConfig::ForwardConsistency(_) => Kind::ForwardConsistency,
            KindConfig::Reference(_) => Kind::Reference,
        }
    }

    /// The kind's sections as TOML, in their declared order.
    fn to_toml(&self) -> Result<String, toml::ser::Error> {
        match self {
            KindConfig::Dataset(c) => toml::to_string_pretty(c),
            KindConfig::Predictor(c) => toml::to_string_pretty(c),
            KindConfig::Critic(c) => toml::to_string_pretty(c),
            KindConfig::Bc(c) | KindConfig::Handcrafted(c) => toml::to_string_pretty(c),
            KindConfig::ForwardConsistency(c) => toml::to_string_pretty(c),
            KindConfig::Reference(c) => toml::to_string_pretty(c),
        }
    }

    fn from_table(kind: Kind, t: toml::Table) -> Result<KindConfig, toml::de::Error> {
        Ok(match kind {
            Kind::Dataset => KindConfig::Dataset(t.try_into()?),
            Kind::Predictor => KindConfig::Predictor(t.try_into()?),
            Kind::Critic => KindConfig::Critic(t.try_into()?),
            Kind::Bc => KindConfig::Bc(t.try_into()?),
            Kind::Handcrafted => KindConfig::Handcrafted(t.try_into()?),
            Kind::ForwardConsistency => KindConfig::ForwardConsistency(t.try_into()?),
            Kind::Reference => KindConfig::Reference(t.try_into()?),
        })
    }
}

/// A resolved run: the header every kind shares and the kind's own sections.
#[derive(Clone, Debug, PartialEq)]
pub struct RunConfig {
    pub format_version: u32,
    /// Human-readable name, e.g. `lab/stoch-conv/seed1`.
    pub name: String,
    pub seed: u64,
    /// The sweep's name for the dataset this run serves (tables group by it).
    pub dataset_name: String,
    /// The model key of the paper's tables (`bc`, `det-conv`, ...; `dataset` for datasets).
    pub model: String,
    pub spec: KindConfig,
}

/// Why a config.toml cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{path}: {msg}")]
    Invalid { path: PathBuf, msg: String },
    #[error("{path}: format_version {found} is not {RUN_FORMAT_VERSION}; plan the run again with this fisx")]
    Version { path: PathBuf, found: i64 },
}

impl RunConfig {
    pub fn new(name: String, seed: u64, dataset_name: &str, model: &str, spec: KindConfig) -> RunConfig {
        RunConfig {
            format_version: RUN_FORMAT_VERSION,
            name,
            seed,
            dataset_name: dataset_name.into(),
            model: model.into(),
            spec,
        }
    }

    pub fn kind(&self) -> Kind {
        self.spec.kind()
    }

    /// The dataset, evaluation and training sections of the kinds that have them (a dataset
    /// run has none; a reference run trains nothing).
    fn sections(&self) -> Option<(&Path, &EvalConfig, Option<&TrainConfig>)> {
        match &self.spec {
            KindConfig::Dataset(_) => None,
            KindConfig::Predictor(c) => Some((&c.dataset, &c.eval, Some(&c.train))),
            KindConfig::Critic(c) => Some((&c.dataset, &c.eval, Some(&c.train))),
            KindConfig::Bc(c) | KindConfig::Handcrafted(c) => Some((&c.dataset, &c.eval, Some(&c.train))),
            KindConfig::ForwardConsistency(c) => Some((&c.dataset, &c.eval, Some(&c.train))),
            KindConfig::Reference(c) => Some((&c.dataset, &c.eval, None)),
        }
    }

    /// The dataset folder this run reads (none for a dataset run, which writes one).
    pub fn dataset(&self) -> Option<&Path> {
        self.sections().map(|s| s.0)
    }

    pub fn eval(&self) -> Option<&EvalConfig> {
        self.sections().map(|s| s.1)
    }

    pub fn train(&self) -> Option<&TrainConfig> {
        self.sections().and_then(|s| s.2)
    }

    pub fn read(run: &Path) -> Result<RunConfig, ConfigError> {
        let path = run.join(super::CONFIG);
        let text = std::fs::read_to_string(&path).map_err(|source| ConfigError::Read { path: path.clone(), source })?;
        Self::parse(&path, &text)
    }

    /// Parses a config.toml; `path` names it in errors.
    pub fn parse(path: &Path, text: &str) -> Result<RunConfig, ConfigError> {
        let invalid = |msg: String| ConfigError::Invalid { path: path.to_path_buf(), msg };
        let mut t: toml::Table = toml::from_str(text).map_err(|e| invalid(e.to_string()))?;
        let version = t.get("format_version").and_then(|v| v.as_integer()).unwrap_or(0);
        if version != RUN_FORMAT_VERSION as i64 {
            return Err(ConfigError::Version { path: path.to_path_buf(), found: version });
        }
        let mut take_str = |k: &str| -> Result<String, ConfigError> {
            match t.remove(k) {
                Some(toml::Value::String(s)) => Ok(s),
                _ => Err(invalid(format!("`{k}` must be a string"))),
            }
        };
        let kind_s = take_str("kind")?;
        let kind = Kind::parse(&kind_s).ok_or_else(|| invalid(format!("unknown kind `{kind_s}`")))?;
        let name = take_str("name")?;
        let dataset_name = take_str("dataset_name")?;
        let model = take_str("model")?;
        let seed = match t.remove("seed") {
            Some(toml::Value::Integer(i)) if i >= 0 => i as u64,
            _ => return Err(invalid("`seed` must be a non-negative integer".into())),
        };
        t.remove("format_version");
        let spec = KindConfig::from_table(kind, t).map_err(|e| invalid(format!("a {kind} run: {}", e.message())))?;
        Ok(RunConfig { format_version: RUN_FORMAT_VERSION, name, seed, dataset_name, model, spec })
    }

    /// The canonical TOML: the header, then the kind's sections in their declared order.
    pub fn to_toml(&self) -> String {
        #[derive(Serialize)]
        struct Header<'a> {
            format_version: u32,
            kind: Kind,
            name: &'a str,
            seed: u64,
            dataset_name: &'a str,
            model: &'a str,
        }
        let header = Header {
            format_version: self.format_version,
            kind: self.kind(),
            name: &self.name,
            seed: self.seed,
            dataset_name: &self.dataset_name,
            model: &self.model,
        };
        let mut doc = toml::to_string(&header).expect("run headers serialise");
        doc.push_str(&self.spec.to_toml().expect("run configs serialise"));
        doc
    }

    /// The run id: the first 12 hex digits of SHA-256 over the format version and the
    /// canonical TOML of the resolved config.
    pub fn id(&self) -> String {
        let mut h = Sha256::new();
        h.update(format!("fisx-run-v{RUN_FORMAT_VERSION}\n").as_bytes());
        h.update(self.to_toml().as_bytes());
        format!("{:x}", h.finalize())[..12].to_string()
    }

    /// Resolves a path from the config against the run folder.
    pub fn resolve(run: &Path, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            run.join(p)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::Preset;

    fn bc() -> RunConfig {
        let spec = KindConfig::Bc(TrunkRun {
            dataset: "../d/dataset".into(),
            trunk: TrunkConfig::default(),
            train: TrainConfig::paper(Preset::Lab),
            eval: EvalConfig::paper(Preset::Lab),
        });
        RunConfig::new("lab/bc/seed1".into(), 1, "lab", "bc", spec)
    }

    #[test]
    fn toml_round_trips_and_the_id_is_stable() {
        let c = bc();
        let text = c.to_toml();
        assert!(text.starts_with("format_version = 3\nkind = \"bc\"\n"), "{text}");
        let back = RunConfig::parse(Path::new("config.toml"), &text).unwrap();
        assert_eq!(back, c);
        assert_eq!(back.id(), c.id());
    }

    #[test]
    fn a_section_of_another_kind_is_refused() {
        let text = bc().to_toml() + "predictor_run = \"../p\"\n";
        let e = RunConfig::parse(Path::new("x/config.toml"), &text).unwrap_err().to_string();
        assert!(e.contains("x/config.toml") && e.contains("predictor_run"), "{e}");
    }

    #[test]
    fn an_old_format_says_to_plan_again() {
        let text = bc().to_toml().replacen("format_version = 3", "format_version = 2", 1);
        let e = RunConfig::parse(Path::new("config.toml"), &text).unwrap_err().to_string();
        assert!(e.contains("format_version 2 is not 3"), "{e}");
    }
}
