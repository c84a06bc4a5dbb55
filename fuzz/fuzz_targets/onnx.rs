//! Fuzz target: any bytes as an ONNX model never panic the loader, and a model that loads runs forward and backward.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| hint2::fuzzing::onnx(data));
