//! Negation normal form and language-preserving simplification, before
//! translation. `docs/normalization.md` lists every rule.
//!
//! [`nnf`] pushes negations down to atomic propositions and expands `->`, `<->`
//! and `xor`, so the result uses only `true false a !a & | X F G U R W M`.
//! [`simplify`] rewrites an NNF formula bottom-up with the rules below until
//! nothing changes; operands of `&` and `|` implied by (or implying) a sibling
//! are dropped using [`super::implies`]. Every rule is an equivalence of LTL on infinite words; the
//! lasso property test checks the whole pipeline against the semantics.
//!
//! Invariant: the output of both is in NNF (negation only on atoms).
//! Cost: linear in the number of distinct subformulas per pass (memoized).

use rustc_hash::FxHashMap as HashMap;

use super::implies::Implications;
use super::{Arena, Formula, Node};

/// The negation normal form of `f` (or of `!f` when `negate`).
pub fn nnf(a: &mut Arena, f: Formula) -> Formula {
    Nnf::default().run(a, f, false)
}

/// The NNF of `!f`.
pub fn nnf_not(a: &mut Arena, f: Formula) -> Formula {
    Nnf::default().run(a, f, true)
}

#[derive(Default)]
struct Nnf {
    memo: HashMap<(Formula, bool), Formula>,
}

impl Nnf {
    fn run(&mut self, a: &mut Arena, f: Formula, neg: bool) -> Formula {
        if let Some(&r) = self.memo.get(&(f, neg)) {
            return r;
        }
        let r = match a.node(f).clone() {
            Node::True => a.constant(!neg),
            Node::False => a.constant(neg),
            Node::Ap(_) => {
                if neg {
                    a.not(f)
                } else {
                    f
                }
            }
            Node::Not(g) => self.run(a, g, !neg),
            Node::Next(g) => {
                let g = self.run(a, g, neg);
                a.next(g)
            }
            Node::Finally(g) => {
                let g = self.run(a, g, neg);
                if neg { a.globally(g) } else { a.finally(g) }
            }
            Node::Globally(g) => {
                let g = self.run(a, g, neg);
                if neg { a.finally(g) } else { a.globally(g) }
            }
            Node::And(ch) | Node::Or(ch) => {
                let is_and = matches!(a.node(f), Node::And(_)) != neg;
                let parts: Vec<Formula> = ch.iter().map(|&c| self.run(a, c, neg)).collect();
                if is_and { a.and(parts) } else { a.or(parts) }
            }
            Node::Implies(l, r) => {
                // l -> r = !l | r; negated: l & !r.
                let nl = self.run(a, l, !neg);
                let nr = self.run(a, r, neg);
                if neg { a.and2(nl, nr) } else { a.or2(nl, nr) }
            }
            Node::Equiv(l, r) | Node::Xor(l, r) => {
                // l <-> r = (l & r) | (!l & !r); l xor r = !(l <-> r).
                let equiv = matches!(a.node(f), Node::Equiv(..)) != neg;
                let (pl, nl) = (self.run(a, l, false), self.run(a, l, true));
                let (pr, nr) = (self.run(a, r, false), self.run(a, r, true));
                let (x, y) = if equiv {
                    (a.and2(pl, pr), a.and2(nl, nr))
                } else {
                    (a.and2(pl, nr), a.and2(nl, pr))
                };
                a.or2(x, y)
            }
            Node::Until(l, r) => {
                let (x, y) = (self.run(a, l, neg), self.run(a, r, neg));
                if neg { a.release(x, y) } else { a.until(x, y) }
            }
            Node::Release(l, r) => {
                let (x, y) = (self.run(a, l, neg), self.run(a, r, neg));
                if neg { a.until(x, y) } else { a.release(x, y) }
            }
            Node::WeakUntil(l, r) => {
                let (x, y) = (self.run(a, l, neg), self.run(a, r, neg));
                if neg {
                    a.strong_release(x, y)
                } else {
                    a.weak_until(x, y)
                }
            }
            Node::StrongRelease(l, r) => {
                let (x, y) = (self.run(a, l, neg), self.run(a, r, neg));
                if neg {
                    a.weak_until(x, y)
                } else {
                    a.strong_release(x, y)
                }
            }
        };
        self.memo.insert((f, neg), r);
        r
    }
}

/// Is `f` (in NNF) a literal: an atomic proposition or its negation?
pub fn is_literal(a: &Arena, f: Formula) -> bool {
    match a.node(f) {
        Node::Ap(_) => true,
        Node::Not(g) => matches!(a.node(*g), Node::Ap(_)),
        _ => false,
    }
}

/// Is `f` purely propositional (no temporal operator)?
pub fn is_boolean(a: &Arena, f: Formula) -> bool {
    match a.node(f) {
        Node::True | Node::False | Node::Ap(_) => true,
        Node::Not(g) => is_boolean(a, *g),
        Node::And(ch) | Node::Or(ch) => ch.iter().all(|&c| is_boolean(a, c)),
        Node::Xor(l, r) | Node::Equiv(l, r) | Node::Implies(l, r) => {
            is_boolean(a, *l) && is_boolean(a, *r)
        }
        _ => false,
    }
}

/// Is `f` an eventuality (`F g`-like: `f` holds on a word iff it holds on every
/// suffix-preserving prefix extension, i.e. `F f ≡ f`)? Syntactic check.
pub fn is_eventual(a: &Arena, f: Formula) -> bool {
    match a.node(f) {
        Node::Finally(_) => true,
        Node::Until(l, r) => matches!(a.node(*l), Node::True) || is_eventual(a, *r),
        Node::And(ch) | Node::Or(ch) => ch.iter().all(|&c| is_eventual(a, c)),
        Node::Globally(g) => is_eventual(a, *g),
        Node::Next(g) => is_eventual(a, *g),
        _ => false,
    }
}

/// Is `f` universal (`G f ≡ f`)? Syntactic check.
pub fn is_universal(a: &Arena, f: Formula) -> bool {
    match a.node(f) {
        Node::Globally(_) => true,
        Node::Release(l, r) => matches!(a.node(*l), Node::False) || is_universal(a, *r),
        Node::And(ch) | Node::Or(ch) => ch.iter().all(|&c| is_universal(a, c)),
        Node::Finally(g) => is_universal(a, *g),
        Node::Next(g) => is_universal(a, *g),
        _ => false,
    }
}

/// Is `f` suspendable: both eventual and universal (`G F b`, `F G b`, and
/// Boolean combinations of them)? Such a formula's truth does not depend on any
/// finite prefix, so it can be moved across `X`, `F` and `G`.
pub fn is_suspendable(a: &Arena, f: Formula) -> bool {
    is_eventual(a, f) && is_universal(a, f)
}

/// Simplifies an NNF formula to a fixpoint of the rules (at most 8 passes).
pub fn simplify(a: &mut Arena, f: Formula) -> Formula {
    simplify_with(a, f, true)
}

/// [`simplify`] for the states of a tableau with promises
/// (`automata::tgba::couvreur`): no operand is dropped because a *different*
/// operand implies it, unless the dropped conjunct is a syntactic safety
/// formula (it owes no promise). Such a drop can be circular otherwise — in
/// `F(p & F q) & F q`, dropping `F q` hands its promise to `F(p & F q)`, whose
/// next fulfilment owes a new `F q` that is dropped again, so q is never
/// required. Apart from safety conjuncts, only exact absorption (`a & (a | b) =
/// a`) and `F b & G F b = G F b` (both promise b) remain.
pub fn simplify_state(a: &mut Arena, f: Formula) -> Formula {
    simplify_with(a, f, false)
}

/// The drops allowed in tableau states: `c` is an operand of `d` (absorption),
/// or, in a conjunction, `c = F b` and `d = G F b`.
fn state_safe_drop(a: &Arena, strong: Formula, weak: Formula, is_and: bool) -> bool {
    let (outer, inner) = if is_and {
        (weak, strong)
    } else {
        (strong, weak)
    };
    let absorbed = match a.node(outer) {
        Node::Or(x) if is_and => x.contains(&inner),
        Node::And(x) if !is_and => x.contains(&inner),
        _ => false,
    };
    absorbed
        || (is_and
            && matches!((a.node(weak), a.node(strong)), (Node::Finally(b), Node::Globally(g))
                if matches!(a.node(*g), Node::Finally(b2) if b2 == b)))
}

fn simplify_with(a: &mut Arena, f: Formula, implications: bool) -> Formula {
    let mut cur = f;
    for _ in 0..8 {
        let mut s = Simplifier {
            memo: HashMap::default(),
            imp: Implications::new(),
            implications,
        };
        let next = s.run(a, cur);
        if next == cur {
            break;
        }
        cur = next;
    }
    cur
}

/// NNF, then [`simplify`].
pub fn normalize(a: &mut Arena, f: Formula) -> Formula {
    let n = nnf(a, f);
    simplify(a, n)
}

struct Simplifier {
    memo: HashMap<Formula, Formula>,
    imp: Implications,
    /// Drop operands implied by other operands (off for tableau states).
    implications: bool,
}

impl Simplifier {
    fn run(&mut self, a: &mut Arena, f: Formula) -> Formula {
        if let Some(&r) = self.memo.get(&f) {
            return r;
        }
        let r = match a.node(f).clone() {
            Node::True | Node::False | Node::Ap(_) | Node::Not(_) => f,
            Node::Next(g) => {
                let g = self.run(a, g);
                match a.node(g) {
                    // X true = true, X false = false (infinite words).
                    Node::True | Node::False => g,
                    // X s = s for a suspendable s (G F b, F G b).
                    _ if is_suspendable(a, g) => g,
                    _ => a.next(g),
                }
            }
            Node::Finally(g) => {
                let g = self.run(a, g);
                self.finally(a, g)
            }
            Node::Globally(g) => {
                let g = self.run(a, g);
                self.globally(a, g)
            }
            Node::And(ch) => {
                let parts: Vec<Formula> = ch.iter().map(|&c| self.run(a, c)).collect();
                self.junction(a, parts, true)
            }
            Node::Or(ch) => {
                let parts: Vec<Formula> = ch.iter().map(|&c| self.run(a, c)).collect();
                self.junction(a, parts, false)
            }
            Node::Until(l, r) => {
                let (l, r) = (self.run(a, l), self.run(a, r));
                match (a.node(l).clone(), a.node(r).clone()) {
                    // 1 U r = F r
                    (Node::True, _) => self.finally(a, r),
                    // X l U X r = X(l U r)
                    (Node::Next(x), Node::Next(y)) => {
                        let u = a.until(x, y);
                        a.next(u)
                    }
                    // l U F r = F r ; l U (eventual r) = r
                    _ if is_eventual(a, r) => r,
                    _ => a.until(l, r),
                }
            }
            Node::WeakUntil(l, r) => {
                let (l, r) = (self.run(a, l), self.run(a, r));
                match (a.node(l).clone(), a.node(r).clone()) {
                    // l W 0 = G l
                    (_, Node::False) => self.globally(a, l),
                    (Node::Next(x), Node::Next(y)) => {
                        let w = a.weak_until(x, y);
                        a.next(w)
                    }
                    // l W (universal r) ... keep; (universal l) W r = l | r
                    _ if is_universal(a, l) => a.or2(l, r),
                    _ => a.weak_until(l, r),
                }
            }
            Node::Release(l, r) => {
                let (l, r) = (self.run(a, l), self.run(a, r));
                match (a.node(l).clone(), a.node(r).clone()) {
                    // 0 R r = G r
                    (Node::False, _) => self.globally(a, r),
                    (Node::Next(x), Node::Next(y)) => {
                        let v = a.release(x, y);
                        a.next(v)
                    }
                    // l R (universal r) = r
                    _ if is_universal(a, r) => r,
                    _ => a.release(l, r),
                }
            }
            Node::StrongRelease(l, r) => {
                let (l, r) = (self.run(a, l), self.run(a, r));
                match (a.node(l).clone(), a.node(r).clone()) {
                    // l M 1 = F l
                    (_, Node::True) => self.finally(a, l),
                    (Node::Next(x), Node::Next(y)) => {
                        let m = a.strong_release(x, y);
                        a.next(m)
                    }
                    // (eventual l) M r = l & r
                    _ if is_eventual(a, l) => a.and2(l, r),
                    _ => a.strong_release(l, r),
                }
            }
            // Not in NNF: leave to the caller's nnf.
            Node::Xor(..) | Node::Equiv(..) | Node::Implies(..) => f,
        };
        self.memo.insert(f, r);
        r
    }

    /// `F g` for a simplified `g`.
    fn finally(&mut self, a: &mut Arena, g: Formula) -> Formula {
        match a.node(g).clone() {
            // F of an eventuality is itself: F F g = F g, F(l U r) … see below.
            _ if is_eventual(a, g) => g,
            // F X g = X F g
            Node::Next(x) => {
                let fx = self.finally(a, x);
                a.next(fx)
            }
            // F(l U r) = F r ; F(l M r) = F(l & r)
            Node::Until(_, r) => self.finally(a, r),
            Node::StrongRelease(l, r) => {
                let c = a.and2(l, r);
                self.finally(a, c)
            }
            // F(a | F b) = F(a | b); F(a | s) = F a | s and F(a & s) = F a & s for
            // a suspendable s (eventual and universal: G F b, F G b), as Babiak et
            // al. (SPIN 2013) suspend them.
            Node::Or(ch) => {
                let (susp, rest): (Vec<Formula>, Vec<Formula>) =
                    ch.iter().partition(|&&c| is_suspendable(a, c));
                let rest: Vec<Formula> = rest
                    .into_iter()
                    .map(|c| match a.node(c) {
                        Node::Finally(x) => *x,
                        _ => c,
                    })
                    .collect();
                if susp.is_empty()
                    && rest.len() == ch.len()
                    && rest.iter().zip(ch.iter()).all(|(x, y)| x == y)
                {
                    return a.finally(g);
                }
                let inner = a.or(rest);
                let inner = self.run(a, inner);
                let mut parts = susp;
                parts.push(self.finally(a, inner));
                self.junction(a, parts, false)
            }
            Node::And(ch) => {
                let (susp, rest): (Vec<Formula>, Vec<Formula>) =
                    ch.iter().partition(|&&c| is_suspendable(a, c));
                if susp.is_empty() {
                    return a.finally(g);
                }
                let inner = a.and(rest);
                let mut parts = susp;
                parts.push(self.finally(a, inner));
                self.junction(a, parts, true)
            }
            // F G F g = G F g (G F g is eventual and universal)
            Node::Globally(x) if is_eventual(a, x) => g,
            _ => a.finally(g),
        }
    }

    /// `G g` for a simplified `g`.
    fn globally(&mut self, a: &mut Arena, g: Formula) -> Formula {
        match a.node(g).clone() {
            _ if is_universal(a, g) => g,
            // G X g = X G g
            Node::Next(x) => {
                let gx = self.globally(a, x);
                a.next(gx)
            }
            // G(l R r) = G r ; G(l W r) = G(l | r)
            Node::Release(_, r) => self.globally(a, r),
            Node::WeakUntil(l, r) => {
                let c = a.or2(l, r);
                self.globally(a, c)
            }
            // G(a & G b) = G(a & b); operands whose G is suspendable (F b, X F b:
            // G F b) come out: G(a & c) = G a & G c; G(a | s) = G a | s.
            Node::And(ch) => {
                let mut out_parts: Vec<Formula> = Vec::new();
                let mut rest: Vec<Formula> = Vec::new();
                for &c in ch.iter() {
                    let gc = a.globally(c);
                    let gc = self.run(a, gc);
                    if is_suspendable(a, gc) {
                        out_parts.push(gc);
                    } else {
                        rest.push(match a.node(c) {
                            Node::Globally(x) => *x,
                            _ => c,
                        });
                    }
                }
                if out_parts.is_empty() && rest.iter().zip(ch.iter()).all(|(x, y)| x == y) {
                    return a.globally(g);
                }
                if !rest.is_empty() {
                    let inner = a.and(rest);
                    let inner = self.run(a, inner);
                    out_parts.push(self.globally(a, inner));
                }
                self.junction(a, out_parts, true)
            }
            Node::Or(ch) => {
                let (susp, rest): (Vec<Formula>, Vec<Formula>) =
                    ch.iter().partition(|&&c| is_suspendable(a, c));
                if susp.is_empty() {
                    return a.globally(g);
                }
                let inner = a.or(rest);
                let mut parts = susp;
                parts.push(self.globally(a, inner));
                self.junction(a, parts, false)
            }
            // G F G g = F G g
            Node::Finally(x) if is_universal(a, x) => g,
            _ => a.globally(g),
        }
    }

    /// Merges the operands `F x` (in a disjunction) or `G x` (in a conjunction)
    /// into one, and likewise `G F x` (disjunction) or `F G x` (conjunction).
    fn merge_unary(&mut self, a: &mut Arena, ops: Vec<Formula>, is_and: bool) -> Vec<Formula> {
        let mut simple: Vec<Formula> = Vec::new();
        let mut nested: Vec<Formula> = Vec::new();
        let mut rest: Vec<Formula> = Vec::new();
        for c in ops {
            match (a.node(c).clone(), is_and) {
                (Node::Globally(x), true) => match a.node(x).clone() {
                    Node::Finally(_) => rest.push(c),
                    _ => simple.push(x),
                },
                (Node::Finally(x), true) => match a.node(x).clone() {
                    Node::Globally(y) => nested.push(y),
                    _ => rest.push(c),
                },
                (Node::Finally(x), false) => match a.node(x).clone() {
                    Node::Globally(_) => rest.push(c),
                    _ => simple.push(x),
                },
                (Node::Globally(x), false) => match a.node(x).clone() {
                    Node::Finally(y) => nested.push(y),
                    _ => rest.push(c),
                },
                _ => rest.push(c),
            }
        }
        let join = |a: &mut Arena, xs: Vec<Formula>| if is_and { a.and(xs) } else { a.or(xs) };
        if simple.len() >= 2 {
            let j = join(a, simple);
            let j = self.run(a, j);
            rest.push(if is_and {
                self.globally(a, j)
            } else {
                self.finally(a, j)
            });
        } else if let Some(&x) = simple.first() {
            rest.push(if is_and { a.globally(x) } else { a.finally(x) });
        }
        if nested.len() >= 2 {
            let j = join(a, nested);
            let j = self.run(a, j);
            let inner = if is_and {
                self.globally(a, j)
            } else {
                self.finally(a, j)
            };
            rest.push(if is_and {
                self.finally(a, inner)
            } else {
                self.globally(a, inner)
            });
        } else if let Some(&y) = nested.first() {
            let inner = if is_and { a.globally(y) } else { a.finally(y) };
            rest.push(if is_and {
                a.finally(inner)
            } else {
                a.globally(inner)
            });
        }
        rest
    }

    /// n-ary `&` (`is_and`) or `|` of simplified parts: complementary operands,
    /// absorption, and `X a & X b = X(a & b)`.
    fn junction(&mut self, a: &mut Arena, parts: Vec<Formula>, is_and: bool) -> Formula {
        let f = if is_and { a.and(parts) } else { a.or(parts) };
        let ch: Vec<Formula> = match a.node(f) {
            Node::And(ch) if is_and => ch.to_vec(),
            Node::Or(ch) if !is_and => ch.to_vec(),
            _ => return f,
        };
        // f & !f = 0, f | !f = 1 (on the NNF negation).
        for &c in &ch {
            let n = nnf_not(a, c);
            if ch.contains(&n) {
                return a.constant(!is_and);
            }
        }
        // Implied operands (this subsumes absorption, a & (a | b) = a): in a
        // conjunction drop c when another operand implies it; in a disjunction
        // drop c when it implies another operand. Of two equivalent operands the
        // later one goes. For tableau states only the safe special cases apply
        // (see `simplify_state`).
        let mut kept: Vec<Formula> = Vec::with_capacity(ch.len());
        for (i, &c) in ch.iter().enumerate() {
            let redundant = ch.iter().enumerate().any(|(j, &d)| {
                if i == j {
                    return false;
                }
                let (strong, weak) = if is_and { (d, c) } else { (c, d) };
                // A safety conjunct owes no promise: implied, it may go.
                let safety_conjunct = is_and && a.flags(weak).safety;
                if !self.implications && !safety_conjunct {
                    return state_safe_drop(a, strong, weak, is_and);
                }
                if !self.imp.implies(a, strong, weak) {
                    return false;
                }
                // Equivalent: keep the first of the two.
                let back = self.imp.implies(a, weak, strong);
                !back || j < i
            });
            if !redundant {
                kept.push(c);
            }
        }
        let kept = self.merge_unary(a, kept, is_and);
        // X a & X b = X(a & b) ; X a | X b = X(a | b).
        let (nexts, rest): (Vec<Formula>, Vec<Formula>) = kept
            .into_iter()
            .partition(|&c| matches!(a.node(c), Node::Next(_)));
        let mut out = rest;
        if nexts.len() >= 2 {
            let inner: Vec<Formula> = nexts
                .iter()
                .map(|&c| match a.node(c) {
                    Node::Next(x) => *x,
                    _ => c,
                })
                .collect();
            let j = self.junction(a, inner, is_and);
            out.push(a.next(j));
        } else {
            out.extend(nexts);
        }
        if is_and { a.and(out) } else { a.or(out) }
    }
}
