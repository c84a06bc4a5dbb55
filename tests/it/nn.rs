//! The ONNX interpreter against its references: onnxruntime (outputs of
//! models written by the `onnx` package in PyTorch's export patterns, and of
//! graphs hint2 writes), central finite differences (every op's gradient),
//! and bad models (each a clear error).

use hint2::nn::builder::{Builder, V};
use hint2::nn::graph::{Op, Unary};
use hint2::nn::{Graph, Tensor};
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
