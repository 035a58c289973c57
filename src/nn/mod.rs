//! fisx's neural network layer on dfdx's tensors and autodiff tape: convolution and the other
//! hot-path ops as fused custom tape ops (dfdx 0.13's own conv needs its nightly feature, and
//! its modules and optimisers are compile-time sized), runtime-shaped parameters, Adam and
//! safetensors checkpoints.

pub mod act;
pub mod adam;
pub mod checkpoint;
pub mod conv;
pub mod gemm;
pub mod layers;
pub mod loss;
pub mod norm;
pub mod ops;
pub mod params;
pub mod tensor;

#[cfg(test)]
mod gradcheck;

pub use act::Act;
pub use adam::Adam;
pub use conv::ConvGeom;
pub use layers::Mode;
pub use params::{ParamStore, Pid};
pub use tensor::{data, dims, tensor, Dev, Grads, Scalar, T4};
