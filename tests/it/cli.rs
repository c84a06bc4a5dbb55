//! The binaries as a user runs them: exit codes (0 ok, 1 spec rejected, 2 usage
//! or I/O error), span-pointing errors on stderr, `inspect --json`.

use crate::common::{bench_rows, path_str, root, run};

/// Malformed formulas: each must exit 1 with a message pointing into the source.
const MALFORMED: &[&str] = &[
    "F (a &",
    "G (a U",
    "a & & b",
    "(a | b",
    "a | b)",
    "F[3,1] a",
    "G[-2,4] a",
    "F a G b",
    "X[1,2] a",
    "F \"unterminated",
    "a U[0,999999] b",
    "! ",
    "F 42",
    "a xor",
    "",
];

#[test]
fn malformed_formulas_exit_1_with_a_span() {
    for f in MALFORMED {
        let (code, stdout, stderr) = run("hint2c", &["inspect", "-f", f]);
        assert_eq!(code, 1, "{f:?}: {stderr}");
        assert!(stdout.is_empty(), "{f:?}: nothing on stdout");
        assert!(stderr.contains("error["), "{f:?}: {stderr}");
        assert!(
            stderr.contains("┌─ <formula>:1:"),
            "{f:?}: a line:column position: {stderr}"
        );
        assert!(
            stderr.contains('^'),
            "{f:?}: a caret under the problem: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{f:?}: {stderr}");
    }
}

#[test]
fn inspect_json_reports_formula_aps_and_classes() {
    let rows = bench_rows();
    for row in rows.iter().step_by(17) {
        let (code, stdout, stderr) = run("hint2c", &["inspect", "-f", &row.formula, "--json"]);
        assert_eq!(code, 0, "{}: {stderr}", row.formula);
        let v: serde_json::Value = serde_json::from_str(&stdout).expect("one JSON object");
        assert_eq!(
            v["syntactic_class"],
            row.synt_class.as_str(),
            "{}",
            row.formula
        );
        assert_eq!(
            v["syntactic_flags"],
            row.synt_flags.as_str(),
            "{}",
            row.formula
        );
        let formula = v["formula"].as_str().unwrap();
        // The printed formula reads back as itself.
        let (code2, stdout2, _) = run("hint2c", &["inspect", "-f", formula, "--json"]);
        assert_eq!(code2, 0);
        let v2: serde_json::Value = serde_json::from_str(&stdout2).unwrap();
        assert_eq!(v2["formula"], v["formula"]);
        assert!(v["aps"].as_array().unwrap().iter().all(|a| a.is_string()));
    }
}

#[test]
fn inspect_a_spec_with_an_env() {
    let spec = path_str(&root().join("specs/calvin/region.spec"));
    let env = path_str(&root().join("specs/calvin/env.json"));
    let (code, stdout, stderr) = run("hint2c", &["inspect", &spec, "--env", &env, "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["aps"], serde_json::json!(["switch_off", "unsafe_region"]));
    assert_eq!(v["atoms"][0]["kind"], "label");
    assert_eq!(v["atoms"][1]["kind"], "predicate");
    assert_eq!(v["syntactic_class"], "O");
    let (code, stdout, _) = run("hint2c", &["inspect", &spec, "--env", &env]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("low-level   unsafe_region := max("),
        "{stdout}"
    );
}

#[test]
fn usage_and_io_errors_exit_2() {
    let env = path_str(&root().join("specs/calvin/env.json"));
    let cases: &[&[&str]] = &[
        &["inspect"],
        &["inspect", "-f", "a", "some.spec"],
        &["inspect", "/nonexistent/x.spec"],
        &["inspect", "-f", "a", "--env", "/nonexistent/env.json"],
        &["inspect", "-f", "a", "--frobnicate"],
        &["frobnicate"],
        &["inspect", "-f", "F a", "--env", &env, "--json", "--json"],
    ];
    for args in cases {
        let (code, _, stderr) = run("hint2c", args);
        assert_eq!(code, 2, "{args:?}: {stderr}");
        assert!(!stderr.is_empty(), "{args:?}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
    let (code, stdout, _) = run("hint2c", &["--help"]);
    assert_eq!(code, 0);
    assert!(stdout.contains("inspect"));
}

#[test]
fn a_bad_env_file_names_the_field_and_exits_2() {
    let dir = std::env::temp_dir().join(format!("hint2-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("env.json");
    std::fs::write(
        &bad,
        r#"{"format": "hint2-env", "version": 1, "labels": ["a"], "feasible": {"exclusive": [["a", "b"]]}, "dt": 1}"#,
    )
    .unwrap();
    let (code, _, stderr) = run(
        "hint2c",
        &["inspect", "-f", "F a", "--env", &path_str(&bad)],
    );
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("feasible.exclusive[0][1]"), "{stderr}");
    let (code, _, stderr) = run("hint2", &["env", &path_str(&bad)]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("unknown label \"b\""), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn hint2_env_summarizes_an_env() {
    let env = path_str(&root().join("specs/calvin/env.json"));
    let (code, stdout, stderr) = run("hint2", &["env", &env]);
    assert_eq!(code, 0, "{stderr}");
    // Seven mutually exclusive labels: the empty set and seven singletons.
    assert!(stdout.contains("feasible    8 label sets"), "{stdout}");
    assert!(
        stdout.contains("signal      tcp_pos = state[0, 1, 2]"),
        "{stdout}"
    );
}

#[test]
fn warnings_go_to_stderr_and_do_not_fail() {
    let (code, stdout, stderr) = run("hint2c", &["inspect", "-f", "let p = a; F b"]);
    assert_eq!(code, 0);
    assert!(stderr.contains("warning[W0101]"), "{stderr}");
    assert!(stdout.contains("formula     Fb"), "{stdout}");
}
