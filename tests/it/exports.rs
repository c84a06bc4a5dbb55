//! Real PyTorch exports (`tests/data/exports/`, written by
//! `scripts/export_fixtures.py` with both of PyTorch's exporters): every file
//! runs on ONNX Runtime through hint2 and reproduces the stored reference
//! outputs; each policy, with the exported world models, forms a bundle
//! (`hint2 bundle new`) that `hint2 run` steers on Toy Squares; bad files are
//! refused naming the file.

use std::path::{Path, PathBuf};

use hint2::bundle::Bundle;
use hint2::engine::onnxruntime::{OrtModel, SessionOptions};
use hint2::nn::Tensor;
use serde_json::{Value, json};

use crate::common::{compile_toy, data, path_str, root, run, tempdir};

/// One fixture of `zoo.json`.
pub struct Fixture {
    pub name: String,
    pub exporter: String,
    pub role: String,
    pub file: PathBuf,
    pub data_file: Option<PathBuf>,
    /// The stored inputs and onnxruntime's outputs, by name.
    pub inputs: Vec<(String, Tensor)>,
    pub outputs: Vec<(String, Tensor)>,
}

pub fn zoo() -> Vec<Fixture> {
    let dir = data("exports");
    let z: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("zoo.json")).unwrap()).unwrap();
    z.as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let io =
                hint2::npy::read_npz(&std::fs::read(dir.join(e["io"].as_str().unwrap())).unwrap())
                    .unwrap();
            let part = |prefix: &str| -> Vec<(String, Tensor)> {
                io.iter()
                    .filter_map(|(k, t)| k.strip_prefix(prefix).map(|n| (n.to_string(), t.clone())))
                    .collect()
            };
            Fixture {
                name: e["name"].as_str().unwrap().into(),
                exporter: e["exporter"].as_str().unwrap().into(),
                role: e["role"].as_str().unwrap().into(),
                file: dir.join(e["file"].as_str().unwrap()),
                data_file: e["data_file"].as_str().map(|f| dir.join(f)),
                inputs: part("input."),
                outputs: part("output."),
            }
        })
        .collect()
}

/// Largest |a − b| (the shapes must be equal).
pub fn max_abs(a: &Tensor, b: &Tensor) -> f32 {
    assert_eq!(a.shape, b.shape);
    a.data
        .iter()
        .zip(&b.data)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn the_zoo_covers_both_exporters_and_every_architecture() {
    let z = zoo();
    for name in ["unet", "transformer", "mlp_policy", "hi", "lo"] {
        for exporter in ["torchscript", "dynamo"] {
            let f = z
                .iter()
                .find(|f| f.name == name && f.exporter == exporter)
                .unwrap_or_else(|| panic!("no {name} {exporter} fixture"));
            assert!(!f.inputs.is_empty() && !f.outputs.is_empty());
            let role = match name {
                "hi" | "lo" => name,
                _ => "policy",
            };
            assert_eq!(f.role, role, "{name} {exporter}");
            // The default exporter writes its weights beside the model.
            assert_eq!(
                f.data_file.is_some(),
                exporter == "dynamo",
                "{name} {exporter}"
            );
        }
    }
}

/// Every fixture runs on ONNX Runtime through hint2 and reproduces the
/// reference outputs (computed by onnxruntime in Python at export time).
#[test]
fn every_export_runs_on_onnx_runtime_and_matches_the_reference() {
    for f in zoo() {
        let m = OrtModel::load(&f.file, SessionOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", f.file.display()));
        let feeds: Vec<(&str, &Tensor)> = f.inputs.iter().map(|(n, t)| (n.as_str(), t)).collect();
        let out = m.run_named(&feeds).unwrap();
        for (name, want) in &f.outputs {
            let k = m.outputs.iter().position(|d| d.name == *name).unwrap();
            let d = max_abs(&out[k], want);
            assert!(
                d <= 1e-5,
                "{} output {name}: max |Δ| = {d}",
                f.file.display()
            );
        }
    }
}

/// Statistics for `hint2 bundle new`: the committed Toy Squares bundle's.
fn toy_stats(dir: &Path) -> PathBuf {
    let m: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("models/toy-squares/manifest.json")).unwrap(),
    )
    .unwrap();
    let p = dir.join("stats.json");
    std::fs::write(
        &p,
        json!({"normalization": m["normalization"], "exec_horizon": 8,
               "description": "export fixtures (untrained weights)"})
        .to_string(),
    )
    .unwrap();
    p
}

fn fixture<'a>(z: &'a [Fixture], name: &str, exporter: &str) -> &'a Fixture {
    z.iter()
        .find(|f| f.name == name && f.exporter == exporter)
        .unwrap()
}

/// `hint2 bundle new` from exports; returns the bundle folder.
pub fn new_bundle(tag: &str, policy: &Path, hi: &Path, lo: &Path) -> PathBuf {
    let d = tempdir(&format!("exports-{tag}"));
    let stats = toy_stats(&d);
    let out = d.join("bundle");
    let (code, stdout, err) = run(
        "hint2",
        &[
            "bundle",
            "new",
            "--env",
            &path_str(&root().join("specs/toy-squares/env.json")),
            "--policy",
            &path_str(policy),
            "--hi",
            &path_str(hi),
            "--lo",
            &path_str(lo),
            "--stats",
            &path_str(&stats),
            "--out",
            &path_str(&out),
        ],
    );
    assert_eq!(code, 0, "bundle new {tag}: {err}");
    assert!(stdout.contains("wrote the bundle"), "{stdout}");
    out
}

/// Each policy export (UNet, transformer, MLP; both exporters), with the
/// exported world models of the same exporter, is a bundle that loads, whose
/// world models run on the gradient engine where it can, and that `hint2 run`
/// steers end to end (a wiring test: the weights are untrained).
#[test]
fn exported_models_form_bundles_that_hint2_runs() {
    let z = zoo();
    let d = tempdir("exports-run");
    let art = compile_toy("rich", &d);
    for policy in ["unet", "transformer", "mlp_policy"] {
        for exporter in ["torchscript", "dynamo"] {
            let tag = format!("{policy}-{exporter}");
            let dir = new_bundle(
                &tag,
                &fixture(&z, policy, exporter).file,
                &fixture(&z, "hi", exporter).file,
                &fixture(&z, "lo", exporter).file,
            );
            let b = Bundle::load(&dir).unwrap_or_else(|e| panic!("{tag}: {e}"));
            assert_eq!(b.manifest.pred_horizon, 16);
            assert_eq!(b.manifest.hi_segments, 2);
            // Both exporters' world models run on the gradient engine too.
            assert!(b.hi.grad.is_ok(), "{tag}: {:?}", b.hi.grad.as_ref().err());
            assert!(b.lo.grad.is_ok(), "{tag}: {:?}", b.lo.grad.as_ref().err());
            // The dynamo exports keep their weights in external data files,
            // listed and hashed in the manifest.
            let listed = b.manifest.models.policy.data.len();
            assert_eq!(listed, usize::from(exporter == "dynamo"), "{tag}");
            let out = d.join(format!("{tag}.json"));
            let (code, stdout, err) = run(
                "hint2",
                &[
                    "run",
                    "--artifact",
                    &path_str(&art),
                    "--bundle",
                    &path_str(&dir),
                    "--episodes",
                    "1",
                    "--max-steps",
                    "16",
                    "--candidates",
                    "4",
                    "--out",
                    &path_str(&out),
                ],
            );
            assert_eq!(code, 0, "{tag}: {err}");
            assert!(stdout.contains("hint2: "), "{tag}: {stdout}");
            let r: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
            assert_eq!(r["episodes"], 1);
            // Two decisions of 8 steps in 16 steps.
            assert_eq!(r["timings"]["decisions"], 2, "{tag}");
        }
    }
}

/// `hint2 model run` writes what ONNX Runtime computes, as .npz.
#[test]
fn model_run_writes_every_output() {
    let z = zoo();
    let f = fixture(&z, "unet", "dynamo");
    let d = tempdir("exports-model-run");
    let mut args = vec!["model".to_string(), "run".into(), path_str(&f.file)];
    for (n, t) in &f.inputs {
        let p = d.join(format!("{n}.npy"));
        std::fs::write(&p, hint2::npy::write_npy(t)).unwrap();
        args.push("--input".into());
        args.push(format!("{n}={}", path_str(&p)));
    }
    let out = d.join("out.npz");
    args.push("--out".into());
    args.push(path_str(&out));
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, stdout, err) = run("hint2", &argv);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("noise [3, 16, 2]"), "{stdout}");
    let got = hint2::npy::read_npz(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(got.len(), 1);
    assert!(max_abs(&got[0].1, &f.outputs[0].1) <= 1e-5);
    // The output may not be one of the inputs.
    let first = args.iter().position(|a| a == "--input").unwrap() + 1;
    let victim = args[first].split_once('=').unwrap().1.to_string();
    let before = std::fs::read(&victim).unwrap();
    let mut same = argv.clone();
    let n = same.len();
    same[n - 1] = &victim;
    let (code, _, err) = run("hint2", &same);
    assert_eq!(code, 2);
    assert!(err.contains("is the same file as the input"), "{err}");
    assert_eq!(std::fs::read(&victim).unwrap(), before);
    // Nor the model's external data file.
    let data_file = path_str(f.data_file.as_ref().unwrap());
    let weights = std::fs::read(&data_file).unwrap();
    same[n - 1] = &data_file;
    let (code, _, err) = run("hint2", &same);
    assert_eq!(code, 2);
    assert!(err.contains("is the same file as the input"), "{err}");
    assert_eq!(std::fs::read(&data_file).unwrap(), weights);
    // A missing input is named.
    let (code, _, err) = run(
        "hint2",
        &["model", "run", &path_str(&f.file), "--out", &path_str(&out)],
    );
    assert_eq!(code, 2);
    assert!(err.contains("needs the input `obs`"), "{err}");
}

/// Rewrites one model file of a bundle with `edit` applied to its decoded
/// ONNX, and the manifest's hash with it.
fn edit_model(dir: &Path, which: &str, edit: impl Fn(&mut hint2::nn::onnx::Model)) {
    let file = dir.join(format!("{which}.onnx"));
    let mut m = hint2::nn::onnx::Model::decode(&std::fs::read(&file).unwrap()).unwrap();
    edit(&mut m);
    let bytes = m.encode();
    std::fs::write(&file, &bytes).unwrap();
    set_manifest(dir, |v| {
        v["models"][which]["sha256"] = json!(hint2::bundle::sha256_hex(&bytes))
    });
}

fn set_manifest(dir: &Path, edit: impl Fn(&mut Value)) {
    let p = dir.join("manifest.json");
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// Every external-data reference of the first external tensor: `location` := `to`.
fn relocate(m: &mut hint2::nn::onnx::Model, to: &str) {
    for t in m.graph.initializers.iter_mut().filter(|t| t.external) {
        for (k, v) in &mut t.external_data {
            if k == "location" {
                *v = to.to_string();
            }
        }
    }
}

/// Bad exports in a bundle: each refused by `Bundle::load` and by `hint2
/// bundle check` (exit 2), with a message naming the file and the problem.
#[test]
fn bad_exports_are_refused_naming_the_file() {
    let z = zoo();
    let good = new_bundle(
        "bad-good",
        &fixture(&z, "unet", "dynamo").file,
        &fixture(&z, "hi", "dynamo").file,
        &fixture(&z, "lo", "dynamo").file,
    );
    type Edit = Box<dyn Fn(&Path)>;
    let cases: Vec<(&str, Edit, &[&str])> = vec![
        (
            "external data outside the folder",
            Box::new(|d: &Path| {
                std::fs::copy(
                    d.join("hi.dynamo.onnx.data"),
                    d.join("../hi.dynamo.onnx.data"),
                )
                .unwrap();
                edit_model(d, "hi", |m| relocate(m, "../hi.dynamo.onnx.data"));
            }),
            &["hi.onnx", "contains `..`"],
        ),
        (
            "external data through a link out of the folder",
            Box::new(|d: &Path| {
                std::fs::copy(d.join("lo.dynamo.onnx.data"), d.join("../outside.data")).unwrap();
                std::os::unix::fs::symlink(d.join("../outside.data"), d.join("link.data")).unwrap();
                edit_model(d, "lo", |m| relocate(m, "link.data"));
            }),
            &["lo.onnx", "outside the model's folder"],
        ),
        (
            "missing .onnx.data",
            Box::new(|d: &Path| std::fs::remove_file(d.join("hi.dynamo.onnx.data")).unwrap()),
            &["hi.onnx", "hi.dynamo.onnx.data", "is missing"],
        ),
        (
            "truncated data file",
            Box::new(|d: &Path| {
                let f = d.join("lo.dynamo.onnx.data");
                let b = std::fs::read(&f).unwrap();
                std::fs::write(&f, &b[..b.len() / 2]).unwrap();
                let sha = hint2::bundle::sha256_hex(&b[..b.len() / 2]);
                set_manifest(d, |v| v["models"]["lo"]["data"][0]["sha256"] = json!(sha));
            }),
            &["lo.onnx", "lo.dynamo.onnx.data", "is truncated"],
        ),
        (
            "changed data file",
            Box::new(|d: &Path| {
                let f = d.join("unet.dynamo.onnx.data");
                let mut b = std::fs::read(&f).unwrap();
                b[100] ^= 1;
                std::fs::write(&f, b).unwrap();
            }),
            &["unet.dynamo.onnx.data", "SHA-256"],
        ),
        (
            "data file not in the manifest",
            Box::new(|d: &Path| set_manifest(d, |v| v["models"]["hi"]["data"] = json!([]))),
            &["hi.onnx", "hi.dynamo.onnx.data", "does not list"],
        ),
        (
            "an operator ONNX Runtime rejects",
            Box::new(|d: &Path| {
                edit_model(d, "lo", |m| m.graph.nodes[1].op_type = "NoSuchOp".into())
            }),
            &["lo.onnx", "ONNX Runtime rejected the model", "NoSuchOp"],
        ),
    ];
    for (what, edit, expect) in cases {
        let d = tempdir(&format!("exports-bad-{}", what.replace(' ', "-")));
        let b = d.join("bundle");
        copy_dir(&good, &b);
        edit(&b);
        let e = Bundle::load(&b).expect_err(what).to_string();
        for x in expect {
            assert!(e.contains(x), "{what}: `{x}` not in: {e}");
        }
        let (code, _, err) = run("hint2", &["bundle", "check", &path_str(&b)]);
        assert_eq!(code, 2, "{what}");
        assert!(err.contains(expect[expect.len() - 1]), "{what}: {err}");
    }
}

/// A world model the gradient engine cannot run still serves selection and
/// the baselines on ONNX Runtime; the uses that need its gradients refuse
/// it, naming the node.
#[test]
fn a_world_model_without_gradients_serves_selection_only() {
    let z = zoo();
    let good = new_bundle(
        "nograd",
        &fixture(&z, "mlp_policy", "torchscript").file,
        &fixture(&z, "hi", "torchscript").file,
        &fixture(&z, "lo", "torchscript").file,
    );
    // Softsign: an ONNX operator ONNX Runtime runs and the gradient engine does not.
    let swap = |m: &mut hint2::nn::onnx::Model| {
        let n = m
            .graph
            .nodes
            .iter_mut()
            .find(|n| n.op_type == "Tanh")
            .unwrap();
        n.op_type = "Softsign".into();
    };
    edit_model(&good, "hi", swap);
    edit_model(&good, "lo", swap);
    let b = Bundle::load(&good).unwrap();
    let why = b.hi.grad.as_ref().unwrap_err();
    assert!(why.contains("Softsign"), "{why}");
    let (code, out, err) = run("hint2", &["bundle", "check", &path_str(&good)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("no gradients") && out.contains("Softsign"),
        "{out}"
    );
    let d = tempdir("exports-nograd-specs");
    let (chain, rich) = (
        path_str(&compile_toy("chain-2", &d)),
        path_str(&compile_toy("rich", &d)),
    );
    let bundle = path_str(&good);
    let go = |art: &str, extra: &[&str]| {
        let mut args = vec![
            "run",
            "--artifact",
            art,
            "--bundle",
            &bundle,
            "--episodes",
            "1",
            "--max-steps",
            "8",
            "--candidates",
            "4",
            "-q",
        ];
        args.extend_from_slice(extra);
        run("hint2", &args)
    };
    // Selection on a spec without low-level atoms: ONNX Runtime only.
    let (code, _, err) = go(&chain, &[]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = go(&rich, &["--guide", "stl-gpc"]);
    assert_eq!(code, 0, "{err}");
    // Gradient mode needs ∇ log J through hi; safety needs lo's gradients.
    let (code, _, err) = go(&chain, &["--mode", "gradient"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--mode gradient") && err.contains("Softsign"),
        "{err}"
    );
    let (code, _, err) = go(&rich, &[]);
    assert_eq!(code, 2);
    assert!(
        err.contains("low-level atoms") && err.contains("Softsign"),
        "{err}"
    );
}

/// `hint2 bundle new` refuses bad arguments before writing anything.
#[test]
fn bundle_new_refuses_bad_arguments() {
    let z = zoo();
    let d = tempdir("exports-new-bad");
    let stats = toy_stats(&d);
    let env = path_str(&root().join("specs/toy-squares/env.json"));
    let (p, h, l) = (
        path_str(&fixture(&z, "unet", "torchscript").file),
        path_str(&fixture(&z, "hi", "torchscript").file),
        path_str(&fixture(&z, "lo", "torchscript").file),
    );
    let new = |policy: &str, stats: &str, out: &Path| {
        run(
            "hint2",
            &[
                "bundle",
                "new",
                "--env",
                &env,
                "--policy",
                policy,
                "--hi",
                &h,
                "--lo",
                &l,
                "--stats",
                stats,
                "--out",
                &path_str(out),
            ],
        )
    };
    // An existing, non-empty folder (here: the fixtures' own) is not written into.
    let before = std::fs::read_dir(data("exports")).unwrap().count();
    let (code, _, err) = new(&p, &path_str(&stats), &data("exports"));
    assert_eq!(code, 2);
    assert!(err.contains("exists and is not an empty folder"), "{err}");
    assert_eq!(std::fs::read_dir(data("exports")).unwrap().count(), before);
    // A model that is not a policy: the missing contract input is named.
    let out = d.join("b1");
    let (code, _, err) = new(&h, &path_str(&stats), &out);
    assert_eq!(code, 2);
    assert!(
        err.contains("has no input `obs`") && err.contains("state, label, actions"),
        "{err}"
    );
    assert!(!out.exists());
    // Bad statistics.
    let bad = d.join("bad-stats.json");
    std::fs::write(
        &bad,
        r#"{"normalization": {"state": {"min": [0], "max": [1]}}}"#,
    )
    .unwrap();
    let (code, _, err) = new(&p, &path_str(&bad), &out);
    assert_eq!(code, 2);
    assert!(
        err.contains("statistics file") && err.contains("missing field"),
        "{err}"
    );
    assert!(!out.exists());
    // Statistics of the wrong size: the new bundle does not load, and nothing is left behind.
    let wrong = d.join("wrong-stats.json");
    std::fs::write(
        &wrong,
        json!({"normalization": {"state": {"min": [0, 0, 0], "max": [1, 1, 1]},
                                 "action": {"min": [0, 0], "max": [1, 1]},
                                 "delta": {"min": [0, 0], "max": [1, 1]}}})
        .to_string(),
    )
    .unwrap();
    let (code, _, err) = new(&p, &path_str(&wrong), &out);
    assert_eq!(code, 2);
    assert!(
        err.contains("does not load") && err.contains("normalization.state"),
        "{err}"
    );
    assert!(!out.exists());
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(".hint2-bundle-")
        })
        .collect();
    assert!(leftovers.is_empty(), "temporary folders left behind");
}

/// A model whose output follows the batch where the contract has a fixed
/// size (here lo's `delta` = state · actionᵀ, [B, B]) cannot pass the dry run
/// by coincidence (Toy Squares' sizes are 2 and 4; the dry run uses batch 3).
#[test]
fn an_output_that_follows_the_batch_is_refused() {
    use hint2::nn::onnx::{Dim, GraphProto as G, Model, Node, ValueInfo};
    let z = zoo();
    let good = new_bundle(
        "batch-follows",
        &fixture(&z, "mlp_policy", "torchscript").file,
        &fixture(&z, "hi", "torchscript").file,
        &fixture(&z, "lo", "torchscript").file,
    );
    let mut out = ValueInfo::float("delta", &[None, None]);
    out.shape = Some(vec![Dim::Param("batch".into()), Dim::Param("other".into())]);
    let m = Model {
        ir_version: 8,
        opsets: vec![(String::new(), 17)],
        graph: G {
            name: "bad_lo".into(),
            nodes: vec![
                Node {
                    name: "t".into(),
                    op_type: "Transpose".into(),
                    inputs: vec!["action".into()],
                    outputs: vec!["at".into()],
                    ..Node::default()
                },
                Node {
                    name: "mm".into(),
                    op_type: "MatMul".into(),
                    inputs: vec!["state".into(), "at".into()],
                    outputs: vec!["delta".into()],
                    ..Node::default()
                },
            ],
            inputs: vec![
                ValueInfo::float("state", &[None, Some(2)]),
                ValueInfo::float("action", &[None, Some(2)]),
            ],
            outputs: vec![out],
            ..G::default()
        },
        ..Model::default()
    };
    let bytes = m.encode();
    std::fs::write(good.join("lo.onnx"), &bytes).unwrap();
    set_manifest(&good, |v| {
        v["models"]["lo"]["sha256"] = json!(hint2::bundle::sha256_hex(&bytes))
    });
    let e = Bundle::load(&good).unwrap_err().to_string();
    assert!(
        e.contains("lo.onnx") && e.contains("output `delta` has shape [3, 3] on a batch of 3"),
        "{e}"
    );
}

/// Without the ONNX Runtime library, commands that run models say what is
/// missing and how to get it (exit 2); the compiler does not need it.
#[test]
fn a_missing_onnx_runtime_library_is_named() {
    let out = std::process::Command::new(crate::common::bin("hint2"))
        .args([
            "bundle",
            "check",
            &path_str(&root().join("models/toy-squares")),
        ])
        .env("HINT2_ORT_LIB", "/nonexistent/libonnxruntime.so")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("ONNX Runtime library is missing")
            && err.contains("/nonexistent/libonnxruntime.so")
            && err.contains("scripts/setup-onnxruntime.sh"),
        "{err}"
    );
}
