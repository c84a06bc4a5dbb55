//! Snapshots of parsed inputs: the source, then the tree with spans. One
//! snapshot per input (`tests/it/snapshots/it__parse__*.snap`).

use hint2::syntax::{self, print};

/// (name, source). Names become snapshot file names.
const CASES: &[(&str, &str)] = &[
    ("atom", "a"),
    ("true", "true"),
    ("false_upper", "FALSE"),
    ("one_zero", "1 U 0"),
    ("quoted_atom", r#""drawer open" & "a\"b""#),
    ("not_spellings", "!a & ~b & not c"),
    ("and_spellings", "a & b && c /\\ d and e"),
    ("or_spellings", "a | b || c \\/ d or e"),
    ("xor_spellings", "a ^ b xor c"),
    ("implies_spellings", "a -> b => c implies d"),
    ("iff_spellings", "a <-> b <=> c iff d"),
    ("implies_right_assoc", "a -> b -> c"),
    ("implies_iff_same_level", "a <-> b -> c"),
    ("or_xor_and_precedence", "a | b xor c & d"),
    ("and_chain_flat", "a & b & c"),
    ("and_chain_parenthesized", "(a & b) & c"),
    ("until_right_assoc", "a U b U c"),
    ("temporal_binary_mix", "a U b R c W d M e"),
    ("release_v", "a V b"),
    ("word_temporal", "a until b unless c release d"),
    ("prefix_binds_tighter", "F a U b"),
    ("not_binds_tighter", "!a U b"),
    ("glued_prefixes", "XFat_blue"),
    ("glued_gf", "GFp0 | FGp1"),
    ("x_digit_is_atom", "X0 & F1x"),
    ("aUb_is_one_atom", "aUb"),
    ("glued_binary_after_operand", "a Ub"),
    ("spin_box_diamond", "[]<>a -> <>[]b"),
    ("f_box", "F[]a"),
    ("word_prefix", "always eventually next a"),
    ("bounded_f", "F[2,5] a"),
    ("bounded_g_colon", "G[0:10] a"),
    ("bounded_dots", "F[1..3] a"),
    ("bounded_unbounded", "G[2,inf] a & F[3:$] b"),
    ("x_repeat", "X[3] a"),
    ("bounded_until", "a U[1,4] b"),
    ("rtamt_bounded", "always[0:5] (x < 1) until[0:3] y > 2"),
    ("predicate_simple", "x < 0.5"),
    ("predicate_norm", "norm(tcp_pos - [0.3, -0.1, 0.6]) < 0.1"),
    ("predicate_index_dot", "dot(v, w) >= v[0] * 2 + -1"),
    ("predicate_min_max", "min(a, b, c) <= max(abs(d), 1e-3)"),
    ("predicate_parens_arith", "(x + 1) * 2 > y / 3"),
    ("predicate_in_parens", "(x + 1 < 3) U b"),
    ("predicate_under_g", "G !(norm(p) > 2)"),
    ("unary_minus", "-x - -y < - - 3"),
    (
        "comments",
        "// a comment\nF a # another\n& /* block /* nested */ */ G b",
    ),
    ("trailing_semicolon", "F a;"),
    ("let_predicate", "let near = norm(p - c) < 0.1;\nF near"),
    (
        "let_expr",
        "let d = norm(p - c);\nlet close = d < 0.05;\nG F close",
    ),
    (
        "let_formula_macro",
        "let reach = F at_blue;\nreach & G !unsafe",
    ),
    ("let_quoted_name", "let \"my atom\" = x > 1;\nF \"my atom\""),
    ("spot_paren_form", "(F(p0)) -> ((!(p1)) U (p0))"),
    ("unicode_ops", "□◇a → ¬b ∧ c"),
];

#[test]
fn parse_snapshots() {
    assert!(CASES.len() >= 40);
    for (name, src) in CASES {
        let tree = match syntax::parse_spec(src) {
            Ok(spec) => print::tree(&spec),
            Err(e) => panic!("{name}: {src:?} does not parse: {e:?}"),
        };
        insta::assert_snapshot!(format!("parse_{name}"), format!("{src}\n----\n{tree}"));
    }
}

#[test]
fn spelling_variants_give_the_same_tree() {
    use hint2::syntax::ast::EraseSpans;
    let groups: &[&[&str]] = &[
        &["!a", "~a", "not a", "¬a"],
        &["a & b", "a && b", "a /\\ b", "a and b", "a ∧ b"],
        &["a | b", "a || b", "a \\/ b", "a or b", "a ∨ b"],
        &["a ^ b", "a xor b", "a ⊕ b"],
        &["a -> b", "a => b", "a --> b", "a implies b", "a → b"],
        &["a <-> b", "a <=> b", "a <--> b", "a iff b", "a ↔ b"],
        &["F a", "<> a", "eventually a", "◇a", "Fa"],
        &["G a", "[] a", "always a", "□a", "Ga"],
        &["X a", "next a", "○a", "Xa"],
        &["a U b", "a until b"],
        &["a R b", "a V b", "a release b"],
        &["a W b", "a unless b"],
        &["true", "1", "TRUE", "True"],
        &["false", "0", "FALSE"],
        &[
            "F[1,2] a",
            "F[1:2] a",
            "F[1..2] a",
            "F [1, 2] a",
            "eventually[1:2] a",
        ],
    ];
    for group in groups {
        let mut first = syntax::parse_spec(group[0]).unwrap();
        first.erase_spans();
        for src in &group[1..] {
            let mut s = syntax::parse_spec(src).unwrap_or_else(|e| panic!("{src}: {e:?}"));
            s.erase_spans();
            assert_eq!(first, s, "{} vs {src}", group[0]);
        }
    }
}

#[test]
fn spans_carry_line_and_column() {
    let src = "let p = x < 1;\n\n  F  p";
    let spec = syntax::parse_spec(src).unwrap();
    let idx = syntax::LineIndex::new(src);
    let pos = idx.position(spec.formula.span.start as usize);
    assert_eq!((pos.line, pos.column), (3, 3));
    let def = &spec.defs[0];
    assert_eq!(&src[def.name.span.range()], "p");
    assert_eq!(&src[def.span.range()], "let p = x < 1;");
}
