//! Syntactic implication between NNF formulas: a sound, incomplete test of
//! `f ⇒ g`, after Somenzi & Bloem ("Efficient Büchi automata from LTL
//! formulae", CAV 2000) as Spot uses it to simplify `&` and `|`.
//!
//! `implies(f, g)` true means every word satisfying f satisfies g. The rules
//! (each sound on infinite words):
//! - `f ⇒ f`, `f ⇒ 1`, `0 ⇒ g`;
//! - `f ⇒ g1 ∧ g2` iff both; `f ⇒ g1 ∨ g2` if one; `f1 ∨ f2 ⇒ g` iff both;
//!   `f1 ∧ f2 ⇒ g` if one;
//! - `f ⇒ F g` if `f ⇒ g`; `F f ⇒ F g` if `f ⇒ g`; `G f ⇒ g` if `f ⇒ g`;
//!   `a U b ⇒ F g` if `b ⇒ g`; `a M b ⇒ F g` if `a ⇒ g`;
//!   `G f ⇒ G g` if `f ⇒ g`; `X f ⇒ X g` if `f ⇒ g`; `G f ⇒ X g` if `G f ⇒ g`;
//!   a universal f (`G f ≡ f`) implies `G g` if `f ⇒ g`; `F f` implies an
//!   eventual g (`F g ≡ g`) if `f ⇒ g`;
//! - `f ⇒ a U b` if `f ⇒ b`; `a U b ⇒ g` if `a ⇒ g` and `b ⇒ g`; `a U b ⇒ c U d`
//!   if `a ⇒ c` and `b ⇒ d`; the same for W (`f ⇒ a W b` also if `f ⇒ G a`);
//! - `a R b ⇒ g` if `b ⇒ g`; `f ⇒ a R b` if `f ⇒ a` and `f ⇒ b`, or `f ⇒ G b`;
//!   the same for M (`a M b ⇒ g` if `b ⇒ g`; `f ⇒ a M b` if `f ⇒ a ∧ b`).
//!
//! Cost: memoized on pairs; each pair is decided from its operands' pairs.

use rustc_hash::FxHashMap as HashMap;

use super::normalize::{is_eventual, is_universal};
use super::{Arena, Formula, Node};

#[derive(Default)]
pub struct Implications {
    memo: HashMap<(Formula, Formula), bool>,
}

impl Implications {
    pub fn new() -> Implications {
        Implications::default()
    }

    /// Is `f ⇒ g` provable by the syntactic rules?
    pub fn implies(&mut self, a: &Arena, f: Formula, g: Formula) -> bool {
        if f == g {
            return true;
        }
        if let Some(&r) = self.memo.get(&(f, g)) {
            return r;
        }
        // Provisional false breaks cycles (none are expected: operands shrink).
        self.memo.insert((f, g), false);
        let r = self.compute(a, f, g);
        self.memo.insert((f, g), r);
        r
    }

    fn compute(&mut self, a: &Arena, f: Formula, g: Formula) -> bool {
        let (nf, ng) = (a.node(f).clone(), a.node(g).clone());
        if matches!(ng, Node::True) || matches!(nf, Node::False) {
            return true;
        }
        // Decompose the right side's conjunctions first, the left side's
        // disjunctions next.
        if let Node::And(ch) = &ng {
            return ch.iter().all(|&c| self.implies(a, f, c));
        }
        if let Node::Or(ch) = &nf {
            return ch.iter().all(|&c| self.implies(a, c, g));
        }
        if let Node::Or(ch) = &ng
            && ch.iter().any(|&c| self.implies(a, f, c))
        {
            return true;
        }
        if let Node::And(ch) = &nf
            && ch.iter().any(|&c| self.implies(a, c, g))
        {
            return true;
        }
        match (&nf, &ng) {
            (_, Node::Finally(y)) if self.implies(a, f, *y) => return true,
            (Node::Finally(x), Node::Finally(y)) if self.implies(a, *x, *y) => return true,
            (Node::Globally(x), _) if self.implies(a, *x, g) => return true,
            (Node::Globally(x), Node::Globally(y)) if self.implies(a, *x, *y) => return true,
            // A universal f implies G y when it implies y (it holds everywhere);
            // F x implies an eventual g when x does.
            (_, Node::Globally(y)) if is_universal(a, f) && self.implies(a, f, *y) => return true,
            (Node::Finally(x), _) if is_eventual(a, g) && self.implies(a, *x, g) => return true,
            (Node::Next(x), Node::Next(y)) if self.implies(a, *x, *y) => return true,
            (Node::Globally(_), Node::Next(y)) if self.implies(a, f, *y) => return true,
            // a U b ⇒ F b ; a M b ⇒ F a (both are strong).
            (Node::Until(_, b), Node::Finally(y)) if self.implies(a, *b, *y) => return true,
            (Node::StrongRelease(x, _), Node::Finally(y)) if self.implies(a, *x, *y) => {
                return true;
            }
            _ => {}
        }
        match ng {
            Node::Until(_, b) if self.implies(a, f, b) => return true,
            Node::WeakUntil(x, b) => {
                if self.implies(a, f, b) {
                    return true;
                }
                let gx_holds = matches!(nf, Node::Globally(y) if self.implies(a, y, x));
                if gx_holds {
                    return true;
                }
            }
            Node::Release(x, b) => {
                if self.implies(a, f, x) && self.implies(a, f, b) {
                    return true;
                }
                if matches!(nf, Node::Globally(y) if self.implies(a, y, b)) {
                    return true;
                }
            }
            Node::StrongRelease(x, b) if self.implies(a, f, x) && self.implies(a, f, b) => {
                return true;
            }
            _ => {}
        }
        match nf {
            Node::Until(x, b) | Node::WeakUntil(x, b) => {
                if self.implies(a, x, g) && self.implies(a, b, g) {
                    return true;
                }
                match ng {
                    Node::Until(c, d) if matches!(nf, Node::Until(..)) => {
                        self.implies(a, x, c) && self.implies(a, b, d)
                    }
                    Node::WeakUntil(c, d) => self.implies(a, x, c) && self.implies(a, b, d),
                    _ => false,
                }
            }
            Node::Release(_, b) | Node::StrongRelease(_, b) => {
                if self.implies(a, b, g) {
                    return true;
                }
                match (nf, ng) {
                    (Node::Release(x, b), Node::Release(c, d))
                    | (Node::StrongRelease(x, b), Node::StrongRelease(c, d)) => {
                        self.implies(a, x, c) && self.implies(a, b, d)
                    }
                    (Node::StrongRelease(x, b), Node::Release(c, d)) => {
                        self.implies(a, x, c) && self.implies(a, b, d)
                    }
                    _ => false,
                }
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basic_implications() {
        let mut a = Arena::new();
        let p = a.ap("p");
        let q = a.ap("q");
        let fp = a.finally(p);
        let gfp = a.globally(fp);
        let gp = a.globally(p);
        let pq = a.and2(p, q);
        let fpq = a.finally(pq);
        let u = a.until(q, p);
        let mut imp = Implications::new();
        assert!(imp.implies(&a, gfp, fp));
        assert!(!imp.implies(&a, fp, gfp));
        assert!(imp.implies(&a, gp, fp));
        assert!(imp.implies(&a, gp, p));
        assert!(imp.implies(&a, fpq, fp));
        assert!(imp.implies(&a, p, u));
        assert!(imp.implies(&a, u, fp));
        assert!(!imp.implies(&a, fp, u));
    }
}
