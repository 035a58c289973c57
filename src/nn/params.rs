//! The parameter store: every module registers its named, runtime-shaped tensors here, so
//! that one place counts them, hands their gradients to the optimiser and saves them.

use super::tensor::*;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::collections::HashMap;

/// Handle of a tensor in a [`ParamStore`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Pid(pub(crate) usize);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Updated by the optimiser.
    Trainable,
    /// State that is saved but not trained (BatchNorm running statistics).
    Buffer,
}

/// How a tensor starts out; the paper's code initialises conv and linear weights N(0, 0.02),
/// biases 0, BatchNorm weights N(1, 0.02).
#[derive(Clone, Copy, Debug)]
pub enum Init {
    Zeros,
    Ones,
    Normal { mean: f32, std: f32 },
    Uniform { bound: f32 },
}

/// How convolution, transposed convolution, linear and BatchNorm layers are initialised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WeightInit {
    /// The paper's code: conv and linear weights N(0, 0.02), biases 0, BatchNorm weights
    /// N(1, 0.02).
    #[default]
    Paper,
    /// PyTorch's defaults: weights and biases U(-1/sqrt(fan_in), 1/sqrt(fan_in)), BatchNorm
    /// weights 1. Under the paper's init the action moves a new predictor's output by about
    /// 1e-7; at the ablation's budget on `sim` the deterministic predictors then ignore it
    /// entirely, under this one they do not (reports/predictor-action).
    Pytorch,
}

impl WeightInit {
    /// (weight, bias) initialisers for a layer with `fan_in` inputs per output.
    pub fn layer(self, fan_in: usize) -> (Init, Init) {
        match self {
            WeightInit::Paper => (Init::Normal { mean: 0.0, std: 0.02 }, Init::Zeros),
            WeightInit::Pytorch => {
                let bound = 1.0 / (fan_in.max(1) as f32).sqrt();
                (Init::Uniform { bound }, Init::Uniform { bound })
            }
        }
    }

    pub fn batch_norm_weight(self) -> Init {
        match self {
            WeightInit::Paper => Init::Normal { mean: 1.0, std: 0.02 },
            WeightInit::Pytorch => Init::Ones,
        }
    }
}

pub struct Entry {
    pub name: String,
    pub kind: Kind,
    pub tensor: T4,
}

pub struct ParamStore {
    /// The initialisation the layers registered next use.
    pub weight_init: WeightInit,
    dev: Dev,
    rng: StdRng,
    entries: Vec<Entry>,
    by_name: HashMap<String, usize>,
}

impl ParamStore {
    /// An empty store whose initialisation draws from `seed`.
    pub fn new(seed: u64) -> Self {
        ParamStore {
            weight_init: WeightInit::Paper,
            dev: Dev::default(),
            rng: StdRng::seed_from_u64(seed),
            entries: Vec::new(),
            by_name: HashMap::new(),
        }
    }

    pub fn device(&self) -> &Dev {
        &self.dev
    }

    pub fn add(&mut self, name: &str, d: [usize; 4], init: Init, kind: Kind) -> Pid {
        assert!(!self.by_name.contains_key(name), "parameter {name} registered twice");
        let n = numel(d);
        let v: Vec<f32> = match init {
            Init::Zeros => vec![0.0; n],
            Init::Ones => vec![1.0; n],
            Init::Normal { mean, std } => {
                let dist = Normal::new(mean, std).expect("valid normal");
                (0..n).map(|_| dist.sample(&mut self.rng)).collect()
            }
            Init::Uniform { bound } => {
                use rand::Rng;
                (0..n).map(|_| self.rng.gen_range(-bound..=bound)).collect()
            }
        };
        self.by_name.insert(name.to_string(), self.entries.len());
        self.entries.push(Entry { name: name.to_string(), kind, tensor: tensor(&self.dev, v, d) });
        Pid(self.entries.len() - 1)
    }

    pub fn get(&self, p: Pid) -> &T4 {
        &self.entries[p.0].tensor
    }

    pub fn data(&self, p: Pid) -> &[f32] {
        data(&self.entries[p.0].tensor)
    }

    pub fn data_mut(&mut self, p: Pid) -> &mut [f32] {
        data_mut(&mut self.entries[p.0].tensor)
    }

    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// The first tensor (trainable or state) holding a NaN or an infinity, by name.
    pub fn first_non_finite(&self) -> Option<&str> {
        self.entries.iter().find(|e| !data(&e.tensor).iter().all(|v| v.is_finite())).map(|e| e.name.as_str())
    }

    pub fn entries_mut(&mut self) -> &mut [Entry] {
        &mut self.entries
    }

    pub fn find(&self, name: &str) -> Option<Pid> {
        self.by_name.get(name).map(|&i| Pid(i))
    }

    /// Number of trainable scalars (what PyTorch's `sum(p.numel() for p in parameters())` counts).
    pub fn trainable_count(&self) -> usize {
        self.entries.iter().filter(|e| e.kind == Kind::Trainable).map(|e| numel(dims(&e.tensor))).sum()
    }

    /// A view that prefixes every name registered through it with `prefix.`.
    pub fn scope(&mut self, prefix: &str) -> Scope<'_> {
        Scope { ps: self, prefix: prefix.to_string() }
    }
}

/// Registers parameters under a dotted name prefix (`enc.e1.conv.weight`).
pub struct Scope<'a> {
    ps: &'a mut ParamStore,
    prefix: String,
}

impl Scope<'_> {
    pub fn sub(&mut self, name: &str) -> Scope<'_> {
        let prefix = if self.prefix.is_empty() { name.to_string() } else { format!("{}.{name}", self.prefix) };
        Scope { ps: self.ps, prefix }
    }

    pub fn weight_init(&self) -> WeightInit {
        self.ps.weight_init
    }

    pub fn set_weight_init(&mut self, i: WeightInit) {
        self.ps.weight_init = i;
    }

    pub fn add(&mut self, name: &str, d: [usize; 4], init: Init, kind: Kind) -> Pid {
        let full = if self.prefix.is_empty() { name.to_string() } else { format!("{}.{name}", self.prefix) };
        self.ps.add(&full, d, init, kind)
    }
}
