//! The tensor type of fisx's network code and zero-copy access to its data.
//!
//! Every activation is a rank-4 dfdx tensor with runtime dimensions laid out **CNHW**
//! (channels, batch, height, width), not PyTorch's NCHW. With channels outermost, a
//! convolution's product over a run of images lands in place in its output, BatchNorm works
//! on contiguous channel planes, and a channel concat is a concatenation of buffers. Vectors are (F, N, 1, 1).

use dfdx::prelude::*;

pub type Dev = Cpu;
pub type Shape4 = (usize, usize, usize, usize);
/// A rank-4 CNHW tensor; `T` is the tape (dfdx's `NoneTape` or `OwnedTape`).
pub type T4<T = NoneTape> = Tensor<Shape4, f32, Cpu, T>;
/// A scalar, e.g. a loss.
pub type Scalar<T = NoneTape> = Tensor<(), f32, Cpu, T>;
pub type Grads = Gradients<f32, Cpu>;
/// The recording tape.
pub type Taped = OwnedTape<f32, Cpu>;

pub fn dims<T>(t: &T4<T>) -> [usize; 4] {
    let s = t.shape();
    [s.0, s.1, s.2, s.3]
}

pub fn numel(d: [usize; 4]) -> usize {
    d.iter().product()
}

/// A tensor from a buffer in CNHW order; takes ownership, no copy.
pub fn tensor(dev: &Dev, data: Vec<f32>, d: [usize; 4]) -> T4 {
    assert_eq!(data.len(), numel(d), "buffer of {} for shape {d:?}", data.len());
    dev.tensor_from_vec(data, (d[0], d[1], d[2], d[3]))
}

pub fn zeros(dev: &Dev, d: [usize; 4]) -> T4 {
    tensor(dev, vec![0.0; numel(d)], d)
}

/// Panics unless `ptr(k)` (the address of the element one step along axis k) is where a
/// contiguous row-major layout puts it.
fn check_layout(d: [usize; 4], base: *const f32, step: [Option<*const f32>; 4], last: *const f32) {
    let mut expect = 1isize;
    for k in (0..4).rev() {
        if let Some(p) = step[k] {
            let off = (p as isize - base as isize) / 4;
            assert_eq!(off, expect, "tensor is not contiguous along axis {k} (dims {d:?})");
        }
        expect *= d[k] as isize;
    }
    let off = (last as isize - base as isize) / 4;
    assert_eq!(off, numel(d) as isize - 1, "tensor buffer does not reach its last element (dims {d:?})");
}

/// The tensor's elements as a slice, without copying.
///
/// dfdx 0.13 has no public borrow of a CPU tensor's buffer, but `Index` returns references
/// into it (bounds-checked against the buffer). Reading the addresses of the first element,
/// of one step along every axis and of the last element proves the layout is the standard
/// contiguous one over a buffer of at least `numel` elements, which makes the slice sound.
/// Broadcast or permuted views fail the check and panic instead of reading out of bounds.
pub fn data<T>(t: &T4<T>) -> &[f32] {
    let d = dims(t);
    let n = numel(d);
    if n == 0 {
        return &[];
    }
    let base: *const f32 = &t[[0, 0, 0, 0]];
    let step = |k: usize| -> Option<*const f32> {
        if d[k] < 2 {
            return None;
        }
        let mut i = [0; 4];
        i[k] = 1;
        Some(&t[i] as *const f32)
    };
    let last: *const f32 = &t[[d[0] - 1, d[1] - 1, d[2] - 1, d[3] - 1]];
    check_layout(d, base, [step(0), step(1), step(2), step(3)], last);
    // SAFETY: check_layout proved that base..base+n lies in the tensor's buffer.
    unsafe { std::slice::from_raw_parts(base, n) }
}

/// Mutable access for in-place parameter updates; copies the buffer first only if it is
/// shared (dfdx's copy-on-write through `IndexMut`).
pub fn data_mut(t: &mut T4) -> &mut [f32] {
    let d = dims(t);
    let n = numel(d);
    if n == 0 {
        return &mut [];
    }
    let base: *mut f32 = &mut t[[0, 0, 0, 0]];
    let mut steps = [None; 4];
    for (k, s) in steps.iter_mut().enumerate() {
        if d[k] >= 2 {
            let mut i = [0; 4];
            i[k] = 1;
            *s = Some(&mut t[i] as *mut f32 as *const f32);
        }
    }
    let last: *const f32 = &mut t[[d[0] - 1, d[1] - 1, d[2] - 1, d[3] - 1]] as *mut f32;
    check_layout(d, base, steps, last);
    // SAFETY: as in `data`; the buffer is uniquely owned after IndexMut's make_mut, and the
    // returned borrow holds `t` mutably.
    unsafe { std::slice::from_raw_parts_mut(base, n) }
}

/// A gradient buffer for `t` in `grads`, allocated as zeros on first use.
pub fn grad_mut<'g>(grads: &'g mut Grads, t: &T4) -> &'g mut Vec<f32> {
    grads.get_or_alloc_mut(t).expect("gradient allocation")
}

/// Takes the gradient of an op's output: the op that made a tensor is the last to need its
/// gradient (every consumer ran its backward before), so it is moved out, not copied.
pub fn take_grad(grads: &mut Grads, t: &T4) -> Vec<f32> {
    std::mem::take(grad_mut(grads, t))
}

/// Splits a tensor's tape off, returning the bare tensor and the tape.
pub fn split<T: Tape<f32, Cpu>>(t: T4<T>) -> (T4, T) {
    t.split_tape()
}

/// A second handle on the same tensor (same id and data) with an empty tape, for using one
/// activation in two places: gradients from both accumulate under the one id.
pub fn share<T: Tape<f32, Cpu>>(t: &T4<T>) -> T4<T> {
    t.retaped::<T>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_reads_and_writes_in_place() {
        let dev = Dev::default();
        let mut t = tensor(&dev, (0..24).map(|v| v as f32).collect(), [2, 3, 2, 2]);
        assert_eq!(data(&t)[13], 13.0);
        data_mut(&mut t)[5] = -1.0;
        assert_eq!(t.as_vec()[5], -1.0);
    }

    #[test]
    #[should_panic(expected = "not contiguous")]
    fn broadcast_views_are_refused() {
        let dev = Dev::default();
        let v: Tensor<(usize,), f32, Cpu> = dev.tensor_from_vec(vec![1.0, 2.0], (2,));
        let b: T4 = v.broadcast_like::<Shape4, Axes3<0, 2, 3>>(&(3usize, 2usize, 1usize, 1usize));
        let _ = data(&b);
    }
}
