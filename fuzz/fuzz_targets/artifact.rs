//! Fuzz target: any bytes as a guidance artifact never panic the loader or the runtime's queries.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| hint2::fuzzing::artifact(data));
