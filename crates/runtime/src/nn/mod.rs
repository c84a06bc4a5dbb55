//! A small ONNX interpreter for the runtime's models: ONNX files (with
//! their external data) are read into an executable [`graph::Graph`] (a
//! documented subset of the operators: the MLP vocabulary of diffusion
//! policies and world models, plus the shape arithmetic PyTorch's exporters
//! emit for a dynamic batch), run forward on the CPU in f32, and
//! differentiated in reverse mode with respect to chosen inputs (for
//! guidance, through a [`FrozenGraph`] whose weights are packed once) or to
//! the weights (for training); graphs built in Rust are written back as ONNX
//! that onnxruntime reads. A model the engine cannot run is refused with
//! [`LoadError::Unsupported`], naming the node.
//!
//! Part of the runtime side: it imports nothing of the compiler.

pub mod adam;
pub mod builder;
pub mod error;
pub mod exec;
pub mod external;
pub mod gemm;
pub mod graph;
pub mod onnx;
pub mod ops;
pub mod shape;
// AVX-512 intrinsics are stable from rustc 1.89 (build.rs sets the cfg);
// the crate's MSRV is older, hence the allowance.
#[cfg(all(target_arch = "x86_64", hint2_avx512))]
#[allow(clippy::incompatible_msrv)]
mod simd;
pub mod tensor;

pub use error::{LoadError, NnError, UnsupportedNode};
pub use exec::FrozenGraph;
pub use graph::Graph;
pub use tensor::Tensor;
