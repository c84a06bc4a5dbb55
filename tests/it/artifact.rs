//! The guidance artifact: every shipped spec compiles (deterministic bytes,
//! small, loads back), its automaton accepts exactly the formula's words over
//! Σ_M, the stutter verdicts are right, Proposition 1 holds numerically when
//! Definition 1 does, and every kind of bad artifact is refused naming the field.

use hint2::artifact::Artifact;
use hint2::artifact::safety::hinge;
use hint2::automata::{equiv, hoa};
use hint2::compile::{self, guidance};
use hint2::env::Env;
use hint2::ltl::eval;

use hint2::stl::robustness::Semantics;

use crate::common::{Rng, data, root, spec_files};

fn compile_spec(
    spec: &std::path::Path,
    env_path: &std::path::Path,
) -> (Artifact, hint2::resolve::Resolved) {
    let source = std::fs::read_to_string(spec).unwrap();
    let env_text = std::fs::read_to_string(env_path).unwrap();
    let env = Env::from_json(&env_text).unwrap();
    let mut r = compile::front(&source, Some(&env)).unwrap();
    let t = compile::automaton(&mut r, Default::default()).unwrap();
    let dba = t.result.clone().unwrap();
    let b = guidance::build(
        &mut r,
        &t,
        &dba,
        Some(&env),
        Some(&env_text),
        &source,
        Default::default(),
    )
    .unwrap();
    (b.artifact, r)
}

#[test]
fn every_spec_compiles_to_a_small_deterministic_artifact() {
    for (spec, env) in spec_files() {
        let (a, _) = compile_spec(&spec, &env);
        let json = a.to_json();
        let (b, _) = compile_spec(&spec, &env);
        assert_eq!(
            json,
            b.to_json(),
            "{}: same input, same bytes",
            spec.display()
        );
        assert!(
            json.len() <= 8192,
            "{}: {} bytes",
            spec.display(),
            json.len()
        );
        let back = Artifact::from_json(&json).unwrap_or_else(|e| panic!("{}: {e}", spec.display()));
        assert_eq!(back, a);
        let rel = spec
            .strip_prefix(root().join("specs"))
            .unwrap()
            .to_string_lossy()
            .replace(['/', '.'], "_");
        let pretty = serde_json::to_string_pretty(
            &serde_json::from_str::<serde_json::Value>(&json).unwrap(),
        )
        .unwrap();
        insta::assert_snapshot!(format!("artifact_{rel}"), pretty);
    }
}

#[test]
fn stutter_verdicts_relative_to_calvin() {
    let env = root().join("specs/calvin/env.json");
    let verdict = |name: &str| {
        let (a, _) = compile_spec(&root().join(format!("specs/calvin/{name}.spec")), &env);
        (
            a.stutter.invariant_env,
            a.stutter.invariant_classic,
            a.stutter.counterexample,
        )
    };
    // X F: not stutter-invariant in general, but relative to one-label-at-a-time Σ_M.
    for name in ["chained", "branched"] {
        let (env_ok, classic, cex) = verdict(name);
        assert!(env_ok && classic == Some(false) && cex.is_none(), "{name}");
    }
    for name in [
        "selection",
        "unordered",
        "conditional",
        "region",
        "angle",
        "gripper",
    ] {
        let (env_ok, classic, _) = verdict(name);
        assert!(env_ok && classic == Some(true), "{name}");
    }
    // The recurring cycle: its accepting state must be left on a held label.
    let (env_ok, _, cex) = verdict("cyclic");
    assert!(!env_ok);
    let c = cex.unwrap();
    assert_eq!(c.labels, ["switch_off"]);
    assert!(c.explanation.contains("accepting"), "{}", c.explanation);
    assert!(
        c.residual
            .contains("reached by {drawer_open} {switch_on} {drawer_close}"),
        "{}",
        c.residual
    );
}

#[test]
fn strict_mode_refuses_what_definition_1_rejects() {
    let env_path = root().join("specs/calvin/env.json");
    let env_text = std::fs::read_to_string(&env_path).unwrap();
    let env = Env::from_json(&env_text).unwrap();
    let source = std::fs::read_to_string(root().join("specs/calvin/cyclic.spec")).unwrap();
    let mut r = compile::front(&source, Some(&env)).unwrap();
    let t = compile::automaton(&mut r, Default::default()).unwrap();
    let dba = t.result.clone().unwrap();
    let opts = guidance::GuidanceOptions {
        gamma: 0.9,
        strict: true,
    };
    let e = guidance::build(&mut r, &t, &dba, Some(&env), Some(&env_text), &source, opts)
        .err()
        .unwrap();
    assert!(e.is_error() && e.message.contains("Definition 1"), "{e:?}");
}

/// The artifact's automaton accepts exactly the formula's lasso words over Σ_M
/// (random words, the evaluator as the judge).
#[test]
fn artifact_automata_agree_with_the_semantics_over_sigma_m() {
    let mut rng = Rng(0x1234_5678_9abc_def0);
    let mut rnd = |n: u64| rng.below(n);
    for (spec, env) in spec_files() {
        let (a, mut r) = compile_spec(&spec, &env);
        let d = guidance::artifact_dba(&a);
        let aps = compile::automaton_aps(&mut r);
        let m = a.atoms.len();
        // Full letter (h, lo) → the arena's letter.
        let to_arena = |x: usize| -> u64 {
            let (h, lo) = (x >> m, x & ((1 << m) - 1));
            let mut out = 0u64;
            let mut pred = 0;
            for (k, at) in r.atoms.iter().enumerate() {
                let on = match at.kind {
                    hint2::resolve::AtomKind::Label { .. } => {
                        let li = a.labels.iter().position(|l| *l == at.name).unwrap() as u32;
                        a.sigma_m[h].contains(&li)
                    }
                    hint2::resolve::AtomKind::Predicate { .. } => {
                        pred += 1;
                        lo >> (pred - 1) & 1 == 1
                    }
                };
                if on {
                    out |= 1 << aps[k].0;
                }
            }
            out
        };
        let letters = a.num_letters() as u64;
        for _ in 0..300 {
            // Words that mostly repeat letters (as behaviour labels do).
            let mut word = Vec::new();
            let len = 1 + rnd(12) as usize;
            while word.len() < len {
                let x = rnd(letters) as usize;
                for _ in 0..1 + rnd(3) {
                    word.push(x);
                }
            }
            let cut = rnd(word.len() as u64) as usize;
            let (u, v) = word.split_at(cut);
            let ours = d
                .accepts_lasso(
                    &u.iter().map(|&x| x as u64).collect::<Vec<_>>(),
                    &v.iter().map(|&x| x as u64).collect::<Vec<_>>(),
                )
                .unwrap();
            let au: Vec<u64> = u.iter().map(|&x| to_arena(x)).collect();
            let av: Vec<u64> = v.iter().map(|&x| to_arena(x)).collect();
            assert_eq!(
                ours,
                eval::holds(&r.arena, r.formula, &au, &av),
                "{}: {u:?} {v:?}",
                spec.display()
            );
        }
    }
}

/// The CALVIN Table-1 artifacts are language-equivalent, over Σ_M, to Spot's
/// reference automata of the same formulas restricted to Σ_M.
#[test]
fn calvin_artifacts_match_spot_restricted_to_sigma_m() {
    let env = root().join("specs/calvin/env.json");
    for (name, row, rename) in [
        ("selection", 218, None),
        ("unordered", 219, None),
        ("conditional", 220, None),
        ("chained", 221, None),
        ("branched", 222, None),
        ("cyclic", 223, None),
        ("region", 224, None),
        ("angle", 225, Some(("tcp_tilt_20deg", "tcp_tilt"))),
        ("gripper", 226, None),
    ] {
        let (a, _) = compile_spec(&root().join(format!("specs/calvin/{name}.spec")), &env);
        let d = guidance::artifact_dba(&a);
        let reference =
            hoa::read(&std::fs::read_to_string(data(&format!("bench/hoa/{row}.hoa"))).unwrap())
                .unwrap();
        let m = a.atoms.len();
        let letter = |x: usize| -> u64 {
            let (h, lo) = (x >> m, x & ((1 << m) - 1));
            let mut out = 0u64;
            for (k, ap) in reference.aps.iter().enumerate() {
                let on = if let Some(li) = a.labels.iter().position(|l| l == ap) {
                    a.sigma_m[h].contains(&(li as u32))
                } else {
                    let ap = rename
                        .filter(|(_, to)| to == ap)
                        .map_or(ap.as_str(), |(from, _)| from);
                    let j = a
                        .atoms
                        .iter()
                        .position(|at| at.name == ap)
                        .unwrap_or_else(|| panic!("{name}: {ap}"));
                    lo >> j & 1 == 1
                };
                if on {
                    out |= 1 << k;
                }
            }
            out
        };
        assert!(
            equiv::compare_on_alphabet(&d, &reference, &letter).is_none(),
            "{name}"
        );
    }
}

/// Proposition 1: with labels drawn independently per proposition (restricted
/// to Σ_M) and each held for T_k ≥ 1 steps, the distribution of automaton
/// states after N segments is α_N, when Definition 1 holds.
#[test]
fn proposition_1_holds_numerically() {
    let mut rng = Rng(0xdead_beef_cafe_f00d);
    let mut unif = || rng.unit();
    let sample = |a: &Artifact,
                  q0: u32,
                  ells: &[Vec<f64>],
                  ts: &[usize],
                  unif: &mut dyn FnMut() -> f64|
     -> u32 {
        let mut q = q0;
        for (ell, &t) in ells.iter().zip(ts) {
            // Draw labels independently until the set is feasible.
            let h = loop {
                let set = (0..a.labels.len())
                    .fold(0u64, |m, i| if unif() < ell[i] { m | 1 << i } else { m });
                if let Some(h) = a.sigma_index(set) {
                    break h;
                }
            };
            for _ in 0..t {
                q = a.automaton.delta_hi[q as usize][h];
            }
        }
        q
    };
    let samples = 4000;
    for (spec, env) in [
        ("specs/calvin/chained.spec", "specs/calvin/env.json"),
        (
            "specs/toy-squares/chain-5.spec",
            "specs/toy-squares/env.json",
        ),
    ] {
        let (a, _) = compile_spec(&root().join(spec), &root().join(env));
        assert!(a.stutter.invariant_hi, "{spec}");
        for trial in 0..6 {
            let n_seg = 1 + trial % 4;
            let q0 = (trial as u32) % a.automaton.states;
            let ells: Vec<Vec<f64>> = (0..n_seg)
                .map(|_| (0..a.labels.len()).map(|_| 0.4 * unif()).collect())
                .collect();
            let ts: Vec<usize> = (0..n_seg).map(|_| 1 + (unif() * 4.0) as usize).collect();
            let alpha = a.alphas(q0, &ells).pop().unwrap();
            let mut counts = vec![0usize; a.num_states()];
            for _ in 0..samples {
                counts[sample(&a, q0, &ells, &ts, &mut unif) as usize] += 1;
            }
            for (q, &c) in counts.iter().enumerate() {
                let f = c as f64 / samples as f64;
                let sd = (alpha[q] * (1.0 - alpha[q]) / samples as f64).sqrt();
                assert!(
                    (f - alpha[q]).abs() <= 5.0 * sd + 1e-3,
                    "{spec} trial {trial} state {q}: {f} vs {}",
                    alpha[q]
                );
            }
        }
    }
    // The recurring cycle violates Definition 1 at its accepting state: holding
    // `switch_off` two steps lands elsewhere than α_1 says.
    let (a, _) = compile_spec(
        &root().join("specs/calvin/cyclic.spec"),
        &root().join("specs/calvin/env.json"),
    );
    let c = a.stutter.counterexample.clone().unwrap();
    let li = a.labels.iter().position(|l| l == "switch_off").unwrap();
    let ell: Vec<f64> = (0..a.labels.len())
        .map(|i| if i == li { 0.95 } else { 0.01 })
        .collect();
    let alpha = a.alphas(c.state, std::slice::from_ref(&ell)).pop().unwrap();
    let mut counts = vec![0usize; a.num_states()];
    for _ in 0..samples {
        counts[sample(&a, c.state, std::slice::from_ref(&ell), &[2], &mut unif) as usize] += 1;
    }
    let f = counts[c.once as usize] as f64 / samples as f64;
    assert!(
        alpha[c.once as usize] > 0.8 && f < 0.2,
        "α says {} for state {}, sampling {f}",
        alpha[c.once as usize],
        c.once
    );
}

/// ∂J/∂ℓ (the high-level guidance gradient) equals finite differences, on
/// artifacts with one and with several labels per letter of Σ_M.
#[test]
fn score_gradient_equals_finite_differences() {
    let mut rng = Rng(0x5c07e);
    for (spec, env) in [
        (
            "specs/toy-squares/chain-4.spec",
            "specs/toy-squares/env.json",
        ),
        ("specs/calvin/branched.spec", "specs/calvin/env.json"),
        ("specs/toy-squares/rich.spec", "specs/toy-squares/env.json"),
    ] {
        let (a, _) = compile_spec(&root().join(spec), &root().join(env));
        for trial in 0..20 {
            let q0 = (trial as u32) % a.automaton.states;
            let n = 1 + trial % 3;
            let ells: Vec<Vec<f64>> = (0..n)
                .map(|_| {
                    (0..a.labels.len())
                        .map(|_| 0.05 + 0.9 * rng.unit())
                        .collect()
                })
                .collect();
            let (j, g) = a.score_grad(q0, &ells);
            assert!((j - a.score(q0, &ells)).abs() < 1e-12, "{spec}: J");
            for k in 0..n {
                for i in 0..a.labels.len() {
                    let h = 1e-6;
                    let mut up = ells.clone();
                    up[k][i] += h;
                    let mut down = ells.clone();
                    down[k][i] -= h;
                    let fd = (a.score(q0, &up) - a.score(q0, &down)) / (2.0 * h);
                    assert!(
                        (fd - g[k][i]).abs() < 1e-6 * (1.0 + fd.abs()),
                        "{spec} q{q0} ∂J/∂ℓ_{k}({i}): analytic {}, finite differences {fd}",
                        g[k][i]
                    );
                }
            }
        }
    }
}

/// The safety robustness of a predicted trajectory along the rich spec's
/// automaton is the depth-from-the-discs of the spec's comment, computed here
/// from the geometry alone: ρ = min over steps and discs of ‖s − c‖ − r, every
/// violating step counted; its smooth gradient equals finite differences.
#[test]
fn safety_robustness_of_a_trajectory_follows_the_geometry() {
    let (a, _) = compile_spec(
        &root().join("specs/toy-squares/rich.spec"),
        &root().join("specs/toy-squares/env.json"),
    );
    let discs = [([0.0, 0.55], 0.15), ([0.0, -0.55], 0.15)];
    let depth = |s: &[f64]| {
        discs
            .iter()
            .map(|(c, r)| ((s[0] - c[0]).powi(2) + (s[1] - c[1]).powi(2)).sqrt() - r)
            .fold(f64::INFINITY, f64::min)
    };
    let empty = a.sigma_index(0).unwrap();
    let mut rng = Rng(0x5afe_7e57);
    let (mut unsafe_runs, mut twice) = (0, 0);
    for _ in 0..300 {
        // Trajectories through the middle column, where the discs are.
        let traj: Vec<Vec<f64>> = (0..8)
            .map(|_| vec![0.5 * rng.unit() - 0.25, 2.0 * rng.unit() - 1.0])
            .collect();
        let h = if rng.below(2) == 0 {
            empty
        } else {
            rng.below(a.sigma_m.len() as u64) as usize
        };
        let (rho, grad) = a.safety_robustness(a.automaton.initial, h, &traj, Semantics::Exact);
        let expect = traj.iter().map(|s| depth(s)).fold(f64::INFINITY, f64::min);
        assert!((rho - expect).abs() < 1e-12, "ρ {rho}, geometry {expect}");
        let bad = traj.iter().filter(|s| depth(s) < 0.0).count();
        unsafe_runs += usize::from(bad > 0);
        twice += usize::from(bad > 1);
        assert_eq!(grad.len(), traj.len());
        // Smooth: the gradient of every state is its finite difference.
        let sem = Semantics::Smooth { temperature: 0.05 };
        let (_, g) = a.safety_robustness(a.automaton.initial, h, &traj, sem);
        for sem in [sem, Semantics::Exact] {
            let v = a.safety_value(a.automaton.initial, h, &traj, sem);
            let r = a.safety_robustness(a.automaton.initial, h, &traj, sem).0;
            assert_eq!(v.to_bits(), r.to_bits(), "the value-only path agrees");
        }
        for k in 0..traj.len() {
            for i in 0..2 {
                let e = 1e-6;
                let mut up = traj.clone();
                up[k][i] += e;
                let mut down = traj.clone();
                down[k][i] -= e;
                let fd = (a.safety_robustness(a.automaton.initial, h, &up, sem).0
                    - a.safety_robustness(a.automaton.initial, h, &down, sem).0)
                    / (2.0 * e);
                assert!(
                    (fd - g[k][i]).abs() < 1e-4 * (1.0 + fd.abs()),
                    "d/d traj[{k}][{i}]: analytic {}, finite differences {fd}",
                    g[k][i]
                );
            }
        }
    }
    assert!(
        unsafe_runs > 50 && twice > 20,
        "{unsafe_runs} unsafe, {twice} twice"
    );
    assert_eq!(hinge(0.3, 0.1), 0.0);
    assert!((hinge(0.05, 0.1) + 0.05).abs() < 1e-12);
}

/// (what to change in a valid artifact's JSON value, expected field path, words)
type Mutation = (&'static str, fn(&mut serde_json::Value), &'static str);

#[test]
fn bad_artifacts_are_refused_naming_the_field() {
    let (a, _) = compile_spec(
        &root().join("specs/calvin/region.spec"),
        &root().join("specs/calvin/env.json"),
    );
    let good: serde_json::Value = serde_json::from_str(&a.to_json()).unwrap();
    let cases: Vec<Mutation> = vec![
        (
            "format",
            |v| v["format"] = "hint2-env".into(),
            "expected \"hint2-guidance\"",
        ),
        (
            "version",
            |v| v["version"] = 2.into(),
            "unsupported version 2",
        ),
        (
            "version",
            |v| {
                v.as_object_mut().unwrap().remove("version");
            },
            "missing",
        ),
        (
            "labels[1]",
            |v| v["labels"] = serde_json::json!(["a", 3]),
            "invalid type",
        ),
        (
            "labels[1]",
            |v| v["labels"][1] = v["labels"][0].clone(),
            "duplicate label",
        ),
        (
            "potentials",
            |v| {
                v["potentials"]
                    .as_array_mut()
                    .unwrap()
                    .pop()
                    .map(drop)
                    .unwrap_or(())
            },
            "potentials for",
        ),
        (
            "potentials[0]",
            |v| v["potentials"][0] = 0.5.into(),
            "does not match the automaton",
        ),
        (
            "potentials[0]",
            |v| v["potentials"][0] = 1.5.into(),
            "in [0, 1]",
        ),
        ("gamma", |v| v["gamma"] = 0.0.into(), "not in (0, 1]"),
        (
            "analysis.translated_over",
            |v| v["analysis"]["translated_over"] = "2^ap".into(),
            "not a known alphabet",
        ),
        (
            "automaton.initial",
            |v| v["automaton"]["initial"] = 99.into(),
            "does not exist",
        ),
        (
            "automaton.delta",
            |v| {
                v["automaton"]["delta"].as_array_mut().unwrap().pop();
            },
            "rows, expected",
        ),
        (
            "automaton.delta[0]",
            |v| {
                v["automaton"]["delta"][0].as_array_mut().unwrap().pop();
            },
            "entries, expected",
        ),
        (
            "automaton.delta[0][0]",
            |v| v["automaton"]["delta"][0][0] = 77.into(),
            "out of range",
        ),
        (
            "automaton.delta_hi[0][0]",
            |v| v["automaton"]["delta_hi"][0][0] = 77.into(),
            "out of range",
        ),
        (
            "automaton.accepting",
            |v| v["automaton"]["accepting"] = serde_json::json!([2, 1]),
            "increasing",
        ),
        (
            "automaton.live",
            |v| {
                v["automaton"]["live"].as_array_mut().unwrap().pop();
            },
            "entries for",
        ),
        (
            "sigma_m",
            |v| v["sigma_m"] = serde_json::json!([]),
            "Σ_M is empty",
        ),
        (
            "sigma_m[1]",
            |v| v["sigma_m"][1] = v["sigma_m"][0].clone(),
            "repeated label set",
        ),
        (
            "sigma_m[1]",
            |v| v["sigma_m"][1] = serde_json::json!([99]),
            "below the number of labels",
        ),
        (
            "atoms[0].margin",
            |v| v["atoms"][0]["margin"] = serde_json::json!(["add"]),
            "instruction 0",
        ),
        (
            "atoms[0].margin",
            |v| v["atoms"][0]["margin"] = serde_json::json!([{"state": 500}]),
            "outside the state",
        ),
        (
            "atoms[0].name",
            |v| v["atoms"][0]["name"] = "switch_on".into(),
            "a label",
        ),
        (
            "low_level.allowed[0][0]",
            |v| v["low_level"]["allowed"][0][0] = 42.into(),
            "out of range",
        ),
        (
            "low_level.constraints[0][0]",
            |v| v["low_level"]["constraints"][0] = serde_json::json!([[4, 4]]),
            "atom that does not exist",
        ),
        (
            "stl",
            |v| v["stl"] = serde_json::json!({"atom": 7}),
            "atom 7 does not exist",
        ),
        (
            "source.spec",
            |v| {
                v["source"].as_object_mut().unwrap().remove("spec");
            },
            "missing",
        ),
        ("extra", |v| v["extra"] = 1.into(), "unknown field"),
        (
            "automaton",
            |v| {
                v.as_object_mut().unwrap().remove("automaton");
            },
            "missing",
        ),
    ];
    assert!(cases.len() >= 20);
    for (path, mutate, words) in cases {
        let mut v = good.clone();
        mutate(&mut v);
        let e = Artifact::from_json(&v.to_string()).expect_err(path);
        assert_eq!(e.path, path, "{e}");
        assert!(e.to_string().contains(words), "{path}: {e}");
    }
    // Not JSON, truncated, empty.
    let text = a.to_json();
    for bad in ["", "{", &text[..text.len() / 2], "[1]", "null"] {
        let e = Artifact::from_json(bad).expect_err(bad);
        assert!(!e.to_string().is_empty());
    }
}

/// Both alphabets of `compile --letters` on every shipped spec (issue 14):
/// translated over the env's feasible letters from the start, the artifact's
/// automaton accepts the same words over Σ_M × 2^AP_lo as the one restricted
/// after the translation over 2^AP, the artifact says which alphabet it was
/// translated over, and its classic stutter verdict is left undecided only
/// where the formula has X. The default (`Auto`) takes 2^AP for all of them,
/// so their artifacts (snapshots) are unchanged.
#[test]
fn feasible_letters_give_the_restricted_automaton_of_every_spec() {
    use hint2::compile::{CompileOptions, Letters};
    let with = |spec: &std::path::Path, env: &std::path::Path, letters: Letters| {
        let source = std::fs::read_to_string(spec).unwrap();
        let env_text = std::fs::read_to_string(env).unwrap();
        let e = Env::from_json(&env_text).unwrap();
        let opts = CompileOptions {
            letters,
            ..Default::default()
        };
        compile::compile(&source, Some((&e, &env_text)), opts)
            .unwrap_or_else(|d| panic!("{}: {:?}", spec.display(), d[0].message))
            .artifact
    };
    for (spec, env) in spec_files() {
        let all = with(&spec, &env, Letters::All);
        let feasible = with(&spec, &env, Letters::Feasible);
        let auto = with(&spec, &env, Letters::Auto);
        assert_eq!(auto.to_json(), all.to_json(), "{}", spec.display());
        assert_eq!(all.analysis.translated_over, None);
        assert_eq!(feasible.sigma_m, all.sigma_m);
        let (da, df) = (
            guidance::artifact_dba(&all),
            guidance::artifact_dba(&feasible),
        );
        assert!(
            equiv::same_language(&da, &df),
            "{}: the two alphabets' automata differ over Σ_M",
            spec.display()
        );
        let env_value = Env::from_json(&std::fs::read_to_string(&env).unwrap()).unwrap();
        let r = compile::front(&std::fs::read_to_string(&spec).unwrap(), Some(&env_value)).unwrap();
        let has_next = hint2::ltl::has_next(&r.arena, r.formula);
        // Over Σ_M only, 2^AP has not been built: unless Σ_M × 2^AP_lo is all
        // of 2^AP, which is the same language.
        if feasible.analysis.translated_over.is_some() {
            assert_eq!(
                feasible.analysis.translated_over.as_deref(),
                Some("sigma_m")
            );
            assert_eq!(
                feasible.stutter.invariant_classic,
                if has_next { None } else { Some(true) },
                "{}",
                spec.display()
            );
        } else {
            assert_eq!(
                feasible.stutter.invariant_classic,
                all.stutter.invariant_classic
            );
        }
        // Not a theorem for recurrence automata, but so on every shipped spec.
        assert_eq!(
            feasible.automaton.states,
            all.automaton.states,
            "{}",
            spec.display()
        );
    }
}
