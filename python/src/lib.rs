//! `hint2._native`, the Rust half of the Python package `hint2` (PyO3): the
//! compiler, the artifact with its tracker, Proposition 1's score J and its
//! gradient, the safety robustness and its gradient, and the ONNX-bundle
//! controller, over numpy arrays.
//!
//! The Python half (`python/hint2/`) re-exports these, decides whether a spec
//! argument is a path or text, turns the compiler's warnings into Python
//! `warnings`, and adds `hint2.torch`. docs/python.md is the user's guide.
//!
//! Invariants: no function here panics on any input a Python caller can
//! give (shapes, dtypes, values and names are checked first and refused with
//! `ValueError` or one of the package's exceptions naming the problem); the
//! numerical work runs with the interpreter detached (`Python::detach`), on
//! the callers' numpy buffers where their dtype and layout allow it.

mod arrays;
mod artifact;
mod compile;
mod errors;
mod guide;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SpecError", py.get_type::<errors::SpecError>())?;
    m.add("ArtifactError", py.get_type::<errors::ArtifactError>())?;
    m.add("BundleError", py.get_type::<errors::BundleError>())?;
    m.add_class::<artifact::Artifact>()?;
    m.add_class::<artifact::Tracker>()?;
    m.add_class::<guide::Guide>()?;
    m.add_class::<guide::World>()?;
    m.add_class::<guide::Env>()?;
    m.add_function(wrap_pyfunction!(compile::compile_text, m)?)?;
    m.add_function(wrap_pyfunction!(compile::compile_file, m)?)?;
    m.add_function(wrap_pyfunction!(artifact::bench_score_rust, m)?)?;
    m.add(
        "DEFAULT_GAMMA",
        hint2_compiler::compile::guidance::DEFAULT_GAMMA,
    )?;
    m.add(
        "DEFAULT_MAX_STATES",
        hint2_compiler::automata::translate::DEFAULT_MAX_STATES,
    )?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
