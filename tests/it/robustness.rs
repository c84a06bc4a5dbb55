//! STL robustness against the reference: RTAMT (PyPI, installed by
//! `scripts/test`) on random formulas × random traces, every step compared;
//! and the analytic gradients against central finite differences.
//!
//! Formulas are generated as text in RTAMT's word syntax, which hint2's spec
//! language also reads, so the whole front end (parser, resolver, lowering to
//! STL, predicate programs) is under test, not only the robustness code.

use hint2::compile::front;
use hint2::env::Env;
use hint2::resolve::AtomKind;
use hint2::stl::program::Program;
use hint2::stl::robustness::{Semantics, Stl, Trace, robustness, robustness_grad};
use serde_json::{Value, json};

use crate::common::{Rng, oracle};

const ENV: &str = r#"{"format": "hint2-env", "version": 1, "labels": ["l"],
  "signals": {"x": {"index": [0]}, "y": {"index": [1]}}, "state_dim": 2, "dt": 1.0}"#;

/// A random constant with two decimals in [-1, 1].
fn constant(rng: &mut Rng) -> String {
    format!("{:.2}", rng.unit() * 2.0 - 1.0)
}

fn atom(rng: &mut Rng) -> String {
    let c = constant(rng);
    match rng.below(9) {
        0 => format!("x < {c}"),
        1 => format!("x >= {c}"),
        2 => format!("y > {c}"),
        3 => format!("y <= {c}"),
        4 => format!("x - y >= {c}"),
        5 => format!("x + y < {c}"),
        6 => format!("abs(x) < {}", c.trim_start_matches('-')),
        7 => format!("x * y > {c}"),
        _ => format!("2 * x - y <= {c}"),
    }
}

/// A window `[a:b]`; `finite` keeps `a = 0` so that the window is never empty.
fn interval(rng: &mut Rng, finite: bool) -> String {
    let a = if finite { 0 } else { rng.below(4) };
    let b = a + rng.below(5);
    format!("[{a}:{b}]")
}

/// A random formula in RTAMT's syntax, fully parenthesized. With `finite`,
/// its robustness is finite at every step (no `next`, no window that can fall
/// off the trace's end): the operands of `iff` and `xor` are such formulas,
/// because RTAMT's `−|a − b|` is NaN on two equal infinities (hint2 defines
/// it, see `stl::robustness`), and NaN inside RTAMT's min/max is
/// order-dependent.
fn formula(rng: &mut Rng, depth: u32, finite: bool) -> String {
    if depth == 0 || rng.below(6) == 0 {
        return format!("({})", atom(rng));
    }
    let sub = |rng: &mut Rng| formula(rng, depth - 1, finite);
    match rng.below(14) {
        0 => format!("(not {})", sub(rng)),
        1 => format!("({} and {})", sub(rng), sub(rng)),
        2 => format!("({} or {})", sub(rng), sub(rng)),
        3 => format!("({} implies {})", sub(rng), sub(rng)),
        4 | 5 => {
            let op = if rng.below(2) == 0 { "iff" } else { "xor" };
            let a = formula(rng, depth - 1, true);
            let b = formula(rng, depth - 1, true);
            format!("({a} {op} {b})")
        }
        6 if !finite => format!("(next {})", sub(rng)),
        7 => format!("(always{} {})", interval(rng, finite), sub(rng)),
        8 => format!("(eventually{} {})", interval(rng, finite), sub(rng)),
        9 => {
            let i = interval(rng, finite);
            format!("({} until{i} {})", sub(rng), sub(rng))
        }
        10 => format!("(always {})", sub(rng)),
        11 => format!("(eventually {})", sub(rng)),
        12 => format!("({} until {})", sub(rng), sub(rng)),
        _ => format!("({} and (not {}))", sub(rng), sub(rng)),
    }
}

/// The formula as hint2 lowers it, with its predicate programs.
fn lower(text: &str, env: &Env) -> (Stl, Vec<Program>) {
    let r = front(text, Some(env)).unwrap_or_else(|d| panic!("hint2 refused {text}: {d:?}"));
    let atoms = r
        .atoms
        .iter()
        .filter_map(|a| match &a.kind {
            AtomKind::Predicate { predicate, .. } => Some(Program::margin(predicate)),
            AtomKind::Label { .. } => None,
        })
        .collect();
    (r.stl, atoms)
}

fn random_trace(rng: &mut Rng, n: usize, round: bool) -> Vec<Vec<f64>> {
    (0..n)
        .map(|_| {
            (0..2)
                .map(|_| {
                    let v = rng.unit() * 2.0 - 1.0;
                    if round {
                        (v * 1000.0).round() / 1000.0
                    } else {
                        v
                    }
                })
                .collect()
        })
        .collect()
}

fn decode(v: &Value) -> f64 {
    match v {
        Value::String(s) if s == "inf" => f64::INFINITY,
        Value::String(s) if s == "-inf" => f64::NEG_INFINITY,
        Value::String(s) if s == "nan" => f64::NAN,
        v => v.as_f64().expect("a number"),
    }
}

fn same(a: f64, b: f64) -> bool {
    if a.is_nan() || b.is_nan() {
        return a.is_nan() && b.is_nan();
    }
    if a.is_infinite() || b.is_infinite() {
        return a == b;
    }
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn exact_robustness_equals_rtamt_on_random_formulas() {
    let env = Env::from_json(ENV).unwrap();
    let mut rng = Rng(0x0123_4567_89ab_cdef);
    const FORMULAS: usize = 1200;
    const TRACES: usize = 3;
    let mut cases = Vec::new();
    let mut ours = Vec::new();
    for _ in 0..FORMULAS {
        let text = formula(&mut rng, 4, false);
        let (stl, atoms) = lower(&text, &env);
        let mut traces = Vec::new();
        let mut mine = Vec::new();
        for _ in 0..TRACES {
            // RTAMT needs two samples to know the sampling period.
            let n = 2 + rng.below(11) as usize;
            let states = random_trace(&mut rng, n, true);
            let tr = Trace {
                states: &states,
                labels: None,
            };
            mine.push(robustness(&stl, &atoms, &tr, Semantics::Exact));
            let col = |i: usize| states.iter().map(|s| s[i]).collect::<Vec<f64>>();
            traces.push(json!({"x": col(0), "y": col(1)}));
        }
        cases.push(json!({"formula": text, "traces": traces}));
        ours.push((text, mine));
    }
    let request = json!({"vars": ["x", "y"], "cases": cases}).to_string();
    let reply = oracle("scripts/rtamt_oracle.py", &[], &request);
    let results = reply["results"].as_array().unwrap();
    assert_eq!(results.len(), FORMULAS);
    let mut compared = 0usize;
    let mut failures = Vec::new();
    for ((text, mine), res) in ours.iter().zip(results) {
        if let Some(e) = res.get("error") {
            failures.push(format!("RTAMT refused {text}: {e}"));
            continue;
        }
        for (k, (m, theirs)) in mine
            .iter()
            .zip(res["values"].as_array().unwrap())
            .enumerate()
        {
            let theirs: Vec<f64> = theirs.as_array().unwrap().iter().map(decode).collect();
            assert_eq!(m.len(), theirs.len(), "{text}: trace {k} length");
            for (t, (&a, &b)) in m.iter().zip(&theirs).enumerate() {
                compared += 1;
                if !same(a, b) {
                    failures.push(format!("{text}: trace {k}, step {t}: hint2 {a}, RTAMT {b}"));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} disagreements of {compared}; first: {:#?}",
        failures.len(),
        &failures[..failures.len().min(10)]
    );
    assert!(compared > 10 * FORMULAS, "only {compared} values compared");
    println!(
        "{compared} robustness values equal to RTAMT's ({FORMULAS} formulas × {TRACES} traces)"
    );
}

/// Central finite differences of the robustness at step 0.
fn finite_differences(
    stl: &Stl,
    atoms: &[Program],
    states: &[Vec<f64>],
    sem: Semantics,
) -> Vec<Vec<f64>> {
    let h = 1e-6;
    let mut out = vec![vec![0.0; 2]; states.len()];
    for t in 0..states.len() {
        for i in 0..2 {
            let mut s = states.to_vec();
            s[t][i] += h;
            let tr = |s: &[Vec<f64>]| {
                robustness(
                    stl,
                    atoms,
                    &Trace {
                        states: s,
                        labels: None,
                    },
                    sem,
                )[0]
            };
            let up = tr(&s);
            s[t][i] -= 2.0 * h;
            let down = tr(&s);
            out[t][i] = (up - down) / (2.0 * h);
        }
    }
    out
}

#[test]
fn gradients_equal_finite_differences() {
    let env = Env::from_json(ENV).unwrap();
    let mut rng = Rng(0xfeed_f00d_1234_5678);
    let mut checked = 0usize;
    for round in 0..600 {
        let text = formula(&mut rng, 3, false);
        let (stl, atoms) = lower(&text, &env);
        let n = 1 + rng.below(8) as usize;
        let states = random_trace(&mut rng, n, false);
        // Smooth semantics everywhere; exact semantics too, where it is
        // differentiable (no ties: the random values make ties unlikely, and
        // a kink within the step shows as a gap that is skipped below).
        let sem = if round % 2 == 0 {
            Semantics::Smooth { temperature: 0.2 }
        } else {
            Semantics::Exact
        };
        let tr = Trace {
            states: &states,
            labels: None,
        };
        let (value, grad) = robustness_grad(&stl, &atoms, &tr, sem);
        if !value.is_finite() {
            continue;
        }
        assert!(
            same(value, robustness(&stl, &atoms, &tr, sem)[0]),
            "{text}: value of robustness_grad differs from robustness"
        );
        let fd = finite_differences(&stl, &atoms, &states, sem);
        // A kink within ±h makes the central difference a mix of two slopes;
        // detect it by comparing one-sided differences, and skip that entry.
        for t in 0..n {
            for i in 0..2 {
                let (g, d) = (grad[t][i], fd[t][i]);
                if (g - d).abs() <= 1e-4 * (1.0 + g.abs()) {
                    checked += 1;
                    continue;
                }
                let kink = {
                    let h = 1e-7;
                    let f = |delta: f64| {
                        let mut s = states.clone();
                        s[t][i] += delta;
                        robustness(
                            &stl,
                            &atoms,
                            &Trace {
                                states: &s,
                                labels: None,
                            },
                            sem,
                        )[0]
                    };
                    let (l, c, r) = (f(-h), f(0.0), f(h));
                    ((r - c) / h - (c - l) / h).abs() > 1e-3
                };
                assert!(
                    kink,
                    "{text} ({sem:?}), d/d state[{t}][{i}]: analytic {g}, finite differences {d}"
                );
            }
        }
    }
    assert!(checked > 1000, "only {checked} gradient entries checked");
    println!("{checked} gradient entries equal to finite differences");
}
