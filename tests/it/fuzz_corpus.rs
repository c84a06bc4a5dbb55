//! Replays the fuzz targets (`hint2::fuzzing`) over the seed corpus: the shipped
//! specs, the bench formulas, and every prefix of each (truncated inputs are the
//! commonest malformed ones); and the `onnx` and `artifact` targets over
//! mutations of the committed models and of compiled artifacts.

use crate::common::{Rng, data, path_str, root, run, spec_files};

fn corpus() -> Vec<String> {
    let mut out: Vec<String> = spec_files()
        .into_iter()
        .map(|(p, _)| std::fs::read_to_string(p).unwrap())
        .collect();
    for f in ["bench/formulas.ltl", "bench/formulas.paren.ltl"] {
        out.extend(
            std::fs::read_to_string(data(f))
                .unwrap()
                .lines()
                .map(str::to_string),
        );
    }
    out
}

#[test]
fn fuzz_targets_hold_on_the_corpus_and_its_prefixes() {
    let mut runs = 0;
    for text in corpus() {
        let cuts: Vec<usize> = (0..=text.len())
            .filter(|&k| text.is_char_boundary(k))
            .collect();
        for k in cuts {
            let prefix = &text.as_bytes()[..k];
            hint2::fuzzing::parse(prefix);
            hint2::fuzzing::roundtrip(prefix);
            runs += 1;
        }
    }
    assert!(runs > 10_000, "{runs}");
}

#[test]
fn translate_target_holds_on_the_corpus() {
    for text in corpus() {
        hint2::fuzzing::translate(text.as_bytes());
    }
}

/// Random byte edits (flip, overwrite, insert, delete, cut) of `bytes`.
fn mutate(bytes: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for _ in 0..1 + rng.below(4) {
        if b.is_empty() {
            break;
        }
        let i = rng.below(b.len() as u64) as usize;
        match rng.below(5) {
            0 => b[i] ^= 1 << rng.below(8),
            1 => b[i] = rng.below(256) as u8,
            2 => b.insert(i, rng.below(256) as u8),
            3 => {
                b.remove(i);
            }
            _ => b.truncate(i),
        }
    }
    b
}

/// The `onnx` target on byte-level mutations of the committed bundle's models
/// and of a small graph (loading never panics; what loads runs forward and
/// backward without panicking).
#[test]
fn onnx_target_holds_on_mutated_models() {
    let mut rng = Rng(0x0123_4567_89ab_cdef);
    let mut files: Vec<(Vec<u8>, usize)> = ["hi.onnx", "lo.onnx", "policy.onnx"]
        .iter()
        .zip([300, 400, 40])
        .map(|(f, n)| {
            (
                std::fs::read(root().join("models/toy-squares").join(f)).unwrap(),
                n,
            )
        })
        .collect();
    files.push((small_graph(), 2000));
    // Real TorchScript exports: their Shape/Gather chains exercise the shape programs.
    for f in ["hi.ts.onnx", "lo.ts.onnx", "mlp_policy.ts.onnx"] {
        files.push((std::fs::read(data("exports").join(f)).unwrap(), 150));
    }
    let mut loaded = 0;
    for (bytes, n) in &files {
        hint2::fuzzing::onnx(bytes);
        for _ in 0..*n {
            let m = mutate(bytes, &mut rng);
            loaded += usize::from(hint2::nn::Graph::from_onnx_bytes(&m).is_ok());
            hint2::fuzzing::onnx(&m);
        }
    }
    assert!(loaded > 100, "some mutants still load and run: {loaded}");
}

/// The `npy` target on mutations of `.npy` files and `.npz` archives (the
/// export fixtures' reference data).
#[test]
fn npy_target_holds_on_mutated_files() {
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    let npz = std::fs::read(data("exports").join("hi.ts.io.npz")).unwrap();
    let arrays = hint2::npy::read_npz(&npz).unwrap();
    let npy = hint2::npy::write_npy(&arrays[0].1);
    let mut read = 0;
    for (bytes, n) in [(&npy, 3000), (&npz, 1000)] {
        hint2::fuzzing::npy(bytes);
        for _ in 0..n {
            let m = mutate(bytes, &mut rng);
            read += usize::from(hint2::npy::read_npy(&m).is_ok());
            hint2::fuzzing::npy(&m);
        }
    }
    assert!(read > 50, "some mutants still read: {read}");
}

/// Inputs the fuzzers found (`tests/data/fuzz/<target>/`), replayed.
#[test]
fn fuzzer_findings_stay_fixed() {
    let mut n = 0;
    for (target, body) in [
        ("onnx", hint2::fuzzing::onnx as fn(&[u8])),
        ("artifact", hint2::fuzzing::artifact),
        ("npy", hint2::fuzzing::npy),
    ] {
        let dir = data(&format!("fuzz/{target}"));
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries {
            body(&std::fs::read(e.unwrap().path()).unwrap());
            n += 1;
        }
    }
    assert!(n >= 1, "the findings are replayed");
}

fn small_graph() -> Vec<u8> {
    use hint2::nn::builder::Builder;
    use hint2::nn::graph::Unary;
    let mut r = hint2::rng::Rng::new(3);
    let mut b = Builder::new();
    let x = b.input("x", &[None, Some(3)]);
    let h = b.mlp(x, &[3, 4, 2], Unary::Mish, "m", &mut r);
    b.output("y", h, &[None, Some(2)]);
    b.finish().to_onnx("").encode()
}

/// The `artifact` target on mutations of real artifacts: byte edits, and
/// structural ones (a number, string or array element of the JSON replaced
/// by another value), which mostly pass the JSON parser and reach validation.
#[test]
fn artifact_target_holds_on_mutated_artifacts() {
    let mut rng = Rng(0xfeed_beef);
    let mut texts = Vec::new();
    for (spec, env) in [
        ("toy-squares/rich.spec", "toy-squares/env.json"),
        ("calvin/cyclic.spec", "calvin/env.json"),
        ("calvin/region.spec", "calvin/env.json"),
    ] {
        let (code, out, err) = run(
            "hint2c",
            &[
                "compile",
                &path_str(&root().join("specs").join(spec)),
                "--env",
                &path_str(&root().join("specs").join(env)),
            ],
        );
        assert_eq!(code, 0, "{err}");
        texts.push(out);
    }
    let (mut valid, mut refused) = (0, 0);
    for text in &texts {
        hint2::fuzzing::artifact(text.as_bytes());
        for _ in 0..150 {
            hint2::fuzzing::artifact(&mutate(text.as_bytes(), &mut rng));
        }
        let doc: serde_json::Value = serde_json::from_str(text).unwrap();
        for _ in 0..600 {
            let mut d = doc.clone();
            for _ in 0..1 + rng.below(2) {
                poke(&mut d, &mut rng);
            }
            let s = d.to_string();
            match hint2::artifact::Artifact::from_json(&s) {
                Ok(_) => valid += 1,
                Err(_) => refused += 1,
            }
            hint2::fuzzing::artifact(s.as_bytes());
        }
    }
    assert!(
        refused > 500,
        "most structural mutants are refused: {refused}"
    );
    assert!(
        valid > 0,
        "some structural mutants are still valid: {valid}"
    );
}

/// Replaces one random leaf (or array element) of a JSON document.
fn poke(v: &mut serde_json::Value, rng: &mut Rng) {
    use serde_json::Value;
    let descend = rng.below(5) != 0;
    match v {
        Value::Object(m) if !m.is_empty() && descend => {
            let k = m
                .keys()
                .nth(rng.below(m.len() as u64) as usize)
                .unwrap()
                .clone();
            return poke(m.get_mut(&k).unwrap(), rng);
        }
        Value::Array(a) if !a.is_empty() && descend => {
            let i = rng.below(a.len() as u64) as usize;
            return poke(&mut a[i], rng);
        }
        _ => {}
    }
    let choices = [
        serde_json::json!(0),
        serde_json::json!(-1),
        serde_json::json!(1),
        serde_json::json!(4_294_967_296u64),
        serde_json::json!(1e300),
        serde_json::json!(0.5),
        serde_json::json!("x"),
        serde_json::json!([]),
        serde_json::json!(null),
        serde_json::json!([0, 1]),
    ];
    let pick = choices[rng.below(choices.len() as u64) as usize].clone();
    let new = match &*v {
        Value::Number(n) => match rng.below(3) {
            0 => serde_json::json!(n.as_u64().map_or(0, |x| x + 1)),
            1 => serde_json::json!(n.as_u64().map_or(0, |x| x.saturating_sub(1))),
            _ => pick,
        },
        Value::Array(a) if !a.is_empty() && rng.below(2) == 0 => {
            let mut a = a.clone();
            a.pop();
            Value::Array(a)
        }
        _ => pick,
    };
    *v = new;
}
