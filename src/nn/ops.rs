//! The other tape ops of the predictor and its relatives: activation, channel concat,
//! flatten, batch repeat, pooling and upsampling, the recurrent gates, the Gaussian
//! reparameterisation. Each is one pass forward and one pass backward.

use super::act::{sigmoid, tanh, Act, PAR_MIN};
use super::isa::isa;
use super::tensor::*;
use dfdx::prelude::*;
use rayon::prelude::*;

/// Merges the tapes of several inputs.
fn merge_tapes<T: Tape<f32, Cpu>>(xs: Vec<T4<T>>) -> (Vec<T4>, T) {
    let mut tape = T::default();
    let mut bare = Vec::with_capacity(xs.len());
    for x in xs {
        let (x, t) = split(x);
        tape = tape.merge(t);
        bare.push(x);
    }
    (bare, tape)
}

/// y = act(x).
pub fn activation<T: Tape<f32, Cpu>>(x: T4<T>, act: Act) -> T4<T> {
    let (x, mut tape) = split(x);
    let mut y = data(&x).to_vec();
    let plane = y.len().max(1);
    super::act::bias_act(&mut y, None, plane, act);
    let y = tensor(x.device(), y, dims(&x));
    if T::OWNS_TAPE {
        let y2 = y.clone();
        tape.add_backward_op(move |grads| {
            let mut dz = take_grad(grads, &y2);
            super::act::act_backward(&mut dz, data(&y2), act);
            add_grad(grads, &x, dz);
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// dst += src, element by element (shared between the cores when large).
pub(crate) fn add_into(dst: &mut [f32], src: &[f32]) {
    if dst.len() >= PAR_MIN {
        dst.par_chunks_mut(PAR_MIN).zip(src.par_chunks(PAR_MIN)).for_each(|(d, s)| {
            for (a, b) in d.iter_mut().zip(s) {
                *a += b;
            }
        });
    } else {
        for (a, b) in dst.iter_mut().zip(src) {
            *a += b;
        }
    }
}

/// The concatenation of `parts` in a new buffer, copied by all the pool's threads when it is
/// large: the decoder's channel concats, copied by one thread, left the other core idle for
/// about 4% of a two-thread training step.
pub fn concat_copy(parts: &[&[f32]]) -> Vec<f32> {
    let total: usize = parts.iter().map(|p| p.len()).sum();
    let mut v = Vec::with_capacity(total);
    if total < PAR_MIN {
        parts.iter().for_each(|p| v.extend_from_slice(p));
        return v;
    }
    let mut pieces = Vec::with_capacity(total / PAR_MIN + parts.len());
    let mut rest = &mut v.spare_capacity_mut()[..total];
    for src in parts.iter().flat_map(|p| p.chunks(PAR_MIN)) {
        let (dst, tail) = std::mem::take(&mut rest).split_at_mut(src.len());
        pieces.push((dst, src));
        rest = tail;
    }
    pieces.into_par_iter().for_each(|(dst, src)| {
        // SAFETY: dst and src have the same length, and dst is this buffer's spare capacity,
        // which no source can overlap.
        unsafe { std::ptr::copy_nonoverlapping(src.as_ptr(), dst.as_mut_ptr().cast::<f32>(), src.len()) };
    });
    // SAFETY: the pieces cover all `total` elements, each written above.
    unsafe { v.set_len(total) };
    v
}

/// The gradient `t` has received so far, taken out, if any: a buffer of t's size.
pub(crate) fn remove_grad(grads: &mut Grads, t: &T4) -> Option<Vec<f32>> {
    let g = grads.remove(t)?;
    assert_eq!(g.len(), numel(dims(t)), "the gradient of a {:?} tensor holds {} values", dims(t), g.len());
    Some(g)
}

/// Adds `g` to t's gradient. A tensor's first gradient is moved in as it is, with no zeroed
/// buffer to add it to: a later one is added to it (`g + prior` is `prior + g` bit for bit, so
/// the sums are those of adding each to zeros in turn, but for the sign of a zero sum).
pub(crate) fn add_grad(grads: &mut Grads, t: &T4, mut g: Vec<f32>) {
    assert_eq!(g.len(), numel(dims(t)), "{} gradient values for a {:?} tensor", g.len(), dims(t));
    if let Some(prior) = remove_grad(grads, t) {
        add_into(&mut g, &prior);
    }
    grads.insert(t, g);
}

/// [`add_grad`] for a gradient that is part of a larger buffer: copied in when it is the first.
pub(crate) fn add_grad_slice(grads: &mut Grads, t: &T4, g: &[f32]) {
    assert_eq!(g.len(), numel(dims(t)), "{} gradient values for a {:?} tensor", g.len(), dims(t));
    match remove_grad(grads, t) {
        Some(mut prior) => {
            add_into(&mut prior, g);
            grads.insert(t, prior);
        }
        None => grads.insert(t, concat_copy(&[g])),
    }
}

/// Concatenation along channels. In CNHW that is a concatenation of the buffers.
pub fn concat<T: Tape<f32, Cpu>>(xs: Vec<T4<T>>) -> T4<T> {
    assert!(!xs.is_empty());
    let (xs, mut tape) = merge_tapes(xs);
    let d0 = dims(&xs[0]);
    let mut c = 0;
    for x in &xs {
        let d = dims(x);
        assert_eq!(d[1..], d0[1..], "concat: {d:?} vs {d0:?}");
        c += d[0];
    }
    let y = concat_copy(&xs.iter().map(data).collect::<Vec<_>>());
    let y = tensor(xs[0].device(), y, [c, d0[1], d0[2], d0[3]]);
    if T::OWNS_TAPE {
        let y2 = y.clone();
        tape.add_backward_op(move |grads| {
            let mut dy = take_grad(grads, &y2);
            // The first input's share stays in dy's buffer and the others are copied out of
            // it, unless an input appears twice (its shares are then added in order).
            let same = |a: &T4, b: &T4| std::ptr::eq(data(a).as_ptr(), data(b).as_ptr());
            let keep_first = !xs[1..].iter().any(|x| same(x, &xs[0]));
            let first = numel(dims(&xs[0]));
            let mut off = 0;
            for (i, x) in xs.iter().enumerate() {
                let n = numel(dims(x));
                if i > 0 || !keep_first {
                    add_grad_slice(grads, x, &dy[off..off + n]);
                }
                off += n;
            }
            if keep_first {
                dy.truncate(first);
                add_grad(grads, &xs[0], dy);
            }
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// Concatenation along the batch: the steps of a sequence stacked so that a layer runs once
/// for all of them. In CNHW each channel's planes of the inputs follow one another.
pub fn concat_batch<T: Tape<f32, Cpu>>(xs: Vec<T4<T>>) -> T4<T> {
    assert!(!xs.is_empty());
    let (xs, mut tape) = merge_tapes(xs);
    let d0 = dims(&xs[0]);
    let (c, p) = (d0[0], d0[2] * d0[3]);
    let mut n = 0;
    for x in &xs {
        let d = dims(x);
        assert!(d[0] == c && d[2..] == d0[2..], "concat_batch: {d:?} vs {d0:?}");
        n += d[1];
    }
    let blocks: Vec<&[f32]> = (0..c)
        .flat_map(|ch| {
            xs.iter().map(move |x| {
                let block = dims(x)[1] * p;
                &data(x)[ch * block..(ch + 1) * block]
            })
        })
        .collect();
    let y = tensor(xs[0].device(), concat_copy(&blocks), [c, n, d0[2], d0[3]]);
    if T::OWNS_TAPE {
        let y2 = y.clone();
        tape.add_backward_op(move |grads| {
            let dy = take_grad(grads, &y2);
            let mut off = 0;
            for x in &xs {
                let block = dims(x)[1] * p;
                let parts: Vec<&[f32]> = (0..c).map(|ch| &dy[ch * n * p + off..][..block]).collect();
                add_grad(grads, x, concat_copy(&parts));
                off += block;
            }
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// Samples `start .. start + len` of the batch.
pub fn slice_batch<T: Tape<f32, Cpu>>(x: T4<T>, start: usize, len: usize) -> T4<T> {
    let (x, mut tape) = split(x);
    let [c, n, h, w] = dims(&x);
    assert!(start + len <= n, "slice_batch {start}..{} of {n}", start + len);
    let p = h * w;
    let xs = data(&x);
    let mut y = Vec::with_capacity(c * len * p);
    for ch in 0..c {
        y.extend_from_slice(&xs[(ch * n + start) * p..(ch * n + start + len) * p]);
    }
    let y = tensor(x.device(), y, [c, len, h, w]);
    if T::OWNS_TAPE {
        let y2 = y.clone();
        tape.add_backward_op(move |grads| {
            let dy = take_grad(grads, &y2);
            let dx = grad_mut(grads, &x);
            for ch in 0..c {
                add_into(
                    &mut dx[(ch * n + start) * p..(ch * n + start + len) * p],
                    &dy[ch * len * p..(ch + 1) * len * p],
                );
            }
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// Reorders (C, N, H, W) to (C*H*W, N, 1, 1): per sample, the features in PyTorch's
/// `flatten(1)` order of an NCHW tensor (channel-major).
pub fn flatten<T: Tape<f32, Cpu>>(x: T4<T>) -> T4<T> {
    let [c, n, h, w] = dims(&x);
    permute_features(x, [c, n, h, w], [c * h * w, n, 1, 1], false)
}

/// The inverse of [`flatten`]: (C*H*W, N, 1, 1) to (C, N, H, W).
pub fn unflatten<T: Tape<f32, Cpu>>(x: T4<T>, c: usize, h: usize, w: usize) -> T4<T> {
    let [f, n, _, _] = dims(&x);
    assert_eq!(f, c * h * w, "unflatten: {f} features into {c}x{h}x{w}");
    permute_features(x, [f, n, 1, 1], [c, n, h, w], true)
}

/// Moves element (c, n, p) of a (C, N, P) layout to (c*P + p, n); `inverse` swaps the roles.
fn permute_features<T: Tape<f32, Cpu>>(x: T4<T>, from: [usize; 4], to: [usize; 4], inverse: bool) -> T4<T> {
    let (x, mut tape) = split(x);
    let (c, n, p) = if inverse { (to[0], to[1], to[2] * to[3]) } else { (from[0], from[1], from[2] * from[3]) };
    let map = move |src: &[f32], dst: &mut [f32], inv: bool| {
        for ci in 0..c {
            for ni in 0..n {
                for pi in 0..p {
                    let cnp = (ci * n + ni) * p + pi;
                    let flat = (ci * p + pi) * n + ni;
                    if inv {
                        dst[cnp] += src[flat];
                    } else {
                        dst[flat] += src[cnp];
                    }
                }
            }
        }
    };
    let mut y = vec![0f32; numel(to)];
    map(data(&x), &mut y, inverse);
    let y = tensor(x.device(), y, to);
    if T::OWNS_TAPE {
        let y2 = y.clone();
        tape.add_backward_op(move |grads| {
            let dy = take_grad(grads, &y2);
            map(&dy, grad_mut(grads, &x), !inverse);
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// Repeats every sample `times` times along the batch: sample b becomes samples
/// b*times .. b*times+times-1 (the candidates of one state stay together).
pub fn repeat_batch<T: Tape<f32, Cpu>>(x: T4<T>, times: usize) -> T4<T> {
    let (x, mut tape) = split(x);
    let [c, n, h, w] = dims(&x);
    let p = h * w;
    let xs = data(&x);
    let mut y = vec![0f32; c * n * times * p];
    for ci in 0..c {
        for b in 0..n {
            let src = &xs[(ci * n + b) * p..(ci * n + b + 1) * p];
            for r in 0..times {
                let o = (ci * n * times + b * times + r) * p;
                y[o..o + p].copy_from_slice(src);
            }
        }
    }
    let y = tensor(x.device(), y, [c, n * times, h, w]);
    if T::OWNS_TAPE {
        let y2 = y.clone();
        tape.add_backward_op(move |grads| {
            let dy = take_grad(grads, &y2);
            let dx = grad_mut(grads, &x);
            for ci in 0..c {
                for b in 0..n {
                    for r in 0..times {
                        let o = (ci * n * times + b * times + r) * p;
                        for (d, s) in dx[(ci * n + b) * p..(ci * n + b + 1) * p].iter_mut().zip(&dy[o..o + p]) {
                            *d += s;
                        }
                    }
                }
            }
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// 2x2 max pooling with stride 2 (the official code's VGG encoder).
pub fn max_pool2<T: Tape<f32, Cpu>>(x: T4<T>) -> T4<T> {
    let (x, mut tape) = split(x);
    let [c, n, h, w] = dims(&x);
    let (ho, wo) = (h / 2, w / 2);
    let xs = data(&x);
    let mut y = vec![0f32; c * n * ho * wo];
    let mut arg = vec![0u32; y.len()];
    for pl in 0..c * n {
        for oh in 0..ho {
            for ow in 0..wo {
                let mut best = f32::NEG_INFINITY;
                let mut bi = 0;
                for (dh, dw) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    let i = (pl * h + oh * 2 + dh) * w + ow * 2 + dw;
                    if xs[i] > best {
                        best = xs[i];
                        bi = i;
                    }
                }
                let o = (pl * ho + oh) * wo + ow;
                y[o] = best;
                arg[o] = bi as u32;
            }
        }
    }
    let y = tensor(x.device(), y, [c, n, ho, wo]);
    if T::OWNS_TAPE {
        let y2 = y.clone();
        tape.add_backward_op(move |grads| {
            let dy = take_grad(grads, &y2);
            let dx = grad_mut(grads, &x);
            for (g, &i) in dy.iter().zip(&arg) {
                dx[i as usize] += g;
            }
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// Nearest-neighbour 2x upsampling.
pub fn upsample2<T: Tape<f32, Cpu>>(x: T4<T>) -> T4<T> {
    let (x, mut tape) = split(x);
    let [c, n, h, w] = dims(&x);
    let xs = data(&x);
    let (ho, wo) = (h * 2, w * 2);
    let mut y = vec![0f32; c * n * ho * wo];
    for pl in 0..c * n {
        for oh in 0..ho {
            for ow in 0..wo {
                y[(pl * ho + oh) * wo + ow] = xs[(pl * h + oh / 2) * w + ow / 2];
            }
        }
    }
    let y = tensor(x.device(), y, [c, n, ho, wo]);
    if T::OWNS_TAPE {
        let y2 = y.clone();
        tape.add_backward_op(move |grads| {
            let dy = take_grad(grads, &y2);
            let dx = grad_mut(grads, &x);
            for pl in 0..c * n {
                for oh in 0..ho {
                    for ow in 0..wo {
                        dx[(pl * h + oh / 2) * w + ow / 2] += dy[(pl * ho + oh) * wo + ow];
                    }
                }
            }
            Ok(())
        });
    }
    y.put_tape(tape)
}

/// The LSTM state update from pre-activation gates (4H, N, h, w), chunked along channels as
/// (input, forget, output, candidate) like `torch.chunk(gates, 4, 1)`:
/// c' = sigmoid(f) c + sigmoid(i) tanh(g), h' = sigmoid(o) tanh(c'). Returns (h', c').
pub fn lstm_update<T: Tape<f32, Cpu>>(gates: T4<T>, c_prev: T4<T>) -> (T4<T>, T4<T>) {
    let (mut xs, mut tape) = merge_tapes(vec![gates, c_prev]);
    let c_prev = xs.pop().unwrap();
    let gates = xs.pop().unwrap();
    let gd = dims(&gates);
    let cd = dims(&c_prev);
    assert_eq!(gd[0], 4 * cd[0], "lstm gates {gd:?} for state {cd:?}");
    assert_eq!(gd[1..], cd[1..]);
    let m = numel(cd);
    let g = data(&gates);
    let cp = data(&c_prev);
    // Activated gates, kept for backward: [i, f, o, g] blocks of m.
    let mut act = vec![0f32; 4 * m];
    let mut c = vec![0f32; m];
    let mut h = vec![0f32; m];
    lstm_forward_on(isa(), g, cp, &mut act, &mut c, &mut h);
    let dev = gates.device().clone();
    let h = tensor(&dev, h, cd);
    let c = tensor(&dev, c, cd);
    if T::OWNS_TAPE {
        let (h2, c2) = (h.clone(), c.clone());
        tape.add_backward_op(move |grads| {
            let dh = take_grad(grads, &h2);
            let dc = take_grad(grads, &c2);
            let cn = data(&c2);
            let cp = data(&c_prev);
            let mut dg = vec![0f32; 4 * m];
            let mut dcp = vec![0f32; m];
            lstm_backward_on(isa(), &act, cn, cp, &dh, &dc, &mut dg, &mut dcp);
            add_grad(grads, &gates, dg);
            add_grad(grads, &c_prev, dcp);
            Ok(())
        });
    }
    (h.put_tape(tape), c.put_tape(T::default()))
}

super::isa::vectorized_fn! {
    /// The gates' activations `act` ([i, f, o, g] blocks), the new cell `c` and hidden `h`.
    fn lstm_forward_on = lstm_forward(g: &[f32], cp: &[f32], act: &mut [f32], c: &mut [f32], h: &mut [f32])
}

#[inline(always)]
fn lstm_forward(g: &[f32], cp: &[f32], act: &mut [f32], c: &mut [f32], h: &mut [f32]) {
    let m = c.len();
    let (g, cp, h) = (&g[..4 * m], &cp[..m], &mut h[..m]);
    let (ai, rest) = act[..4 * m].split_at_mut(m);
    let (af, rest) = rest.split_at_mut(m);
    let (ao, ag) = rest.split_at_mut(m);
    for k in 0..m {
        let (i, f, o, gg) = (sigmoid(g[k]), sigmoid(g[m + k]), sigmoid(g[2 * m + k]), tanh(g[3 * m + k]));
        let cn = f * cp[k] + i * gg;
        (ai[k], af[k], ao[k], ag[k]) = (i, f, o, gg);
        c[k] = cn;
        h[k] = o * tanh(cn);
    }
}

super::isa::vectorized_fn! {
    /// dL/dgates `dg` and dL/dc_prev `dcp` from the kept activations and the new cell `cn`.
    #[allow(clippy::too_many_arguments)]
    fn lstm_backward_on = lstm_backward(
        act: &[f32],
        cn: &[f32],
        cp: &[f32],
        dh: &[f32],
        dc: &[f32],
        dg: &mut [f32],
        dcp: &mut [f32],
    )
}

#[inline(always)]
fn lstm_backward(act: &[f32], cn: &[f32], cp: &[f32], dh: &[f32], dc: &[f32], dg: &mut [f32], dcp: &mut [f32]) {
    let m = dcp.len();
    let (act, cn, cp, dh, dc) = (&act[..4 * m], &cn[..m], &cp[..m], &dh[..m], &dc[..m]);
    let (di, rest) = dg[..4 * m].split_at_mut(m);
    let (df, rest) = rest.split_at_mut(m);
    let (dout, dgg) = rest.split_at_mut(m);
    for k in 0..m {
        let (i, f, o, gg) = (act[k], act[m + k], act[2 * m + k], act[3 * m + k]);
        let tc = tanh(cn[k]);
        let dct = dc[k] + dh[k] * o * (1.0 - tc * tc);
        di[k] = dct * gg * i * (1.0 - i);
        df[k] = dct * cp[k] * f * (1.0 - f);
        dout[k] = dh[k] * tc * o * (1.0 - o);
        dgg[k] = dct * i * (1.0 - gg * gg);
        dcp[k] = dct * f;
    }
}

/// z = mu + exp(logvar / 2) * eps, with `eps` standard normal noise (data, no gradient).
pub fn reparameterize<T: Tape<f32, Cpu>>(mu: T4<T>, logvar: T4<T>, eps: &T4) -> T4<T> {
    let (mut xs, mut tape) = merge_tapes(vec![mu, logvar]);
    let logvar = xs.pop().unwrap();
    let mu = xs.pop().unwrap();
    let d = dims(&mu);
    assert_eq!(d, dims(&logvar));
    assert_eq!(d, dims(eps));
    let (m, lv, e) = (data(&mu), data(&logvar), data(eps));
    let z: Vec<f32> = (0..m.len()).map(|k| m[k] + (0.5 * lv[k]).exp() * e[k]).collect();
    let z = tensor(mu.device(), z, d);
    if T::OWNS_TAPE {
        let (z2, eps) = (z.clone(), eps.clone());
        tape.add_backward_op(move |grads| {
            let dz = take_grad(grads, &z2);
            let (lv, e) = (data(&logvar), data(&eps));
            let dlv: Vec<f32> = (0..dz.len()).map(|k| dz[k] * e[k] * 0.5 * (0.5 * lv[k]).exp()).collect();
            add_grad(grads, &mu, dz);
            add_grad(grads, &logvar, dlv);
            Ok(())
        });
    }
    z.put_tape(tape)
}

/// Reshape: the same elements in the same order under new dims. The output is a copy (dfdx
/// tensors cannot share a buffer under two shapes); the gradient flows back unchanged.
pub fn reshape<T: Tape<f32, Cpu>>(x: T4<T>, to: [usize; 4]) -> T4<T> {
    let (x, mut tape) = split(x);
    assert_eq!(numel(dims(&x)), numel(to), "reshape {:?} to {to:?}", dims(&x));
    let y = tensor(x.device(), data(&x).to_vec(), to);
    if T::OWNS_TAPE {
        let y2 = y.clone();
        tape.add_backward_op(move |grads| {
            let dy = take_grad(grads, &y2);
            add_grad(grads, &x, dy);
            Ok(())
        });
    }
    y.put_tape(tape)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The parallel copy is the parts one after the other, for parts below and above the size
    /// it splits at, not multiples of it, and empty ones.
    #[test]
    fn concat_copy_is_the_parts_in_order() {
        let sizes = [3, PAR_MIN + 5, 0, 2 * PAR_MIN - 1, 7];
        let mut next = 0f32;
        let parts: Vec<Vec<f32>> = sizes
            .iter()
            .map(|&n| {
                (0..n)
                    .map(|_| {
                        next += 1.0;
                        next
                    })
                    .collect()
            })
            .collect();
        let refs: Vec<&[f32]> = parts.iter().map(|p| p.as_slice()).collect();
        let want: Vec<f32> = parts.concat();
        assert_eq!(concat_copy(&refs), want);
        assert_eq!(concat_copy(&refs[..1]), parts[0]);
        assert!(concat_copy(&[]).is_empty());
    }
}
