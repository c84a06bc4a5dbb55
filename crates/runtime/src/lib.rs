//! hint2-runtime: guided control of a diffusion policy from a guidance
//! artifact and a model bundle.
//!
//! [`bundle`] loads the exported models (ONNX) and checks them; [`engine`] runs
//! forward passes on ONNX Runtime, [`nn`] (the gradient engine) runs the world
//! models where a gradient is needed; [`diffusion`] samples action chunks;
//! [`runtime`] scores and steers them and runs episodes in the environments of
//! [`sim`] (Toy Squares, and the MuJoCo UR5e tabletop with the `mujoco`
//! feature); [`train`] trains the Toy Squares bundle; [`plot`] draws results.
//! It depends on the artifact alone ([`hint2_contract`]), never on the compiler.

// Numeric kernels index several parallel tables; index loops are clearer there.
#![allow(clippy::needless_range_loop)]

pub mod bundle;
pub mod diffusion;
pub mod engine;
pub mod nn;
pub mod npy;
pub mod plot;
pub mod runtime;
pub mod sim;
pub mod train;
