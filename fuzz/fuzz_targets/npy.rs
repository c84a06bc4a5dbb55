//! Fuzz target: any bytes as a `.npy` file or `.npz` archive never panic the reader, and what reads writes back equal.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| hint2::fuzzing::npy(data));
