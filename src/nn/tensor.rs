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

/// The tensor's elements as a slice, without copying. Broadcast or permuted views panic
/// (fisx's ops work on contiguous CNHW buffers only).
pub fn data<T>(t: &T4<T>) -> &[f32] {
    t.contiguous_slice().unwrap_or_else(|| panic!("tensor is not contiguous (dims {:?})", dims(t)))
}

/// Mutable access for in-place parameter updates; copies the buffer first only if it is
/// shared (copy-on-write).
pub fn data_mut(t: &mut T4) -> &mut [f32] {
    let d = dims(t);
    t.contiguous_slice_mut().unwrap_or_else(|| panic!("tensor is not contiguous (dims {d:?})"))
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
