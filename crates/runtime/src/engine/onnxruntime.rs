//! ONNX Runtime sessions: the engine for every forward pass of the bundle's
//! models (the policy's denoising steps, f_hi in selection mode, f_lo in the
//! stl-gpc baseline), through the `ort` crate with `load-dynamic`.
//!
//! The library is not linked at build time: it is loaded on first use from
//! `HINT2_ORT_LIB` if set, else from the path baked in by
//! `.cargo/config.toml` (`third_party/onnxruntime/lib/`, where
//! `scripts/setup-onnxruntime.sh` puts the pinned PyPI wheel's
//! `libonnxruntime.so.1.32.0`). A missing or too old library is an
//! [`OrtError`] naming the path and the set-up command, never a panic (the
//! `ort` crate panics when its API is used before a library is loaded, so
//! every entry point here goes through [`environment`] first).
//!
//! Sessions run on `threads` intra-op threads (default 1: the machines have
//! two cores and the controller's own work runs beside), no inter-op
//! parallelism, all graph optimizations. A session is behind a mutex: `ort`
//! runs need `&mut Session`, and the runtime shares the bundle by reference.
//!
//! Cost: one run copies the inputs into ONNX Runtime tensors and the outputs
//! back into [`Tensor`]s (a few µs for the runtime's sizes), plus ONNX
//! Runtime's own per-call overhead (about 10–20 µs on this machine).

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use ort::environment::Environment;
use ort::session::Session;
use ort::session::builder::GraphOptimizationLevel;
use ort::value::{TensorElementType, TensorRef, ValueType};

use crate::nn::Tensor;

/// The ONNX Runtime release the project pins (scripts/onnxruntime-requirements.txt).
pub const PINNED_VERSION: &str = "1.32.0";

/// A failure of ONNX Runtime or of loading it, with what was being done.
#[derive(Clone, Debug, PartialEq)]
pub struct OrtError(pub String);

impl fmt::Display for OrtError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for OrtError {}

/// Where ONNX Runtime executes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Provider {
    /// ONNX Runtime's CPU provider (MLAS).
    #[default]
    Cpu,
    /// The CUDA provider: needs `--features cuda` and a GPU build of the
    /// library in `HINT2_ORT_LIB` (untested on the project's machines).
    Cuda,
}

/// How sessions are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SessionOptions {
    /// Intra-op threads (≥ 1).
    pub threads: usize,
    pub provider: Provider,
}

impl Default for SessionOptions {
    fn default() -> SessionOptions {
        SessionOptions {
            threads: 1,
            provider: Provider::Cpu,
        }
    }
}

/// The library path: `HINT2_ORT_LIB`, else the build-time default.
pub fn library_path() -> PathBuf {
    match std::env::var_os("HINT2_ORT_LIB") {
        Some(p) if !p.is_empty() => PathBuf::from(p),
        _ => PathBuf::from(
            option_env!("HINT2_ORT_DEFAULT_LIB").unwrap_or("libonnxruntime.so.1.32.0"),
        ),
    }
}

static ENVIRONMENT: OnceLock<Result<Environment, OrtError>> = OnceLock::new();

/// The process's ONNX Runtime environment, loading the library on first use.
pub fn environment() -> Result<&'static Environment, OrtError> {
    ENVIRONMENT
        .get_or_init(|| {
            let path = library_path();
            let setup = format!(
                "run `bash scripts/setup-onnxruntime.sh` (it fetches ONNX Runtime {PINNED_VERSION} from PyPI), \
                 or set HINT2_ORT_LIB to a libonnxruntime.so of version 1.{} or newer ({PINNED_VERSION} is the tested one)",
                ort::MINOR_VERSION
            );
            // The file checked is the file loaded: an absolute, resolved path.
            let path = match path.canonicalize() {
                Ok(p) if p.is_file() => p,
                _ => {
                    return Err(OrtError(format!(
                        "the ONNX Runtime library is missing: no file at `{}`; {setup}",
                        path.display()
                    )));
                }
            };
            let builder = ort::init_from(&path).map_err(|e| {
                OrtError(format!(
                    "cannot load ONNX Runtime from `{}`: {e}; {setup}",
                    path.display()
                ))
            })?;
            builder.with_name("hint2").build().map_err(|e| {
                OrtError(format!("cannot start ONNX Runtime: {e}"))
            })
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// The version string of the loaded library.
pub fn version() -> Result<String, OrtError> {
    environment()?;
    Ok(ort::info()
        .split(',')
        .find_map(|p| p.trim().strip_prefix("git-branch=rel-"))
        .unwrap_or(PINNED_VERSION)
        .to_string())
}

/// One declared dimension of a model input or output.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Dim {
    Fixed(usize),
    /// A symbolic dimension and its name as the exporter wrote it (may be empty).
    Symbolic(String),
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Dim::Fixed(n) => write!(f, "{n}"),
            Dim::Symbolic(s) if s.is_empty() => f.write_str("?"),
            Dim::Symbolic(s) => write!(f, "\"{s}\""),
        }
    }
}

/// A declared model input or output: name, element type and dims.
#[derive(Clone, Debug, PartialEq)]
pub struct Decl {
    pub name: String,
    /// `None` when it is not a tensor.
    pub elem: Option<String>,
    pub float32: bool,
    pub dims: Vec<Dim>,
}

impl Decl {
    /// `[batch, 16, "noise_dim_2"]`-style text of the dims.
    pub fn dims_text(&self) -> String {
        let d: Vec<String> = self.dims.iter().map(Dim::to_string).collect();
        format!("[{}]", d.join(", "))
    }
}

fn decl(name: &str, t: &ValueType) -> Decl {
    match t {
        ValueType::Tensor {
            ty,
            shape,
            dimension_symbols,
        } => Decl {
            name: name.to_string(),
            elem: Some(format!("{ty:?}").to_lowercase()),
            float32: *ty == TensorElementType::Float32,
            dims: shape
                .iter()
                .enumerate()
                .map(|(i, &d)| {
                    if d >= 0 {
                        Dim::Fixed(d as usize)
                    } else {
                        Dim::Symbolic(
                            dimension_symbols
                                .get(i)
                                .map(|s| s.to_string())
                                .unwrap_or_default(),
                        )
                    }
                })
                .collect(),
        },
        _ => Decl {
            name: name.to_string(),
            elem: None,
            float32: false,
            dims: vec![],
        },
    }
}

/// An ONNX model in an ONNX Runtime session.
pub struct OrtModel {
    session: Mutex<Session>,
    /// The model's inputs and outputs as declared in the file.
    pub inputs: Vec<Decl>,
    pub outputs: Vec<Decl>,
    /// The file, for messages.
    pub path: PathBuf,
}

impl fmt::Debug for OrtModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("OrtModel")
            .field("path", &self.path)
            .field("inputs", &self.inputs)
            .field("outputs", &self.outputs)
            .finish()
    }
}

impl OrtModel {
    /// Opens a model file (external data next to it, as ONNX Runtime
    /// resolves it: callers check those paths first).
    pub fn load(path: &Path, opts: SessionOptions) -> Result<OrtModel, OrtError> {
        let env = environment()?;
        let fail = |what: &str, e: &dyn fmt::Display| {
            OrtError(format!("ONNX Runtime {what}: {}", e.to_string().trim()))
        };
        let mut b = Session::builder(env)
            .map_err(|e| fail("cannot make a session", &e))?
            .with_optimization_level(GraphOptimizationLevel::All)
            .map_err(|e| fail("refused the options", &e))?
            .with_intra_threads(opts.threads.max(1))
            .map_err(|e| fail("refused the options", &e))?
            .with_inter_threads(1)
            .map_err(|e| fail("refused the options", &e))?;
        if opts.provider == Provider::Cuda {
            b = with_cuda(b)?;
        }
        let session = b
            .commit_from_file(path)
            .map_err(|e| fail("rejected the model", &e))?;
        let inputs = session
            .inputs()
            .iter()
            .map(|o| decl(o.name(), o.dtype()))
            .collect();
        let outputs = session
            .outputs()
            .iter()
            .map(|o| decl(o.name(), o.dtype()))
            .collect();
        Ok(OrtModel {
            session: Mutex::new(session),
            inputs,
            outputs,
            path: path.to_path_buf(),
        })
    }

    /// Runs the model on named f32 inputs; returns every output, in the
    /// model's output order.
    pub fn run_named(&self, feeds: &[(&str, &Tensor)]) -> Result<Vec<Tensor>, OrtError> {
        let fail = |e: ort::Error| OrtError(format!("ONNX Runtime: {}", e.to_string().trim()));
        let mut values = Vec::with_capacity(feeds.len());
        for (name, t) in feeds {
            let v =
                TensorRef::from_array_view((t.shape.clone(), t.data.as_slice())).map_err(fail)?;
            values.push((name.to_string(), v));
        }
        let mut session = self
            .session
            .lock()
            .map_err(|_| OrtError("ONNX Runtime session poisoned by an earlier panic".into()))?;
        let out = session.run(values).map_err(fail)?;
        let mut res = Vec::with_capacity(self.outputs.len());
        for d in &self.outputs {
            let v = out
                .get(d.name.as_str())
                .ok_or_else(|| OrtError(format!("ONNX Runtime returned no output `{}`", d.name)))?;
            let (shape, data) = v.try_extract_tensor::<f32>().map_err(|_| {
                OrtError(format!(
                    "output `{}` is not a float32 tensor ({})",
                    d.name,
                    d.elem.as_deref().unwrap_or("not a tensor")
                ))
            })?;
            res.push(Tensor::new(
                shape.iter().map(|&x| x.max(0) as usize).collect(),
                data.to_vec(),
            ));
        }
        Ok(res)
    }
}

#[cfg(feature = "cuda")]
fn with_cuda(
    b: ort::session::builder::SessionBuilder,
) -> Result<ort::session::builder::SessionBuilder, OrtError> {
    b.with_execution_providers([ort::ep::CUDA::default().build().error_on_failure()])
        .map_err(|e| OrtError(format!("the CUDA execution provider is unavailable: {e}")))
}

#[cfg(not(feature = "cuda"))]
fn with_cuda(
    _: ort::session::builder::SessionBuilder,
) -> Result<ort::session::builder::SessionBuilder, OrtError> {
    Err(OrtError(
        "`--provider cuda` needs hint2 built with `--features cuda` and a GPU build of ONNX Runtime in HINT2_ORT_LIB"
            .into(),
    ))
}
