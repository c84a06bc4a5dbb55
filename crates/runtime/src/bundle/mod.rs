//! The model bundle (`hint2-bundle`, version 1): a folder with
//! `manifest.json` and three ONNX models, the export contract for users who
//! bring their own policy and world models (`docs/bundle.md`).
//!
//! - `policy.onnx`: `obs` [B, T_o, S], `sample` [B, H, A], `timestep` [B] →
//!   `noise` [B, H, A] (an unconditioned ε-prediction diffusion policy);
//! - `hi.onnx`: `state` [B, S], `label` [B, L], `actions` [B, C, A] →
//!   `logits` [B, N, L] (the next N distinct label sets after the current one);
//! - `lo.onnx`: `state` [B, S], `action` [B, A] → `delta` [B, S] (the
//!   normalized state change of one step).
//!
//! States, actions and deltas are min–max normalized to [−1, 1] with the
//! manifest's statistics; labels are 0/1 in the manifest's label order.
//!
//! The loader checks the format and version, every size, the files' SHA-256,
//! that each model's inputs and outputs have the contract's names and shapes,
//! and runs each model once on a batch of two; [`Bundle::check_artifact`]
//! checks that an artifact speaks about the same labels and Σ_M. Every refusal
//! names the file and the field.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::diffusion::{Method, Schedule};
use crate::engine::onnxruntime::Dim;
use crate::engine::{Model, SessionOptions};
use crate::nn::{FrozenGraph, Graph, Tensor};
use hint2_contract::artifact::Artifact;
use hint2_contract::fsutil::write_atomic;
use hint2_contract::rng::Rng;

pub const FORMAT: &str = "hint2-bundle";
pub const VERSION: u64 = 1;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: String,
    pub version: u64,
    pub env_id: String,
    #[serde(default)]
    pub description: String,
    /// AP_hi in model order (the `label` input and the `logits` output).
    pub labels: Vec<String>,
    /// Σ_M: the feasible label sets, label indices increasing.
    pub sigma_m: Vec<Vec<u32>>,
    pub state_dim: usize,
    pub action_dim: usize,
    pub obs_horizon: usize,
    pub pred_horizon: usize,
    pub exec_horizon: usize,
    /// Actions per chunk that `hi` reads (C).
    pub hi_chunk: usize,
    /// Label segments that `hi` predicts (N).
    pub hi_segments: usize,
    pub normalization: Normalization,
    pub scheduler: SchedulerSpec,
    pub models: Models,
    /// How the models were made (free-form, for provenance).
    #[serde(default)]
    pub training: serde_json::Value,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    pub min: Vec<f32>,
    pub max: Vec<f32>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normalization {
    pub state: Range,
    pub action: Range,
    pub delta: Range,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SchedulerSpec {
    pub train_steps: usize,
    pub beta_schedule: String,
    pub prediction: String,
    pub clip_sample: bool,
    /// The default sampler at run time.
    pub inference: Method,
    pub inference_steps: usize,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Models {
    pub policy: ModelFile,
    pub hi: ModelFile,
    pub lo: ModelFile,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    pub file: String,
    pub sha256: String,
    /// External data files the model refers to (the default PyTorch exporter
    /// writes `NAME.onnx.data`), each with its hash.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub data: Vec<DataFile>,
    pub inputs: Vec<TensorSpec>,
    pub outputs: Vec<TensorSpec>,
}

/// The three models of a bundle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The unconditioned diffusion policy (ε-prediction).
    Policy,
    /// f_hi, the high-level label world model.
    Hi,
    /// f_lo, the low-level dynamics world model.
    Lo,
}

impl Role {
    pub const ALL: [Role; 3] = [Role::Policy, Role::Hi, Role::Lo];

    /// Its name in the manifest (`models.NAME`) and its file (`NAME.onnx`).
    pub fn name(self) -> &'static str {
        match self {
            Role::Policy => "policy",
            Role::Hi => "hi",
            Role::Lo => "lo",
        }
    }

    /// Does guidance take gradients through it (the world models)?
    pub fn needs_gradients(self) -> bool {
        !matches!(self, Role::Policy)
    }
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Models {
    /// The entry of one role.
    pub fn get(&self, role: Role) -> &ModelFile {
        match role {
            Role::Policy => &self.policy,
            Role::Hi => &self.hi,
            Role::Lo => &self.lo,
        }
    }

    /// Sets the entry of one role.
    pub fn set(&mut self, role: Role, mf: ModelFile) {
        match role {
            Role::Policy => self.policy = mf,
            Role::Hi => self.hi = mf,
            Role::Lo => self.lo = mf,
        }
    }
}

impl SchedulerSpec {
    /// diffusion_policy's training schedule (100 steps, `squaredcos_cap_v2`,
    /// ε-prediction, clipping), sampled with DDIM in `inference_steps` steps.
    pub fn diffusion_policy(inference_steps: usize) -> SchedulerSpec {
        SchedulerSpec {
            train_steps: 100,
            beta_schedule: "squaredcos_cap_v2".into(),
            prediction: "epsilon".into(),
            clip_sample: true,
            inference: Method::Ddim,
            inference_steps,
        }
    }
}

/// An external data file of a model: a plain name in the bundle folder.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataFile {
    pub file: String,
    pub sha256: String,
}

/// A named tensor and its shape; `"batch"` marks the free batch dimension.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensorSpec {
    pub name: String,
    pub shape: Vec<serde_json::Value>,
}

/// A loaded, checked bundle.
#[derive(Debug)]
pub struct Bundle {
    pub dir: PathBuf,
    pub manifest: Manifest,
    /// Forward passes on ONNX Runtime only.
    pub policy: Model,
    /// On ONNX Runtime and, if it can, on the gradient engine.
    pub hi: Model,
    pub lo: Model,
    pub schedule: Schedule,
}

/// What kind of problem a bundle has (what a caller, or a test, can match).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BundleErrorKind {
    /// A file cannot be read.
    Io,
    /// The manifest is not JSON, has another format or version, or a field
    /// is missing or out of range.
    Manifest,
    /// A file's SHA-256 is not the manifest's.
    Hash,
    /// A model file is not a valid ONNX model, refers to bad external data,
    /// does not load on ONNX Runtime, or fails its dry run.
    Model,
    /// A model's inputs or outputs (declared or actual) are not the contract's.
    Contract,
    /// The bundle and an artifact disagree (env, labels, Σ_M, state size).
    Mismatch,
}

/// A problem with a bundle: its kind, where (file and field) and what.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{at}: {message}")]
pub struct BundleError {
    pub kind: BundleErrorKind,
    pub at: String,
    pub message: String,
}

fn fail<T>(
    kind: BundleErrorKind,
    at: impl Into<String>,
    message: impl Into<String>,
) -> Result<T, BundleError> {
    Err(BundleError {
        kind,
        at: at.into(),
        message: message.into(),
    })
}

/// A manifest problem.
fn bad<T>(at: impl Into<String>, message: impl Into<String>) -> Result<T, BundleError> {
    fail(BundleErrorKind::Manifest, at, message)
}

pub use hint2_contract::fsutil::sha256_hex;

/// Tensor names with their shapes (`None` = the batch dimension).
pub type Signature = Vec<(&'static str, Vec<Option<usize>>)>;

impl Manifest {
    /// The contract's inputs and outputs of each model: (name, shape with None = batch).
    pub fn contract(&self, role: Role) -> (Signature, Signature) {
        let (s, a, l) = (self.state_dim, self.action_dim, self.labels.len());
        match role {
            Role::Policy => (
                vec![
                    ("obs", vec![None, Some(self.obs_horizon), Some(s)]),
                    ("sample", vec![None, Some(self.pred_horizon), Some(a)]),
                    ("timestep", vec![None]),
                ],
                vec![("noise", vec![None, Some(self.pred_horizon), Some(a)])],
            ),
            Role::Hi => (
                vec![
                    ("state", vec![None, Some(s)]),
                    ("label", vec![None, Some(l)]),
                    ("actions", vec![None, Some(self.hi_chunk), Some(a)]),
                ],
                vec![("logits", vec![None, Some(self.hi_segments), Some(l)])],
            ),
            Role::Lo => (
                vec![
                    ("state", vec![None, Some(s)]),
                    ("action", vec![None, Some(a)]),
                ],
                vec![("delta", vec![None, Some(s)])],
            ),
        }
    }

    /// The field checks after the header (`header::check` has read the
    /// format and version before the manifest was deserialized).
    fn validate(&self) -> Result<(), BundleError> {
        let at = "manifest.json";
        let f = |field: &str| format!("{at}: field `{field}`");
        for (name, v) in [
            ("state_dim", self.state_dim),
            ("action_dim", self.action_dim),
            ("obs_horizon", self.obs_horizon),
            ("pred_horizon", self.pred_horizon),
            ("exec_horizon", self.exec_horizon),
            ("hi_chunk", self.hi_chunk),
            ("hi_segments", self.hi_segments),
        ] {
            if v == 0 || v > 4096 {
                return bad(f(name), format!("{v} is not a size in 1..=4096"));
            }
        }
        if self.exec_horizon > self.pred_horizon {
            return bad(
                f("exec_horizon"),
                format!(
                    "{} exceeds pred_horizon {}",
                    self.exec_horizon, self.pred_horizon
                ),
            );
        }
        if self.hi_chunk > self.pred_horizon {
            return bad(
                f("hi_chunk"),
                format!(
                    "{} exceeds pred_horizon {}",
                    self.hi_chunk, self.pred_horizon
                ),
            );
        }
        if self.labels.is_empty() || self.labels.len() > 64 {
            return bad(f("labels"), "between 1 and 64 labels are needed");
        }
        for (i, l) in self.labels.iter().enumerate() {
            if l.is_empty() || self.labels[..i].contains(l) {
                return bad(
                    f(&format!("labels[{i}]")),
                    format!("\"{l}\" is empty or repeated"),
                );
            }
        }
        if self.sigma_m.is_empty() {
            return bad(f("sigma_m"), "Σ_M is empty");
        }
        for (h, set) in self.sigma_m.iter().enumerate() {
            if set.windows(2).any(|w| w[0] >= w[1])
                || set.iter().any(|&i| i as usize >= self.labels.len())
            {
                return bad(
                    f(&format!("sigma_m[{h}]")),
                    "label indices must be increasing and below the number of labels",
                );
            }
        }
        let n = &self.normalization;
        for (name, r, d) in [
            ("state", &n.state, self.state_dim),
            ("action", &n.action, self.action_dim),
            ("delta", &n.delta, self.state_dim),
        ] {
            if r.min.len() != d || r.max.len() != d {
                return bad(
                    f(&format!("normalization.{name}")),
                    format!(
                        "{} minima and {} maxima for {d} components",
                        r.min.len(),
                        r.max.len()
                    ),
                );
            }
            if let Some(i) = (0..d)
                .find(|&i| !(r.min[i].is_finite() && r.max[i].is_finite() && r.max[i] >= r.min[i]))
            {
                return bad(
                    f(&format!("normalization.{name}")),
                    format!("component {i}: need finite min ≤ max"),
                );
            }
        }
        let s = &self.scheduler;
        if s.train_steps == 0 || s.train_steps > 10_000 {
            return bad(
                f("scheduler.train_steps"),
                format!("{} is not in 1..=10000", s.train_steps),
            );
        }
        if s.beta_schedule != "squaredcos_cap_v2" {
            return bad(
                f("scheduler.beta_schedule"),
                format!(
                    "\"{}\": only \"squaredcos_cap_v2\" is supported",
                    s.beta_schedule
                ),
            );
        }
        if s.prediction != "epsilon" {
            return bad(
                f("scheduler.prediction"),
                format!("\"{}\": only \"epsilon\" is supported", s.prediction),
            );
        }
        if !s.clip_sample {
            return bad(
                f("scheduler.clip_sample"),
                "only clip_sample = true is supported",
            );
        }
        if s.inference_steps == 0 || s.inference_steps > s.train_steps {
            return bad(
                f("scheduler.inference_steps"),
                format!("{} is not in 1..={}", s.inference_steps, s.train_steps),
            );
        }
        Ok(())
    }

    /// Normalizes a raw value into [−1, 1] (a constant component maps to 0).
    pub fn normalize(r: &Range, x: &[f64]) -> Vec<f32> {
        x.iter()
            .enumerate()
            .map(|(i, &v)| {
                let (lo, hi) = (f64::from(r.min[i]), f64::from(r.max[i]));
                if hi > lo {
                    (2.0 * (v - lo) / (hi - lo) - 1.0) as f32
                } else {
                    0.0
                }
            })
            .collect()
    }

    pub fn denormalize(r: &Range, x: &[f32]) -> Vec<f64> {
        x.iter()
            .enumerate()
            .map(|(i, &v)| {
                let (lo, hi) = (f64::from(r.min[i]), f64::from(r.max[i]));
                if hi > lo {
                    (f64::from(v) + 1.0) / 2.0 * (hi - lo) + lo
                } else {
                    lo
                }
            })
            .collect()
    }

    /// d(raw)/d(normalized) per component.
    pub fn scale(r: &Range) -> Vec<f64> {
        r.min
            .iter()
            .zip(&r.max)
            .map(|(&lo, &hi)| (f64::from(hi) - f64::from(lo)) / 2.0)
            .collect()
    }
}

/// The manifest's form of a signature.
pub fn tensor_specs(v: &[(&str, Vec<Option<usize>>)]) -> Vec<TensorSpec> {
    v.iter()
        .map(|(n, s)| TensorSpec {
            name: n.to_string(),
            shape: spec_shape(s),
        })
        .collect()
}

fn spec_shape(dims: &[Option<usize>]) -> Vec<serde_json::Value> {
    dims.iter()
        .map(|d| match d {
            Some(n) => serde_json::json!(n),
            None => serde_json::json!("batch"),
        })
        .collect()
}

fn parse_shape(v: &[serde_json::Value]) -> Option<Vec<Option<usize>>> {
    v.iter()
        .map(|x| match x {
            serde_json::Value::String(s) if s == "batch" => Some(None),
            x => x.as_u64().map(|n| Some(n as usize)),
        })
        .collect()
}

impl Bundle {
    /// Loads and checks a bundle folder, with ONNX Runtime's default options:
    /// the manifest, each model's hash, its inputs and outputs against the
    /// contract, and one dry run.
    ///
    /// ```
    /// use hint2_runtime::bundle::{Bundle, BundleErrorKind};
    /// use std::path::Path;
    /// let b = Bundle::load(Path::new("../../models/toy-squares")).unwrap();
    /// assert_eq!(b.manifest.env_id, "toy-squares");
    /// assert_eq!(b.manifest.labels.len(), 4);
    /// let e = Bundle::load(Path::new("../../models/no-such-bundle")).unwrap_err();
    /// assert_eq!(e.kind, BundleErrorKind::Io);
    /// ```
    pub fn load(dir: &Path) -> Result<Bundle, BundleError> {
        Bundle::load_with(dir, SessionOptions::default())
    }

    /// Loads and checks a bundle folder; `opts` for the ONNX Runtime sessions.
    pub fn load_with(dir: &Path, opts: SessionOptions) -> Result<Bundle, BundleError> {
        let mpath = dir.join("manifest.json");
        let text = std::fs::read_to_string(&mpath).or_else(|e| {
            fail(
                BundleErrorKind::Io,
                mpath.display().to_string(),
                format!("cannot read: {e}"),
            )
        })?;
        let value: serde_json::Value = serde_json::from_str(&text).or_else(|e| {
            bad(
                "manifest.json",
                format!(
                    "invalid JSON at line {}, column {}: {e}",
                    e.line(),
                    e.column()
                ),
            )
        })?;
        if let Err(h) = hint2_contract::header::check(&value, FORMAT, VERSION) {
            return bad(format!("manifest.json: field `{}`", h.field), h.message);
        }
        let manifest: Manifest =
            serde_json::from_value(value).or_else(|e| bad("manifest.json", e.to_string()))?;
        manifest.validate()?;
        let load = |role: Role| load_model(dir, &manifest, role, opts);
        let policy = load(Role::Policy)?;
        let hi = load(Role::Hi)?;
        let lo = load(Role::Lo)?;
        let schedule = Schedule::squaredcos_cap_v2(manifest.scheduler.train_steps);
        Ok(Bundle {
            dir: dir.to_path_buf(),
            manifest,
            policy,
            hi,
            lo,
            schedule,
        })
    }

    /// Every file of the bundle: the manifest, the models and their data.
    pub fn files(&self) -> Vec<PathBuf> {
        let m = &self.manifest.models;
        let mut out = vec![self.dir.join("manifest.json")];
        for mf in [&m.policy, &m.hi, &m.lo] {
            out.push(self.dir.join(&mf.file));
            out.extend(mf.data.iter().map(|d| self.dir.join(&d.file)));
        }
        out
    }

    /// Does the artifact speak about the same labels, Σ_M, state and env?
    pub fn check_artifact(&self, a: &Artifact) -> Result<(), BundleError> {
        let m = &self.manifest;
        if let Some(id) = &a.source.env_id {
            if *id != m.env_id {
                return fail(
                    BundleErrorKind::Mismatch,
                    "artifact and bundle",
                    format!(
                        "the artifact is for env `{id}`, the bundle for `{}`",
                        m.env_id
                    ),
                );
            }
        }
        if a.labels != m.labels {
            return fail(
                BundleErrorKind::Mismatch,
                "artifact and bundle",
                format!(
                    "labels differ: the artifact has [{}], the bundle [{}] (compile the spec against the bundle's env)",
                    a.labels.join(", "),
                    m.labels.join(", ")
                ),
            );
        }
        let mut sa = a.sigma_m.clone();
        let mut sb = m.sigma_m.clone();
        sa.sort();
        sb.sort();
        if sa != sb {
            return fail(
                BundleErrorKind::Mismatch,
                "artifact and bundle",
                "Σ_M differs (the feasible label sets of the env)".to_string(),
            );
        }
        if let Some(d) = a.source.state_dim {
            if d as usize != m.state_dim {
                return fail(
                    BundleErrorKind::Mismatch,
                    "artifact and bundle",
                    format!(
                        "the artifact's atoms read a state of {d} components, the bundle's is {}",
                        m.state_dim
                    ),
                );
            }
        }
        Ok(())
    }

    /// Writes a bundle atomically: the models, then the manifest with their
    /// hashes, each through a temporary file and a rename.
    pub fn write(
        dir: &Path,
        mut manifest: Manifest,
        graphs: [(Role, &Graph); 3],
    ) -> std::io::Result<()> {
        std::fs::create_dir_all(dir)?;
        for (role, g) in graphs {
            let which = role.name();
            let bytes = g
                .to_onnx(&format!("hint2 {which} model for {}", manifest.env_id))
                .encode();
            let file = format!("{which}.onnx");
            write_atomic(&dir.join(&file), &bytes)?;
            let (ins, outs) = manifest.contract(role);
            let mf = ModelFile {
                file,
                sha256: sha256_hex(&bytes),
                data: vec![],
                inputs: tensor_specs(&ins),
                outputs: tensor_specs(&outs),
            };
            manifest.models.set(role, mf);
        }
        let mut text = serde_json::to_string_pretty(&manifest).map_err(std::io::Error::other)?;
        text.push('\n');
        write_atomic(&dir.join("manifest.json"), text.as_bytes())
    }
}

/// The external data files a model refers to (each once, as the model
/// names them), after the gradient engine's checks of every reference: a
/// relative path without `..`, inside `dir` after following links, a regular
/// file, each tensor's range inside it.
pub fn external_files(
    model: &crate::nn::onnx::Model,
    dir: &Path,
) -> Result<Vec<String>, crate::nn::NnError> {
    // Tensors inside subgraphs (If/Loop/Scan bodies) are not decoded, so
    // their data files could not be checked or hashed: refuse such models.
    if let Some(n) = model.graph.nodes.iter().find(|n| {
        n.attributes
            .iter()
            .any(|a| matches!(a.value, crate::nn::onnx::AttrValue::Unsupported("a graph")))
    }) {
        return Err(crate::nn::NnError(format!(
            "node `{}` ({}) has a subgraph; bundles take models without control flow (If, Loop, Scan)",
            n.name, n.op_type
        )));
    }
    let mut files: Vec<String> = Vec::new();
    for r in crate::nn::onnx::external_data(model, dir)? {
        if !files.contains(&r.location) {
            files.push(r.location);
        }
    }
    Ok(files)
}

/// Is `name` a plain file name (no folder, not hidden)?
pub fn plain_name(name: &str) -> bool {
    !name.is_empty() && !name.contains('/') && !name.contains('\\') && !name.starts_with('.')
}

/// The batch of the dry run: the smallest size from 3 up that equals none of
/// the contract's sizes, so that an output that follows the batch where the
/// contract has a fixed size cannot pass by coincidence.
pub fn probe_batch(m: &Manifest) -> usize {
    let sizes = [
        m.state_dim,
        m.action_dim,
        m.labels.len(),
        m.obs_horizon,
        m.pred_horizon,
        m.hi_chunk,
        m.hi_segments,
    ];
    (3..).find(|b| !sizes.contains(b)).expect("a free size")
}

/// Deterministic test inputs for named inputs of the given shapes, as a
/// model of the contract expects them: `label` 0/1, `timestep` whole steps
/// below `steps`, anything else uniform in [−1, 1].
pub fn seeded_inputs(named: &[(&str, Vec<usize>)], steps: usize, seed: u64) -> Vec<Tensor> {
    let mut r = Rng::new(seed);
    named
        .iter()
        .map(|(name, shape)| {
            let n = shape.iter().product();
            let data = (0..n)
                .map(|_| match *name {
                    "label" => r.below(2) as f32,
                    "timestep" => r.below(steps) as f32,
                    _ => r.range(-1.0, 1.0) as f32,
                })
                .collect();
            Tensor::new(shape.clone(), data)
        })
        .collect()
}

/// [`seeded_inputs`] of the contract's shapes at [`probe_batch`].
pub fn probe_inputs(m: &Manifest, role: Role) -> Vec<Tensor> {
    let (ins, _) = m.contract(role);
    let batch = probe_batch(m);
    let named: Vec<(&str, Vec<usize>)> = ins
        .iter()
        .map(|(n, s)| (*n, s.iter().map(|d| d.unwrap_or(batch)).collect()))
        .collect();
    seeded_inputs(&named, m.scheduler.train_steps, 0x5eed)
}

/// Loads one model of a bundle: the file's hash (and its external data's),
/// ONNX Runtime's session with the declared inputs and outputs checked against
/// the contract (any symbolic dim accepted where the contract has a size), the
/// gradient engine for the world models, and the dry run whose actual shapes
/// must be the contract's.
fn load_model(
    dir: &Path,
    manifest: &Manifest,
    role: Role,
    opts: SessionOptions,
) -> Result<Model, BundleError> {
    let (which, mf) = (role.name(), manifest.models.get(role));
    let gradients = role.needs_gradients();
    let at = format!("manifest.json: field `models.{which}`");
    if !plain_name(&mf.file) {
        return bad(
            format!("{at}.file"),
            format!(
                "\"{}\" must be a plain file name in the bundle folder",
                mf.file
            ),
        );
    }
    let path = dir.join(&mf.file);
    let bytes = std::fs::read(&path).or_else(|e| {
        fail(
            BundleErrorKind::Io,
            path.display().to_string(),
            format!("cannot read: {e}"),
        )
    })?;
    check_hash(&mf.file, &bytes, &mf.sha256)?;
    let model = crate::nn::onnx::Model::decode(&bytes).or_else(|e| {
        fail(
            BundleErrorKind::Model,
            mf.file.clone(),
            format!("not a valid ONNX model: {}", e.0),
        )
    })?;
    // External data: every file the model refers to must be listed, in the
    // folder, and hashed, before ONNX Runtime opens any of it.
    let refs = external_files(&model, dir)
        .or_else(|e| fail(BundleErrorKind::Model, mf.file.clone(), e.0))?;
    for f in &refs {
        if !plain_name(f) {
            return fail(
                BundleErrorKind::Model,
                mf.file.clone(),
                format!(
                    "its external data file `{f}` must be a plain file name in the bundle folder"
                ),
            );
        }
        let Some(k) = mf.data.iter().position(|d| d.file == *f) else {
            return bad(
                format!("{at}.data"),
                format!(
                    "{} refers to the external data file `{f}`, which the manifest does not list (with its sha256)",
                    mf.file
                ),
            );
        };
        let data = std::fs::read(dir.join(f))
            .or_else(|e| fail(BundleErrorKind::Io, f.clone(), format!("cannot read: {e}")))?;
        check_hash(f, &data, &mf.data[k].sha256)?;
    }
    for (k, d) in mf.data.iter().enumerate() {
        if mf.data[..k].iter().any(|e| e.file == d.file) {
            return bad(
                format!("{at}.data[{k}]"),
                format!("`{}` is listed twice", d.file),
            );
        }
        if !refs.contains(&d.file) {
            return bad(
                format!("{at}.data[{k}]"),
                format!("{} does not refer to `{}`", mf.file, d.file),
            );
        }
    }
    let (ins, outs) = manifest.contract(role);
    check_declared(&at, "inputs", &mf.inputs, &ins)?;
    check_declared(&at, "outputs", &mf.outputs, &outs)?;
    let mut m = Model::load(&path, opts, &ins, &outs)
        .or_else(|e| fail(BundleErrorKind::Model, mf.file.clone(), e.0))?;
    check_session(&mf.file, &m, &ins, &outs)?;
    if gradients {
        // Same names as ONNX Runtime read (checked above), so the reorder holds.
        let mut model = model;
        m.grad = crate::nn::onnx::load_external_data(&mut model, dir)
            .and_then(|_| Graph::from_onnx(&model))
            .map_err(|e| e.0)
            .and_then(|g| {
                let same = g.inputs.len() == ins.len()
                    && ins.iter().all(|(n, _)| g.input_index(n).is_some())
                    && g.outputs.len() == outs.len()
                    && outs.iter().all(|(n, _)| g.output_index(n) == Some(0));
                if same {
                    Ok(FrozenGraph::new(reorder_inputs(g, &ins)))
                } else {
                    Err("its inputs or outputs differ from ONNX Runtime's reading".into())
                }
            });
    }
    let probe = probe_inputs(manifest, role);
    let out = m.check_engines(&probe).or_else(|e| {
        fail(
            BundleErrorKind::Model,
            mf.file.clone(),
            format!("a test run failed: {e}"),
        )
    })?;
    for (name, t) in outs.iter().map(|(n, _)| n).zip(&out) {
        if t.data.iter().any(|x| !x.is_finite()) {
            return fail(
                BundleErrorKind::Model,
                mf.file.clone(),
                format!("output `{name}` is not finite on the test batch"),
            );
        }
    }
    Ok(m)
}

fn check_hash(file: &str, bytes: &[u8], want: &str) -> Result<(), BundleError> {
    let digest = sha256_hex(bytes);
    if digest != want.to_ascii_lowercase() {
        return fail(
            BundleErrorKind::Hash,
            file.to_string(),
            format!(
                "SHA-256 {digest} does not match the manifest's {want} (the file changed, or the manifest is stale)"
            ),
        );
    }
    Ok(())
}

/// The manifest's declared inputs or outputs must be the contract's.
fn check_declared(
    at: &str,
    kind: &str,
    declared: &[TensorSpec],
    want: &[(&str, Vec<Option<usize>>)],
) -> Result<(), BundleError> {
    if declared.len() != want.len() {
        return fail(
            BundleErrorKind::Contract,
            format!("{at}.{kind}"),
            format!(
                "{} {kind} declared, the contract has {}",
                declared.len(),
                want.len()
            ),
        );
    }
    for (k, ((name, shape), d)) in want.iter().zip(declared).enumerate() {
        let ds = parse_shape(&d.shape);
        if d.name != *name || ds.as_deref() != Some(shape.as_slice()) {
            return fail(
                BundleErrorKind::Contract,
                format!("{at}.{kind}[{k}]"),
                format!(
                    "declared `{}` {:?}; the contract needs `{name}` {}",
                    d.name,
                    d.shape,
                    serde_json::Value::from(spec_shape(shape))
                ),
            );
        }
    }
    Ok(())
}

/// The model's own declarations (as ONNX Runtime reads them) against the
/// contract: the same input names, float32, the same rank, and every fixed
/// dim equal to the contract's (a symbolic dim of any name is accepted: the
/// dry run checks the actual shapes).
fn check_session(
    file: &str,
    m: &Model,
    ins: &[(&str, Vec<Option<usize>>)],
    outs: &[(&str, Vec<Option<usize>>)],
) -> Result<(), BundleError> {
    let decls = [
        ("input", &m.ort.inputs, ins),
        ("output", &m.ort.outputs, outs),
    ];
    for (kind, have, want) in decls {
        for (name, shape) in want {
            let Some(d) = have.iter().find(|d| d.name == *name) else {
                let names: Vec<&str> = have.iter().map(|d| d.name.as_str()).collect();
                return fail(
                    BundleErrorKind::Contract,
                    file.to_string(),
                    format!(
                        "the model has no {kind} `{name}` (its {kind}s: {})",
                        names.join(", ")
                    ),
                );
            };
            if !d.float32 {
                return fail(
                    BundleErrorKind::Contract,
                    file.to_string(),
                    format!(
                        "{kind} `{name}` is {}; the contract needs float32",
                        d.elem.as_deref().unwrap_or("not a tensor")
                    ),
                );
            }
            let fits = d.dims.len() == shape.len()
                && d.dims
                    .iter()
                    .zip(shape)
                    .all(|(have, want)| match (have, want) {
                        (Dim::Fixed(n), Some(w)) => n == w,
                        (Dim::Fixed(_), None) => false,
                        (Dim::Symbolic(_), _) => true,
                    });
            if !fits {
                return fail(
                    BundleErrorKind::Contract,
                    file.to_string(),
                    format!(
                        "{kind} `{name}` is declared {}; the contract needs {} (\"batch\": any symbolic dim)",
                        d.dims_text(),
                        serde_json::Value::from(spec_shape(shape))
                    ),
                );
            }
        }
    }
    for (kind, have, want) in decls {
        if have.len() != want.len() {
            let extra: Vec<&str> = have
                .iter()
                .filter(|d| !want.iter().any(|(n, _)| *n == d.name))
                .map(|d| d.name.as_str())
                .collect();
            return fail(
                BundleErrorKind::Contract,
                file.to_string(),
                format!(
                    "{kind}s the contract does not have: {} (the contract has {})",
                    extra.join(", "),
                    want.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
                ),
            );
        }
    }
    Ok(())
}

/// Puts a graph's inputs in the contract's order (renumbering slots), so
/// that callers feed tensors positionally.
fn reorder_inputs(mut g: Graph, want: &[(&str, Vec<Option<usize>>)]) -> Graph {
    let perm: Vec<usize> = want
        .iter()
        .map(|(n, _)| g.inputs.iter().position(|p| p.name == *n).expect("checked"))
        .collect();
    if perm.iter().enumerate().all(|(i, &p)| i == p) {
        return g;
    }
    g.permute_inputs(&perm);
    g
}
