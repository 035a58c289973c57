//! config.toml: everything a run does, fully resolved (no value left to a default that could
//! change between fisx versions), so that its hash identifies the run.

use crate::eval::EvalConfig;
use crate::models::{PredictorConfig, TrunkConfig};
use crate::sim::Preset;
use crate::train::TrainConfig;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Bumped when the meaning of a resolved config changes; part of every run id.
pub const RUN_FORMAT_VERSION: u32 = 1;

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
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Dataset => "dataset",
            Kind::Predictor => "predictor",
            Kind::Critic => "critic",
            Kind::Bc => "bc",
            Kind::Handcrafted => "handcrafted",
            Kind::ForwardConsistency => "forward-consistency",
        }
    }
}

/// What `fisx dataset generate` would be asked.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateSpec {
    pub preset: Preset,
    pub seed: u64,
    pub per_class: usize,
    pub test_per_class: usize,
    pub distractor: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    pub format_version: u32,
    pub kind: Kind,
    /// Human-readable name, e.g. `lab/stoch-conv/seed1`.
    pub name: String,
    pub seed: u64,
    /// Dataset folder, relative to this run's folder (or absolute).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dataset: Option<PathBuf>,
    /// The predictor run a critic builds on, relative to this run's folder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predictor_run: Option<PathBuf>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generate: Option<GenerateSpec>,
    /// The predictor's widths (kind predictor; the forward model of forward-consistency).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predictor: Option<PredictorConfig>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trunk: Option<TrunkConfig>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub train: Option<TrainConfig>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eval: Option<EvalConfig>,
}

impl RunConfig {
    pub fn read(run: &Path) -> Result<RunConfig> {
        let path = run.join(super::CONFIG);
        let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
        let c: RunConfig = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        if c.format_version != RUN_FORMAT_VERSION {
            bail!(
                "{}: format_version {} is not {RUN_FORMAT_VERSION}; re-plan the run",
                path.display(),
                c.format_version
            );
        }
        c.validate().with_context(|| format!("{} is incomplete", path.display()))?;
        Ok(c)
    }

    /// Every kind's required sections are present.
    pub fn validate(&self) -> Result<()> {
        let need = |present: bool, key: &str| -> Result<()> {
            if present {
                Ok(())
            } else {
                bail!("a {} run needs `{key}`", self.kind.name())
            }
        };
        if self.kind == Kind::Dataset {
            return need(self.generate.is_some(), "[generate]");
        }
        // Every model trains on a dataset and is evaluated.
        need(self.dataset.is_some(), "dataset")?;
        need(self.train.is_some(), "[train]")?;
        need(self.eval.is_some(), "[eval]")?;
        if matches!(self.kind, Kind::Predictor | Kind::ForwardConsistency) {
            need(self.predictor.is_some(), "[predictor]")?;
        }
        if self.kind != Kind::Predictor {
            need(self.trunk.is_some(), "[trunk]")?;
        }
        if self.kind == Kind::Critic {
            need(self.predictor_run.is_some(), "predictor_run")?;
        }
        Ok(())
    }

    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("run configs serialise")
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
