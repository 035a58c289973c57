//! The sweep TOML: datasets, variants, seeds, budgets and evaluation settings.
//!
//! ```toml
//! name = "ablation"
//! seeds = [1]
//! [datasets.lab]            # a preset with sizes, or `path = "..."` for an imported dataset
//! preset = "lab"
//! trajectories = 12
//! [defaults.train]          # merged into every variant (under the variant's own values)
//! batch = 32
//! [variants.stoch-conv]     # a critic on its predictor: stages dataset -> predictor -> critic
//! kind = "critic"
//! predictor = { state = "conv", stochastic = true }
//! predictor_train = { steps = 1500 }
//! train = { steps = 300 }
//! ```
//!
//! Parsing is strict: an unknown key is an error naming file, line and column, with the
//! nearest valid key; nothing is written for a bad spec.

use crate::eval::EvalConfig;
use crate::models::{PredictorConfig, TrunkConfig};
use crate::rundir::Kind;
use crate::sim::Preset;
use crate::train::TrainConfig;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A spec error: where and what.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError {
    pub file: PathBuf,
    pub line: usize,
    pub col: usize,
    pub msg: String,
}

impl std::fmt::Display for SpecError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}: {}", self.file.display(), self.line, self.col, self.msg)
    }
}

impl std::error::Error for SpecError {}

#[derive(Clone, Debug, PartialEq)]
pub enum DatasetSource {
    Generate {
        preset: Preset,
        per_class: usize,
        test_per_class: usize,
        seed: u64,
        distractor: bool,
    },
    /// An existing dataset folder (e.g. imported), relative to the spec file.
    Path(PathBuf),
}

#[derive(Clone, Debug, PartialEq)]
pub struct DatasetSpec {
    pub name: String,
    pub source: DatasetSource,
}

/// One model of the study with its options as raw tables, resolved per dataset later (the
/// paper's defaults depend on the preset).
#[derive(Clone, Debug, PartialEq)]
pub struct VariantSpec {
    pub name: String,
    pub kind: Kind,
    /// Predictor widths: of the critic's predictor, or the forward-consistency forward model.
    pub predictor: toml::Table,
    /// Training of the critic's predictor.
    pub predictor_train: toml::Table,
    pub trunk: toml::Table,
    pub train: toml::Table,
    pub eval: toml::Table,
    /// Restricts the variant to these datasets (default: all).
    pub datasets: Option<Vec<String>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    pub file: PathBuf,
    pub name: String,
    pub seeds: Vec<u64>,
    pub datasets: Vec<DatasetSpec>,
    pub variants: Vec<VariantSpec>,
    pub defaults: BTreeMap<String, toml::Table>,
}

/// Line and column (1-based) of a byte offset.
fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map(|l| l.chars().count()).unwrap_or(0) + 1;
    (line, col)
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            cur.push((prev[j + 1] + 1).min(cur[j] + 1).min(prev[j] + usize::from(ca != *cb)));
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The valid key nearest to `key`, if it is close enough to be a typo.
pub fn nearest<'a>(key: &str, valid: &[&'a str]) -> Option<&'a str> {
    valid
        .iter()
        .map(|v| {
            // A key that is the start of a valid one (`trials` for `trials_per_class`) is close.
            let d = if v.starts_with(key) && key.len() >= 3 { 1 } else { levenshtein(key, v) };
            (d, *v)
        })
        .filter(|(d, _)| *d <= 3.max(key.len() / 3))
        .min()
        .map(|(_, v)| v)
}

/// Spans of the document, for error positions.
struct Spans<'t> {
    text: &'t str,
    doc: toml_edit::ImDocument<&'t str>,
}

impl Spans<'_> {
    /// Position of the key at `path` (or of the nearest enclosing key that exists).
    fn pos(&self, path: &[&str]) -> (usize, usize) {
        let mut table: &dyn toml_edit::TableLike = self.doc.as_table();
        let mut best = 0;
        for k in path {
            let Some((key, item)) = table.get_key_value(k) else { break };
            if let Some(s) = key.span() {
                best = s.start;
            }
            match item.as_table_like() {
                Some(t) => table = t,
                None => break,
            }
        }
        line_col(self.text, best)
    }
}

/// The field names of a config struct, read off its serialised default.
fn keys_of<T: Serialize>(v: &T) -> Vec<String> {
    match toml::Table::try_from(v) {
        Ok(t) => t.keys().cloned().collect(),
        Err(_) => Vec::new(),
    }
}

pub struct Parser<'t> {
    file: PathBuf,
    spans: Spans<'t>,
}

impl<'t> Parser<'t> {
    pub fn err(&self, path: &[&str], msg: impl Into<String>) -> SpecError {
        let (line, col) = self.spans.pos(path);
        SpecError { file: self.file.clone(), line, col, msg: msg.into() }
    }

    /// Checks that `table` (at `path`) has only `valid` keys.
    pub fn check_keys(&self, table: &toml::Table, path: &[&str], valid: &[&str]) -> Result<(), SpecError> {
        for k in table.keys() {
            if !valid.contains(&k.as_str()) {
                let mut p: Vec<&str> = path.to_vec();
                p.push(k);
                let where_ =
                    if path.is_empty() { "at the top level".to_string() } else { format!("in [{}]", path.join(".")) };
                let hint = match nearest(k, valid) {
                    Some(n) => format!("; did you mean `{n}`?"),
                    None => format!(
                        "; valid keys are {}",
                        valid.iter().map(|v| format!("`{v}`")).collect::<Vec<_>>().join(", ")
                    ),
                };
                return Err(self.err(&p, format!("unknown key `{k}` {where_}{hint}")));
            }
        }
        Ok(())
    }

    /// Overlays `layers` (lowest first) on `base` and deserialises the result, checking every
    /// layer's keys against the struct's fields. `paths[i]` locates layer i in the file.
    pub fn resolve<T: Serialize + DeserializeOwned>(
        &self,
        base: &T,
        layers: &[(&toml::Table, Vec<&str>)],
    ) -> Result<T, SpecError> {
        let keys = keys_of(base);
        let valid: Vec<&str> = keys.iter().map(String::as_str).collect();
        let mut merged = toml::Table::try_from(base).map_err(|e| self.err(&[], format!("internal: {e}")))?;
        for (layer, path) in layers {
            self.check_keys(layer, path, &valid)?;
            for (k, v) in layer.iter() {
                merge(&mut merged, k, v.clone());
            }
        }
        merged.try_into::<T>().map_err(|e| {
            // Point at the first layer key that the message names, else at the innermost layer.
            let msg = e.to_string().trim().to_string();
            let at = layers.iter().rev().find_map(|(l, p)| {
                l.keys()
                    .find(|k| msg.contains(&format!("`{k}`")) || msg.contains(k.as_str()))
                    .map(|k| (p.clone(), k.clone()))
            });
            match at {
                Some((mut p, k)) => {
                    let k2 = k.clone();
                    p.push(&k2);
                    self.err(&p, format!("bad value for `{k}`: {msg}"))
                }
                None => self.err(layers.last().map(|l| l.1.as_slice()).unwrap_or(&[]), msg),
            }
        })
    }
}

/// Sets `k` to `v`, merging nested tables key by key.
fn merge(t: &mut toml::Table, k: &str, v: toml::Value) {
    match (t.get_mut(k), v) {
        (Some(toml::Value::Table(dst)), toml::Value::Table(src)) => {
            for (k2, v2) in src {
                merge(dst, &k2, v2);
            }
        }
        (_, v) => {
            t.insert(k.to_string(), v);
        }
    }
}

fn table_at(t: &toml::Table, key: &str) -> Option<toml::Table> {
    t.get(key).and_then(|v| v.as_table()).cloned()
}

impl SweepSpec {
    pub fn read(path: &Path) -> anyhow::Result<SweepSpec> {
        let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("cannot read {}: {e}", path.display()))?;
        Ok(Self::parse(path, &text)?)
    }

    pub fn parse(file: &Path, text: &str) -> Result<SweepSpec, SpecError> {
        let syntax = |e: toml_edit::TomlError| {
            let (line, col) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
            SpecError { file: file.to_path_buf(), line, col, msg: e.message().to_string() }
        };
        let doc = toml_edit::ImDocument::parse(text).map_err(syntax)?;
        let p = Parser { file: file.to_path_buf(), spans: Spans { text, doc } };
        let root: toml::Table = toml::from_str(text).map_err(|e| p.err(&[], e.message().to_string()))?;
        p.check_keys(&root, &[], &["name", "description", "seeds", "datasets", "defaults", "variants"])?;
        let name = match root.get("name") {
            Some(toml::Value::String(s)) if valid_name(s) => s.clone(),
            Some(_) => return Err(p.err(&["name"], "`name` must be a string of letters, digits, `-` and `_`")),
            None => return Err(p.err(&[], "missing `name`: every sweep is named (its runs go to runs/<name>/)")),
        };
        let seeds = match root.get("seeds") {
            None => vec![1],
            Some(toml::Value::Array(a)) if !a.is_empty() => a
                .iter()
                .map(|v| v.as_integer().filter(|i| *i >= 0).map(|i| i as u64))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| p.err(&["seeds"], "`seeds` must be a list of non-negative integers"))?,
            Some(_) => return Err(p.err(&["seeds"], "`seeds` must be a non-empty list of integers")),
        };
        let dir = file.parent().unwrap_or(Path::new("."));
        let mut datasets = Vec::new();
        let ds_table =
            table_at(&root, "datasets").ok_or_else(|| p.err(&[], "missing [datasets]: name at least one dataset"))?;
        for (dname, v) in &ds_table {
            let t = v
                .as_table()
                .ok_or_else(|| p.err(&["datasets", dname], format!("[datasets.{dname}] must be a table")))?;
            p.check_keys(t, &["datasets", dname], &["preset", "trajectories", "test", "seed", "distractor", "path"])?;
            let source = if let Some(path) = t.get("path") {
                let s = path.as_str().ok_or_else(|| p.err(&["datasets", dname, "path"], "`path` must be a string"))?;
                DatasetSource::Path(dir.join(s))
            } else {
                let preset_s = t.get("preset").and_then(|v| v.as_str()).ok_or_else(|| {
                    p.err(
                        &["datasets", dname],
                        format!("[datasets.{dname}] needs `preset = \"lab\"` or `\"sim\"`, or a `path`"),
                    )
                })?;
                let preset = Preset::parse(preset_s).ok_or_else(|| {
                    p.err(&["datasets", dname, "preset"], format!("unknown preset `{preset_s}`; use `lab` or `sim`"))
                })?;
                let defaults = crate::data::generate::GenerateOptions::paper_defaults(preset);
                let int = |k: &str, d: usize| -> Result<usize, SpecError> {
                    match t.get(k) {
                        None => Ok(d),
                        Some(v) => v.as_integer().filter(|i| *i >= 0).map(|i| i as usize).ok_or_else(|| {
                            p.err(&["datasets", dname, k], format!("`{k}` must be a non-negative integer"))
                        }),
                    }
                };
                let per_class = int("trajectories", defaults.per_class)?;
                let test = int("test", defaults.test_per_class.min(per_class.saturating_sub(1)).max(1))?;
                if per_class < 2 || test >= per_class {
                    return Err(p.err(
                        &["datasets", dname],
                        "need at least 2 trajectories per class and fewer test than trajectories",
                    ));
                }
                let distractor = t.get("distractor").map(|v| v.as_bool().unwrap_or(false)).unwrap_or(false);
                DatasetSource::Generate {
                    preset,
                    per_class,
                    test_per_class: test,
                    seed: int("seed", 1)? as u64,
                    distractor,
                }
            };
            datasets.push(DatasetSpec { name: dname.clone(), source });
        }
        let mut defaults = BTreeMap::new();
        if let Some(d) = table_at(&root, "defaults") {
            p.check_keys(&d, &["defaults"], &["train", "predictor_train", "eval", "trunk", "predictor"])?;
            for (k, v) in d {
                let t = v
                    .as_table()
                    .cloned()
                    .ok_or_else(|| p.err(&["defaults", &k], format!("[defaults.{k}] must be a table")))?;
                defaults.insert(k, t);
            }
        }
        let mut variants = Vec::new();
        let vt =
            table_at(&root, "variants").ok_or_else(|| p.err(&[], "missing [variants]: name at least one model"))?;
        for (vname, v) in &vt {
            let t = v
                .as_table()
                .ok_or_else(|| p.err(&["variants", vname], format!("[variants.{vname}] must be a table")))?;
            p.check_keys(
                t,
                &["variants", vname],
                &["kind", "predictor", "predictor_train", "trunk", "train", "eval", "datasets"],
            )?;
            let kind_s = t.get("kind").and_then(|k| k.as_str()).ok_or_else(|| {
                p.err(
                    &["variants", vname],
                    format!(
                        "[variants.{vname}] needs `kind`: critic, bc, handcrafted, forward-consistency or predictor"
                    ),
                )
            })?;
            let kinds = ["critic", "bc", "handcrafted", "forward-consistency", "predictor"];
            let kind = match kind_s {
                "critic" => Kind::Critic,
                "bc" => Kind::Bc,
                "handcrafted" => Kind::Handcrafted,
                "forward-consistency" => Kind::ForwardConsistency,
                "predictor" => Kind::Predictor,
                other => {
                    let hint = nearest(other, &kinds).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
                    return Err(p.err(&["variants", vname, "kind"], format!("unknown kind `{other}`{hint}")));
                }
            };
            let sub = |k: &str| -> Result<toml::Table, SpecError> {
                match t.get(k) {
                    None => Ok(toml::Table::new()),
                    Some(toml::Value::Table(x)) => Ok(x.clone()),
                    Some(_) => Err(p.err(&["variants", vname, k], format!("`{k}` must be a table"))),
                }
            };
            let only = match t.get("datasets") {
                None => None,
                Some(toml::Value::Array(a)) => {
                    let names: Option<Vec<String>> = a.iter().map(|v| v.as_str().map(String::from)).collect();
                    let names = names
                        .ok_or_else(|| p.err(&["variants", vname, "datasets"], "`datasets` must list dataset names"))?;
                    for n in &names {
                        if !datasets.iter().any(|d| &d.name == n) {
                            return Err(p.err(
                                &["variants", vname, "datasets"],
                                format!("no dataset named `{n}` in [datasets]"),
                            ));
                        }
                    }
                    Some(names)
                }
                Some(_) => return Err(p.err(&["variants", vname, "datasets"], "`datasets` must be a list")),
            };
            variants.push(VariantSpec {
                name: vname.clone(),
                kind,
                predictor: sub("predictor")?,
                predictor_train: sub("predictor_train")?,
                trunk: sub("trunk")?,
                train: sub("train")?,
                eval: sub("eval")?,
                datasets: only,
            });
        }
        let spec = SweepSpec { file: file.to_path_buf(), name, seeds, datasets, variants, defaults };
        // Resolve everything once so that every value error surfaces now, with its position.
        super::plan::resolve_all(&spec, &p)?;
        Ok(spec)
    }

    /// Re-parses for resolution (the parser holds the spans for error positions).
    pub fn with_parser<R>(&self, f: impl FnOnce(&Parser) -> Result<R, SpecError>) -> Result<R, SpecError> {
        let text = std::fs::read_to_string(&self.file).map_err(|e| SpecError {
            file: self.file.clone(),
            line: 1,
            col: 1,
            msg: format!("cannot read: {e}"),
        })?;
        let doc = toml_edit::ImDocument::parse(text.as_str()).map_err(|e| SpecError {
            file: self.file.clone(),
            line: 1,
            col: 1,
            msg: e.message().to_string(),
        })?;
        let p = Parser { file: self.file.clone(), spans: Spans { text: &text, doc } };
        f(&p)
    }
}

fn valid_name(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// The defaults every resolution starts from, per kind and preset.
pub fn base_train(kind: Kind, preset: Preset) -> TrainConfig {
    TrainConfig::paper(kind, preset)
}
pub fn base_eval(preset: Preset) -> EvalConfig {
    EvalConfig::paper(preset)
}
pub fn base_trunk() -> TrunkConfig {
    TrunkConfig::default()
}
pub fn base_predictor() -> PredictorConfig {
    PredictorConfig::default()
}
