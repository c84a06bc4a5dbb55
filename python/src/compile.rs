//! `hint2.compile`: spec text or file (+ env file) → [`Artifact`], the same
//! pipeline and the same bytes as `hint2c compile` (one in-process call of
//! `hint2_compiler::compile::compile`), refusals as `SpecError` carrying the
//! CLI's rendered text, and warnings rendered the same way.

use std::path::{Path, PathBuf};

use hint2_compiler::automata::translate::TranslateOptions;
use hint2_compiler::compile::{self, CompileOptions, guidance::GuidanceOptions};
use hint2_compiler::diagnostic::{Diagnostic, render};
use hint2_compiler::env::Env;
use hint2_compiler::syntax::span::LineIndex;
use hint2_contract::fsutil::{MAX_ENV_INPUT, MAX_TEXT_INPUT, read_text_limited};
use pyo3::prelude::*;

use crate::artifact::Artifact;
use crate::errors::{self, SpecError};

/// The env description and its text (the artifact records its hash).
fn load_env(path: &Path) -> PyResult<(Env, String)> {
    let text =
        read_text_limited(path, MAX_ENV_INPUT).map_err(|e| errors::read("env file", path, e))?;
    let env = Env::from_json(&text)
        .map_err(|e| errors::value(format!("env file `{}`: {e}", path.display())))?;
    Ok((env, text))
}

fn options(gamma: f64, strict: bool, max_states: usize, letters: &str) -> PyResult<CompileOptions> {
    let Some(letters) = compile::Letters::from_name(letters) else {
        return Err(errors::value(format!(
            "letters = {letters:?} is not one of \"auto\", \"all\", \"feasible\""
        )));
    };
    if !(gamma > 0.0 && gamma <= 1.0) {
        return Err(errors::value(format!(
            "gamma = {gamma} is not a discount in (0, 1]"
        )));
    }
    if !hint2_compiler::automata::translate::MAX_STATES_RANGE.contains(&max_states) {
        return Err(errors::value(format!(
            "max_states = {max_states} is not a number of states from 1 to 10000000"
        )));
    }
    Ok(CompileOptions {
        translate: TranslateOptions {
            max_states,
            ..Default::default()
        },
        letters,
        guidance: GuidanceOptions { gamma, strict },
    })
}

/// The refusal as a `SpecError`: the rendered diagnostics (warnings first,
/// as the CLI prints them), and the first error's code and position.
fn refused(py: Python<'_>, name: &str, source: &str, diags: &[Diagnostic]) -> PyErr {
    let text = render::to_string(name, source, diags);
    let first = diags.iter().find(|d| d.is_error()).or(diags.first());
    let err = SpecError::new_err(text.trim_end().to_string());
    let value = err.value(py);
    let code = first.and_then(|d| d.code);
    let pos = first
        .and_then(|d| d.primary.as_ref())
        .map(|l| LineIndex::new(source).position(l.span.start as usize));
    // Setting attributes on a fresh exception instance cannot fail.
    let _ = value.setattr("code", code);
    let _ = value.setattr("line", pos.map(|p| p.line));
    let _ = value.setattr("column", pos.map(|p| p.column));
    let _ = value.setattr("name", name);
    err
}

fn run(
    py: Python<'_>,
    name: &str,
    source: &str,
    env: Option<PathBuf>,
    opts: CompileOptions,
) -> PyResult<(Artifact, Vec<String>)> {
    let env = env.as_deref().map(load_env).transpose()?;
    let out =
        py.detach(|| compile::compile(source, env.as_ref().map(|e| (&e.0, e.1.as_str())), opts));
    match out {
        Ok(c) => {
            let warnings = c
                .warnings
                .iter()
                .map(|w| {
                    render::to_string(name, source, std::slice::from_ref(w))
                        .trim_end()
                        .to_string()
                })
                .collect();
            Ok((Artifact::new(c.artifact), warnings))
        }
        Err(diags) => Err(refused(py, name, source, &diags)),
    }
}

/// Compiles spec text (`name` labels it in diagnostics, as the CLI's
/// `<formula>` does for `-f`). Returns the artifact and the rendered warnings.
#[pyfunction]
#[allow(clippy::too_many_arguments)] // one per keyword argument of `hint2.compile`
#[pyo3(signature = (text, env=None, gamma=compile::guidance::DEFAULT_GAMMA, strict=false, max_states=hint2_compiler::automata::translate::DEFAULT_MAX_STATES, name="<formula>", letters="auto"))]
pub fn compile_text(
    py: Python<'_>,
    text: &str,
    env: Option<PathBuf>,
    gamma: f64,
    strict: bool,
    max_states: usize,
    name: &str,
    letters: &str,
) -> PyResult<(Artifact, Vec<String>)> {
    let opts = options(gamma, strict, max_states, letters)?;
    run(py, name, text, env, opts)
}

/// Compiles a spec file (read with the CLI's size limit; its path, as
/// given, labels the diagnostics).
#[pyfunction]
#[pyo3(signature = (path, env=None, gamma=compile::guidance::DEFAULT_GAMMA, strict=false, max_states=hint2_compiler::automata::translate::DEFAULT_MAX_STATES, letters="auto"))]
pub fn compile_file(
    py: Python<'_>,
    path: PathBuf,
    env: Option<PathBuf>,
    gamma: f64,
    strict: bool,
    max_states: usize,
    letters: &str,
) -> PyResult<(Artifact, Vec<String>)> {
    let opts = options(gamma, strict, max_states, letters)?;
    let source =
        read_text_limited(&path, MAX_TEXT_INPUT).map_err(|e| errors::read("spec", &path, e))?;
    run(py, &path.display().to_string(), &source, env, opts)
}
