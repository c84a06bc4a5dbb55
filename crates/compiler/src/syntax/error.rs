//! The parser's own error type: what went wrong, and where.
//!
//! [`SyntaxError`] is what [`super::parse_spec`] and [`super::parse_formula`] return.
//! It knows nothing of rendering; [`crate::diagnostic`] turns it into a [`Diagnostic`]
//! with a message, labels and a hint.
//!
//! Inside the parser, [`PErr`] is the `nom` error: either a soft "expected X at
//! offset" failure (alternatives may still match, the furthest one wins) or a
//! committed [`SyntaxError`] that stops the parse.

use super::span::Span;
use crate::diagnostic::{Diagnostic, Label};

/// A syntax error in a spec: a kind, the primary span, and related spans.
#[derive(Clone, Debug, PartialEq)]
pub struct SyntaxError {
    pub kind: SyntaxErrorKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum SyntaxErrorKind {
    /// Nothing but whitespace and comments.
    EmptySpec,
    /// Only `let` definitions, no formula.
    NoFormula { last_def: Span },
    /// Something that cannot start or continue a formula here.
    Unexpected {
        found: String,
        expected: &'static str,
    },
    /// An operator without its left or right operand.
    MissingOperand { op: String, side: Side },
    /// `(` or `[` or `"` or `/*` never closed; the span is the opener.
    Unclosed {
        open: &'static str,
        found: String,
        at: Span,
    },
    /// A `)` or `]` with no opener.
    UnmatchedClose { close: char },
    /// A bound with `lo > hi`.
    EmptyInterval { lo: u32, hi: u32 },
    /// A negative bound.
    NegativeBound,
    /// A bound that is not a whole number of steps.
    FractionalBound,
    /// `X[a,b]`: X takes a single step count.
    NextRange,
    /// A number too large for its place (bounds, indices, or an infinite literal).
    NumberTooLarge { text: String, max: String },
    /// A second formula after the first.
    TwoFormulas { first: Span },
    /// A `let` after the formula.
    DefinitionAfterFormula { formula: Span },
    /// `let name = value` without the `;`.
    MissingSemicolon,
    /// A keyword where a name was expected.
    KeywordAsName { word: String },
    /// An arithmetic expression where a formula was expected (no comparison).
    ExpectedComparison,
    /// A number literal where a formula was expected.
    NumberAsFormula { text: String },
    /// `==`, `!=`: not part of the language.
    Equality { op: String },
    /// A function called with the wrong number of arguments.
    Arity {
        func: &'static str,
        expected: String,
        found: usize,
    },
    /// Nesting deeper than the parser's limit.
    TooDeep { limit: usize },
    /// `name(…)` where `name` is not a function.
    UnknownFunction {
        name: String,
        suggestion: Option<&'static str>,
    },
    /// A name longer than the limit.
    NameTooLong { len: usize, limit: usize },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
    /// The single operand of a prefix operator.
    Only,
}

impl SyntaxError {
    pub fn new(kind: SyntaxErrorKind, span: Span) -> SyntaxError {
        SyntaxError { kind, span }
    }

    /// A short stable code, shown as `error[E…]`.
    pub fn code(&self) -> &'static str {
        use SyntaxErrorKind::*;
        match self.kind {
            EmptySpec => "E0001",
            NoFormula { .. } => "E0002",
            Unexpected { .. } => "E0003",
            MissingOperand { .. } => "E0004",
            Unclosed { .. } => "E0005",
            UnmatchedClose { .. } => "E0006",
            EmptyInterval { .. } => "E0007",
            NegativeBound => "E0008",
            FractionalBound => "E0009",
            NextRange => "E0010",
            NumberTooLarge { .. } => "E0011",
            TwoFormulas { .. } => "E0012",
            DefinitionAfterFormula { .. } => "E0013",
            MissingSemicolon => "E0014",
            KeywordAsName { .. } => "E0015",
            ExpectedComparison => "E0016",
            NumberAsFormula { .. } => "E0017",
            Equality { .. } => "E0018",
            Arity { .. } => "E0019",
            TooDeep { .. } => "E0020",
            UnknownFunction { .. } => "E0021",
            NameTooLong { .. } => "E0022",
        }
    }

    pub fn to_diagnostic(&self) -> Diagnostic {
        use SyntaxErrorKind::*;
        let span = self.span;
        let d = |msg: String, label: &str| {
            Diagnostic::error(msg)
                .with_code(self.code())
                .with_primary(Label::new(span, label))
        };
        match &self.kind {
            EmptySpec => d("the spec is empty".into(), "expected a formula here")
                .with_hint("write one LTL formula, e.g. `F drawer_close & G !unsafe_region`"),
            NoFormula { last_def } => d(
                "the spec has definitions but no formula".into(),
                "expected a formula here",
            )
            .with_secondary(Label::new(*last_def, "the last definition"))
            .with_hint("after the `let` definitions, write the formula that uses them"),
            Unexpected { found, expected } => d(
                format!("unexpected {found}"),
                &format!("expected {expected}"),
            ),
            MissingOperand { op, side } => {
                let (msg, label) = match side {
                    Side::Left => (
                        format!("operator `{op}` is missing its left operand"),
                        "nothing before this operator",
                    ),
                    Side::Right => (
                        format!("operator `{op}` is missing its right operand"),
                        "nothing after this operator",
                    ),
                    Side::Only => (
                        format!("operator `{op}` is missing its operand"),
                        "nothing after this operator",
                    ),
                };
                d(msg, label)
            }
            Unclosed { open, found, at } => {
                let close = match *open {
                    "(" => "`)`",
                    "[" => "`]`",
                    "\"" => "a closing `\"`",
                    "/*" => "`*/`",
                    _ => "a closing delimiter",
                };
                d(format!("unclosed `{open}`"), "opened here, never closed")
                    .with_secondary(Label::new(*at, format!("expected {close}, found {found}")))
            }
            UnmatchedClose { close } => {
                let open = if *close == ')' { '(' } else { '[' };
                d(format!("unmatched `{close}`"), "no matching opener")
                    .with_hint(format!("remove it, or add a `{open}` before it"))
            }
            EmptyInterval { lo, hi } => d(
                format!("empty interval: lower bound {lo} is greater than upper bound {hi}"),
                "this interval contains no step",
            )
            .with_hint(format!("did you mean [{hi}, {lo}]?")),
            NegativeBound => d(
                "interval bounds cannot be negative".into(),
                "a negative number of steps",
            )
            .with_hint("bounds count steps from now: 0 is the current step"),
            FractionalBound => d(
                "interval bounds must be whole numbers of steps".into(),
                "not an integer",
            )
            .with_hint("time is discrete: divide a duration by the env's `dt` to get steps"),
            NextRange => d(
                "`X` takes a single step count, not a range".into(),
                "write X[n]",
            )
            .with_hint("for \"at some step in [a, b]\" use F[a,b]; for \"at every step\" G[a,b]"),
            NumberTooLarge { text, max } => d(
                format!("number `{text}` does not fit"),
                &format!("the maximum here is {max}"),
            ),
            TwoFormulas { first } => d(
                "a spec holds exactly one formula, this is a second one".into(),
                "second formula",
            )
            .with_secondary(Label::new(*first, "first formula"))
            .with_hint("combine them with `&` (both must hold) or `|` (one of them)"),
            DefinitionAfterFormula { formula } => d(
                "`let` definitions must come before the formula".into(),
                "definition after the formula",
            )
            .with_secondary(Label::new(*formula, "the formula")),
            MissingSemicolon => d("missing `;` after a definition".into(), "expected `;` here")
                .with_hint("every `let name = value` ends with `;`"),
            KeywordAsName { word } => d(
                format!("`{word}` is a keyword, not a name"),
                "keyword used as a name",
            )
            .with_hint(format!(
                "to use an atomic proposition called {word}, quote it: \"{word}\""
            )),
            ExpectedComparison => d(
                "an arithmetic expression is not a formula".into(),
                "expected a comparison (<, <=, >, >=) after this",
            )
            .with_hint("a predicate compares two expressions, e.g. `norm(tcp_pos - c) < 0.1`"),
            NumberAsFormula { text } => d(
                format!("the number `{text}` is not a formula"),
                "expected a formula",
            )
            .with_hint(
                "the constants are `true`/`1` and `false`/`0`; a predicate needs a comparison",
            ),
            Equality { op } => d(
                format!("`{op}` is not supported in predicates"),
                "equality comparison",
            )
            .with_hint("compare with a tolerance instead, e.g. `abs(x - c) < 0.01`"),
            Arity {
                func,
                expected,
                found,
            } => d(
                format!("`{func}` takes {expected}, found {found}"),
                "wrong number of arguments",
            ),
            TooDeep { limit } => d(
                format!("the formula is nested too deeply (more than {limit} levels)"),
                "nesting limit reached here",
            )
            .with_hint("split the spec with `let` definitions"),
            NameTooLong { len, limit } => d(
                format!("a name of {len} bytes; names have at most {limit}"),
                "this name",
            )
            .with_hint("labels, signals and definitions have short names"),
            UnknownFunction { name, suggestion } => {
                let d = d(format!("unknown function `{name}`"), "not a function");
                match suggestion {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None => d.with_hint("the functions are norm, abs, dot, min and max"),
                }
            }
        }
    }
}

/// The `nom` error used while parsing.
#[derive(Clone, Debug)]
pub(crate) enum PErr {
    /// A soft failure: `expected` was expected where `remaining` bytes of input were left.
    Expected {
        remaining: usize,
        expected: &'static str,
    },
    /// A committed error: stop and report.
    Syntax(SyntaxError),
}

impl PErr {
    fn remaining(&self) -> usize {
        match self {
            PErr::Expected { remaining, .. } => *remaining,
            PErr::Syntax(_) => 0,
        }
    }
}

impl<'a> nom::error::ParseError<&'a str> for PErr {
    fn from_error_kind(input: &'a str, _kind: nom::error::ErrorKind) -> Self {
        PErr::Expected {
            remaining: input.len(),
            expected: "something else",
        }
    }

    fn append(_input: &'a str, _kind: nom::error::ErrorKind, other: Self) -> Self {
        other
    }

    /// Of two failed alternatives, keep the one that got further.
    fn or(self, other: Self) -> Self {
        if other.remaining() <= self.remaining() {
            other
        } else {
            self
        }
    }
}
