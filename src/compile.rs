//! The compiler pipeline as one call per stage: the facade the CLI and tests use.
//!
//! Today: spec text (+ env) → [`Resolved`] (parse, then resolve). Later stages
//! (translation, analysis, artifact) hang off the same facade.

use crate::diagnostic::Diagnostic;
use crate::env::Env;
use crate::resolve::{self, Resolved};
use crate::syntax;

/// Parses and resolves a spec; on failure, every diagnostic found.
pub fn front(source: &str, env: Option<&Env>) -> Result<Resolved, Vec<Diagnostic>> {
    let spec = syntax::parse_spec(source).map_err(|e| vec![e.to_diagnostic()])?;
    resolve::resolve(&spec, env, source)
}
