//! Fuzz target: whatever parses prints back to text that parses to the same tree.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| hint2::fuzzing::roundtrip(data));
