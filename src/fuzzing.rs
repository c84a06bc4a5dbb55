//! Bodies of the fuzz targets, shared by `fuzz/` (cargo-fuzz) and the test suite
//! (which replays the seed corpus), so both exercise the same code.

use crate::syntax::ast::EraseSpans;
use crate::syntax::{self, print};

/// Parse arbitrary bytes; render any error. Must never panic.
pub fn parse(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match syntax::parse_spec(text) {
        Ok(spec) => {
            if let Err(diags) = crate::resolve::resolve(&spec, None, text) {
                let _ = crate::diagnostic::render::to_string("fuzz", text, &diags);
            }
        }
        Err(e) => {
            let _ = crate::diagnostic::render::to_string("fuzz", text, &[e.to_diagnostic()]);
        }
    }
}

/// If the bytes parse, printing and parsing again gives the same tree.
pub fn roundtrip(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut spec) = syntax::parse_spec(text) else {
        return;
    };
    let printed = print::spec(&spec);
    let mut again = match syntax::parse_spec(&printed) {
        Ok(s) => s,
        Err(e) => {
            panic!("printed spec does not parse: {e:?}\ninput: {text:?}\nprinted: {printed:?}")
        }
    };
    spec.erase_spans();
    again.erase_spans();
    assert_eq!(
        spec, again,
        "round trip changed the tree\ninput: {text:?}\nprinted: {printed:?}"
    );
}

/// If the bytes parse as a formula with at most 4 propositions, the translation
/// (bounded to 500 states per automaton) never panics, over every valuation
/// and over a listed alphabet drawn from the bytes (as with an env's feasible
/// letters); a DBA either returns agrees with the evaluator on lasso words
/// over its letters drawn from the bytes, the listed one exists wherever
/// the one over every valuation does, and the symbolic route's automaton,
/// where that route applies, is the explicit one.
pub fn translate(data: &[u8]) {
    use crate::automata::letters::Alphabet;
    use crate::automata::translate::{TranslateOptions, translate_over};
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(mut r) = crate::compile::front(text, None) else {
        return;
    };
    if r.atoms.len() > 4 {
        return;
    }
    let opts = TranslateOptions {
        max_states: 500,
        ..Default::default()
    };
    let Ok(t) = crate::compile::automaton(&mut r, opts) else {
        return;
    };
    let k = r.atoms.len();
    let aps = crate::compile::automaton_aps(&mut r);
    let mut seed = data.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let all: Vec<u64> = (0..1u64 << k).collect();
    let mut listed: Vec<u64> = all.iter().copied().filter(|_| next() % 2 == 0).collect();
    if listed.is_empty() {
        listed.push(next() % (1u64 << k));
    }
    let formula = r.formula;
    // Where the symbolic route (BDD labels) applies, it gives the explicit
    // route's automaton.
    if let Ok(Some(s)) =
        crate::automata::translate::translate_symbolic(&mut r.arena.clone(), formula, &aps, opts)
        && let Ok(d) = &t.result
    {
        assert_eq!(
            s.to_explicit(),
            *d,
            "{text:?}: symbolic and explicit routes"
        );
    }
    let sigma = Alphabet::listed(k, listed.clone());
    let over_sigma = translate_over(&mut r.arena, formula, &aps, &sigma, opts);
    if let Ok(Err(w)) = over_sigma.as_ref().map(|s| &s.result) {
        assert!(
            t.result.is_err(),
            "{text:?}: a DBA over every valuation but none over {listed:?}: {w:?}"
        );
    }
    // Letters over the automaton's propositions, mapped to the arena's AP bits.
    let to_arena = |l: u64| -> u64 {
        aps.iter()
            .enumerate()
            .filter(|(i, _)| l >> i & 1 == 1)
            .fold(0, |acc, (_, a)| acc | 1 << a.0)
    };
    let runs = [
        (t.result.as_ref().ok(), &all),
        (
            over_sigma
                .as_ref()
                .ok()
                .and_then(|s| s.result.as_ref().ok()),
            &listed,
        ),
    ];
    for (dba, letters) in runs {
        let Some(dba) = dba else { continue };
        for _ in 0..8 {
            let m = (next() % 4) as usize;
            let n = 1 + (next() % 4) as usize;
            let word: Vec<u64> = (0..m + n)
                .map(|_| letters[(next() % letters.len() as u64) as usize])
                .collect();
            let (u, v) = word.split_at(m);
            let ours = dba.accepts_lasso(u, v).expect("letters of the alphabet");
            let au: Vec<u64> = u.iter().map(|&l| to_arena(l)).collect();
            let av: Vec<u64> = v.iter().map(|&l| to_arena(l)).collect();
            let truth = crate::ltl::eval::holds(&r.arena, r.formula, &au, &av);
            assert_eq!(
                ours, truth,
                "DBA of {text:?} over {letters:?} on {u:?}·{v:?}^ω"
            );
        }
    }
}

/// Any bytes as an ONNX model: loading never panics, and a model that loads
/// runs forward and backward (inputs and weights) on a batch of two without
/// panicking (errors are fine). Inputs larger than 2^20 values are skipped.
pub fn onnx(data: &[u8]) {
    use crate::nn::{Graph, Tensor};
    let Ok(g) = Graph::from_onnx_bytes(data) else {
        return;
    };
    let mut total = 0usize;
    let mut ins = Vec::with_capacity(g.inputs.len());
    for p in &g.inputs {
        let shape: Vec<usize> = p.dims.iter().map(|d| d.unwrap_or(2)).collect();
        let Some(n) = shape.iter().try_fold(1usize, |a, &d| a.checked_mul(d)) else {
            return;
        };
        total = total.saturating_add(n);
        if total > 1 << 20 {
            return;
        }
        ins.push(Tensor::new(
            shape,
            (0..n).map(|i| (i % 7) as f32 / 3.0 - 1.0).collect(),
        ));
    }
    let Ok(tape) = g.forward_tape(ins) else {
        return;
    };
    let og: Vec<Option<Tensor>> = g
        .outputs(&tape)
        .iter()
        .map(|o| Some(Tensor::new(o.shape.clone(), vec![1.0; o.data.len()])))
        .collect();
    let want = vec![true; g.inputs.len()];
    let _ = g.backward(&tape, og, &want, true);
    let _ = g.to_onnx("fuzz").encode();
}

/// Any bytes as a guidance artifact: loading never panics, and an artifact
/// that loads answers the runtime's questions (tracking, scoring, safety) on
/// a few label sets and states without panicking.
pub fn artifact(data: &[u8]) {
    use crate::artifact::Artifact;
    use crate::stl::robustness::Semantics;
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(a) = Artifact::from_json(text) else {
        return;
    };
    use crate::stl::program::Instr;
    let dim = a
        .atoms
        .iter()
        .flat_map(|at| at.margin.0.iter())
        .filter_map(|i| match i {
            Instr::State(k) => Some(*k as usize + 1),
            _ => None,
        })
        .max()
        .unwrap_or(2)
        .min(1024);
    let states: Vec<Vec<f64>> = (0..4)
        .map(|k| (0..dim).map(|i| ((i + k) % 5) as f64 / 2.0 - 1.0).collect())
        .collect();
    for h in 0..a.sigma_m.len() {
        let lo = a.low_bits(&states[h % states.len()]);
        let q = a.step(a.automaton.initial, h, lo);
        let _ = a.is_accepting(q);
        let _ = a.safety_robustness(q, h, &states, Semantics::Exact);
        let _ = a.safety_robustness(q, h, &states, Semantics::Smooth { temperature: 0.1 });
    }
    let n = a.labels.len();
    let ells = vec![vec![0.5; n]; 2];
    let _ = a.score(a.automaton.initial, &ells);
    let _ = a.score_grad(a.automaton.initial, &ells);
    let _ = a.to_json();
}

/// Any bytes as a `.npy` file and as an `.npz` archive: reading never
/// panics, and what reads writes back to an equal tensor.
pub fn npy(data: &[u8]) {
    if let Ok(t) = crate::npy::read_npy(data) {
        let back = crate::npy::read_npy(&crate::npy::write_npy(&t)).expect("own output reads");
        assert_eq!(back.shape, t.shape);
        assert!(
            back.data
                .iter()
                .zip(&t.data)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
    let _ = crate::npy::read_npz(data);
}
