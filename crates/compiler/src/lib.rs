//! hint2-compiler: spec text (and an env description) to a guidance artifact.
//!
//! [`syntax`] parses a spec, [`resolve`] resolves its names against an env
//! description ([`env`]) into an LTL formula ([`ltl`]) whose atoms are labels or
//! STL predicates, [`automata`] translates it into a deterministic Büchi
//! automaton (or refuses it with a witness), and [`compile`] builds the artifact
//! ([`hint2_contract::artifact`]); every stage reports through [`diagnostic`].
//! Nothing here runs a model: the runtime never depends on this crate.

// Automata code indexes several parallel tables by state; index loops are clearer there.
#![allow(clippy::needless_range_loop)]

pub mod automata;
pub mod compile;
pub mod diagnostic;
pub mod env;
pub mod ltl;
pub mod resolve;
pub mod syntax;
