//! fisx's neural network layer on dfdx's tensors and autodiff tape: convolution and the other
//! hot-path ops as fused custom tape ops (dfdx 0.13's own conv needs its nightly feature, and
//! its modules and optimisers are compile-time sized), runtime-shaped parameters, Adam and
//! safetensors checkpoints.

pub mod act;
pub mod adam;
pub mod checkpoint;
pub mod conv;
mod direct;
pub mod gemm;
pub mod isa;
pub mod layers;
pub mod loss;
pub mod norm;
pub mod ops;
pub mod params;
pub mod shared;
pub mod tensor;

#[cfg(test)]
mod gradcheck;

/// Keeps freed memory in the process. Every training step allocates and frees the same
/// multi-megabyte activation buffers; glibc would hand them back to the kernel and fault
/// fresh zeroed pages in on the next step, which costs more than the arithmetic of the
/// smaller layers. Called once by the binary.
pub fn tune_allocator() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only adjusts glibc's allocation thresholds.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
        libc::mallopt(libc::M_TOP_PAD, 64 << 20);
    }
}

pub use act::Act;
pub use adam::Adam;
pub use conv::ConvGeom;
pub use layers::Mode;
pub use params::{ParamStore, Pid};
pub use tensor::{data, dims, tensor, Dev, Grads, Scalar, T4};
