//! Positions in a TOML text and strict, layered resolution of config tables against it: the
//! machinery behind every spec error's `file:line:col` and its "did you mean" hint.

use serde::de::DeserializeOwned;
use serde::Serialize;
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

/// Line and column (1-based) of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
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
    /// Parses `text` (read from `file`) for its spans.
    pub fn new(file: &Path, text: &'t str) -> Result<Parser<'t>, toml_edit::TomlError> {
        let doc = toml_edit::ImDocument::parse(text)?;
        Ok(Parser { file: file.to_path_buf(), spans: Spans { text, doc } })
    }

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
        self.resolve_with(base, layers, &[])
    }

    /// [`Self::resolve`] for a struct with `optional` fields that it writes only when they
    /// differ from their default (so `base` does not show them as keys).
    pub fn resolve_with<T: Serialize + DeserializeOwned>(
        &self,
        base: &T,
        layers: &[(&toml::Table, Vec<&str>)],
        optional: &[&str],
    ) -> Result<T, SpecError> {
        let keys = keys_of(base);
        let mut valid: Vec<&str> = keys.iter().map(String::as_str).collect();
        valid.extend(optional.iter().filter(|k| !keys.iter().any(|have| have == *k)));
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
