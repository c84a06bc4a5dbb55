//! Property test: for random ASTs, printing then parsing gives the same tree.

use hint2::syntax::ast::*;
use hint2::syntax::{self, Span, print};
use proptest::prelude::*;

fn sp() -> Span {
    Span::default()
}

fn name() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => "[a-z_][a-z0-9_]{0,5}",
        1 => Just("p0".to_string()),
        1 => Just("aUb".to_string()),
        1 => Just("X0".to_string()),
        1 => Just("min".to_string()),
        1 => Just("a.b".to_string()),
    ]
    .prop_filter("bare names only", |n| hint2::syntax::lexer::is_bare_name(n))
}

/// Atom names, including ones that must be quoted.
fn atom_name() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => name(),
        1 => Just("F".to_string()),
        1 => Just("U".to_string()),
        1 => Just("true".to_string()),
        1 => Just("until".to_string()),
        1 => Just("drawer open".to_string()),
        1 => Just("Fridge".to_string()),
        1 => Just("a\"b\\c".to_string()),
        1 => Just("".to_string()),
    ]
}

fn num() -> impl Strategy<Value = f64> {
    prop_oneof![
        (0u32..1000).prop_map(f64::from),
        Just(0.5),
        Just(1e-3),
        Just(123.25),
        Just(1e20),
        Just(3e300),
        Just(0.1),
    ]
}

fn expr() -> impl Strategy<Value = Expr> {
    let leaf = prop_oneof![
        num().prop_map(|v| Expr {
            kind: ExprKind::Num(v),
            span: sp()
        }),
        name().prop_map(|n| Expr {
            kind: ExprKind::Name(n),
            span: sp()
        }),
    ];
    leaf.prop_recursive(4, 24, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 1..4).prop_map(|v| Expr {
                kind: ExprKind::Vector(v),
                span: sp()
            }),
            (inner.clone(), 0u32..5).prop_map(|(e, i)| Expr {
                kind: ExprKind::Index(
                    Box::new(e),
                    Index {
                        value: i,
                        span: sp()
                    }
                ),
                span: sp()
            }),
            inner.clone().prop_map(|e| Expr {
                kind: ExprKind::Neg(Box::new(e)),
                span: sp()
            }),
            (
                prop_oneof![
                    Just(ArithOp::Add),
                    Just(ArithOp::Sub),
                    Just(ArithOp::Mul),
                    Just(ArithOp::Div)
                ],
                inner.clone(),
                inner.clone()
            )
                .prop_map(|(op, a, b)| Expr {
                    kind: ExprKind::Binary(op, Box::new(a), Box::new(b)),
                    span: sp()
                }),
            (
                prop_oneof![Just(Func::Norm), Just(Func::Abs)],
                inner.clone()
            )
                .prop_map(|(f, a)| Expr {
                    kind: ExprKind::Call(f, vec![a]),
                    span: sp()
                }),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Expr {
                kind: ExprKind::Call(Func::Dot, vec![a, b]),
                span: sp()
            }),
            (
                prop_oneof![Just(Func::Min), Just(Func::Max)],
                prop::collection::vec(inner, 2..4)
            )
                .prop_map(|(f, v)| Expr {
                    kind: ExprKind::Call(f, v),
                    span: sp()
                }),
        ]
    })
}

fn bound() -> impl Strategy<Value = Bound> {
    (0u32..20, prop::option::of(0u32..20)).prop_map(|(lo, extra)| Bound {
        lo,
        hi: extra.map(|e| lo + e),
        span: sp(),
    })
}

fn formula() -> impl Strategy<Value = Formula> {
    let f = |kind| Formula { kind, span: sp() };
    let leaf = prop_oneof![
        1 => any::<bool>().prop_map(move |b| f(FormulaKind::Bool(b))),
        4 => atom_name().prop_map(move |n| f(FormulaKind::Atom(n))),
        2 => (expr(), prop_oneof![Just(Cmp::Lt), Just(Cmp::Le), Just(Cmp::Gt), Just(Cmp::Ge)], expr())
            .prop_map(move |(lhs, cmp, rhs)| f(FormulaKind::Pred(Box::new(Predicate { lhs, cmp, rhs })))),
    ];
    leaf.prop_recursive(6, 48, 2, move |inner| {
        let unary = (
            prop_oneof![
                Just(UnaryOp::Not),
                Just(UnaryOp::Next),
                Just(UnaryOp::Finally),
                Just(UnaryOp::Globally)
            ],
            prop::option::of(bound()),
            inner.clone(),
        )
            .prop_map(move |(op, b, arg)| {
                let bound = match op {
                    UnaryOp::Not => None,
                    UnaryOp::Next => b.map(|b| Bound {
                        hi: Some(b.lo),
                        ..b
                    }),
                    _ => b,
                };
                f(FormulaKind::Unary {
                    op,
                    bound,
                    arg: Box::new(arg),
                })
            });
        // `|`, `xor` and `&` are flat chains of two or more operands.
        let chain = (
            prop_oneof![Just(BinaryOp::Or), Just(BinaryOp::Xor), Just(BinaryOp::And)],
            prop::collection::vec(inner.clone(), 2..5),
        )
            .prop_map(move |(op, operands)| f(FormulaKind::Chain { op, operands }));
        let binary = (
            prop_oneof![
                Just(BinaryOp::Implies),
                Just(BinaryOp::Iff),
                Just(BinaryOp::Until),
                Just(BinaryOp::Release),
                Just(BinaryOp::WeakUntil),
                Just(BinaryOp::StrongRelease),
            ],
            prop::option::of(bound()),
            inner.clone(),
            inner,
        )
            .prop_map(move |(op, b, l, r)| {
                let bound = if op == BinaryOp::Until { b } else { None };
                f(FormulaKind::Binary {
                    op,
                    bound,
                    lhs: Box::new(l),
                    rhs: Box::new(r),
                })
            });
        prop_oneof![unary, chain, binary]
    })
}

fn spec() -> impl Strategy<Value = Spec> {
    let def = (
        name(),
        prop_oneof![
            formula().prop_map(DefValue::Formula),
            expr().prop_map(DefValue::Expr)
        ],
    )
        .prop_filter("keep definitions unambiguous", |(_, v)| match v {
            // An expression definition must be certainly arithmetic (a bare name or
            // 0/1 reads as a formula), and a formula definition must not be a lone
            // number that would read as an expression.
            DefValue::Expr(e) => {
                !matches!(&e.kind, ExprKind::Name(_))
                    && !matches!(e.kind, ExprKind::Num(v) if v == 0.0 || v == 1.0)
            }
            DefValue::Formula(_) => true,
        })
        .prop_map(|(n, value)| Def {
            name: Ident {
                name: n,
                span: sp(),
            },
            value,
            span: sp(),
        });
    (prop::collection::vec(def, 0..3), formula()).prop_map(|(defs, formula)| Spec { defs, formula })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn print_then_parse_is_identity(s in spec()) {
        let printed = print::spec(&s);
        let mut parsed = syntax::parse_spec(&printed)
            .map_err(|e| TestCaseError::fail(format!("{printed:?} does not parse: {e:?}")))?;
        parsed.erase_spans();
        prop_assert_eq!(&parsed, &s, "printed: {}", printed);
    }
}
