//! hint2-contract: what the compiler hands the runtime, and the little both
//! sides share.
//!
//! [`artifact`] is the guidance artifact (`hint2-guidance` JSON) with its
//! validation and the scoring pieces of Proposition 1; [`stl`] the resolved STL
//! predicates, their margin programs and robustness. [`header`] checks the
//! format label and version of every hint2 JSON file, [`fsutil`] writes files
//! atomically and hashes them, [`rng`] is the seeded PRNG. This crate depends
//! on neither the compiler nor the runtime: both depend on it.

// Index loops over parallel tables are clearer than zipped iterators here.
#![allow(clippy::needless_range_loop)]

pub mod artifact;
pub mod fsutil;
pub mod header;
pub mod rng;
pub mod stl;
