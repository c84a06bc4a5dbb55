//! Fuzz target: parsing (and resolving, and rendering errors for) any bytes never panics.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| hint2::fuzzing::parse(data));
