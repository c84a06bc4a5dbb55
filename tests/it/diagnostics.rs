//! Snapshots of rendered diagnostics: the source, then the error as a user sees
//! it. Specs that use signals are checked against `specs/calvin/env.json`.

use hint2::compile;
use hint2::diagnostic::render;
use hint2::env::Env;

use crate::common::root;

fn calvin() -> Env {
    let text = std::fs::read_to_string(root().join("specs/calvin/env.json")).unwrap();
    Env::from_json(&text).unwrap()
}

/// (name, with the CALVIN env?, source)
const CASES: &[(&str, bool, &str)] = &[
    ("empty", false, ""),
    ("only_comments", false, "// nothing here\n# nor here\n"),
    (
        "defs_without_formula",
        true,
        "let g = gripper_width > 0.06;\n",
    ),
    ("missing_right_operand", false, "F (a &"),
    ("missing_left_operand", false, "& b"),
    ("missing_unary_operand", false, "G F"),
    ("missing_until_operand", false, "a U"),
    ("double_operator", false, "a & | b"),
    ("unclosed_paren", false, "(a U (b & c)"),
    ("unmatched_close", false, "a & b)"),
    ("empty_parens", false, "F ()"),
    ("unclosed_string", false, "F \"drawer"),
    ("unclosed_comment", false, "F a /* never closed"),
    ("empty_interval", false, "F[5,2] a"),
    ("negative_bound", false, "G[-1, 3] a"),
    ("fractional_bound", false, "F[0.5, 2] a"),
    ("bound_too_large", false, "F[0, 99999999999] a"),
    ("next_range", false, "X[1,3] a"),
    ("unclosed_bound", false, "F[1,2 a"),
    ("number_too_large", true, "tcp_tilt < 1e999"),
    ("index_too_large", true, "tcp_pos[70000] < 1"),
    ("two_formulas", false, "F a\nG b"),
    ("two_formulas_semicolon", false, "F a; G b"),
    ("garbage_after_formula", false, "F a G b"),
    ("let_after_formula", false, "F a\nlet b = c;"),
    (
        "missing_semicolon",
        true,
        "let g = gripper_width > 0.06\nF g",
    ),
    ("keyword_as_name", false, "F until"),
    ("keyword_let_name", false, "let and = a;\nF and"),
    ("number_as_formula", false, "F 2"),
    ("arithmetic_as_formula", true, "F (tcp_tilt + 1)"),
    ("equality", true, "tcp_tilt == 20"),
    ("wrong_arity", true, "norm(tcp_pos, tcp_pos) < 1"),
    ("unknown_function", true, "nrm(tcp_pos) < 1"),
    ("unclosed_vector", true, "norm(tcp_pos - [1, 2) < 1"),
    (
        "too_deep",
        false,
        "((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((a",
    ),
    ("unknown_label", true, "F swich_off"),
    ("unknown_label_no_suggestion", true, "F banana"),
    ("def_name_reads_as_operator", false, "let Xy = 1;\nF Xy"),
    (
        "signal_as_proposition",
        true,
        "F drawer_close & G gripper_width",
    ),
    ("vector_signal_as_proposition", true, "G !tcp_pos"),
    ("label_in_arithmetic", true, "switch_on + 1 > 0"),
    ("no_signals_without_env", false, "x < 3"),
    (
        "dimension_mismatch",
        true,
        "norm(tcp_pos - [0.3, 0.1]) < 0.1",
    ),
    ("dimension_mismatch_scalar_vector", true, "tcp_pos + 1 < 2"),
    ("compare_vector", true, "tcp_pos < 1"),
    ("index_out_of_range", true, "tcp_pos[3] > 0"),
    ("index_scalar", true, "tcp_tilt[0] > 0"),
    ("nested_vector", true, "norm([tcp_pos, 1]) > 0"),
    ("dot_mismatch", true, "dot(tcp_pos, joints) > 0"),
    (
        "duplicate_definition",
        true,
        "let g = gripper_width > 0.06;\nlet g = gripper_width > 0.07;\nG g",
    ),
    (
        "definition_hides_label",
        true,
        "let switch_on = tcp_tilt > 1;\nF switch_on",
    ),
    (
        "expr_def_as_proposition",
        true,
        "let d = norm(tcp_pos);\nF d",
    ),
    (
        "formula_def_in_arithmetic",
        true,
        "let r = F switch_on;\nG (r > 1)",
    ),
    ("unknown_signal", true, "norm(tcp_poss) < 1"),
];

#[test]
fn diagnostic_snapshots() {
    assert!(CASES.len() >= 30);
    let env = calvin();
    for (name, with_env, src) in CASES {
        let r = compile::front(src, with_env.then_some(&env));
        let diags = match r {
            Err(d) => d,
            Ok(_) => panic!("{name}: {src:?} was accepted"),
        };
        assert!(
            diags.iter().all(|d| d.primary.is_some()),
            "{name}: every error points somewhere"
        );
        let rendered = render::to_string("spec", src, &diags);
        insta::assert_snapshot!(format!("diag_{name}"), format!("{src}\n----\n{rendered}"));
    }
}

#[test]
fn a_label_glued_to_a_prefix_letter_gets_a_quoting_hint() {
    // Labels starting with F, G or X followed by a letter read as operators.
    let env = Env::from_json(
        r#"{"format": "hint2-env", "version": 1, "labels": ["Fridge_open", "lamp"], "dt": 1}"#,
    )
    .unwrap();
    let src = "G (lamp -> F Fridge_open)";
    let diags = compile::front(src, Some(&env)).unwrap_err();
    let rendered = render::to_string("spec", src, &diags);
    insta::assert_snapshot!(
        "diag_glued_prefix_label",
        format!("{src}\n----\n{rendered}")
    );
    // Quoted, it is the label.
    let ok = compile::front("G (lamp -> F \"Fridge_open\")", Some(&env)).unwrap();
    assert_eq!(ok.labels().count(), 2);
}

#[test]
fn unused_definitions_warn_but_compile() {
    let env = calvin();
    let r = compile::front(
        "let g = gripper_width > 0.06;\nlet t = tcp_tilt < 3;\nF g",
        Some(&env),
    )
    .unwrap();
    assert_eq!(r.warnings.len(), 1);
    assert!(r.warnings[0].message.contains("`t`"));
}

/// The code table is complete and current: every code the compiler's source
/// emits has an entry (and no entry is stale), docs/errors.md is the table,
/// and `hint2c explain` prints an entry or refuses an unknown code.
#[test]
fn every_code_is_explained_and_documented() {
    use hint2::diagnostic::codes;
    let mut emitted = std::collections::BTreeSet::new();
    let mut stack = vec![crate::common::root().join("crates/compiler/src")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") && !p.ends_with("codes.rs") {
                let text = std::fs::read_to_string(&p).unwrap();
                for (i, _) in text.match_indices('"') {
                    let w = &text[i + 1..];
                    if w.len() > 5
                        && (w.starts_with('E') || w.starts_with('W'))
                        && w[1..5].bytes().all(|b| b.is_ascii_digit())
                        && w.as_bytes()[5] == b'"'
                    {
                        emitted.insert(w[..5].to_string());
                    }
                }
            }
        }
    }
    let table: std::collections::BTreeSet<String> =
        codes::CODES.iter().map(|c| c.0.to_string()).collect();
    assert_eq!(emitted, table, "codes emitted vs codes explained");
    let doc = std::fs::read_to_string(crate::common::root().join("docs/errors.md")).unwrap();
    assert_eq!(
        doc,
        codes::markdown(),
        "docs/errors.md is stale: regenerate it from codes.rs"
    );
    let (code, out, _) = crate::common::run("hint2c", &["explain", "e0111"]);
    assert_eq!(code, 0);
    assert!(
        out.starts_with("E0111: definitions nest too deeply"),
        "{out}"
    );
    let (code, _, err) = crate::common::run("hint2c", &["explain", "E9999"]);
    assert_eq!(code, 2);
    assert!(err.contains("no diagnostic code `E9999`"), "{err}");
}

/// The symbolic route's limits as the user sees them (source, then the
/// error with its hint): labels that would print as too many cubes (known
/// before any edge is made), a product state with too many edges, and a
/// product past `--max-states`.
#[test]
fn symbolic_limits_render_with_their_hints() {
    use hint2::automata::translate::TranslateOptions;
    let conj =
        |n: usize, part: &dyn Fn(usize) -> String| (0..n).map(part).collect::<Vec<_>>().join(" & ");
    let cases = [
        ("cubes", conj(20, &|i| format!("F (a{i} | b{i})"))),
        ("state_edges", conj(23, &|i| format!("F a{i}"))),
        ("product_states", conj(16, &|i| format!("F a{i}"))),
    ];
    for (name, src) in cases {
        let mut r = compile::front(&src, None).expect("parses");
        let refusal = match compile::symbolic_automaton(&mut r, TranslateOptions::default()) {
            Err(e) => e,
            Ok(d) => panic!("{name}: built ({:?} states)", d.map(|d| d.num_states())),
        };
        assert!(
            refusal.diagnostic.primary.is_some(),
            "{name}: points at the formula"
        );
        let rendered = render::to_string("spec", &src, &[*refusal.diagnostic]);
        insta::assert_snapshot!(
            format!("symbolic_limit_{name}"),
            format!("{src}\n----\n{rendered}")
        );
    }
}
