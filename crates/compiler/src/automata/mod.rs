//! Automata over explicit alphabets: from LTL to deterministic Büchi automata.
//!
//! One folder per automaton kind, one file per algorithm (each names the paper
//! it implements):
//! - [`tgba`]: transition-based generalized Büchi automata; `couvreur`
//!   translates LTL to them (the route), `gastin_oddoux` is a second
//!   translation, checked against the same oracle;
//! - [`dba`]: deterministic Büchi automata (the output); `wdba` the minimal
//!   weak DBA of obligations, `minimize` state merging;
//! - [`dpa`]: deterministic parity automata; `determinize` (Safra–Piterman),
//!   `buchi_type` (Krishnan–Puri–Brayton);
//! - [`translate`]: the facade, formula → DBA or refusal;
//! - [`hoa`], [`dot`], [`labels`]: output (and HOA input for tests);
//!   [`equiv`]: language equivalence with a counterexample.

pub mod dba;
pub mod dot;
pub mod dpa;
pub mod equiv;
pub mod graph;
pub mod hoa;
pub mod labels;
pub mod letters;
pub mod stutter;
pub mod symbolic;
pub mod tgba;
pub mod translate;

/// How much text the HOA and DOT writers gather before writing it out.
pub(crate) const WRITE_CHUNK: usize = 1 << 16;

/// The text a writer makes, in memory (where writing cannot fail; the
/// writers emit UTF-8).
pub(crate) fn written(write: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>) -> String {
    let mut out = Vec::new();
    write(&mut out).expect("writing to memory does not fail");
    String::from_utf8(out).expect("the writers emit UTF-8")
}

/// A construction would exceed its state limit (`--max-states`); it stopped
/// when the limit was reached, with `states` built.
#[derive(Debug, Clone, PartialEq)]
pub struct TooLarge {
    pub states: usize,
}
