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
//! [launcher]               # optional: where runs execute (see launcher.rs)
//! kind = "local"
//! [variants.stoch-conv]     # a critic on its predictor: stages dataset -> predictor -> critic
//! kind = "critic"
//! predictor = { state = "conv", stochastic = true }
//! predictor_train = { steps = 1500 }
//! train = { steps = 300 }
//! ```
//!
//! Parsing is strict: an unknown key is an error naming file, line and column, with the
//! nearest valid key; nothing is written for a bad spec. Values of the model sections are
//! checked when the plan resolves them (`plan.rs`), at their position in this text.

use super::launcher::LauncherSpec;
use super::parser::{line_col, nearest, Parser, SpecError};
use crate::eval::reference::ReferencePolicy;
use crate::rundir::Kind;
use crate::sim::{ExpertStyle, Preset};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub enum DatasetSource {
    Generate {
        preset: Preset,
        per_class: usize,
        test_per_class: usize,
        seed: u64,
        distractor: bool,
        expert: ExpertStyle,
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
    /// Which reference policy a `reference` variant drives.
    pub policy: Option<ReferencePolicy>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    pub file: PathBuf,
    /// The spec's text, kept so that values resolved later are reported at their position.
    pub text: String,
    pub name: String,
    pub seeds: Vec<u64>,
    pub datasets: Vec<DatasetSpec>,
    pub variants: Vec<VariantSpec>,
    pub defaults: BTreeMap<String, toml::Table>,
    /// Where the runs execute (`[launcher]`; local when absent).
    pub launcher: LauncherSpec,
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
        let p = Parser::new(file, text).map_err(syntax)?;
        let root: toml::Table = toml::from_str(text).map_err(|e| p.err(&[], e.message().to_string()))?;
        p.check_keys(&root, &[], &["name", "description", "seeds", "datasets", "defaults", "variants", "launcher"])?;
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
            p.check_keys(
                t,
                &["datasets", dname],
                &["preset", "trajectories", "test", "seed", "distractor", "expert", "path"],
            )?;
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
                let distractor = match t.get("distractor") {
                    None => false,
                    Some(v) => v.as_bool().ok_or_else(|| {
                        p.err(&["datasets", dname, "distractor"], "`distractor` must be true or false")
                    })?,
                };
                let expert = match t.get("expert") {
                    None => ExpertStyle::default(),
                    Some(v) => v.as_str().and_then(ExpertStyle::parse).ok_or_else(|| {
                        p.err(
                            &["datasets", dname, "expert"],
                            "`expert` must be \"human\" (smooth, the paper's teleoperated demonstrations) or \
                             \"recovering\" (swerves and recoveries)",
                        )
                    })?,
                };
                DatasetSource::Generate {
                    preset,
                    per_class,
                    test_per_class: test,
                    seed: int("seed", 1)? as u64,
                    distractor,
                    expert,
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
        if vt.is_empty() {
            return Err(p.err(&["variants"], "[variants] is empty: name at least one model to train"));
        }
        for (vname, v) in &vt {
            let t = v
                .as_table()
                .ok_or_else(|| p.err(&["variants", vname], format!("[variants.{vname}] must be a table")))?;
            p.check_keys(
                t,
                &["variants", vname],
                &["kind", "predictor", "predictor_train", "trunk", "train", "eval", "datasets", "policy"],
            )?;
            let kind_s = t.get("kind").and_then(|k| k.as_str()).ok_or_else(|| {
                p.err(
                    &["variants", vname],
                    format!(
                        "[variants.{vname}] needs `kind`: critic, bc, handcrafted, forward-consistency or predictor"
                    ),
                )
            })?;
            // Datasets are stages of their own, named in [datasets], not variants.
            let kinds: Vec<&str> = Kind::ALL.iter().filter(|k| **k != Kind::Dataset).map(|k| k.name()).collect();
            let kind = match Kind::parse(kind_s).filter(|k| *k != Kind::Dataset) {
                Some(k) => k,
                None => {
                    let hint = nearest(kind_s, &kinds).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
                    return Err(p.err(&["variants", vname, "kind"], format!("unknown kind `{kind_s}`{hint}")));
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
            let policies: Vec<&str> = ReferencePolicy::ALL.iter().map(|r| r.name()).collect();
            let policy = match (kind, t.get("policy")) {
                (Kind::Reference, Some(toml::Value::String(name))) => {
                    Some(ReferencePolicy::ALL.into_iter().find(|r| r.name() == name).ok_or_else(|| {
                        let hint =
                            nearest(name, &policies).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
                        p.err(&["variants", vname, "policy"], format!("unknown reference policy `{name}`{hint}"))
                    })?)
                }
                (Kind::Reference, _) => {
                    return Err(p.err(
                        &["variants", vname],
                        format!("a reference variant needs `policy`: {}", policies.join(", ")),
                    ))
                }
                (_, Some(_)) => {
                    return Err(p.err(&["variants", vname, "policy"], "`policy` is for `kind = \"reference\"` variants"))
                }
                (_, None) => None,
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
                policy,
            });
        }
        let launcher = match root.get("launcher") {
            None => LauncherSpec::default(),
            Some(toml::Value::Table(t)) => LauncherSpec::parse(&p, Some(t))?,
            Some(_) => return Err(p.err(&["launcher"], "[launcher] must be a table")),
        };
        Ok(SweepSpec {
            file: file.to_path_buf(),
            text: text.to_string(),
            name,
            seeds,
            datasets,
            variants,
            defaults,
            launcher,
        })
    }

    /// A parser over the spec's text, for errors at the position of a key.
    pub fn parser(&self) -> Parser<'_> {
        Parser::new(&self.file, &self.text).expect("the text parsed when the spec was read")
    }
}

/// A sweep name: it names runs/<name>/ and reports/<name>/.
pub fn valid_name(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}
