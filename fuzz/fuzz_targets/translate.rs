//! Fuzz target: translation never panics, and its DBAs agree with the evaluator.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| hint2::fuzzing::translate(data));
