//! Hostile inputs to the compiler: sizes meant to exhaust the stack, the time or
//! the memory get their own errors (exit 1 for a spec, 2 for a file), never a
//! crash, and no diagnostic echoes megabytes.

use crate::common::{path_str, run, tempdir};

/// Compiles `spec` (written to a file in `dir`) with `extra` arguments; the
/// exit code and stderr. Nothing is written on failure.
fn compile(dir: &std::path::Path, spec: &str, extra: &[&str]) -> (i32, String) {
    let src = dir.join("s.spec");
    let out = dir.join("s.json");
    std::fs::write(&src, spec).unwrap();
    let _ = std::fs::remove_file(&out);
    let (src, out_s) = (path_str(&src), path_str(&out));
    let mut args = vec!["compile", src.as_str(), "-o", out_s.as_str()];
    args.extend_from_slice(extra);
    let (code, _, err) = run("hint2c", &args);
    if code != 0 {
        assert!(!out.exists(), "no artifact after a refusal");
    }
    (code, err)
}

#[test]
fn two_million_disjuncts_neither_overflow_nor_echo() {
    // 2 million `|` terms (14 MB): parsed as one flat chain, resolved, and
    // refused for its 40 propositions, with the source cut in the message.
    let dir = tempdir("limits-disjuncts");
    let terms: Vec<String> = (0..2_000_000).map(|i| format!("p{}", i % 40)).collect();
    let (code, err) = compile(&dir, &terms.join(" | "), &[]);
    assert_eq!(code, 1, "{}", &err[..err.len().min(2000)]);
    assert!(err.contains("40 atomic propositions"), "{err}");
    assert!(err.len() < 4000, "the diagnostic is {} bytes", err.len());
    assert!(err.contains('…'), "the long line is shown cut: {err}");
}

#[test]
fn a_flat_conjunction_of_many_terms_compiles() {
    let dir = tempdir("limits-conjuncts");
    let terms: Vec<String> = (0..100_000).map(|i| format!("F p{}", i % 3)).collect();
    let (code, err) = compile(&dir, &terms.join(" & "), &[]);
    assert_eq!(code, 0, "{err}");
    let art: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    // F p0 & F p1 & F p2 over three propositions: the 8-state DBA.
    assert_eq!(art["automaton"]["states"], 8);
}

#[test]
fn a_twenty_megabyte_name_is_refused_in_a_short_message() {
    let dir = tempdir("limits-name");
    let (code, err) = compile(&dir, &format!("F {}", "a".repeat(20 << 20)), &[]);
    assert_eq!(code, 1);
    assert!(
        err.contains("E0022") && err.contains("names have at most 256"),
        "{err}"
    );
    assert!(err.len() < 4000, "the diagnostic is {} bytes", err.len());
}

#[test]
fn let_chains_deeper_than_the_limit_have_their_own_error() {
    let dir = tempdir("limits-let-depth");
    let mut spec = "let b0 = p;\n".to_string();
    for i in 1..3000 {
        spec += &format!("let b{i} = F b{};\n", i - 1);
    }
    spec += "b2999\n";
    let (code, err) = compile(&dir, &spec, &[]);
    assert_eq!(code, 1);
    assert!(err.contains("definitions nest too deeply"), "{err}");
    assert!(!err.contains("internal error"), "{err}");
    // Reported once, at the first definition past the limit (b65).
    assert_eq!(err.matches("E0111").count(), 1, "{err}");
    assert!(err.contains("let b65 = F b64"), "{err}");
}

#[test]
fn doubling_definitions_are_caught_by_the_size_limit() {
    let dir = tempdir("limits-let-doubling");
    for (op, body) in [("&", "p"), ("+", "x")] {
        let mut spec = format!("let a0 = {body};\n");
        for i in 1..60 {
            spec += &format!("let a{i} = a{} {op} a{};\n", i - 1, i - 1);
        }
        spec += if op == "&" {
            "F a59\n"
        } else {
            "F (a59 < 3)\n"
        };
        let (code, err) = compile(&dir, &spec, &[]);
        assert_eq!(code, 1, "{op}");
        assert!(err.contains("E0110"), "{op}: {err}");
        // The first definition past 2^22 nodes is named.
        assert!(err.contains("let a22 = a21"), "{op}: {err}");
    }
}

#[test]
fn large_bounds_are_refused_before_they_are_expanded() {
    let dir = tempdir("limits-bounds");
    for spec in [
        "F[4000,4096] p",
        "G[0,200] F[0,100] p",
        "p U[0,4096] q",
        "let w = F[0,200] p; w & X w",
    ] {
        let (code, err) = compile(&dir, spec, &[]);
        assert_eq!(code, 1, "{spec}: {err}");
        assert!(err.contains("E0116"), "{spec}: {err}");
    }
    // Under the limit: the 257-state DBA of a 256-step window.
    let (code, err) = compile(&dir, "F[0,255] p", &[]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn huge_env_files_are_refused_without_quadratic_work() {
    let dir = tempdir("limits-env");
    std::fs::write(dir.join("s.spec"), "F l1").unwrap();
    // 50 MB: refused by size before it is parsed.
    let big = dir.join("big.json");
    let labels: Vec<String> = (0..5_000_000).map(|i| format!("\"l{i}\"")).collect();
    std::fs::write(
        &big,
        format!(
            "{{\"format\": \"hint2-env\", \"version\": 1, \"dt\": 0.1, \"labels\": [{}]}}",
            labels.join(",")
        ),
    )
    .unwrap();
    let (spec, big_s) = (path_str(&dir.join("s.spec")), path_str(&big));
    let (code, _, err) = run("hint2c", &["inspect", &spec, "--env", &big_s]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("larger than 1 MiB"), "{err}");
    // Under the size limit, 100,000 labels are refused by their count, and
    // 4,097 indices of one signal by theirs.
    let many = dir.join("many.json");
    std::fs::write(
        &many,
        format!(
            "{{\"format\": \"hint2-env\", \"version\": 1, \"dt\": 0.1, \"labels\": [{}]}}",
            labels[..100_000].join(",")
        ),
    )
    .unwrap();
    let (code, _, err) = run("hint2c", &["inspect", &spec, "--env", &path_str(&many)]);
    assert_eq!(code, 2);
    assert!(err.contains("100000 labels; at most 64"), "{err}");
    let idx: Vec<String> = (0..4097).map(|i| i.to_string()).collect();
    std::fs::write(
        &many,
        format!(
            "{{\"format\": \"hint2-env\", \"version\": 1, \"dt\": 0.1, \"labels\": [\"l1\"], \"signals\": {{\"s\": {{\"index\": [{}]}}}}}}",
            idx.join(",")
        ),
    )
    .unwrap();
    let (code, _, err) = run("hint2c", &["inspect", &spec, "--env", &path_str(&many)]);
    assert_eq!(code, 2);
    assert!(
        err.contains("signals.s.index") && err.contains("4097 indices"),
        "{err}"
    );
}

#[test]
fn max_states_names_the_stage_that_reached_it() {
    let dir = tempdir("limits-states");
    // Five states (n + 1 levels): the product of the split conjunction stops
    // at the fifth.
    let (code, err) = compile(
        &dir,
        "G F a & G F b & G F c & G F d",
        &["--max-states", "4"],
    );
    assert_eq!(code, 1);
    assert!(err.contains("more than 4 states (reached 5)"), "{err}");
    assert!(err.contains("DBA product"), "{err}");
}

/// `F a0 & … & F a15`: 2^16 states. The split conjunction's product stops at
/// the state limit; where its table would not fit (the default limit), the
/// general route's tableau stops at the edges of its first state, which
/// --max-states bounds too, before 2^16 terms are built.
#[test]
fn max_states_bounds_the_edges_of_a_tableau_state() {
    let dir = tempdir("limits-edges");
    let conj =
        |n: usize, f: &dyn Fn(usize) -> String| (0..n).map(f).collect::<Vec<_>>().join(" & ");
    // Independent obligations: their minimal WDBA is the product of the
    // parts. Its table fits at 1,001 rows, so the product is built and stops
    // at state 1,001; at the default limit it would not, and the product is
    // refused before it is built, by the state limit or, within it, by the
    // size of its table (2^14 states × 2^14 letters).
    let f16 = conj(16, &|i| format!("F a{i}"));
    let (code, err) = compile(&dir, &f16, &["--max-states", "1000"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("DBA product would have more than 1000 states (reached 1001)"),
        "{err}"
    );
    let (code, err) = compile(&dir, &f16, &[]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("product of the conjunction's parts would have more than 20000 states"),
        "{err}"
    );
    let (code, err) = compile(&dir, &conj(14, &|i| format!("F a{i}")), &[]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("transition table would need more than 134217728 entries"),
        "{err}"
    );
    // Obligations that share a proposition are split too: their product
    // stops at the limit.
    let shared = conj(15, &|i| format!("F (a{i} & x)"));
    let (code, err) = compile(&dir, &shared, &["--max-states", "2000"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("DBA product would have more than 2000 states (reached 2001)"),
        "{err}"
    );
    // Obligations whose product's table would not fit (2^15 states × 2^16
    // letters at the default limit) go through the whole tableau: over 16
    // propositions its first state has 2^15 + 1 terms, past the limit on one
    // state's edges (the bound on the letter sets' memory, which the tableau
    // also has, is the unit test `the_letter_sets_memory_is_bounded`). So
    // does a formula that is no conjunction: `(F a0 & … & F a14) U x`, 2^15
    // terms too.
    for (f, limit) in [
        (shared, "20000"),
        (
            format!("({}) U x", conj(15, &|i| format!("F a{i}"))),
            "2000",
        ),
    ] {
        let (code, err) = compile(&dir, &f, &["--max-states", limit]);
        assert_eq!(code, 1, "{err}");
        assert!(
            err.contains(&format!(
                "a state of the TGBA would have more than {limit} edges"
            )),
            "{err}"
        );
    }
}

#[test]
fn a_flood_of_diagnostics_is_counted_not_drawn() {
    // 200 unused definitions: 200 warnings, 50 drawn.
    let dir = tempdir("limits-flood");
    let mut spec = String::new();
    for i in 0..200 {
        spec += &format!("let d{i} = p;\n");
    }
    spec += "F p\n";
    let (code, err) = compile(&dir, &spec, &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(err.matches("warning[W0101]").count(), 50, "{err}");
    assert!(
        err.contains("… and 150 more (0 errors, 150 warnings) not shown"),
        "{err}"
    );
}

#[test]
fn a_definition_used_deep_in_a_formula_lowers_to_its_body() {
    // `m` under 70 `X`: the STL form is X^70 at_blue (label 3), not a label
    // looked up by the definition's name.
    let dir = tempdir("limits-deep-macro");
    let env = crate::common::root().join("specs/toy-squares/env.json");
    let (code, err) = compile(
        &dir,
        &format!("let m = at_blue;\n{}m", "X ".repeat(70)),
        &["--env", &path_str(&env)],
    );
    assert_eq!(code, 0, "{err}");
    let art: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap()).unwrap();
    let mut s = &art["stl"];
    for _ in 0..70 {
        s = &s["next"];
    }
    assert_eq!(s, &serde_json::json!({"label": 3}), "{}", art["stl"]);
}
