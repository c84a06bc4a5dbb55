//! Env descriptions: valid ones load, and every kind of bad one is refused with
//! the JSON path of the offending field.

use hint2::env::{Env, Feasible};

use crate::common::root;

const GOOD: &str = r#"{"format": "hint2-env", "version": 1, "labels": ["a", "b", "c"],
  "feasible": {"exclusive": [["a", "b"]]}, "signals": {"p": {"index": [0, 1]}, "w": {"index": [2]}},
  "state_dim": 3, "dt": 0.5}"#;

#[test]
fn the_shipped_envs_load() {
    for name in ["calvin", "toy-squares", "ur5e-pour"] {
        let text =
            std::fs::read_to_string(root().join("specs").join(name).join("env.json")).unwrap();
        let env = Env::from_json(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(matches!(env.feasible, Feasible::Exclusive(_)), "{name}");
        // Behaviour labels are mutually exclusive: Σ_M is ∅ and the singletons.
        assert_eq!(
            env.feasible_sets(1 << 16).unwrap().len(),
            env.labels.len() + 1,
            "{name}"
        );
    }
}

#[test]
fn explicit_sets_are_sigma_m() {
    let env = Env::from_json(
        r#"{"format": "hint2-env", "version": 1, "labels": ["a", "b"], "feasible": {"sets": [[], ["a"], ["a", "b"]]}, "dt": 1}"#,
    )
    .unwrap();
    assert_eq!(env.feasible_sets(10).unwrap(), vec![0b00, 0b01, 0b11]);
    assert!(!env.is_feasible(0b10));
}

#[test]
fn no_feasible_field_means_every_label_set() {
    let env = Env::from_json(
        r#"{"format": "hint2-env", "version": 1, "labels": ["a", "b", "c"], "dt": 1}"#,
    )
    .unwrap();
    assert_eq!(env.feasible_sets(100).unwrap().len(), 8);
    assert_eq!(env.feasible_sets(7), None);
}

/// (replace this, with this, expected path, expected words in the message)
const BAD: &[(&str, &str, &str, &str)] = &[
    (
        "\"hint2-env\"",
        "\"hint2-artifact\"",
        "format",
        "expected \"hint2-env\"",
    ),
    (
        "\"version\": 1",
        "\"version\": 2",
        "version",
        "unsupported version 2",
    ),
    (
        "\"version\": 1",
        "\"version\": \"1\"",
        "version",
        "expected an integer",
    ),
    (
        "\"labels\": [\"a\", \"b\", \"c\"]",
        "\"labels\": [\"a\", \"a\"]",
        "labels[1]",
        "duplicate label",
    ),
    (
        "\"labels\": [\"a\", \"b\", \"c\"]",
        "\"labels\": [\"a\", 3]",
        "labels[1]",
        "expected a string",
    ),
    (
        "\"labels\": [\"a\", \"b\", \"c\"]",
        "\"labels\": [\"\"]",
        "labels[0]",
        "cannot be empty",
    ),
    (
        "\"labels\": [\"a\", \"b\", \"c\"]",
        "\"labels\": {}",
        "labels",
        "expected an array",
    ),
    (
        "[[\"a\", \"b\"]]",
        "[[\"a\", \"x\"]]",
        "feasible.exclusive[0][1]",
        "unknown label \"x\"",
    ),
    (
        "[[\"a\", \"b\"]]",
        "[[\"a\", \"a\"]]",
        "feasible.exclusive[0][1]",
        "repeated",
    ),
    (
        "[[\"a\", \"b\"]]",
        "[\"a\"]",
        "feasible.exclusive[0]",
        "expected an array",
    ),
    (
        "{\"exclusive\": [[\"a\", \"b\"]]}",
        "{\"sets\": []}",
        "feasible.sets",
        "cannot be empty",
    ),
    (
        "{\"exclusive\": [[\"a\", \"b\"]]}",
        "{\"sets\": [[\"a\"], [\"a\"]]}",
        "feasible.sets[1]",
        "the same set",
    ),
    (
        "{\"exclusive\": [[\"a\", \"b\"]]}",
        "{\"sets\": [[\"q\"]]}",
        "feasible.sets[0][0]",
        "unknown label",
    ),
    (
        "{\"exclusive\": [[\"a\", \"b\"]]}",
        "{\"exclusive\": [], \"sets\": []}",
        "feasible",
        "not both",
    ),
    (
        "{\"exclusive\": [[\"a\", \"b\"]]}",
        "{\"exclusiv\": []}",
        "feasible.exclusiv",
        "unknown field",
    ),
    (
        "{\"exclusive\": [[\"a\", \"b\"]]}",
        "{}",
        "feasible",
        "expected `exclusive` or `sets`",
    ),
    (
        "\"index\": [0, 1]",
        "\"index\": [0, -1]",
        "signals.p.index[1]",
        "non-negative integer",
    ),
    (
        "\"index\": [0, 1]",
        "\"index\": []",
        "signals.p.index",
        "at least one index",
    ),
    (
        "\"index\": [0, 1]",
        "\"index\": [0, 5]",
        "signals.p.index[1]",
        "outside the state",
    ),
    (
        "\"index\": [0, 1]",
        "\"index\": [1, 1]",
        "signals.p.index[1]",
        "repeated",
    ),
    (
        "\"index\": [0, 1]",
        "\"indices\": [0, 1]",
        "signals.p.indices",
        "unknown field",
    ),
    (
        "\"p\": {",
        "\"a\": {",
        "signals.a",
        "both a label and a signal",
    ),
    ("\"p\": {", "\"Fp\": {", "signals.Fp", "cannot be written"),
    ("\"dt\": 0.5", "\"dt\": 0", "dt", "positive number"),
    ("\"dt\": 0.5", "\"dt\": -1", "dt", "positive number"),
    ("\"dt\": 0.5", "\"step\": 0.5", "step", "unknown field"),
    (", \"dt\": 0.5", "", "dt", "missing"),
    (
        "\"state_dim\": 3",
        "\"state_dim\": 0",
        "state_dim",
        "positive integer",
    ),
];

#[test]
fn bad_env_files_are_refused_naming_the_field() {
    assert!(Env::from_json(GOOD).is_ok());
    for (from, to, path, words) in BAD {
        assert!(GOOD.contains(from), "test case pattern {from:?}");
        let text = GOOD.replacen(from, to, 1);
        let e = Env::from_json(&text).expect_err(&text);
        assert_eq!(&e.path, path, "{text}: {e}");
        assert!(e.to_string().contains(words), "{text}: {e}");
    }
}

#[test]
fn malformed_json_reports_line_and_column() {
    for text in [
        "",
        "{",
        "[1, 2]",
        "{\"format\": \"hint2-env\",}",
        "null",
        "{\"format\": \"hint2-env\" \"version\": 1}",
    ] {
        let e = Env::from_json(text).expect_err(text);
        let s = e.to_string();
        assert!(
            s.contains("line") || s.contains("expected an object"),
            "{text}: {s}"
        );
    }
    let e = Env::from_json("{\n  \"format\": \"hint2-env\",\n  \"version\": 1,,\n}").unwrap_err();
    assert!(e.to_string().contains("line 3"), "{e}");
}

#[test]
fn too_many_labels_are_refused() {
    let labels: Vec<String> = (0..65).map(|i| format!("\"l{i}\"")).collect();
    let text = format!(
        r#"{{"format": "hint2-env", "version": 1, "labels": [{}], "dt": 1}}"#,
        labels.join(",")
    );
    let e = Env::from_json(&text).unwrap_err();
    assert_eq!(e.path, "labels");
}
