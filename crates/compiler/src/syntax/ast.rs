//! The spec AST: what the parser produces, with a span on every node.
//!
//! The AST is a faithful tree of what was written: no simplification, no name
//! resolution, operator spellings folded (`&&`, `/\`, `and` are all [`BinaryOp::And`]).
//! The associative operators `|`, `xor` and `&` are flat chains
//! ([`FormulaKind::Chain`]: `a & b & c` is one node with three operands, so a
//! formula of millions of terms is not millions of levels deep); the other binary
//! operators are binary and nested as parsed.
//!
//! Invariants (relied on by [`super::print`], checked by the round-trip tests):
//! - a [`ExprKind::Num`] is finite and non-negative (unary minus is [`ExprKind::Neg`]);
//! - a [`Bound`] has `lo <= hi`; on `X` it is a single step count (`lo == hi`);
//! - a bound appears only on `X`, `F`, `G` and `U`;
//! - a [`FormulaKind::Chain`] has at least two operands and its operator is `|`,
//!   `xor` or `&`; [`FormulaKind::Binary`] never has one of those three.

use super::span::Span;
pub use hint2_contract::stl::{ArithOp, Cmp, Func};

/// A whole spec file: `let` definitions, then exactly one formula.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    pub defs: Vec<Def>,
    pub formula: Formula,
}

/// `let name = value;`
#[derive(Clone, Debug, PartialEq)]
pub struct Def {
    pub name: Ident,
    pub value: DefValue,
    /// From `let` to the `;`.
    pub span: Span,
}

/// The right-hand side of a `let`: a formula (which includes a single predicate),
/// or an arithmetic expression over signals.
#[derive(Clone, Debug, PartialEq)]
pub enum DefValue {
    Formula(Formula),
    Expr(Expr),
}

/// A name as written, with its span.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Formula {
    pub kind: FormulaKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum FormulaKind {
    /// `true`/`1` or `false`/`0`.
    Bool(bool),
    /// A bare or double-quoted name: a label, or a `let`-bound name.
    Atom(String),
    /// An STL predicate `lhs cmp rhs` over signals.
    Pred(Box<Predicate>),
    Unary {
        op: UnaryOp,
        bound: Option<Bound>,
        arg: Box<Formula>,
    },
    Binary {
        op: BinaryOp,
        bound: Option<Bound>,
        lhs: Box<Formula>,
        rhs: Box<Formula>,
    },
    /// `a | b | …`, `a xor b xor …`, `a & b & …` as written (a parenthesized
    /// operand of the same operator stays its own chain).
    Chain {
        op: BinaryOp,
        operands: Vec<Formula>,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `!`, `~`, `not`
    Not,
    /// `X`, `next`
    Next,
    /// `F`, `<>`, `eventually`
    Finally,
    /// `G`, `[]`, `always`
    Globally,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `->`, `=>`, `-->`, `implies`
    Implies,
    /// `<->`, `<=>`, `<-->`, `iff`
    Iff,
    /// `|`, `||`, `\/`, `or`
    Or,
    /// `^`, `xor`
    Xor,
    /// `&`, `&&`, `/\`, `and`
    And,
    /// `U`, `until`
    Until,
    /// `R`, `V`, `release`
    Release,
    /// `W`, `unless`
    WeakUntil,
    /// `M`
    StrongRelease,
}

/// Binding strength of a binary operator; higher binds tighter.
/// Prefix operators bind tighter than every binary operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    Implication = 1,
    Or = 2,
    Xor = 3,
    And = 4,
    Temporal = 5,
}

impl BinaryOp {
    pub fn level(self) -> Level {
        match self {
            BinaryOp::Implies | BinaryOp::Iff => Level::Implication,
            BinaryOp::Or => Level::Or,
            BinaryOp::Xor => Level::Xor,
            BinaryOp::And => Level::And,
            BinaryOp::Until | BinaryOp::Release | BinaryOp::WeakUntil | BinaryOp::StrongRelease => {
                Level::Temporal
            }
        }
    }

    /// `->`, `<->` and the temporal operators associate to the right; `|`, `xor`, `&`
    /// to the left.
    pub fn right_assoc(self) -> bool {
        matches!(self.level(), Level::Implication | Level::Temporal)
    }

    /// The canonical spelling, used by the printer.
    pub fn symbol(self) -> &'static str {
        match self {
            BinaryOp::Implies => "->",
            BinaryOp::Iff => "<->",
            BinaryOp::Or => "|",
            BinaryOp::Xor => "xor",
            BinaryOp::And => "&",
            BinaryOp::Until => "U",
            BinaryOp::Release => "R",
            BinaryOp::WeakUntil => "W",
            BinaryOp::StrongRelease => "M",
        }
    }
}

impl UnaryOp {
    pub fn symbol(self) -> &'static str {
        match self {
            UnaryOp::Not => "!",
            UnaryOp::Next => "X",
            UnaryOp::Finally => "F",
            UnaryOp::Globally => "G",
        }
    }
}

/// A step interval `[lo, hi]` (`hi == None`: unbounded, written `inf` or `$`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    pub lo: u32,
    pub hi: Option<u32>,
    pub span: Span,
}

/// `lhs cmp rhs`
#[derive(Clone, Debug, PartialEq)]
pub struct Predicate {
    pub lhs: Expr,
    pub cmp: Cmp,
    pub rhs: Expr,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A finite, non-negative number literal.
    Num(f64),
    /// `[e1, e2, ...]`
    Vector(Vec<Expr>),
    /// A signal, or a `let`-bound expression.
    Name(String),
    /// `e[i]`
    Index(Box<Expr>, Index),
    /// `-e`
    Neg(Box<Expr>),
    Binary(ArithOp, Box<Expr>, Box<Expr>),
    /// `norm(e)`, `abs(e)`, `dot(a, b)`, `min(a, b, ...)`, `max(a, b, ...)`
    Call(Func, Vec<Expr>),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Index {
    pub value: u32,
    pub span: Span,
}

/// Sets every span in a tree to `Span::default()`, so that trees parsed from
/// different texts can be compared for shape with `==`.
pub trait EraseSpans {
    fn erase_spans(&mut self);
}

impl EraseSpans for Spec {
    fn erase_spans(&mut self) {
        for d in &mut self.defs {
            d.erase_spans();
        }
        self.formula.erase_spans();
    }
}

impl EraseSpans for Def {
    fn erase_spans(&mut self) {
        self.span = Span::default();
        self.name.span = Span::default();
        match &mut self.value {
            DefValue::Formula(f) => f.erase_spans(),
            DefValue::Expr(e) => e.erase_spans(),
        }
    }
}

impl EraseSpans for Formula {
    fn erase_spans(&mut self) {
        self.span = Span::default();
        match &mut self.kind {
            FormulaKind::Bool(_) | FormulaKind::Atom(_) => {}
            FormulaKind::Pred(p) => {
                p.lhs.erase_spans();
                p.rhs.erase_spans();
            }
            FormulaKind::Unary { bound, arg, .. } => {
                if let Some(b) = bound {
                    b.span = Span::default();
                }
                arg.erase_spans();
            }
            FormulaKind::Binary {
                bound, lhs, rhs, ..
            } => {
                if let Some(b) = bound {
                    b.span = Span::default();
                }
                lhs.erase_spans();
                rhs.erase_spans();
            }
            FormulaKind::Chain { operands, .. } => {
                for f in operands {
                    f.erase_spans();
                }
            }
        }
    }
}

impl EraseSpans for Expr {
    fn erase_spans(&mut self) {
        self.span = Span::default();
        match &mut self.kind {
            ExprKind::Num(_) | ExprKind::Name(_) => {}
            ExprKind::Vector(items) | ExprKind::Call(_, items) => {
                for e in items {
                    e.erase_spans();
                }
            }
            ExprKind::Index(e, i) => {
                i.span = Span::default();
                e.erase_spans();
            }
            ExprKind::Neg(e) => e.erase_spans(),
            ExprKind::Binary(_, a, b) => {
                a.erase_spans();
                b.erase_spans();
            }
        }
    }
}
