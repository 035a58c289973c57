//! Pointwise activations, fused into the ops that produce them (bias add, BatchNorm).
//! Each derivative is written in terms of the activation's *output*, so backward passes keep
//! only the output.

use rayon::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Act {
    Identity,
    LeakyRelu(f32),
    Tanh,
    Sigmoid,
}

impl Act {
    #[inline(always)]
    pub fn apply(self, z: f32) -> f32 {
        match self {
            Act::Identity => z,
            Act::LeakyRelu(a) => {
                if z > 0.0 {
                    z
                } else {
                    a * z
                }
            }
            Act::Tanh => tanh(z),
            Act::Sigmoid => sigmoid(z),
        }
    }

    /// d act / dz at the point whose output is `y`. Leaky ReLU with a positive slope keeps
    /// the sign, so the output tells which side of zero the input was on.
    #[inline(always)]
    pub fn grad_from_output(self, y: f32) -> f32 {
        match self {
            Act::Identity => 1.0,
            Act::LeakyRelu(a) => {
                if y > 0.0 {
                    1.0
                } else {
                    a
                }
            }
            Act::Tanh => 1.0 - y * y,
            Act::Sigmoid => y * (1.0 - y),
        }
    }
}

#[inline(always)]
pub fn sigmoid(z: f32) -> f32 {
    1.0 / (1.0 + (-z).exp())
}

/// tanh through one exp: libm's tanhf is several times slower and this is on the hot path.
/// Absolute error below 1e-7; saturates cleanly for large |z|.
#[inline(always)]
pub fn tanh(z: f32) -> f32 {
    let z = z.clamp(-15.0, 15.0);
    1.0 - 2.0 / ((2.0 * z).exp() + 1.0)
}

/// out[i] = act(pre(i)), with the match on the activation outside the loop so that each arm
/// compiles to its own vectorised loop.
#[inline(always)]
pub fn apply_into(out: &mut [f32], act: Act, pre: impl Fn(usize) -> f32) {
    match act {
        Act::Identity => out.iter_mut().enumerate().for_each(|(i, o)| *o = pre(i)),
        Act::LeakyRelu(a) => out.iter_mut().enumerate().for_each(|(i, o)| {
            let z = pre(i);
            *o = if z > 0.0 { z } else { a * z }
        }),
        Act::Tanh => out.iter_mut().enumerate().for_each(|(i, o)| *o = tanh(pre(i))),
        Act::Sigmoid => out.iter_mut().enumerate().for_each(|(i, o)| *o = sigmoid(pre(i))),
    }
}

/// Minimum elements per parallel task: below it, rayon's overhead outweighs the work.
pub const PAR_MIN: usize = 1 << 14;

/// y[c, :] = act(y[c, :] + b[c]) over planes of `plane` elements.
pub fn bias_act(y: &mut [f32], bias: Option<&[f32]>, plane: usize, act: Act) {
    bias_affine_act(y, bias, None, plane, act)
}

/// A per-channel affine map z -> z * scale[c] + shift[c]: an eval-mode BatchNorm.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelAffine {
    pub scale: Vec<f32>,
    pub shift: Vec<f32>,
}

/// y[c, :] = act((y[c, :] + b[c]) * scale[c] + shift[c]) over planes of `plane` elements (the
/// affine skipped where `affine` is None): the arithmetic of a bias pass and then a BatchNorm
/// pass, in one pass. Each case has its own loop, so that each vectorises and none computes
/// more than the separate passes did (the results are theirs bit for bit).
pub fn bias_affine_act(y: &mut [f32], bias: Option<&[f32]>, affine: Option<&ChannelAffine>, plane: usize, act: Act) {
    if bias.is_none() && affine.is_none() && act == Act::Identity {
        return;
    }
    let f = |(c, row): (usize, &mut [f32])| {
        let b = bias.map_or(0.0, |b| b[c]);
        match (affine, bias.is_some()) {
            (None, _) => apply_in_place(row, act, |v| v + b),
            (Some(af), true) => {
                let (s, t) = (af.scale[c], af.shift[c]);
                apply_in_place(row, act, |v| (v + b) * s + t)
            }
            (Some(af), false) => {
                let (s, t) = (af.scale[c], af.shift[c]);
                apply_in_place(row, act, |v| v * s + t)
            }
        }
    };
    if y.len() >= PAR_MIN {
        y.par_chunks_mut(plane).enumerate().for_each(f);
    } else {
        y.chunks_mut(plane).enumerate().for_each(f);
    }
}

/// row[i] = act(pre(row[i])), one loop per activation.
#[inline(always)]
fn apply_in_place(row: &mut [f32], act: Act, pre: impl Fn(f32) -> f32) {
    match act {
        Act::Identity => row.iter_mut().for_each(|v| *v = pre(*v)),
        Act::LeakyRelu(a) => row.iter_mut().for_each(|v| {
            let z = pre(*v);
            *v = if z > 0.0 { z } else { a * z }
        }),
        Act::Tanh => row.iter_mut().for_each(|v| *v = tanh(pre(*v))),
        Act::Sigmoid => row.iter_mut().for_each(|v| *v = sigmoid(pre(*v))),
    }
}

/// dz = dy * act'(y), in place, on the calling thread. One loop per activation so that each
/// vectorises.
pub fn act_backward_serial(d: &mut [f32], y: &[f32], act: Act) {
    match act {
        Act::Identity => {}
        Act::LeakyRelu(a) => d.iter_mut().zip(y).for_each(|(g, &o)| *g *= if o > 0.0 { 1.0 } else { a }),
        Act::Tanh => d.iter_mut().zip(y).for_each(|(g, &o)| *g *= 1.0 - o * o),
        Act::Sigmoid => d.iter_mut().zip(y).for_each(|(g, &o)| *g *= o * (1.0 - o)),
    }
}

/// dz = dy * act'(y), in place, shared between the cores when large.
pub fn act_backward(dy: &mut [f32], y: &[f32], act: Act) {
    if act == Act::Identity {
        return;
    }
    if dy.len() >= PAR_MIN {
        dy.par_chunks_mut(PAR_MIN).zip(y.par_chunks(PAR_MIN)).for_each(|(d, y)| act_backward_serial(d, y, act));
    } else {
        act_backward_serial(dy, y, act);
    }
}

/// db[c] += sum of dz over channel c's plane.
pub fn bias_grad(db: &mut [f32], dz: &[f32], plane: usize) {
    let sums: Vec<f32> = if dz.len() >= PAR_MIN {
        dz.par_chunks(plane).map(|r| r.iter().sum()).collect()
    } else {
        dz.chunks(plane).map(|r| r.iter().sum()).collect()
    };
    for (d, s) in db.iter_mut().zip(sums) {
        *d += s;
    }
}
