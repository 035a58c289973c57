//! The convolutional trunk shared by the critic and the baselines, and the small networks
//! built on it (architecture.md): V_hat, behavioral cloning, the handcrafted critic Q_hat and
//! the forward-consistency policy.

use crate::nn::layers::{ConvBn, Linear, Mode};
use crate::nn::params::{ParamStore, Scope};
use crate::nn::tensor::*;
use crate::nn::{ops, Act};
use dfdx::prelude::*;
use serde::{Deserialize, Serialize};

/// Widths of the trunk networks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrunkConfig {
    pub nf: usize,
    /// Width of the hidden fully connected layer.
    pub hidden: usize,
    /// Action code size of the handcrafted critic's action encoder.
    pub ac: usize,
}

impl Default for TrunkConfig {
    fn default() -> Self {
        TrunkConfig { nf: 16, hidden: 256, ac: 8 }
    }
}

/// down(3,nf) down(nf,2nf) down(2nf,4nf) down(4nf,8nf) to 4x4, flattened to 8nf*16 features.
pub struct Trunk {
    blocks: [ConvBn; 4],
    pub features: usize,
}

impl Trunk {
    pub fn new(s: &mut Scope, nf: usize) -> Self {
        Trunk {
            blocks: [
                ConvBn::down(&mut s.sub("d1"), 3, nf).first_layer(),
                ConvBn::down(&mut s.sub("d2"), nf, 2 * nf),
                ConvBn::down(&mut s.sub("d3"), 2 * nf, 4 * nf),
                ConvBn::down(&mut s.sub("d4"), 4 * nf, 8 * nf),
            ],
            features: 8 * nf * 16,
        }
    }

    /// (3, N, 64, 64) images to (8nf*16, N, 1, 1) features.
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, mode: Mode) -> T4<T> {
        let mut h = x;
        for b in &self.blocks {
            h = b.forward(ps, h, mode);
        }
        ops::flatten(h)
    }
}

/// Trunk, Linear(F, hidden) LeakyReLU, Linear(hidden, out): V_hat (out 1) and BC (out 3).
pub struct TrunkHead {
    pub trunk: Trunk,
    fc1: Linear,
    fc2: Linear,
}

impl TrunkHead {
    pub fn new(s: &mut Scope, cfg: &TrunkConfig, out: usize) -> Self {
        let trunk = Trunk::new(&mut s.sub("trunk"), cfg.nf);
        let fc1 = Linear::new(&mut s.sub("fc1"), trunk.features, cfg.hidden);
        let fc2 = Linear::new(&mut s.sub("fc2"), cfg.hidden, out);
        TrunkHead { trunk, fc1, fc2 }
    }

    /// (3, N, 64, 64) to (out, N, 1, 1).
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, mode: Mode) -> T4<T> {
        let f = self.trunk.forward(ps, x, mode);
        let h = self.fc1.forward(ps, f, Act::LeakyRelu(0.2));
        self.fc2.forward(ps, h, Act::Identity)
    }
}

/// The handcrafted critic Q_hat(I, a) = F([C(I), Act(a)]).
pub struct HandcraftedCritic {
    trunk: Trunk,
    act: [Linear; 3],
    fc1: Linear,
    fc2: Linear,
}

impl HandcraftedCritic {
    pub fn new(s: &mut Scope, cfg: &TrunkConfig) -> Self {
        let trunk = Trunk::new(&mut s.sub("trunk"), cfg.nf);
        let act = [
            Linear::new(&mut s.sub("act.l1"), 3, 32).first_layer(),
            Linear::new(&mut s.sub("act.l2"), 32, 32),
            Linear::new(&mut s.sub("act.l3"), 32, cfg.ac),
        ];
        let fc1 = Linear::new(&mut s.sub("fc1"), trunk.features + cfg.ac, cfg.hidden);
        let fc2 = Linear::new(&mut s.sub("fc2"), cfg.hidden, 1);
        HandcraftedCritic { trunk, act, fc1, fc2 }
    }

    /// Scores `k` candidate actions (3, N*k, 1, 1) for each of N images (3, N, 64, 64); the
    /// trunk runs once per image. Returns (1, N*k, 1, 1), candidates of one image adjacent.
    pub fn forward<T: Tape<f32, Cpu>>(
        &self,
        ps: &mut ParamStore,
        x: T4<T>,
        actions: T4<T>,
        k: usize,
        mode: Mode,
    ) -> T4<T> {
        let f = ops::repeat_batch(self.trunk.forward(ps, x, mode), k);
        let mut a = actions;
        for l in &self.act {
            a = l.forward(ps, a, Act::Tanh);
        }
        let h = self.fc1.forward(ps, ops::concat(vec![f, a]), Act::LeakyRelu(0.2));
        self.fc2.forward(ps, h, Act::Identity)
    }
}

/// The forward-consistency policy pi(I_t, I_goal): one trunk applied to both images (shared
/// weights), concatenated, Linear(2F, hidden) LeakyReLU, Linear(hidden, 3).
pub struct GoalPolicy {
    trunk: Trunk,
    fc1: Linear,
    fc2: Linear,
}

impl GoalPolicy {
    pub fn new(s: &mut Scope, cfg: &TrunkConfig) -> Self {
        let trunk = Trunk::new(&mut s.sub("trunk"), cfg.nf);
        let fc1 = Linear::new(&mut s.sub("fc1"), 2 * trunk.features, cfg.hidden);
        let fc2 = Linear::new(&mut s.sub("fc2"), cfg.hidden, 3);
        GoalPolicy { trunk, fc1, fc2 }
    }

    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, goal: T4<T>, mode: Mode) -> T4<T> {
        let a = self.trunk.forward(ps, x, mode);
        let b = self.trunk.forward(ps, goal, mode);
        let h = self.fc1.forward(ps, ops::concat(vec![a, b]), Act::LeakyRelu(0.2));
        self.fc2.forward(ps, h, Act::Identity)
    }
}
