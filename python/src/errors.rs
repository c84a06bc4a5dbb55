//! The package's exceptions and the conversions of the libraries' errors into
//! them: every message names the input and the problem, as the CLI's do.

use std::path::Path;

use hint2_contract::fsutil::ReadError;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    hint2,
    SpecError,
    PyValueError,
    "A spec the compiler refuses. str() is the rendered diagnostics, as `hint2c compile` prints them; \
     .code, .line and .column locate the first error (line and column from 1)."
);
pyo3::create_exception!(
    hint2,
    ArtifactError,
    PyValueError,
    "An artifact file that is not a valid hint2-guidance artifact; the message names the field."
);
pyo3::create_exception!(
    hint2,
    BundleError,
    PyValueError,
    "A model bundle that does not load, or does not fit the artifact; the message names the file."
);

/// `ValueError(message)`.
pub fn value(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// A text file that could not be read: `FileNotFoundError`, `OSError`, or
/// `ValueError` (too large, not UTF-8), naming the file and what it is.
pub fn read(what: &str, path: &Path, e: ReadError) -> PyErr {
    let message = format!("cannot read {what} `{}`: {e}", path.display());
    match e {
        ReadError::Io(io) if io.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(message)
        }
        ReadError::Io(_) => PyOSError::new_err(message),
        ReadError::TooLarge(_) | ReadError::NotUtf8(_) => value(message),
    }
}

/// A file that could not be written.
pub fn write(path: &Path, e: std::io::Error) -> PyErr {
    PyOSError::new_err(format!("cannot write `{}`: {e}", path.display()))
}
