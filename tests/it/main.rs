//! The one integration-test binary: every module below is a test group.

mod artifact;
mod automata;
mod bench;
mod calvin;
mod calvin_bundle;

mod cli;
mod common;
mod diagnostics;
mod env;
mod exports;
mod fuzz_corpus;
mod lasso;
mod limits;
mod nn;
mod parse;
mod pour;
mod pour_bundle;
mod robustness;
mod roundtrip;
mod runtime;
mod schedulers;
mod specs;
mod tidy;
