//! inputs.json: fingerprints of everything a run read, recorded when it starts. A run whose
//! inputs have changed since (a dataset regenerated at the same path, a predictor retrained, a
//! config edited in place) must not be resumed or reused as if they had not.

use super::config::{KindConfig, RunConfig};
use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::Path;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// SHA-256 of the canonical config.toml the run executes.
    pub config: String,
    /// The checksum of the dataset it trains on, from its manifest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dataset: Option<String>,
    /// SHA-256 of the final checkpoint of the predictor run it builds on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predictor: Option<String>,
}

fn sha256_file(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(format!("sha256:{:x}", Sha256::digest(&bytes)))
}

impl Inputs {
    /// The fingerprints of `cfg`'s inputs as they are now, for the run in `dir`. An input
    /// that does not exist yet (a predictor that has not finished) has none.
    pub fn now(dir: &Path, cfg: &RunConfig) -> Inputs {
        let dataset = cfg
            .dataset()
            .and_then(|d| crate::data::format::Manifest::read(&RunConfig::resolve(dir, d)).ok())
            .map(|m| m.checksum);
        let predictor = match &cfg.spec {
            KindConfig::Critic(c) => c
                .predictor_run
                .as_ref()
                .and_then(|p| sha256_file(&super::final_checkpoint(&RunConfig::resolve(dir, p))).ok()),
            _ => None,
        };
        Inputs { config: format!("sha256:{:x}", Sha256::digest(cfg.to_toml().as_bytes())), dataset, predictor }
    }

    pub fn read(dir: &Path) -> Option<Inputs> {
        std::fs::read_to_string(dir.join(super::INPUTS)).ok().and_then(|t| serde_json::from_str(&t).ok())
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        crate::atomic::write_file(&dir.join(super::INPUTS), serde_json::to_string_pretty(self)?.as_bytes())
    }

    /// What differs between the inputs a run recorded (`self`) and `now`, a line each; an
    /// input unknown on either side is not compared.
    pub fn changes(&self, now: &Inputs) -> Vec<String> {
        let mut out = Vec::new();
        if self.config != now.config {
            out.push("its config.toml changed".to_string());
        }
        let mut cmp = |what: &str, a: &Option<String>, b: &Option<String>| {
            if let (Some(a), Some(b)) = (a, b) {
                if a != b {
                    out.push(format!("{what} changed ({} -> {})", short(a), short(b)));
                }
            }
        };
        cmp("its dataset", &self.dataset, &now.dataset);
        cmp("its predictor's checkpoint", &self.predictor, &now.predictor);
        out
    }
}

fn short(h: &str) -> &str {
    let h = h.strip_prefix("sha256:").unwrap_or(h);
    &h[..h.len().min(12)]
}
