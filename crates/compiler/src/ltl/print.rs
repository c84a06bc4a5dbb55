//! Printing LTL formulas in Spot's syntax.
//!
//! [`parenthesized`] writes every operand in parentheses, as Spot's
//! `ltlfilt --full-parentheses` does (`(F(p0)) -> ((!(p1)) U (p0))`); it is the
//! exchange form, read back identically by Spot and by hint2. [`readable`] writes
//! the compact form (`Fp0 -> (!p1 U p0)`): prefix operators glued to their operand,
//! binary operands parenthesized unless they are atoms or prefix-operator chains.
//! Constants print as `1` and `0`; names that are not bare in both Spot's and
//! hint2's syntax are double-quoted.

use super::{Arena, Formula, Node};
use crate::syntax::lexer::{is_bare_name, quote};

/// A name as Spot and hint2 both read it back.
pub fn atom_name(name: &str) -> String {
    // `S` is Spot's strict-until operator and `first_match` a PSL keyword.
    if is_bare_name(name) && name != "S" && name != "first_match" {
        name.to_string()
    } else {
        quote(name)
    }
}

fn binop(n: &Node) -> Option<(&'static str, Formula, Formula)> {
    Some(match *n {
        Node::Xor(a, b) => ("xor", a, b),
        Node::Equiv(a, b) => ("<->", a, b),
        Node::Implies(a, b) => ("->", a, b),
        Node::Until(a, b) => ("U", a, b),
        Node::Release(a, b) => ("R", a, b),
        Node::WeakUntil(a, b) => ("W", a, b),
        Node::StrongRelease(a, b) => ("M", a, b),
        _ => return None,
    })
}

fn unop(n: &Node) -> Option<(&'static str, Formula)> {
    Some(match *n {
        Node::Not(a) => ("!", a),
        Node::Next(a) => ("X", a),
        Node::Finally(a) => ("F", a),
        Node::Globally(a) => ("G", a),
        _ => return None,
    })
}

/// Fully parenthesized Spot syntax.
pub fn parenthesized(arena: &Arena, f: Formula) -> String {
    let mut out = String::new();
    write_paren(arena, f, &mut out);
    out
}

fn write_paren(arena: &Arena, f: Formula, out: &mut String) {
    let n = arena.node(f);
    match n {
        Node::True => out.push('1'),
        Node::False => out.push('0'),
        Node::Ap(a) => out.push_str(&atom_name(arena.ap_name(*a))),
        Node::And(ch) | Node::Or(ch) => {
            let sep = if matches!(n, Node::And(_)) {
                " & "
            } else {
                " | "
            };
            for (k, &c) in ch.iter().enumerate() {
                if k > 0 {
                    out.push_str(sep);
                }
                out.push('(');
                write_paren(arena, c, out);
                out.push(')');
            }
        }
        _ => {
            if let Some((op, a)) = unop(n) {
                out.push_str(op);
                out.push('(');
                write_paren(arena, a, out);
                out.push(')');
            } else if let Some((op, a, b)) = binop(n) {
                out.push('(');
                write_paren(arena, a, out);
                out.push_str(") ");
                out.push_str(op);
                out.push_str(" (");
                write_paren(arena, b, out);
                out.push(')');
            }
        }
    }
}

/// Compact Spot syntax.
pub fn readable(arena: &Arena, f: Formula) -> String {
    let mut out = String::new();
    write_readable(arena, f, &mut out);
    out
}

/// Atoms, constants and prefix-operator formulas need no parentheses as operands
/// (prefix operators bind tighter than every binary operator).
fn is_simple(arena: &Arena, f: Formula) -> bool {
    let n = arena.node(f);
    matches!(n, Node::True | Node::False | Node::Ap(_)) || unop(n).is_some()
}

fn write_operand(arena: &Arena, f: Formula, out: &mut String) {
    if is_simple(arena, f) {
        write_readable(arena, f, out);
    } else {
        out.push('(');
        write_readable(arena, f, out);
        out.push(')');
    }
}

fn write_readable(arena: &Arena, f: Formula, out: &mut String) {
    let n = arena.node(f);
    match n {
        Node::True => out.push('1'),
        Node::False => out.push('0'),
        Node::Ap(a) => out.push_str(&atom_name(arena.ap_name(*a))),
        Node::And(ch) | Node::Or(ch) => {
            let sep = if matches!(n, Node::And(_)) {
                " & "
            } else {
                " | "
            };
            for (k, &c) in ch.iter().enumerate() {
                if k > 0 {
                    out.push_str(sep);
                }
                write_operand(arena, c, out);
            }
        }
        _ => {
            if let Some((op, a)) = unop(n) {
                out.push_str(op);
                let mut inner = String::new();
                write_operand(arena, a, &mut inner);
                // `X0` would read as a name: keep a space before a digit.
                if inner.starts_with(|c: char| c.is_ascii_digit()) {
                    out.push(' ');
                }
                out.push_str(&inner);
            } else if let Some((op, a, b)) = binop(n) {
                write_operand(arena, a, out);
                out.push(' ');
                out.push_str(op);
                out.push(' ');
                write_operand(arena, b, out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_forms() {
        let mut a = Arena::new();
        let p0 = a.ap("p0");
        let p1 = a.ap("p1");
        let fp0 = a.finally(p0);
        let np1 = a.not(p1);
        let u = a.until(np1, p0);
        let f = a.implies(fp0, u);
        assert_eq!(parenthesized(&a, f), "(F(p0)) -> ((!(p1)) U (p0))");
        assert_eq!(readable(&a, f), "Fp0 -> (!p1 U p0)");
        let ff = a.ff();
        let x0 = a.next(ff);
        assert_eq!(readable(&a, x0), "X 0");
        let q = a.ap("F oo");
        assert_eq!(readable(&a, q), "\"F oo\"");
    }
}
