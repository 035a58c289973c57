//! Checkpoints: the parameter store (and optimiser state) as named safetensors, written
//! atomically; loading checks every name and shape and says what does not match.

use super::adam::Adam;
use super::params::ParamStore;
use super::tensor::*;
use crate::atomic;
use anyhow::{bail, Context, Result};
use safetensors::tensor::{Dtype, TensorView};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

fn to_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Writes the store, Adam's moments (`adam.m.<name>`, `adam.v.<name>`) and `meta` (string
/// pairs, e.g. the training step) to `path`.
pub fn save(path: &Path, ps: &ParamStore, adam: Option<&Adam>, meta: &HashMap<String, String>) -> Result<()> {
    let mut blobs: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
    for (i, e) in ps.entries().iter().enumerate() {
        let shape = dims(&e.tensor).to_vec();
        blobs.push((e.name.clone(), shape.clone(), to_bytes(data(&e.tensor))));
        if let Some(a) = adam {
            if a.m.get(i).is_some_and(|m| !m.is_empty()) {
                blobs.push((format!("adam.m.{}", e.name), shape.clone(), to_bytes(&a.m[i])));
                blobs.push((format!("adam.v.{}", e.name), shape, to_bytes(&a.v[i])));
            }
        }
    }
    let mut meta: BTreeMap<String, String> = meta.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    if let Some(a) = adam {
        meta.insert("adam.step".into(), a.step.to_string());
        meta.insert("adam.lr".into(), a.lr.to_string());
    }
    let views: Vec<(String, TensorView)> = blobs
        .iter()
        .map(|(n, s, b)| Ok((n.clone(), TensorView::new(Dtype::F32, s.clone(), b)?)))
        .collect::<Result<_, safetensors::SafeTensorError>>()?;
    let bytes = with_metadata(safetensors::serialize(views, &None)?, &meta)?;
    atomic::write_file(path, &bytes)
}

/// A serialised safetensors file (written without metadata) with `meta` in its header, keys
/// in order. safetensors writes its metadata from a HashMap, in an order that changes from one
/// process to the next, so the same checkpoint differed byte for byte between two runs.
fn with_metadata(bytes: Vec<u8>, meta: &BTreeMap<String, String>) -> Result<Vec<u8>> {
    let len = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) as usize;
    let header = std::str::from_utf8(&bytes[8..8 + len]).context("safetensors header is not UTF-8")?;
    let Some(rest) = header.trim_end().strip_prefix('{') else { bail!("safetensors header is not an object") };
    let sep = if rest.trim_start().starts_with('}') { "" } else { "," };
    let mut out = format!(r#"{{"__metadata__":{}{sep}{rest}"#, serde_json::to_string(meta)?).into_bytes();
    // The data starts 8-aligned, as safetensors pads it.
    out.resize(out.len().next_multiple_of(8), b' ');
    let mut file = Vec::with_capacity(8 + out.len() + bytes.len() - 8 - len);
    file.extend_from_slice(&(out.len() as u64).to_le_bytes());
    file.extend_from_slice(&out);
    file.extend_from_slice(&bytes[8 + len..]);
    Ok(file)
}

/// Loads `path` into `ps` (every store tensor must be present with its shape) and, when given,
/// Adam's state. Returns the metadata.
pub fn load(path: &Path, ps: &mut ParamStore, adam: Option<&mut Adam>) -> Result<HashMap<String, String>> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read checkpoint {}", path.display()))?;
    let st = safetensors::SafeTensors::deserialize(&bytes)
        .map_err(|e| anyhow::anyhow!("{}: not a safetensors checkpoint ({e:?})", path.display()))?;
    let (_, header) = safetensors::SafeTensors::read_metadata(&bytes)
        .map_err(|e| anyhow::anyhow!("{}: unreadable header ({e:?})", path.display()))?;
    let meta = header.metadata().clone().unwrap_or_default();
    let mut problems = Vec::new();
    let mut values: Vec<Option<Vec<f32>>> = Vec::new();
    for e in ps.entries() {
        let want = dims(&e.tensor).to_vec();
        match st.tensor(&e.name) {
            Ok(t) if t.dtype() != Dtype::F32 => {
                problems.push(format!("{}: dtype {:?}, expected F32", e.name, t.dtype()))
            }
            Ok(t) if t.shape() != want.as_slice() => {
                problems.push(format!("{}: shape {:?} in the checkpoint, the model has {:?}", e.name, t.shape(), want))
            }
            Ok(t) => {
                values.push(Some(
                    t.data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect(),
                ));
                continue;
            }
            Err(_) => problems.push(format!("{}: missing from the checkpoint", e.name)),
        }
        values.push(None);
    }
    let known: std::collections::HashSet<&str> = ps.entries().iter().map(|e| e.name.as_str()).collect();
    for name in st.names() {
        if !name.starts_with("adam.") && !known.contains(name.as_str()) {
            problems.push(format!("{name}: in the checkpoint but not in the model"));
        }
    }
    if !problems.is_empty() {
        problems.sort();
        bail!(
            "{} does not match the model ({} problem{}):\n  {}",
            path.display(),
            problems.len(),
            if problems.len() == 1 { "" } else { "s" },
            problems.join("\n  ")
        );
    }
    for (e, v) in ps.entries_mut().iter_mut().zip(values) {
        data_mut(&mut e.tensor).copy_from_slice(&v.unwrap());
    }
    if let Some(a) = adam {
        let n = ps.entries().len();
        a.m = vec![Vec::new(); n];
        a.v = vec![Vec::new(); n];
        for (i, e) in ps.entries().iter().enumerate() {
            let read = |name: String| -> Option<Vec<f32>> {
                st.tensor(&name)
                    .ok()
                    .map(|t| t.data().chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
            };
            if let (Some(m), Some(v)) = (read(format!("adam.m.{}", e.name)), read(format!("adam.v.{}", e.name))) {
                a.m[i] = m;
                a.v[i] = v;
            }
        }
        a.step = meta.get("adam.step").and_then(|s| s.parse().ok()).unwrap_or(0);
    }
    Ok(meta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::act::Act;
    use crate::nn::layers::{ConvBn, Linear, Mode};
    use crate::nn::ops;
    use crate::nn::params::ParamStore;
    use dfdx::prelude::*;

    fn model(seed: u64) -> (ParamStore, ConvBn, Linear) {
        let mut ps = ParamStore::new(seed);
        let c = ConvBn::down(&mut ps.scope("c"), 3, 4);
        let l = Linear::new(&mut ps.scope("l"), 4 * 4 * 4, 2);
        (ps, c, l)
    }

    fn run(ps: &mut ParamStore, c: &ConvBn, l: &Linear, x: &T4) -> Vec<f32> {
        let h = c.forward(ps, x.clone(), Mode::Eval);
        l.forward(ps, ops::flatten(h), Act::Tanh).as_vec()
    }

    #[test]
    fn round_trip_gives_identical_outputs() {
        let d = tempfile::tempdir().unwrap();
        let (mut a, c, l) = model(1);
        let x = tensor(a.device(), (0..3 * 2 * 64).map(|i| (i as f32 * 0.1).sin()).collect(), [3, 2, 8, 8]);
        // A train-mode pass moves the running statistics, which must be saved too.
        let _ = c.forward(&mut a, x.clone().leaky_traced(), Mode::Train);
        let mut adam = Adam::new(1e-3);
        adam.step = 7;
        let meta = HashMap::from([("step".to_string(), "42".to_string())]);
        let path = d.path().join("ck.safetensors");
        save(&path, &a, Some(&adam), &meta).unwrap();
        let (mut b, c2, l2) = model(2);
        assert_ne!(run(&mut a, &c, &l, &x), run(&mut b, &c2, &l2, &x));
        let mut adam2 = Adam::new(1e-3);
        let got = load(&path, &mut b, Some(&mut adam2)).unwrap();
        assert_eq!(got.get("step").map(String::as_str), Some("42"));
        assert_eq!(adam2.step, 7);
        assert_eq!(run(&mut a, &c, &l, &x), run(&mut b, &c2, &l2, &x));
    }

    /// The same store and metadata give the same bytes, whatever order the metadata's map
    /// holds its keys in (each map hashes with its own keys), and they load back.
    #[test]
    fn the_same_checkpoint_is_the_same_bytes() {
        let d = tempfile::tempdir().unwrap();
        let (a, _, _) = model(1);
        let meta: HashMap<String, String> = (0..12).map(|i| (format!("key{i}"), format!("value {i}"))).collect();
        let files: Vec<Vec<u8>> = (0..3)
            .map(|i| {
                let meta: HashMap<String, String> = meta.clone().into_iter().collect();
                let path = d.path().join(format!("ck{i}.safetensors"));
                save(&path, &a, Some(&Adam::new(1e-3)), &meta).unwrap();
                std::fs::read(&path).unwrap()
            })
            .collect();
        assert!(files.iter().all(|f| f == &files[0]), "one checkpoint, different bytes");
        let (mut b, _, _) = model(2);
        let got = load(&d.path().join("ck0.safetensors"), &mut b, None).unwrap();
        assert_eq!(got.len(), 14, "{got:?}");
        assert_eq!(got.get("key7").map(String::as_str), Some("value 7"));
        let empty = d.path().join("empty.safetensors");
        save(&empty, &ParamStore::new(0), None, &HashMap::new()).unwrap();
        assert!(load(&empty, &mut ParamStore::new(0), None).unwrap().is_empty());
    }

    #[test]
    fn mismatches_are_named() {
        let d = tempfile::tempdir().unwrap();
        let (a, _, _) = model(1);
        let path = d.path().join("ck.safetensors");
        save(&path, &a, None, &HashMap::new()).unwrap();
        let mut other = ParamStore::new(0);
        let _ = ConvBn::down(&mut other.scope("c"), 3, 5);
        let e = load(&path, &mut other, None).unwrap_err().to_string();
        assert!(e.contains("c.conv.weight: shape [4, 3, 4, 4] in the checkpoint, the model has [5, 3, 4, 4]"), "{e}");
        assert!(e.contains("l.weight: in the checkpoint but not in the model"), "{e}");
    }
}
