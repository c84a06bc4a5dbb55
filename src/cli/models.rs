//! The model commands: `bundle new` (ONNX exports + env + statistics → a
//! checked bundle folder, hashes and shapes filled in), `bundle check`,
//! `model run` (one ONNX file on `.npy` inputs, every output to `.npz`) and
//! `bench-onnx` (ONNX Runtime beside the gradient engine).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::runtime::{EngineArgs, median_ms, random_feeds};
use super::{Failure, out, outln};
use crate::bundle::{
    self, Bundle, DataFile, Manifest, ModelFile, Normalization, Role, SchedulerSpec,
};
use crate::engine::SessionOptions;
use crate::engine::onnxruntime::{Decl, Dim, OrtModel};
use crate::nn::{Graph, Tensor};

/// `stats.json` of `hint2 bundle new`: what the ONNX files do not say.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Stats {
    normalization: Normalization,
    /// Actions executed per decision (default: half the prediction horizon).
    #[serde(default)]
    exec_horizon: Option<usize>,
    /// Default: diffusion_policy's (100 steps, squaredcos_cap_v2, ε, clipping, DDIM 10).
    #[serde(default)]
    scheduler: Option<SchedulerSpec>,
    #[serde(default)]
    description: String,
    #[serde(default)]
    training: serde_json::Value,
}

/// `hint2 bundle new` arguments.
#[derive(clap::Args, Clone, Debug)]
pub struct NewArgs {
    /// The env description the models were trained in (labels, Σ_M, id).
    #[arg(long)]
    pub env: PathBuf,
    #[arg(long)]
    pub policy: PathBuf,
    #[arg(long)]
    pub hi: PathBuf,
    #[arg(long)]
    pub lo: PathBuf,
    /// Normalization statistics and options (docs/bundle.md).
    #[arg(long)]
    pub stats: PathBuf,
    /// The bundle folder to create (must not exist, or be empty).
    #[arg(long)]
    pub out: PathBuf,
}

/// A fixed size of a declared dim, in the manifest's range 1..=4096.
fn fixed(d: &Decl, axis: usize, what: &str, file: &Path) -> Result<usize, Failure> {
    match d.dims.get(axis) {
        Some(Dim::Fixed(n)) if (1..=4096).contains(n) => Ok(*n),
        Some(Dim::Fixed(n)) => Err(Failure::usage(format!(
            "`{}`: {what}: dim {axis} of `{}` is {n}, not a size in 1..=4096",
            file.display(),
            d.name
        ))),
        _ => Err(Failure::usage(format!(
            "`{}`: {what}: dim {axis} of `{}` {} must be a fixed size",
            file.display(),
            d.name,
            d.dims_text()
        ))),
    }
}

fn find<'a>(m: &'a OrtModel, name: &str, kind: &str) -> Result<&'a Decl, Failure> {
    let list = if kind == "input" {
        &m.inputs
    } else {
        &m.outputs
    };
    list.iter().find(|d| d.name == name).ok_or_else(|| {
        let names: Vec<&str> = list.iter().map(|d| d.name.as_str()).collect();
        Failure::usage(format!(
            "`{}` has no {kind} `{name}` (its {kind}s: {}); docs/bundle.md lists the names of the contract",
            m.path.display(),
            names.join(", ")
        ))
    })
}

/// `hint2 bundle new`: copies the three models (and their external data)
/// into a new folder, reads the sizes from their declared shapes, writes the
/// manifest with every hash, and loads the result as `hint2 run` would. The
/// folder appears whole or not at all (built beside it, then renamed).
pub(crate) fn bundle_new(a: NewArgs) -> Result<(), Failure> {
    let env = super::load_env(&a.env)?;
    let stats_text = super::read_file(&a.stats, "statistics file")?;
    let stats: Stats = serde_json::from_str(&stats_text)
        .map_err(|e| Failure::usage(format!("statistics file `{}`: {e}", a.stats.display())))?;
    if a.out.exists()
        && !(a.out.is_dir() && std::fs::read_dir(&a.out).is_ok_and(|mut d| d.next().is_none()))
    {
        return Err(Failure::usage(format!(
            "--out `{}` exists and is not an empty folder (the bundle is written whole into a new one)",
            a.out.display()
        )));
    }
    let opts = SessionOptions::default();
    let open = |p: &Path| {
        OrtModel::load(p, opts).map_err(|e| Failure::usage(format!("`{}`: {e}", p.display())))
    };
    let (pm, hm) = (open(&a.policy)?, open(&a.hi)?);
    open(&a.lo)?;
    let obs = find(&pm, "obs", "input")?;
    let sample = find(&pm, "sample", "input")?;
    let (to, s) = (
        fixed(obs, 1, "obs horizon", &a.policy)?,
        fixed(obs, 2, "state size", &a.policy)?,
    );
    let (h, act) = (
        fixed(sample, 1, "prediction horizon", &a.policy)?,
        fixed(sample, 2, "action size", &a.policy)?,
    );
    let c = fixed(find(&hm, "actions", "input")?, 1, "hi chunk", &a.hi)?;
    let logits = find(&hm, "logits", "output")?;
    let n = match logits.dims.get(1) {
        Some(Dim::Fixed(n)) => *n,
        // The TorchScript exporter may name constant dims: run it once.
        _ => {
            let l = env.labels.len();
            let r = hm
                .run_named(&[
                    ("state", &Tensor::zeros(&[1, s])),
                    ("label", &Tensor::zeros(&[1, l])),
                    ("actions", &Tensor::zeros(&[1, c, act])),
                ])
                .map_err(|e| Failure::usage(format!("`{}`: {e}", a.hi.display())))?;
            let k = hm
                .outputs
                .iter()
                .position(|d| d.name == "logits")
                .unwrap_or(0);
            r[k].shape.get(1).copied().unwrap_or(0)
        }
    };
    let sigma = env.feasible_sets(4096).ok_or_else(|| {
        Failure::usage(format!(
            "env file `{}`: more than 4096 feasible label sets",
            a.env.display()
        ))
    })?;
    let sigma_m: Vec<Vec<u32>> = sigma
        .iter()
        .map(|&set| (0..64u32).filter(|i| set >> i & 1 == 1).collect())
        .collect();
    if let Some(d) = env.state_dim {
        if d != s {
            return Err(Failure::usage(format!(
                "the env's state_dim is {d}, the policy's `obs` has {s} components"
            )));
        }
    }
    let mut manifest = Manifest {
        format: bundle::FORMAT.into(),
        version: bundle::VERSION,
        env_id: env.id.clone().unwrap_or_default(),
        description: stats.description,
        labels: env.labels.clone(),
        sigma_m,
        state_dim: s,
        action_dim: act,
        obs_horizon: to,
        pred_horizon: h,
        exec_horizon: stats.exec_horizon.unwrap_or(h.div_ceil(2)),
        hi_chunk: c,
        hi_segments: n,
        normalization: stats.normalization,
        scheduler: stats
            .scheduler
            .unwrap_or_else(|| SchedulerSpec::diffusion_policy(10)),
        models: bundle::Models::default(),
        training: stats.training,
    };
    if manifest.env_id.is_empty() {
        return Err(Failure::usage(format!(
            "env file `{}`: an `id` is needed (the bundle records the env it was trained in)",
            a.env.display()
        )));
    }
    // Build the folder beside the target, then rename it into place.
    let parent = match a.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = tempfile::Builder::new()
        .prefix(".hint2-bundle-")
        .tempdir_in(&parent)
        .map_err(|e| {
            Failure::usage(format!(
                "cannot create a folder in `{}`: {e}",
                parent.display()
            ))
        })?;
    // A file of the new bundle, in the folder being built.
    let put = |name: &str, bytes: &[u8]| {
        std::fs::write(tmp.path().join(name), bytes)
            .map_err(|e| Failure::usage(format!("cannot write in `{}`: {e}", tmp.path().display())))
    };
    let mut taken: Vec<String> = Vec::new();
    for (role, src) in [
        (Role::Policy, &a.policy),
        (Role::Hi, &a.hi),
        (Role::Lo, &a.lo),
    ] {
        let which = role.name();
        let file = format!("{which}.onnx");
        let bytes = std::fs::read(src)
            .map_err(|e| Failure::usage(format!("cannot read `{}`: {e}", src.display())))?;
        let model = crate::nn::onnx::Model::decode(&bytes).map_err(|e| {
            Failure::usage(format!(
                "`{}`: not a valid ONNX model: {}",
                src.display(),
                e.0
            ))
        })?;
        let src_dir = src
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        let refs = bundle::external_files(&model, src_dir)
            .map_err(|e| Failure::usage(format!("`{}`: {}", src.display(), e.0)))?;
        let mut data = Vec::new();
        for r in refs {
            if !bundle::plain_name(&r) {
                return Err(Failure::usage(format!(
                    "`{}`: its external data file `{r}` is not a plain file name (a bundle keeps every file in one folder); export with the data beside the model",
                    src.display()
                )));
            }
            if taken.contains(&r) || r == "manifest.json" || r.ends_with(".onnx") {
                return Err(Failure::usage(format!(
                    "`{}`: its external data file `{r}` clashes with another file of the bundle; export the models with distinct names",
                    src.display()
                )));
            }
            let d = std::fs::read(src_dir.join(&r)).map_err(|e| {
                Failure::usage(format!("cannot read `{}`: {e}", src_dir.join(&r).display()))
            })?;
            put(&r, &d)?;
            data.push(DataFile {
                file: r.clone(),
                sha256: bundle::sha256_hex(&d),
            });
            taken.push(r);
        }
        put(&file, &bytes)?;
        let (ins, outs) = manifest.contract(role);
        let mf = ModelFile {
            file,
            sha256: bundle::sha256_hex(&bytes),
            data,
            inputs: bundle::tensor_specs(&ins),
            outputs: bundle::tensor_specs(&outs),
        };
        manifest.models.set(role, mf);
    }
    let mut text =
        serde_json::to_string_pretty(&manifest).map_err(|e| Failure::usage(e.to_string()))?;
    text.push('\n');
    put("manifest.json", text.as_bytes())?;
    let b = Bundle::load(tmp.path())
        .map_err(|e| Failure::usage(format!("the new bundle does not load: {e}")))?;
    let summary = bundle_summary(&b);
    // rename(2) replaces an empty folder atomically.
    let kept = tmp.keep();
    std::fs::rename(&kept, &a.out).map_err(|e| {
        let _ = std::fs::remove_dir_all(&kept);
        Failure::usage(format!("cannot create `{}`: {e}", a.out.display()))
    })?;
    outln!("wrote the bundle `{}`", a.out.display());
    out!("{summary}");
    Ok(())
}

/// A human summary of a loaded bundle: sizes, files, engines.
pub fn bundle_summary(b: &Bundle) -> String {
    let m = &b.manifest;
    let mut out = format!(
        "env         {}\nlabels      {} ({} feasible sets)\nsizes       state {}, action {}, obs horizon {}, prediction horizon {}, executed {}, hi chunk {}, hi segments {}\nscheduler   {} steps, {} {} steps at run time\n",
        m.env_id,
        m.labels.join(", "),
        m.sigma_m.len(),
        m.state_dim,
        m.action_dim,
        m.obs_horizon,
        m.pred_horizon,
        m.exec_horizon,
        m.hi_chunk,
        m.hi_segments,
        m.scheduler.train_steps,
        m.scheduler.inference.name(),
        m.scheduler.inference_steps
    );
    for (role, model) in [
        (Role::Policy, &b.policy),
        (Role::Hi, &b.hi),
        (Role::Lo, &b.lo),
    ] {
        let (which, mf) = (role.name(), m.models.get(role));
        let data: Vec<&str> = mf.data.iter().map(|d| d.file.as_str()).collect();
        let grad = match (role, &model.grad) {
            (Role::Policy, _) => "ONNX Runtime (forward only)".to_string(),
            (_, Ok(_)) => {
                "ONNX Runtime; gradients: hint2's engine (matches ONNX Runtime)".to_string()
            }
            (_, Err(why)) => format!("ONNX Runtime; no gradients: {why}"),
        };
        out.push_str(&format!(
            "{which:<11} {}{}  {}\n",
            mf.file,
            if data.is_empty() {
                String::new()
            } else {
                format!(" + {}", data.join(", "))
            },
            grad
        ));
    }
    out
}

/// `hint2 bundle check DIR`.
pub(crate) fn bundle_check(dir: &Path, engine: EngineArgs) -> Result<(), Failure> {
    let b = Bundle::load_with(dir, engine.session())
        .map_err(|e| Failure::usage(format!("bundle `{}`: {e}", dir.display())))?;
    outln!("bundle `{}`: ok", dir.display());
    out!("{}", bundle_summary(&b));
    Ok(())
}

/// Which engine `model run` uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineKind {
    /// ONNX Runtime.
    Ort,
    /// hint2's gradient engine (the MLP vocabulary of world models).
    Hint2,
}

/// `hint2 model run` arguments.
#[derive(clap::Args, Clone, Debug)]
pub struct ModelRunArgs {
    pub file: PathBuf,
    /// An input: NAME=PATH.npy (repeat for each input).
    #[arg(long = "input", value_name = "NAME=PATH.npy")]
    pub inputs: Vec<String>,
    /// Every output, as an .npz archive.
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, value_enum, default_value_t = EngineKind::Ort)]
    pub engine: EngineKind,
    #[command(flatten)]
    pub ort: EngineArgs,
}

/// An ONNX file and the external data files it refers to (as far as they
/// can be read: a bad reference is reported when the model loads).
pub(crate) fn model_files(file: &Path) -> Vec<PathBuf> {
    let mut out = vec![file.to_path_buf()];
    let dir = file
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if let Ok(bytes) = std::fs::read(file)
        && let Ok(m) = crate::nn::onnx::Model::decode(&bytes)
        && let Ok(refs) = crate::nn::onnx::external_data(&m, dir)
    {
        out.extend(refs.into_iter().map(|r| r.path));
    }
    out
}

/// `hint2 model run`.
pub(crate) fn model_run(a: ModelRunArgs) -> Result<(), Failure> {
    let mut feeds: Vec<(String, PathBuf, Tensor)> = Vec::new();
    for spec in &a.inputs {
        let Some((name, path)) = spec.split_once('=') else {
            return Err(Failure::usage(format!(
                "--input `{spec}`: expected NAME=PATH.npy"
            )));
        };
        if feeds.iter().any(|(n, _, _)| n == name) {
            return Err(Failure::usage(format!("--input `{name}` is given twice")));
        }
        let path = PathBuf::from(path);
        let bytes = std::fs::read(&path)
            .map_err(|e| Failure::usage(format!("cannot read `{}`: {e}", path.display())))?;
        let t = crate::npy::read_npy(&bytes)
            .map_err(|e| Failure::usage(format!("--input `{name}`: `{}`: {e}", path.display())))?;
        feeds.push((name.to_string(), path, t));
    }
    let mut ins = model_files(&a.file);
    ins.extend(feeds.iter().map(|(_, p, _)| p.clone()));
    super::refuse_same("--out", &a.out, &ins)?;
    let bad = |e: &dyn std::fmt::Display| Failure::usage(format!("`{}`: {e}", a.file.display()));
    let outputs: Vec<(String, Tensor)> = match a.engine {
        EngineKind::Ort => {
            let m = OrtModel::load(&a.file, a.ort.session()).map_err(|e| bad(&e))?;
            check_names(
                &m.inputs.iter().map(|d| d.name.clone()).collect::<Vec<_>>(),
                &feeds,
                &a.file,
            )?;
            let named: Vec<(&str, &Tensor)> =
                feeds.iter().map(|(n, _, t)| (n.as_str(), t)).collect();
            let out = m.run_named(&named).map_err(|e| bad(&e))?;
            m.outputs.iter().map(|d| d.name.clone()).zip(out).collect()
        }
        EngineKind::Hint2 => {
            let g = load_graph(&a.file)?;
            let names: Vec<String> = g.inputs.iter().map(|p| p.name.clone()).collect();
            check_names(&names, &feeds, &a.file)?;
            let ordered: Vec<Tensor> = names
                .iter()
                .map(|n| {
                    feeds
                        .iter()
                        .find(|(m, _, _)| m == n)
                        .expect("checked")
                        .2
                        .clone()
                })
                .collect();
            let out = g.run(ordered).map_err(|e| bad(&e))?;
            g.outputs
                .iter()
                .map(|(p, _)| p.name.clone())
                .zip(out)
                .collect()
        }
    };
    let bytes = crate::npy::write_npz(&outputs).map_err(|e| Failure::usage(e.0))?;
    super::write_atomic(&a.out, &bytes)?;
    for (n, t) in &outputs {
        outln!("{n} {:?}", t.shape);
    }
    Ok(())
}

fn check_names(
    model: &[String],
    feeds: &[(String, PathBuf, Tensor)],
    file: &Path,
) -> Result<(), Failure> {
    for (n, _, _) in feeds {
        if !model.contains(n) {
            return Err(Failure::usage(format!(
                "--input `{n}`: `{}` has no such input (its inputs: {})",
                file.display(),
                model.join(", ")
            )));
        }
    }
    for n in model {
        if !feeds.iter().any(|(m, _, _)| m == n) {
            return Err(Failure::usage(format!(
                "`{}` needs the input `{n}`: give --input {n}=PATH.npy",
                file.display()
            )));
        }
    }
    Ok(())
}

/// A model file on the gradient engine (external data from its folder).
fn load_graph(file: &Path) -> Result<Graph, Failure> {
    Graph::from_onnx_file(file).map_err(|e| Failure::usage(format!("`{}`: {e}", file.display())))
}

/// `hint2 bench-onnx FILE...` arguments.
#[derive(clap::Args, Clone, Debug)]
pub struct BenchOnnxArgs {
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Batch sizes (comma-separated).
    #[arg(long, default_value = "1,32", value_delimiter = ',', value_parser = crate::cli::count(1, 4096))]
    pub batch: Vec<usize>,
    #[arg(long, default_value_t = 200, value_parser = crate::cli::count(1, 1_000_000))]
    pub reps: usize,
    /// Also write the numbers as JSON.
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[command(flatten)]
    pub ort: EngineArgs,
}

/// Largest batch `bench-onnx` runs.
pub const MAX_BENCH_BATCH: usize = 4096;

/// `hint2 bench-onnx`: per file and batch, the median time of ONNX Runtime's
/// forward, the gradient engine's forward, and its forward + the gradient
/// with respect to every input (what guidance uses), side by side.
pub(crate) fn bench_onnx(a: BenchOnnxArgs) -> Result<(), Failure> {
    if a.reps == 0 || a.reps > 1_000_000 {
        return Err(Failure::usage(format!(
            "--reps {}: expected 1..=1000000",
            a.reps
        )));
    }
    if let Some(b) = a.batch.iter().find(|&&b| b == 0 || b > MAX_BENCH_BATCH) {
        return Err(Failure::usage(format!(
            "--batch {b}: expected 1..={MAX_BENCH_BATCH}"
        )));
    }
    let mut rows = Vec::new();
    outln!(
        "{:<40} {:>5} {:>11} {:>11} {:>13} {:>8} {:>8}",
        "model",
        "batch",
        "ORT ms",
        "hint2 ms",
        "hint2+VJP ms",
        "fwd/ORT",
        "VJP/ORT"
    );
    for file in &a.files {
        let ort = OrtModel::load(file, a.ort.session())
            .map_err(|e| Failure::usage(format!("`{}`: {e}", file.display())))?;
        let decls: Vec<(String, Vec<Option<usize>>)> = ort
            .inputs
            .iter()
            .map(|d| {
                (
                    d.name.clone(),
                    d.dims
                        .iter()
                        .map(|x| match x {
                            Dim::Fixed(n) => Some(*n),
                            Dim::Symbolic(_) => None,
                        })
                        .collect(),
                )
            })
            .collect();
        let graph = load_graph(file).map(crate::nn::FrozenGraph::new);
        for &batch in &a.batch {
            let ins = random_feeds(&decls, batch)
                .map_err(|e| Failure::usage(format!("`{}`: {e}", file.display())))?;
            let named: Vec<(&str, &Tensor)> =
                decls.iter().map(|(n, _)| n.as_str()).zip(&ins).collect();
            ort.run_named(&named)
                .map_err(|e| Failure::usage(format!("`{}`: {e}", file.display())))?;
            let ort_ms = median_ms(a.reps, || {
                let _ = std::hint::black_box(ort.run_named(&named));
            });
            let (fwd, vjp, note) = match &graph {
                Err(f) => (None, None, f.message.clone().unwrap_or_default()),
                Ok(g) => {
                    let ordered: Option<Vec<Tensor>> = g
                        .inputs
                        .iter()
                        .map(|p| {
                            decls
                                .iter()
                                .position(|(n, _)| *n == p.name)
                                .map(|k| ins[k].clone())
                        })
                        .collect();
                    let Some(ordered) = ordered else {
                        return Err(Failure::usage(format!(
                            "`{}`: the gradient engine and ONNX Runtime read different inputs",
                            file.display()
                        )));
                    };
                    match g.run(ordered.clone()) {
                        Err(e) => (None, None, e.0),
                        Ok(_) => {
                            let f = median_ms(a.reps, || {
                                let _ = std::hint::black_box(g.run(ordered.clone()));
                            });
                            let want = vec![true; ordered.len()];
                            let v = median_ms(a.reps, || {
                                let Ok(tape) = g.forward_tape(ordered.clone()) else {
                                    return;
                                };
                                let og: Vec<Option<Tensor>> = g
                                    .outputs(&tape)
                                    .iter()
                                    .map(|o| {
                                        Some(Tensor::new(o.shape.clone(), vec![1.0; o.data.len()]))
                                    })
                                    .collect();
                                std::hint::black_box(g.backward(&tape, og, &want, false));
                            });
                            (Some(f), Some(v), String::new())
                        }
                    }
                }
            };
            let cell = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.4}"));
            let ratio =
                |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{:.2}x", v / ort_ms));
            outln!(
                "{:<40} {batch:>5} {ort_ms:>11.4} {:>11} {:>13} {:>8} {:>8}",
                file.display().to_string(),
                cell(fwd),
                cell(vjp),
                ratio(fwd),
                ratio(vjp)
            );
            if !note.is_empty() && batch == a.batch[0] {
                outln!("  (gradient engine: {note})");
            }
            rows.push(serde_json::json!({
                "file": file.display().to_string(), "batch": batch, "ort_ms": ort_ms,
                "hint2_ms": fwd, "hint2_vjp_ms": vjp, "gradient_engine": if note.is_empty() { None } else { Some(note) },
            }));
        }
    }
    if let Some(p) = &a.json {
        let doc = serde_json::json!({
            "threads": a.ort.threads, "reps": a.reps,
            "onnxruntime": crate::engine::onnxruntime::version().unwrap_or_default(),
            "rows": rows,
        });
        let mut text =
            serde_json::to_string_pretty(&doc).map_err(|e| Failure::usage(e.to_string()))?;
        text.push('\n');
        super::write_atomic(p, text.as_bytes())?;
    }
    Ok(())
}
