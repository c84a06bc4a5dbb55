//! hint2: temporal-logic guidance for diffusion policies; the command-line
//! tools (`hint2c`, the compiler, and `hint2`, the runtime) over the workspace's
//! crates, re-exported here under one name.
//!
//! - [`hint2_contract`]: the artifact and the STL programs, and the helpers both
//!   sides share ([`artifact`], [`stl`], [`header`], [`fsutil`], [`rng`]);
//! - [`hint2_compiler`]: spec → artifact ([`syntax`], [`diagnostic`], [`env`],
//!   [`ltl`], [`resolve`], [`automata`], [`compile`]);
//! - [`hint2_runtime`]: artifact + bundle → guided control ([`nn`], [`npy`],
//!   [`engine`], [`diffusion`], [`bundle`], [`runtime`], [`sim`], [`plot`],
//!   [`train`]).
//!
//! This crate adds [`cli`] (both binaries' commands), [`experiment`] (what
//! `hint2 eval` runs) and [`fuzzing`] (the fuzz targets' bodies). See
//! `ARCHITECTURE.md` for the map.

pub use hint2_compiler::{automata, compile, diagnostic, env, ltl, resolve, syntax};
pub use hint2_contract::{artifact, fsutil, header, rng, stl};
pub use hint2_runtime::{bundle, diffusion, engine, nn, npy, plot, runtime, sim, train};

pub mod cli;
pub mod experiment;
pub mod fuzzing;
