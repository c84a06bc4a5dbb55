//! The ONNX interpreter against its references: onnxruntime (outputs of
//! models written by the `onnx` package in PyTorch's export patterns, of
//! graphs hint2 writes, and of real PyTorch exports by both exporters in
//! `tests/data/exports/`), central finite differences (every op's
//! gradient), the plain graph against its frozen (packed-weight) form, and
//! bad models and bad external data (each a clear error).

use std::path::Path;

use hint2::nn::builder::{Builder, V};
use hint2::nn::graph::{Op, Unary};
use hint2::nn::onnx::{self, AttrValue, Attribute, Dim, Node, TensorProto, ValueInfo};
use hint2::nn::{FrozenGraph, Graph, LoadError, Tensor};
use hint2::rng::Rng;
use serde_json::{Value, json};

use crate::common::{oracle, tempdir};

fn random_inputs(g: &Graph, batch: usize, rng: &mut Rng) -> Vec<Tensor> {
    g.inputs
        .iter()
        .map(|p| {
            let shape: Vec<usize> = p.dims.iter().map(|d| d.unwrap_or(batch)).collect();
            let n = shape.iter().product();
            // Positive-ish values keep Log and Sqrt defined; the spread keeps
            // Relu and Abs away from their kinks most of the time.
            Tensor::new(shape, (0..n).map(|_| rng.range(-1.5, 1.5) as f32).collect())
        })
        .collect()
}

fn tensor_json(t: &Tensor) -> Value {
    json!({"shape": t.shape, "data": t.data})
}

/// onnxruntime's outputs for each (model file, inputs).
fn ort(cases: &[(String, &Graph, Vec<Tensor>)]) -> Vec<Result<Vec<Tensor>, String>> {
    let req: Vec<Value> = cases
        .iter()
        .map(|(file, g, ins)| {
            let inputs: serde_json::Map<String, Value> = g
                .inputs
                .iter()
                .zip(ins)
                .map(|(p, t)| (p.name.clone(), tensor_json(t)))
                .collect();
            json!({"model": file, "inputs": inputs})
        })
        .collect();
    let reply = oracle(
        "scripts/onnx_oracle.py",
        &["run"],
        &json!({"cases": req}).to_string(),
    );
    reply["results"]
        .as_array()
        .unwrap()
        .iter()
        .zip(cases)
        .map(|(r, (_, g, _))| {
            if let Some(e) = r.get("error") {
                return Err(e.to_string());
            }
            Ok(g.outputs
                .iter()
                .map(|(p, _)| {
                    let o = &r["outputs"][&p.name];
                    let shape: Vec<usize> = o["shape"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_u64().unwrap() as usize)
                        .collect();
                    let data: Vec<f32> = o["data"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x.as_f64().unwrap() as f32)
                        .collect();
                    Tensor::new(shape, data)
                })
                .collect())
        })
        .collect()
}

fn assert_close(what: &str, a: &Tensor, b: &Tensor, tol: f32) {
    assert_eq!(a.shape, b.shape, "{what}: shapes");
    for (i, (&x, &y)) in a.data.iter().zip(&b.data).enumerate() {
        assert!(
            (x - y).abs() <= tol * (1.0 + x.abs().max(y.abs())),
            "{what}[{i}]: hint2 {x}, reference {y}"
        );
    }
}

/// d/d inputs of L = Σ_o Σ_i w_oi · y_oi, analytic against central
/// differences; entries at a kink (one-sided slopes differ) are skipped.
/// Returns the number of entries compared.
fn check_gradients(what: &str, g: &Graph, inputs: &[Tensor], rng: &mut Rng) -> usize {
    let tape = g.forward_tape(inputs.to_vec()).unwrap();
    let weights: Vec<Tensor> = g
        .outputs(&tape)
        .iter()
        .map(|y| {
            let data = (0..y.numel())
                .map(|_| rng.range(-1.0, 1.0) as f32)
                .collect();
            Tensor::new(y.shape.clone(), data)
        })
        .collect();
    let loss = |ins: &[Tensor]| -> f64 {
        let ys = g.run(ins.to_vec()).unwrap();
        ys.iter()
            .zip(&weights)
            .map(|(y, w)| {
                y.data
                    .iter()
                    .zip(&w.data)
                    .map(|(&a, &b)| f64::from(a) * f64::from(b))
                    .sum::<f64>()
            })
            .sum()
    };
    let grads = g.backward(
        &tape,
        weights.iter().cloned().map(Some).collect(),
        &vec![true; inputs.len()],
        false,
    );
    let mut compared = 0;
    for (k, gi) in grads.inputs.iter().enumerate() {
        let gi = gi.as_ref().unwrap();
        for j in 0..inputs[k].numel() {
            let at = |d: f32| {
                let mut ins = inputs.to_vec();
                ins[k].data[j] += d;
                loss(&ins)
            };
            let an = f64::from(gi.data[j]);
            // Central differences at several step sizes (f32 rounding grows as
            // the step shrinks, curvature error as it grows; the best is
            // taken); a kink within ±1e-3 (one-sided slopes differ) is skipped.
            let mut best = f64::INFINITY;
            let mut kink = false;
            for h in [1e-2f32, 3e-3, 1e-3, 3e-4] {
                let (lo, mid, hi) = (at(-h), at(0.0), at(h));
                let fd = (hi - lo) / (2.0 * f64::from(h));
                best = best.min((fd - an).abs());
                if h == 1e-3 {
                    kink = ((hi - mid) - (mid - lo)).abs() / f64::from(h) > 0.05 * (1.0 + an.abs());
                }
            }
            if kink {
                continue;
            }
            assert!(
                best <= 3e-3 * (1.0 + an.abs()),
                "{what}: d/d {}[{j}]: analytic {an}, finite differences off by {best}",
                g.inputs[k].name
            );
            compared += 1;
        }
    }
    compared
}

/// Models written by the `onnx` package in PyTorch's export patterns (Mish as
/// Softplus/Tanh/Mul, opset 11 axes attributes, Constant nodes, Dropout,
/// MatMul + Add, batched MatMul, Transpose) load, run like onnxruntime, and
/// have correct input gradients.
#[test]
fn third_party_models_match_onnxruntime() {
    let dir = tempdir("nn-third-party");
    let made = oracle(
        "scripts/onnx_oracle.py",
        &["make", dir.to_str().unwrap()],
        "",
    );
    assert_eq!(made["models"], 3);
    let listing: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("models.json")).unwrap()).unwrap();
    let mut rng = Rng::new(3);
    let mut graphs = Vec::new();
    for m in listing.as_array().unwrap() {
        let file = dir.join(m["file"].as_str().unwrap());
        let g = Graph::from_onnx_bytes(&std::fs::read(&file).unwrap())
            .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        graphs.push((file.to_string_lossy().into_owned(), g));
    }
    // The PyTorch-style Mish was fused into one op.
    assert!(
        graphs[0]
            .1
            .steps
            .iter()
            .any(|s| s.op == Op::Unary(Unary::Mish)),
        "Softplus → Tanh → Mul fused"
    );
    let cases: Vec<(String, &Graph, Vec<Tensor>)> = graphs
        .iter()
        .flat_map(|(f, g)| [1, 5].map(|b| (f.clone(), g, random_inputs(g, b, &mut rng))))
        .collect();
    let theirs = ort(&cases);
    let mut compared = 0;
    for ((file, g, ins), r) in cases.iter().zip(theirs) {
        let r = r.unwrap_or_else(|e| panic!("onnxruntime on {file}: {e}"));
        let ours = g.run(ins.clone()).unwrap();
        for (a, b) in ours.iter().zip(&r) {
            assert_close(file, a, b, 1e-5);
        }
        compared += check_gradients(file, g, ins, &mut rng);
    }
    assert!(compared > 100, "{compared} gradient entries");
}

/// Graphs built in Rust use every supported op; written as ONNX they load
/// back to the same graph, and onnxruntime computes the same outputs.
#[test]
fn own_graphs_round_trip_and_match_onnxruntime() {
    let dir = tempdir("nn-own");
    let mut rng = Rng::new(11);
    let mut graphs: Vec<(String, Graph)> = Vec::new();

    // The policy shape: obs [B,2,2], sample [B,16,2], timestep [B].
    let mut b = Builder::new();
    let obs = b.input("obs", &[None, Some(2), Some(2)]);
    let sample = b.input("sample", &[None, Some(16), Some(2)]);
    let t = b.input("timestep", &[None]);
    let of = b.op(Op::Flatten { axis: 1 }, &[obs], "obs_flat");
    let sf = b.op(Op::reshape(vec![0, -1]), &[sample], "sample_flat");
    let te = b.timestep_embedding(t, 16, "temb");
    let x = b.op(Op::Concat { axis: 1 }, &[of, te, sf], "cat");
    let h = b.mlp(x, &[4 + 16 + 32, 48, 48, 32], Unary::Mish, "net", &mut rng);
    let y = b.op(Op::reshape(vec![-1, 16, 2]), &[h], "unflat");
    b.output("noise", y, &[None, Some(16), Some(2)]);
    graphs.push(("policy_like".into(), b.finish()));

    // Elementwise and shape ops, broadcasting both ways.
    let mut b = Builder::new();
    let x = b.input("x", &[None, Some(3), Some(4)]);
    let c = b.param("c", Tensor::new(vec![4], vec![0.5, -1.0, 2.0, 1.5]), true);
    let r = b.param("r", Tensor::new(vec![3, 1], vec![1.0, 2.0, 3.0]), true);
    let mut v: V = b.op(Op::Add, &[x, c], "add");
    v = b.op(Op::Mul, &[v, r], "mul");
    let d = b.param(
        "d",
        Tensor::new(
            vec![1, 3, 4],
            (0..12).map(|i| 1.5 + i as f32 / 12.0).collect(),
        ),
        true,
    );
    v = b.op(Op::Div, &[v, d], "div");
    v = b.op(Op::Sub, &[c, v], "sub");
    let mut outs = Vec::new();
    for u in [
        Unary::Tanh,
        Unary::Sigmoid,
        Unary::Softplus,
        Unary::Relu,
        Unary::LeakyRelu(0.2),
        Unary::Neg,
        Unary::Sin,
        Unary::Cos,
        Unary::Abs,
    ] {
        outs.push(b.unary(u, v, &format!("{u:?}")));
    }
    let sig = b.unary(Unary::Sigmoid, v, "pos");
    let e = b.unary(Unary::Exp, sig, "exp");
    outs.push(b.unary(Unary::Log, e, "log"));
    outs.push(b.unary(Unary::Sqrt, e, "sqrt"));
    let cat = b.op(Op::Concat { axis: -1 }, &outs, "cat");
    let tr = b.op(
        Op::Transpose {
            perm: Some(vec![0, 2, 1]),
        },
        &[cat],
        "tr",
    );
    let un = b.op(Op::Unsqueeze { axes: vec![1] }, &[tr], "un");
    let sq = b.op(
        Op::Squeeze {
            axes: Some(vec![1]),
        },
        &[un],
        "sq",
    );
    let w = b.param(
        "w",
        Tensor::new(vec![3, 2], vec![1.0, -0.5, 0.25, 2.0, -1.0, 0.5]),
        true,
    );
    let mm = b.op(Op::MatMul, &[sq, w], "matmul");
    b.output("y", mm, &[None, Some(44), Some(2)]);
    graphs.push(("elementwise".into(), b.finish()));

    let mut cases = Vec::new();
    for (name, g) in &graphs {
        let file = dir.join(format!("{name}.onnx"));
        std::fs::write(&file, g.to_onnx("test").encode()).unwrap();
        let back = Graph::from_onnx_bytes(&std::fs::read(&file).unwrap()).unwrap();
        let ins = random_inputs(g, 4, &mut rng);
        let (y1, y2) = (g.run(ins.clone()).unwrap(), back.run(ins.clone()).unwrap());
        assert_eq!(y1, y2, "{name}: the reloaded graph computes the same bits");
        cases.push((file.to_string_lossy().into_owned(), g, ins));
    }
    let theirs = ort(&cases);
    for ((file, g, ins), r) in cases.iter().zip(theirs) {
        let r = r.unwrap_or_else(|e| panic!("onnxruntime on {file}: {e}"));
        for (a, b) in g.run(ins.clone()).unwrap().iter().zip(&r) {
            assert_close(file, a, b, 1e-5);
        }
    }
    let mut compared = 0;
    for (file, g, ins) in &cases {
        compared += check_gradients(file, g, ins, &mut rng);
    }
    assert!(compared > 150, "{compared} gradient entries");
}

/// Weight gradients (training) against finite differences on a small MLP,
/// including the bias of a Gemm and a Gemm with transposed operands.
#[test]
fn weight_gradients_match_finite_differences() {
    let mut rng = Rng::new(5);
    let mut b = Builder::new();
    let x = b.input("x", &[None, Some(3)]);
    let h = b.mlp(x, &[3, 5, 2], Unary::Tanh, "m", &mut rng);
    let wt = b.param(
        "wt",
        Tensor::new(vec![3, 2], vec![0.3, -0.2, 0.1, 0.5, -0.4, 0.2]),
        true,
    );
    let g2 = b.op(
        Op::Gemm {
            alpha: 0.7,
            beta: 0.0,
            trans_a: true,
            trans_b: false,
        },
        &[x, wt],
        "gemm_t",
    );
    b.output("y", h, &[None, Some(2)]);
    b.output("z", g2, &[Some(3), Some(2)]);
    let g = b.finish();
    let ins = random_inputs(&g, 3, &mut rng);
    let tape = g.forward_tape(ins.clone()).unwrap();
    let gy: Vec<Option<Tensor>> = g
        .outputs(&tape)
        .iter()
        .map(|y| Some(y.map(|_| 1.0)))
        .collect();
    let grads = g.backward(&tape, gy, &[false], true);
    for (j, p) in g.params.iter().enumerate() {
        let an = grads.params[j].as_ref().unwrap();
        for i in 0..p.tensor.numel() {
            let h = 1e-2;
            let at = |d: f32| {
                let mut g2 = g.clone();
                g2.params[j].tensor.data[i] += d;
                g2.run(ins.clone())
                    .unwrap()
                    .iter()
                    .map(|y| y.data.iter().map(|&v| f64::from(v)).sum::<f64>())
                    .sum::<f64>()
            };
            let fd = (at(h) - at(-h)) / (2.0 * f64::from(h));
            assert!(
                (fd - f64::from(an.data[i])).abs() < 2e-3 * (1.0 + fd.abs()),
                "{}[{i}]: analytic {}, finite differences {fd}",
                p.name,
                an.data[i]
            );
        }
    }
}

/// Bad models: each a clear error that names the problem, never a panic.
#[test]
fn bad_models_are_refused_naming_the_problem() {
    let mut rng = Rng::new(1);
    let mut b = Builder::new();
    let x = b.input("x", &[None, Some(3)]);
    let h = b.mlp(x, &[3, 4, 2], Unary::Relu, "m", &mut rng);
    b.output("y", h, &[None, Some(2)]);
    let g = b.finish();
    let good = g.to_onnx("").encode();
    // Truncations never panic; a cut inside the graph is an error.
    for k in (0..good.len()).step_by(7) {
        let _ = Graph::from_onnx_bytes(&good[..k]);
    }
    let e = Graph::from_onnx_bytes(&good[..good.len() / 2]).unwrap_err();
    assert!(e.0.contains("not a valid ONNX model"), "{e}");
    assert!(Graph::from_onnx_bytes(b"not protobuf at all \xff\xff\xff").is_err());

    let mut m = g.to_onnx("");
    m.graph.nodes[1].op_type = "Erfinv".into();
    let e = Graph::from_onnx(&m).unwrap_err();
    assert!(
        e.0.contains("operator `Erfinv` is not supported") && e.0.contains("node 1"),
        "{e}"
    );

    let mut m = g.to_onnx("");
    m.graph.nodes[0].inputs[0] = "nowhere".into();
    let e = Graph::from_onnx(&m).unwrap_err();
    assert!(e.0.contains("`nowhere` is not defined"), "{e}");

    let mut m = g.to_onnx("");
    m.graph.outputs[0].name = "missing".into();
    let e = Graph::from_onnx(&m).unwrap_err();
    assert!(e.0.contains("output `missing`"), "{e}");

    let mut m = g.to_onnx("");
    m.opsets.clear();
    assert!(Graph::from_onnx(&m).unwrap_err().0.contains("opset"));

    let mut m = g.to_onnx("");
    m.graph.initializers[0].raw_data.pop();
    let e = Graph::from_onnx(&m).unwrap_err();
    assert!(e.0.contains("raw bytes"), "{e}");

    // Shapes are checked when the graph runs.
    let e = g.run(vec![Tensor::zeros(&[2, 4])]).unwrap_err();
    assert!(
        e.0.contains("input x [batch, 3]") && e.0.contains("[2, 4]"),
        "{e}"
    );
    let mut g2 = g.clone();
    g2.params[0].tensor = Tensor::zeros(&[4, 5]);
    let e = g2.run(vec![Tensor::zeros(&[2, 3])]).unwrap_err();
    assert!(
        e.0.contains("Gemm") && e.0.contains("inner dimensions"),
        "{e}"
    );
}

// ------------------------------------------------------------ helpers

fn node(op: &str, name: &str, inputs: &[&str], outputs: &[&str], attrs: Vec<Attribute>) -> Node {
    Node {
        name: name.into(),
        op_type: op.into(),
        domain: String::new(),
        inputs: inputs.iter().map(|s| s.to_string()).collect(),
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
        attributes: attrs,
    }
}

fn int_attr(name: &str, v: i64) -> Attribute {
    Attribute {
        name: name.into(),
        value: AttrValue::Int(v),
    }
}

fn value_info(name: &str, dims: &[Dim]) -> ValueInfo {
    ValueInfo {
        name: name.into(),
        elem_type: onnx::FLOAT,
        shape: Some(dims.to_vec()),
    }
}

fn model(
    nodes: Vec<Node>,
    inits: Vec<TensorProto>,
    inputs: Vec<ValueInfo>,
    outputs: Vec<ValueInfo>,
    opset: i64,
) -> onnx::Model {
    onnx::Model {
        ir_version: 8,
        opsets: vec![(String::new(), opset)],
        producer_name: "hint2-test".into(),
        graph: onnx::GraphProto {
            name: "g".into(),
            nodes,
            initializers: inits,
            inputs,
            outputs,
        },
        ..Default::default()
    }
}

fn batch() -> Dim {
    Dim::Param("batch".into())
}

/// Inputs for `g` at batch `b` (seeded).
fn inputs_at(g: &Graph, b: usize, seed: u64) -> Vec<Tensor> {
    random_inputs(g, b, &mut Rng::new(seed))
}

// ------------------------------------------------------------ external data

/// Moves every float initializer of `m` into `dir/data_name` (in order),
/// as PyTorch's default exporter does; returns the externalized model.
fn externalize(m: &onnx::Model, data_name: &str, dir: &Path) -> onnx::Model {
    let mut m = m.clone();
    let mut blob = Vec::new();
    for t in &mut m.graph.initializers {
        if t.data_type != onnx::FLOAT {
            continue;
        }
        let (off, len) = (blob.len(), t.raw_data.len());
        blob.extend_from_slice(&t.raw_data);
        // Align like the exporter does (offsets need not be contiguous).
        blob.resize(blob.len().div_ceil(64) * 64, 0);
        t.raw_data.clear();
        t.external = true;
        t.external_data = vec![
            ("location".into(), data_name.into()),
            ("offset".into(), off.to_string()),
            ("length".into(), len.to_string()),
        ];
    }
    std::fs::write(dir.join(data_name), blob).unwrap();
    m
}

fn set_entry(m: &mut onnx::Model, tensor: usize, key: &str, value: &str) {
    let t = &mut m.graph.initializers[tensor];
    t.external_data.retain(|(k, _)| k != key);
    t.external_data.push((key.into(), value.into()));
}

/// External data: a good file loads (and onnxruntime reads it too), and each
/// bad reference is refused naming the tensor and the problem.
#[test]
fn external_data_loads_and_bad_references_are_refused() {
    let dir = tempdir("nn-external");
    let mut rng = Rng::new(21);
    let mut b = Builder::new();
    let x = b.input("x", &[None, Some(3)]);
    let h = b.mlp(x, &[3, 8, 2], Unary::Tanh, "m", &mut rng);
    b.output("y", h, &[None, Some(2)]);
    let g = b.finish();
    let inline = g.to_onnx("");
    let good = externalize(&inline, "model.onnx.data", &dir);
    let path = dir.join("model.onnx");
    std::fs::write(&path, good.encode()).unwrap();
    let refs = onnx::external_data(&good, &dir).unwrap();
    assert_eq!(refs.len(), 4, "{refs:?}");
    assert_eq!(refs[0].tensor, "m.0.weight");
    assert_eq!((refs[0].offset, refs[0].length), (0, 8 * 3 * 4));
    assert_eq!(
        refs[1].offset, 128,
        "the next one starts after the aligned first"
    );
    assert!(refs.iter().all(|r| r.location == "model.onnx.data"));
    let loaded = Graph::from_onnx_file(&path).unwrap();
    let ins = inputs_at(&g, 5, 1);
    assert_eq!(
        loaded.run(ins.clone()).unwrap(),
        g.run(ins.clone()).unwrap(),
        "the same weights"
    );
    let theirs = ort(&[(path.to_string_lossy().into_owned(), &g, ins.clone())]);
    let theirs = theirs.into_iter().next().unwrap().unwrap();
    assert_close(
        "external data in onnxruntime",
        &g.run(ins).unwrap()[0],
        &theirs[0],
        1e-5,
    );
    // Without the file loader, external data is an error that says how to load it.
    let e = Graph::from_onnx(&good).unwrap_err();
    assert!(
        e.0.contains("from_onnx_file") && e.0.contains("m.0.weight"),
        "{e}"
    );

    // Each bad reference, in a folder of its own.
    let outside = tempdir("nn-external-outside");
    std::fs::copy(dir.join("model.onnx.data"), outside.join("model.onnx.data")).unwrap();
    let case = |name: &str, m: &onnx::Model, prepare: &dyn Fn(&Path)| -> String {
        let d = tempdir(&format!("nn-external-{name}"));
        std::fs::copy(dir.join("model.onnx.data"), d.join("model.onnx.data")).unwrap();
        prepare(&d);
        let p = d.join("model.onnx");
        std::fs::write(&p, m.encode()).unwrap();
        let direct = onnx::external_data(m, &d).map(|_| ()).unwrap_err().0;
        let e = Graph::from_onnx_file(&p).unwrap_err().to_string();
        assert!(
            e.contains(&direct),
            "{name}: the loader reports the same problem: {e}"
        );
        e
    };
    let nothing = |_: &Path| {};
    let mut m = good.clone();
    set_entry(
        &mut m,
        0,
        "location",
        "../nn-external-outside/model.onnx.data",
    );
    let e = case("dotdot", &m, &nothing);
    assert!(e.contains("m.0.weight") && e.contains("`..`"), "{e}");

    let mut m = good.clone();
    let abs = outside.join("model.onnx.data");
    set_entry(&mut m, 1, "location", abs.to_str().unwrap());
    let e = case("absolute", &m, &nothing);
    assert!(e.contains("m.0.bias") && e.contains("absolute"), "{e}");

    let e = case("missing", &good, &|d| {
        std::fs::remove_file(d.join("model.onnx.data")).unwrap()
    });
    assert!(
        e.contains("model.onnx.data") && e.contains("missing"),
        "{e}"
    );

    let e = case("truncated", &good, &|d| {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(d.join("model.onnx.data"))
            .unwrap();
        f.set_len(128 + 8 * 4 + 64 + 16).unwrap(); // the second weight is cut
    });
    assert!(e.contains("m.1.weight") && e.contains("truncated"), "{e}");

    let mut m = good.clone();
    set_entry(&mut m, 2, "location", "link.data");
    let e = case("symlink", &m, &|d| {
        std::os::unix::fs::symlink(outside.join("model.onnx.data"), d.join("link.data")).unwrap()
    });
    assert!(
        e.contains("m.1.weight") && e.contains("outside the model's folder"),
        "{e}"
    );

    let mut m = good.clone();
    set_entry(&mut m, 3, "length", "4");
    let e = case("length", &m, &nothing);
    assert!(
        e.contains("m.1.bias") && e.contains("length 4") && e.contains("need 8"),
        "{e}"
    );

    let mut m = good.clone();
    set_entry(&mut m, 0, "location", "sub");
    let e = case("directory", &m, &|d| {
        std::fs::create_dir(d.join("sub")).unwrap()
    });
    assert!(e.contains("`sub` is not a regular file"), "{e}");

    let mut m = good.clone();
    set_entry(&mut m, 0, "offset", "lots");
    let e = case("offset", &m, &nothing);
    assert!(e.contains("`offset` = `lots`"), "{e}");

    // A symlink that stays inside the folder is fine.
    let mut m = good.clone();
    for t in 0..4 {
        set_entry(&mut m, t, "location", "inside.data");
    }
    let d = tempdir("nn-external-inside-link");
    std::fs::copy(dir.join("model.onnx.data"), d.join("model.onnx.data")).unwrap();
    std::os::unix::fs::symlink("model.onnx.data", d.join("inside.data")).unwrap();
    std::fs::write(d.join("model.onnx"), m.encode()).unwrap();
    Graph::from_onnx_file(&d.join("model.onnx")).unwrap();
}

// ------------------------------------------------------------ Reshape

/// Reshape's `allowzero`: without it a 0 copies the input's dimension, with
/// it a 0 is a literal 0 (checked against onnxruntime, empty tensors
/// included); 0 and −1 together with allowzero = 1 is refused.
#[test]
fn reshape_allowzero_follows_the_specification() {
    let dir = tempdir("nn-allowzero");
    let shape = |v: &[i64]| TensorProto::from_i64("shape", &[v.len()], v);
    let reshape = |allowzero: i64| {
        node(
            "Reshape",
            "r",
            &["x", "shape"],
            &["y"],
            vec![int_attr("allowzero", allowzero)],
        )
    };
    let mk = |x: &[i64], target: &[i64], allowzero: i64, y: &[i64]| {
        let dims = |v: &[i64]| v.iter().map(|&d| Dim::Value(d)).collect::<Vec<_>>();
        model(
            vec![reshape(allowzero)],
            vec![shape(target)],
            vec![value_info("x", &dims(x))],
            vec![value_info("y", &dims(y))],
            18,
        )
    };
    let mut cases = Vec::new();
    let graphs = [
        // 0 copies: [2, 3, 4] → [0, -1] = [2, 12].
        ("copy", mk(&[2, 3, 4], &[0, -1], 0, &[2, 12]), vec![2, 12]),
        // allowzero = 1 without a 0 is an ordinary reshape (the dynamo exporter's case).
        ("no_zero", mk(&[2, 3, 4], &[-1, 4], 1, &[6, 4]), vec![6, 4]),
        // A literal 0: [3, 0] → [0, 3] (with allowzero = 0 the 0 would copy the 3).
        ("literal", mk(&[3, 0], &[0, 3], 1, &[0, 3]), vec![0, 3]),
    ];
    let loaded: Vec<(String, Graph, Vec<usize>)> = graphs
        .iter()
        .map(|(n, m, s)| {
            let f = dir.join(format!("{n}.onnx"));
            std::fs::write(&f, m.encode()).unwrap();
            (
                f.to_string_lossy().into_owned(),
                Graph::from_onnx(m).unwrap(),
                s.clone(),
            )
        })
        .collect();
    for (f, g, want) in &loaded {
        let ins = inputs_at(g, 1, 2);
        let y = g.run(ins.clone()).unwrap();
        assert_eq!(&y[0].shape, want, "{f}");
        cases.push((f.clone(), g, ins));
    }
    for ((f, g, ins), r) in cases.iter().zip(ort(&cases)) {
        let r = r.unwrap_or_else(|e| panic!("onnxruntime on {f}: {e}"));
        assert_close(f, &g.run(ins.clone()).unwrap()[0], &r[0], 0.0);
    }
    // Without allowzero the literal case copies the 3 and cannot fit 0 values.
    let g = Graph::from_onnx(&mk(&[3, 0], &[0, 3], 0, &[3, 3])).unwrap();
    let e = g.run(vec![Tensor::zeros(&[3, 0])]).unwrap_err();
    assert!(
        e.0.contains("Reshape `r`") && e.0.contains("cannot reshape [3, 0]"),
        "{e}"
    );
    let e = Graph::from_onnx(&mk(&[2, 3], &[0, -1], 1, &[2, 3])).unwrap_err();
    assert!(e.0.contains("both 0 and −1 with allowzero = 1"), "{e}");
}

// ------------------------------------------------------------ shape programs

/// A TorchScript-style dynamic-batch graph: `x.reshape(x.shape[0], -1)` as
/// Shape → Gather → Unsqueeze → Concat → Reshape, diffusion_policy's
/// `timestep.expand(sample.shape[0])` as its ConstantOfShape / Mul / Equal /
/// Where / Expand chain, int64 Cast and Mul, and an output with made-up
/// symbolic dims.
fn dynamic_batch_model() -> onnx::Model {
    let mut rng = Rng::new(4);
    let mut w = |n: usize| {
        (0..n)
            .map(|_| rng.range(-0.6, 0.6) as f32)
            .collect::<Vec<f32>>()
    };
    let i64s = |name: &str, dims: &[usize], v: &[i64]| TensorProto::from_i64(name, dims, v);
    let ones_attr = Attribute {
        name: "value".into(),
        value: AttrValue::Tensor(TensorProto::from_i64("", &[1], &[1])),
    };
    let to_int = int_attr("to", i64::from(onnx::INT64));
    let nodes = vec![
        node("Shape", "/Shape", &["sample"], &["s"], vec![]),
        node(
            "Gather",
            "/Gather",
            &["s", "zero"],
            &["b"],
            vec![int_attr("axis", 0)],
        ),
        node("Cast", "/Cast", &["b"], &["b64"], vec![to_int]),
        node("Mul", "/Mul_int", &["b64", "one"], &["b1"], vec![]),
        node("Unsqueeze", "/Unsqueeze", &["b1", "axes0"], &["bu"], vec![]),
        node(
            "Concat",
            "/Concat",
            &["bu", "eight"],
            &["flat_shape"],
            vec![int_attr("axis", 0)],
        ),
        node(
            "Reshape",
            "/Reshape",
            &["sample", "flat_shape"],
            &["flat"],
            vec![],
        ),
        node(
            "Gemm",
            "/fc/Gemm",
            &["flat", "W", "bias"],
            &["h"],
            vec![int_attr("transB", 1)],
        ),
        node("Relu", "/act/Relu", &["h"], &["a"], vec![]),
        // timestep.expand(sample.shape[0])
        node("Shape", "/Shape_1", &["bu"], &["bu_shape"], vec![]),
        node(
            "ConstantOfShape",
            "/ConstantOfShape",
            &["bu_shape"],
            &["ones"],
            vec![ones_attr],
        ),
        node("Mul", "/Mul_1", &["ones", "minus_one"], &["neg"], vec![]),
        node("Equal", "/Equal", &["bu", "neg"], &["eq"], vec![]),
        node(
            "Where",
            "/Where",
            &["eq", "ones", "bu"],
            &["target"],
            vec![],
        ),
        node("Expand", "/Expand", &["timestep", "target"], &["t"], vec![]),
        node(
            "Unsqueeze",
            "/Unsqueeze_1",
            &["t", "axes1"],
            &["t2"],
            vec![],
        ),
        node("Mul", "/Mul_2", &["a", "t2"], &["at"], vec![]),
        node(
            "Concat",
            "/Concat_1",
            &["bu", "two", "four"],
            &["out_shape"],
            vec![int_attr("axis", 0)],
        ),
        node(
            "Reshape",
            "/Reshape_1",
            &["at", "out_shape"],
            &["noise"],
            vec![],
        ),
    ];
    let inits = vec![
        i64s("zero", &[], &[0]),
        i64s("one", &[], &[1]),
        i64s("minus_one", &[], &[-1]),
        i64s("axes0", &[1], &[0]),
        i64s("axes1", &[1], &[1]),
        i64s("eight", &[1], &[8]),
        i64s("two", &[1], &[2]),
        i64s("four", &[1], &[4]),
        TensorProto::from_f32("W", &[8, 8], &w(64)),
        TensorProto::from_f32("bias", &[8], &w(8)),
    ];
    model(
        nodes,
        inits,
        vec![
            value_info("sample", &[batch(), Dim::Value(4), Dim::Value(2)]),
            value_info("timestep", &[batch()]),
        ],
        vec![value_info(
            "noise",
            &[
                batch(),
                Dim::Param("Reshapenoise_dim_1".into()),
                Dim::Param("Reshapenoise_dim_2".into()),
            ],
        )],
        17,
    )
}

/// Shape arithmetic from dynamic-batch exports is evaluated per batch size
/// (and cached), runs like onnxruntime, and differentiates; symbolic dims
/// keep their names; integers computed from float data are refused naming
/// the node.
#[test]
fn shape_programs_follow_the_batch() {
    let dir = tempdir("nn-shapes");
    let m = dynamic_batch_model();
    let file = dir.join("dynamic.onnx");
    std::fs::write(&file, m.encode()).unwrap();
    let g = Graph::from_onnx(&m).unwrap();
    assert!(
        !g.shape_program.is_empty(),
        "the chains depend on the batch"
    );
    let out = &g.outputs[0].0;
    assert_eq!(
        out.to_string(),
        "noise [batch, Reshapenoise_dim_1, Reshapenoise_dim_2]"
    );
    assert_eq!(out.dims, vec![None, None, None]);
    let f = file.to_string_lossy().into_owned();
    let cases: Vec<(String, &Graph, Vec<Tensor>)> = [1, 3, 5, 3]
        .iter()
        .map(|&b| (f.clone(), &g, inputs_at(&g, b, b as u64)))
        .collect();
    let mut rng = Rng::new(9);
    let mut compared = 0;
    for ((_, g, ins), r) in cases.iter().zip(ort(&cases)) {
        let r = r.unwrap_or_else(|e| panic!("onnxruntime: {e}"));
        let y = g.run(ins.clone()).unwrap();
        assert_eq!(y[0].shape, vec![ins[0].shape[0], 2, 4]);
        assert_close("dynamic batch", &y[0], &r[0], 1e-5);
        compared += check_gradients("dynamic batch", g, ins, &mut rng);
    }
    assert!(compared > 40, "{compared}");
    // A clone (empty cache) and the frozen form agree.
    let ins = inputs_at(&g, 7, 70);
    let y = g.run(ins.clone()).unwrap();
    assert_eq!(g.clone().run(ins.clone()).unwrap(), y);
    assert_close(
        "frozen",
        &FrozenGraph::new(g.clone()).run(ins).unwrap()[0],
        &y[0],
        1e-5,
    );

    // An integer shape computed from float values cannot be evaluated.
    let mut bad = m.clone();
    bad.graph.nodes.insert(
        0,
        node(
            "Cast",
            "/values/Cast",
            &["timestep"],
            &["tint"],
            vec![int_attr("to", i64::from(onnx::INT64))],
        ),
    );
    bad.graph.nodes[3].inputs[0] = "tint".into(); // /Mul_int reads it
    match Graph::load(&bad) {
        Err(LoadError::Unsupported(u)) => {
            assert_eq!(
                (u.op_type.as_str(), u.name.as_str()),
                ("Cast", "/values/Cast"),
                "{u}"
            );
            assert!(
                u.to_string()
                    .contains("integer values computed from float data"),
                "{u}"
            );
        }
        other => panic!("expected an unsupported node, got {other:?}"),
    }
    // A shape-dependent float op outside the supported set is named too.
    let mut bad = m.clone();
    bad.graph.nodes[6].op_type = "Tile".into();
    let e = Graph::load(&bad).unwrap_err();
    let u = e.unsupported().unwrap_or_else(|| panic!("{e}"));
    assert_eq!(
        (u.op_type.as_str(), u.name.as_str()),
        ("Tile", "/Reshape"),
        "{u}"
    );
}

// ------------------------------------------------------------ frozen graphs

/// The frozen graph (packed weights, the kernels guidance uses) computes
/// what the graph computes, for every batch size around the kernels' block
/// sizes, forward and backward (inputs and weights), Gemm and MatMul.
#[test]
fn frozen_graphs_match_their_graphs() {
    let mut rng = Rng::new(8);
    let mut b = Builder::new();
    let x = b.input("x", &[None, Some(30)]);
    let h = b.mlp(x, &[30, 70, 50], Unary::Mish, "m", &mut rng);
    let w = b.param(
        "w",
        Tensor::new(
            vec![50, 23],
            (0..50 * 23)
                .map(|i| ((i * 37) % 19) as f32 / 19.0 - 0.5)
                .collect(),
        ),
        true,
    );
    let y = b.op(Op::MatMul, &[h, w], "mm");
    let r = b.unary(Unary::Relu, y, "relu");
    let y2 = b.linear(r, 23, 9, "out", &mut rng);
    b.output("y", y2, &[None, Some(9)]);
    let g = b.finish();
    let f = FrozenGraph::new(g.clone());
    // The four Gemm and MatMul steps with a weight are packed where the CPU
    // has the packed kernels (AVX-512); elsewhere none is, and the frozen
    // graph runs the unpacked ones, which must agree just the same.
    let packing = hint2::nn::gemm::PackedB::new(&[1.0], 1, 1, 1, 1).is_some();
    assert_eq!(f.num_packed(), if packing { 4 } else { 0 });
    for batch in [1, 7, 8, 9, 16, 33] {
        let ins = inputs_at(&g, batch, batch as u64);
        let (tg, tf) = (
            g.forward_tape(ins.clone()).unwrap(),
            f.forward_tape(ins.clone()).unwrap(),
        );
        let (yg, yf) = (g.outputs(&tg)[0].clone(), f.outputs(&tf)[0].clone());
        assert_close(&format!("forward B={batch}"), &yf, &yg, 1e-5);
        let og = vec![Some(yg.map(|v| v.sin()))];
        let gg = g.backward(&tg, og.clone(), &[true], true);
        let gf = f.backward(&tf, og, &[true], true);
        assert_close(
            &format!("d/dx B={batch}"),
            gf.inputs[0].as_ref().unwrap(),
            gg.inputs[0].as_ref().unwrap(),
            1e-5,
        );
        for (j, (a, b)) in gf.params.iter().zip(&gg.params).enumerate() {
            assert_close(
                &format!("d/d param {j} B={batch}"),
                a.as_ref().unwrap(),
                b.as_ref().unwrap(),
                1e-4,
            );
        }
    }
}

// ------------------------------------------------------------ PyTorch exports

/// Every MLP world model and MLP policy PyTorch exports (both exporters;
/// the default one with external data) loads into the gradient engine,
/// reproduces onnxruntime's stored outputs, runs at other batch sizes like
/// onnxruntime, and has input gradients equal to finite differences; the
/// convolutional and transformer policies are refused naming their first
/// unsupported node.
#[test]
fn pytorch_exports_load_run_and_differentiate() {
    let mut rng = Rng::new(12);
    let mut checked = 0;
    let mut loaded = Vec::new();
    for e in crate::exports::zoo() {
        let (file, name) = (&e.file, e.name.as_str());
        let what = file.file_name().unwrap().to_string_lossy().into_owned();
        let r = Graph::from_onnx_file(file);
        if name == "unet" || name == "transformer" {
            let err = r.expect_err(&what);
            let u = err.unsupported().unwrap_or_else(|| panic!("{what}: {err}"));
            assert!(!u.name.is_empty(), "{what}: {u}");
            let msg = err.to_string();
            assert!(
                msg.contains(&u.op_type) && msg.contains(&u.name),
                "{what}: {msg}"
            );
            assert!(
                ["Conv", "LayerNormalization"].contains(&u.op_type.as_str()),
                "{what}: {msg}"
            );
            continue;
        }
        let g = r.unwrap_or_else(|e| panic!("{what}: {e}"));
        let io: std::collections::HashMap<String, Tensor> = e
            .inputs
            .iter()
            .cloned()
            .chain(e.outputs.iter().cloned())
            .collect();
        let ins: Vec<Tensor> = g.inputs.iter().map(|p| io[&p.name].clone()).collect();
        let ys = g.run(ins.clone()).unwrap();
        let fys = FrozenGraph::new(g.clone()).run(ins.clone()).unwrap();
        for (((p, _), y), fy) in g.outputs.iter().zip(&ys).zip(&fys) {
            let want = &io[&p.name];
            for (engine, got) in [("", y), (" (frozen)", fy)] {
                let worst = crate::exports::max_abs(got, want);
                assert!(
                    worst <= 1e-5,
                    "{what}{engine}: output {} off onnxruntime's by {worst}",
                    p.name
                );
            }
        }
        checked += check_gradients(&what, &g, &ins, &mut rng);
        loaded.push((file.to_string_lossy().into_owned(), g));
    }
    assert_eq!(loaded.len(), 6, "hi, lo and mlp_policy, both exporters");
    assert!(checked > 300, "{checked} gradient entries");
    // Other batch sizes (the shape programs of the TorchScript exports).
    let cases: Vec<(String, &Graph, Vec<Tensor>)> = loaded
        .iter()
        .flat_map(|(f, g)| [1, 6].map(|b| (f.clone(), g, inputs_at(g, b, b as u64))))
        .collect();
    for ((f, g, ins), r) in cases.iter().zip(ort(&cases)) {
        let r = r.unwrap_or_else(|e| panic!("onnxruntime on {f}: {e}"));
        for (a, b) in g.run(ins.clone()).unwrap().iter().zip(&r) {
            assert_close(f, a, b, 1e-5);
        }
    }
}

/// The wire format both ways: every model hint2 wrote itself (the committed
/// Toy Squares bundle) decodes and encodes back to the same bytes, and the
/// PyTorch exports decode and re-encode to bytes that decode to the same model.
#[test]
fn onnx_files_round_trip_through_the_codec() {
    use hint2::nn::onnx::Model;
    for which in ["policy", "hi", "lo"] {
        let p = crate::common::root().join(format!("models/toy-squares/{which}.onnx"));
        let bytes = std::fs::read(&p).unwrap();
        let m = Model::decode(&bytes).unwrap();
        assert!(m.encode() == bytes, "{which}.onnx re-encodes differently");
    }
    for which in ["policy", "hi", "lo"] {
        let p = crate::common::root().join(format!("models/calvin-ur5e/{which}.onnx"));
        let m = Model::decode(&std::fs::read(&p).unwrap()).unwrap();
        assert_eq!(Model::decode(&m.encode()).unwrap(), m, "{which}.onnx");
    }
}
