//! hint2: temporal-logic guidance for diffusion policies.
//!
//! The compiler side (`hint2c`) reads a spec ([`syntax`]), resolves its names
//! against an env description ([`env`], [`resolve`]) into an LTL formula
//! ([`ltl`]) whose atoms are labels or STL predicates ([`stl`]), and reports on it
//! through [`diagnostic`]. See `ARCHITECTURE.md` for the map.

// Automata code indexes several parallel tables by state; index loops are clearer there.
#![allow(clippy::needless_range_loop)]

pub mod artifact;
pub mod automata;
pub mod bundle;
pub mod cli;
pub mod compile;
pub mod diagnostic;
pub mod diffusion;
pub mod engine;
pub mod env;
pub mod experiment;
pub mod fsutil;
pub mod fuzzing;
pub mod header;
pub mod ltl;
pub mod nn;
pub mod npy;
pub mod plot;
pub mod resolve;
pub mod rng;
pub mod runtime;
pub mod sim;
pub mod stl;
pub mod syntax;
pub mod train;
