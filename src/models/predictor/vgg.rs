//! The official code's VGG predictor (`arch = "paper-arch"`, ../shared/reference/official-code.md):
//! blocks of Conv 3x3 + BatchNorm + LeakyReLU(0.2) with 2x2 max-pooling between them at
//! 64/32/16/8 pixels, a state x 2 x 2 map, and a mirrored decoder that upsamples by nearest
//! neighbour and concatenates each block's skip. With the official widths (64/128/256/512) one
//! training iteration costs about a minute on two cores, so default sweeps do not train it.

use super::{Skips, VggWidths};
use crate::nn::layers::{ConvBn, ConvTBn, ConvTranspose2d, Mode};
use crate::nn::params::{ParamStore, Scope};
use crate::nn::tensor::*;
use crate::nn::{ops, Act, ConvGeom};
use dfdx::prelude::*;

/// The official `cnn_layer`: Conv 3x3 pad 1, BatchNorm, LeakyReLU(0.2).
fn cnn_layer(s: &mut Scope, cin: usize, cout: usize) -> ConvBn {
    ConvBn::new(s, cin, cout, ConvGeom::new(3, 1, 1), Act::LeakyRelu(0.2))
}

/// A chain of cnn_layers through `widths` (input width first).
fn block(s: &mut Scope, widths: &[usize]) -> Vec<ConvBn> {
    widths.windows(2).enumerate().map(|(i, w)| cnn_layer(&mut s.sub(&i.to_string()), w[0], w[1])).collect()
}

fn run<T: Tape<f32, Cpu>>(layers: &[ConvBn], ps: &mut ParamStore, mut h: T4<T>, mode: Mode) -> T4<T> {
    for layer in layers {
        h = layer.forward(ps, h, mode);
    }
    h
}

pub struct VggEncoder {
    /// c1..c4 at 64, 32, 16 and 8 pixels.
    blocks: Vec<Vec<ConvBn>>,
    /// c5: Conv 3x3 valid (4x4 -> 2x2) to the state width, BatchNorm, Tanh.
    head: ConvBn,
}

impl VggEncoder {
    pub fn new(s: &mut Scope, v: &VggWidths) -> Self {
        let w = v.width;
        let mut blocks = vec![
            block(&mut s.sub("c1"), &[3, w, w]),
            block(&mut s.sub("c2"), &[w, 2 * w, 2 * w]),
            block(&mut s.sub("c3"), &[2 * w, 4 * w, 4 * w, 4 * w]),
            block(&mut s.sub("c4"), &[4 * w, 8 * w, 8 * w, 8 * w]),
        ];
        blocks[0][0] = blocks[0][0].first_layer();
        let head = ConvBn::new(&mut s.sub("c5"), 8 * w, v.state, ConvGeom::new(3, 1, 0), Act::Tanh);
        VggEncoder { blocks, head }
    }

    /// The state map and the skips [h1, h2, h3, h4] (shallow to deep).
    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, x: T4<T>, mode: Mode) -> (T4<T>, Skips<T>) {
        let mut skips = Vec::with_capacity(self.blocks.len());
        let mut h = x;
        for (i, layers) in self.blocks.iter().enumerate() {
            if i > 0 {
                h = ops::max_pool2(h);
            }
            h = run(layers, ps, h, mode);
            skips.push(share(&h));
        }
        (self.head.forward(ps, ops::max_pool2(h), mode), Skips(skips))
    }
}

pub struct VggDecoder {
    /// upc1: ConvTranspose 3x3 valid (2x2 -> 4x4) to 8w, BatchNorm, LeakyReLU.
    stem: ConvTBn,
    /// upc2..upc5 at 8, 16, 32 and 64 pixels, each over [upsampled, skip].
    blocks: Vec<Vec<ConvBn>>,
    /// The last layer: ConvTranspose 3x3 pad 1 to RGB, Sigmoid.
    out: ConvTranspose2d,
}

impl VggDecoder {
    pub fn new(s: &mut Scope, v: &VggWidths) -> Self {
        let w = v.width;
        VggDecoder {
            stem: ConvTBn::new(&mut s.sub("upc1"), v.state, 8 * w, ConvGeom::new(3, 1, 0), Act::LeakyRelu(0.2), true),
            blocks: vec![
                block(&mut s.sub("upc2"), &[16 * w, 8 * w, 8 * w, 4 * w]),
                block(&mut s.sub("upc3"), &[8 * w, 4 * w, 4 * w, 2 * w]),
                block(&mut s.sub("upc4"), &[4 * w, 2 * w, w]),
                block(&mut s.sub("upc5"), &[2 * w, w]),
            ],
            out: ConvTranspose2d::new(&mut s.sub("out"), w, 3, ConvGeom::new(3, 1, 1)),
        }
    }

    pub fn forward<T: Tape<f32, Cpu>>(&self, ps: &mut ParamStore, h: T4<T>, skips: Skips<T>, mode: Mode) -> T4<T> {
        assert_eq!(skips.0.len(), self.blocks.len(), "the VGG encoder keeps one skip per block");
        let mut d = self.stem.forward(ps, h, mode);
        for (layers, skip) in self.blocks.iter().zip(skips.0.into_iter().rev()) {
            d = run(layers, ps, ops::concat(vec![ops::upsample2(d), skip]), mode);
        }
        self.out.forward(ps, d, Act::Sigmoid)
    }
}
