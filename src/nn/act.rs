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
            Act::Tanh => z.tanh(),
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

/// Minimum elements per parallel task: below it, rayon's overhead outweighs the work.
pub const PAR_MIN: usize = 1 << 14;

/// y[c, :] = act(y[c, :] + b[c]) over planes of `plane` elements.
pub fn bias_act(y: &mut [f32], bias: Option<&[f32]>, plane: usize, act: Act) {
    if bias.is_none() && act == Act::Identity {
        return;
    }
    let f = |(c, row): (usize, &mut [f32])| {
        let b = bias.map_or(0.0, |b| b[c]);
        for v in row.iter_mut() {
            *v = act.apply(*v + b);
        }
    };
    if y.len() >= PAR_MIN {
        y.par_chunks_mut(plane).enumerate().for_each(f);
    } else {
        y.chunks_mut(plane).enumerate().for_each(f);
    }
}

/// dz = dy * act'(y), in place.
pub fn act_backward(dy: &mut [f32], y: &[f32], act: Act) {
    if act == Act::Identity {
        return;
    }
    let f = |(d, y): (&mut [f32], &[f32])| {
        for (g, &o) in d.iter_mut().zip(y) {
            *g *= act.grad_from_output(o);
        }
    };
    if dy.len() >= PAR_MIN {
        dy.par_chunks_mut(PAR_MIN).zip(y.par_chunks(PAR_MIN)).for_each(f);
    } else {
        f((dy, y));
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
