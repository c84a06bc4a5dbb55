//! The AST printer: hint2 syntax with the fewest parentheses that parse back to
//! the same tree (`parse(print(ast)) == ast`, spans aside).
//!
//! Operators are printed in their canonical spelling (`&`, `|`, `->`, `U`, …);
//! names that are not bare names are double-quoted. The rules for parentheses
//! follow the precedence table of `grammar/hint2.ebnf`: a binary operand is
//! parenthesized when it binds more loosely than its parent, or equally on the
//! side the parent does not associate to; the operand of a prefix operator is
//! parenthesized when it is binary.

use std::fmt::Write;

use super::ast::*;
use super::lexer::{is_bare_name, quote};

/// Prints a whole spec: one `let` per line, then the formula.
pub fn spec(s: &Spec) -> String {
    let mut out = String::new();
    for d in &s.defs {
        let _ = write!(out, "let {} = ", name(&d.name.name));
        match &d.value {
            DefValue::Formula(f) => write_formula(&mut out, f),
            DefValue::Expr(e) => write_expr(&mut out, e),
        }
        out.push_str(";\n");
    }
    write_formula(&mut out, &s.formula);
    out
}

pub fn formula(f: &Formula) -> String {
    let mut out = String::new();
    write_formula(&mut out, f);
    out
}

pub fn expr(e: &Expr) -> String {
    let mut out = String::new();
    write_expr(&mut out, e);
    out
}

/// A name, quoted if it would not read back as itself.
pub fn name(n: &str) -> String {
    if is_bare_name(n) {
        n.to_string()
    } else {
        quote(n)
    }
}

fn write_bound(out: &mut String, b: &Bound, single: bool) {
    match b.hi {
        Some(hi) if single => {
            let _ = write!(out, "[{hi}]");
        }
        Some(hi) => {
            let _ = write!(out, "[{},{}]", b.lo, hi);
        }
        None => {
            let _ = write!(out, "[{},inf]", b.lo);
        }
    }
}

fn write_formula(out: &mut String, f: &Formula) {
    match &f.kind {
        FormulaKind::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        FormulaKind::Atom(n) => out.push_str(&name(n)),
        FormulaKind::Pred(p) => {
            let mut s = String::new();
            write_expr(&mut s, &p.lhs);
            let _ = write!(s, " {} ", p.cmp.symbol());
            write_expr(&mut s, &p.rhs);
            // A leading `[` would read as a bound after F, G, X or U.
            if s.starts_with('[') {
                let _ = write!(out, "({s})");
            } else {
                out.push_str(&s);
            }
        }
        FormulaKind::Unary { op, bound, arg } => {
            out.push_str(op.symbol());
            if let Some(b) = bound {
                write_bound(out, b, *op == UnaryOp::Next);
            }
            let paren = matches!(
                arg.kind,
                FormulaKind::Binary { .. } | FormulaKind::Chain { .. }
            );
            if paren {
                out.push_str(" (");
                write_formula(out, arg);
                out.push(')');
            } else {
                if *op != UnaryOp::Not || bound.is_some() {
                    out.push(' ');
                }
                write_formula(out, arg);
            }
        }
        FormulaKind::Binary {
            op,
            bound,
            lhs,
            rhs,
        } => {
            let level = op.level();
            let lp =
                binary_level(lhs).is_some_and(|l| l < level || (l == level && op.right_assoc()));
            let rp =
                binary_level(rhs).is_some_and(|l| l < level || (l == level && !op.right_assoc()));
            write_operand(out, lhs, lp);
            let _ = write!(out, " {}", op.symbol());
            if let Some(b) = bound {
                write_bound(out, b, false);
            }
            out.push(' ');
            write_operand(out, rhs, rp);
        }
        FormulaKind::Chain { op, operands } => {
            // An operand binding as loosely as the chain is a chain of its own.
            let level = op.level();
            for (i, g) in operands.iter().enumerate() {
                if i > 0 {
                    let _ = write!(out, " {} ", op.symbol());
                }
                write_operand(out, g, binary_level(g).is_some_and(|l| l <= level));
            }
        }
    }
}

fn binary_level(f: &Formula) -> Option<Level> {
    match &f.kind {
        FormulaKind::Binary { op, .. } | FormulaKind::Chain { op, .. } => Some(op.level()),
        _ => None,
    }
}

fn write_operand(out: &mut String, f: &Formula, paren: bool) {
    if paren {
        out.push('(');
        write_formula(out, f);
        out.push(')');
    } else {
        write_formula(out, f);
    }
}

/// 1 for `+ -`, 2 for `* /`, 3 for unary minus, 4 for everything else.
fn expr_level(e: &Expr) -> u8 {
    match &e.kind {
        ExprKind::Binary(op, ..) => op.level(),
        ExprKind::Neg(_) => 3,
        _ => 4,
    }
}

fn write_num(out: &mut String, v: f64) {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        let _ = write!(out, "{}", v as i64);
    } else {
        let _ = write!(out, "{v:?}");
    }
}

fn write_expr(out: &mut String, e: &Expr) {
    match &e.kind {
        ExprKind::Num(v) => write_num(out, *v),
        ExprKind::Name(n) => out.push_str(n),
        ExprKind::Vector(items) => {
            out.push('[');
            write_list(out, items);
            out.push(']');
        }
        ExprKind::Call(f, args) => {
            out.push_str(f.name());
            out.push('(');
            write_list(out, args);
            out.push(')');
        }
        ExprKind::Index(base, i) => {
            if expr_level(base) < 4 {
                out.push('(');
                write_expr(out, base);
                out.push(')');
            } else {
                write_expr(out, base);
            }
            let _ = write!(out, "[{}]", i.value);
        }
        ExprKind::Neg(arg) => {
            out.push('-');
            match expr_level(arg) {
                1 | 2 => {
                    out.push('(');
                    write_expr(out, arg);
                    out.push(')');
                }
                3 => {
                    out.push(' ');
                    write_expr(out, arg);
                }
                _ => write_expr(out, arg),
            }
        }
        ExprKind::Binary(op, a, b) => {
            let l = op.level();
            let lp = expr_level(a) < l;
            let rp = expr_level(b) <= l;
            for (x, p, sep) in [(a, lp, true), (b, rp, false)] {
                if p {
                    out.push('(');
                    write_expr(out, x);
                    out.push(')');
                } else {
                    write_expr(out, x);
                }
                if sep {
                    let _ = write!(out, " {} ", op.symbol());
                }
            }
        }
    }
}

fn write_list(out: &mut String, items: &[Expr]) {
    for (k, e) in items.iter().enumerate() {
        if k > 0 {
            out.push_str(", ");
        }
        write_expr(out, e);
    }
}

/// A debugging dump of the tree as an S-expression with spans, one `let` per
/// line: `(U@0..7 (F@0..3 a@2..3) b@6..7)`.
pub fn tree(s: &Spec) -> String {
    let mut out = String::new();
    for d in &s.defs {
        let _ = write!(
            out,
            "(let@{:?} {}@{:?} ",
            d.span,
            name(&d.name.name),
            d.name.span
        );
        match &d.value {
            DefValue::Formula(f) => tree_formula(&mut out, f),
            DefValue::Expr(e) => tree_expr(&mut out, e),
        }
        out.push_str(")\n");
    }
    tree_formula(&mut out, &s.formula);
    out.push('\n');
    out
}

fn tree_bound(out: &mut String, b: &Option<Bound>) {
    if let Some(b) = b {
        match b.hi {
            Some(hi) => {
                let _ = write!(out, "[{},{}]", b.lo, hi);
            }
            None => {
                let _ = write!(out, "[{},inf]", b.lo);
            }
        }
    }
}

fn tree_formula(out: &mut String, f: &Formula) {
    match &f.kind {
        FormulaKind::Bool(b) => {
            let _ = write!(out, "{b}@{:?}", f.span);
        }
        FormulaKind::Atom(n) => {
            let _ = write!(out, "{}@{:?}", name(n), f.span);
        }
        FormulaKind::Pred(p) => {
            let _ = write!(out, "({}@{:?} ", p.cmp.symbol(), f.span);
            tree_expr(out, &p.lhs);
            out.push(' ');
            tree_expr(out, &p.rhs);
            out.push(')');
        }
        FormulaKind::Unary { op, bound, arg } => {
            out.push('(');
            out.push_str(op.symbol());
            tree_bound(out, bound);
            let _ = write!(out, "@{:?} ", f.span);
            tree_formula(out, arg);
            out.push(')');
        }
        FormulaKind::Binary {
            op,
            bound,
            lhs,
            rhs,
        } => {
            out.push('(');
            out.push_str(op.symbol());
            tree_bound(out, bound);
            let _ = write!(out, "@{:?} ", f.span);
            tree_formula(out, lhs);
            out.push(' ');
            tree_formula(out, rhs);
            out.push(')');
        }
        FormulaKind::Chain { op, operands } => {
            let _ = write!(out, "({}@{:?}", op.symbol(), f.span);
            for g in operands {
                out.push(' ');
                tree_formula(out, g);
            }
            out.push(')');
        }
    }
}

fn tree_expr(out: &mut String, e: &Expr) {
    match &e.kind {
        ExprKind::Num(v) => {
            write_num(out, *v);
            let _ = write!(out, "@{:?}", e.span);
        }
        ExprKind::Name(n) => {
            let _ = write!(out, "{n}@{:?}", e.span);
        }
        ExprKind::Vector(items) | ExprKind::Call(_, items) => {
            let head = match &e.kind {
                ExprKind::Call(f, _) => f.name(),
                _ => "vec",
            };
            let _ = write!(out, "({head}@{:?}", e.span);
            for it in items {
                out.push(' ');
                tree_expr(out, it);
            }
            out.push(')');
        }
        ExprKind::Index(b, i) => {
            let _ = write!(out, "(index@{:?} ", e.span);
            tree_expr(out, b);
            let _ = write!(out, " {}@{:?})", i.value, i.span);
        }
        ExprKind::Neg(x) => {
            let _ = write!(out, "(neg@{:?} ", e.span);
            tree_expr(out, x);
            out.push(')');
        }
        ExprKind::Binary(op, a, b) => {
            let _ = write!(out, "({}@{:?} ", op.symbol(), e.span);
            tree_expr(out, a);
            out.push(' ');
            tree_expr(out, b);
            out.push(')');
        }
    }
}
