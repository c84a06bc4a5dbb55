//! An evaluator of LTL on ultimately periodic words u·v^ω, written from the
//! semantics and independent of every automaton construction: the oracle the
//! translation is tested against.
//!
//! A lasso with prefix `u` (length m ≥ 0) and cycle `v` (length n ≥ 1) has
//! positions 0..m+n−1; the successor of m+n−1 is m. Each subformula gets one
//! truth value per position, bottom-up. `X f` reads f at the successor. The
//! until family are fixpoints of `v(i) = r(i) ∨ (l(i) ∧ v(next i))` (U, W) and
//! `v(i) = r(i) ∧ (l(i) ∨ v(next i))` (R, M); U, M and F are least fixpoints
//! (iterate from all false), W, R and G greatest (from all true). Each fixpoint
//! is reached in at most m+n+1 rounds.
//!
//! Cost: O(|φ| · (m+n)²) in the worst case.

use std::collections::HashMap;

use super::{Arena, Formula, Node};

/// A letter: bit `i` is the atomic proposition `Ap(i)` of the arena.
pub type Letter = u64;

/// Does the lasso `prefix · cycle^ω` satisfy `f`? `cycle` must not be empty.
pub fn holds(arena: &Arena, f: Formula, prefix: &[Letter], cycle: &[Letter]) -> bool {
    assert!(!cycle.is_empty(), "a lasso needs a non-empty cycle");
    let mut ev = Evaluator {
        arena,
        word: prefix.iter().chain(cycle).copied().collect(),
        loop_start: prefix.len(),
        memo: HashMap::new(),
    };
    ev.values(f)[0]
}

struct Evaluator<'a> {
    arena: &'a Arena,
    word: Vec<Letter>,
    loop_start: usize,
    memo: HashMap<Formula, Vec<bool>>,
}

impl Evaluator<'_> {
    fn next(&self, i: usize) -> usize {
        if i + 1 == self.word.len() {
            self.loop_start
        } else {
            i + 1
        }
    }

    fn values(&mut self, f: Formula) -> Vec<bool> {
        if let Some(v) = self.memo.get(&f) {
            return v.clone();
        }
        let len = self.word.len();
        let out: Vec<bool> = match self.arena.node(f).clone() {
            Node::True => vec![true; len],
            Node::False => vec![false; len],
            Node::Ap(a) => self.word.iter().map(|l| l >> a.0 & 1 == 1).collect(),
            Node::Not(g) => self.values(g).iter().map(|b| !b).collect(),
            Node::Next(g) => {
                let v = self.values(g);
                (0..len).map(|i| v[self.next(i)]).collect()
            }
            Node::And(ch) => {
                let mut acc = vec![true; len];
                for c in ch.iter() {
                    let v = self.values(*c);
                    acc.iter_mut().zip(v).for_each(|(a, b)| *a &= b);
                }
                acc
            }
            Node::Or(ch) => {
                let mut acc = vec![false; len];
                for c in ch.iter() {
                    let v = self.values(*c);
                    acc.iter_mut().zip(v).for_each(|(a, b)| *a |= b);
                }
                acc
            }
            Node::Xor(a, b) => {
                let (x, y) = (self.values(a), self.values(b));
                x.iter().zip(&y).map(|(p, q)| p != q).collect()
            }
            Node::Equiv(a, b) => {
                let (x, y) = (self.values(a), self.values(b));
                x.iter().zip(&y).map(|(p, q)| p == q).collect()
            }
            Node::Implies(a, b) => {
                let (x, y) = (self.values(a), self.values(b));
                x.iter().zip(&y).map(|(p, q)| !p || *q).collect()
            }
            Node::Finally(g) => {
                let r = self.values(g);
                self.fixpoint(&vec![true; len], &r, true, false)
            }
            Node::Globally(g) => {
                let r = self.values(g);
                self.fixpoint(&vec![false; len], &r, false, true)
            }
            Node::Until(a, b) => {
                let (l, r) = (self.values(a), self.values(b));
                self.fixpoint(&l, &r, true, false)
            }
            Node::WeakUntil(a, b) => {
                let (l, r) = (self.values(a), self.values(b));
                self.fixpoint(&l, &r, true, true)
            }
            Node::Release(a, b) => {
                let (l, r) = (self.values(a), self.values(b));
                self.fixpoint(&l, &r, false, true)
            }
            Node::StrongRelease(a, b) => {
                let (l, r) = (self.values(a), self.values(b));
                self.fixpoint(&l, &r, false, false)
            }
        };
        self.memo.insert(f, out.clone());
        out
    }

    /// The fixpoint of `v(i) = r(i) ∨ (l(i) ∧ v(next i))` (`until_like`) or
    /// `v(i) = r(i) ∧ (l(i) ∨ v(next i))`, from all `start`.
    fn fixpoint(&self, l: &[bool], r: &[bool], until_like: bool, start: bool) -> Vec<bool> {
        let len = self.word.len();
        let mut v = vec![start; len];
        for _ in 0..=len + 1 {
            let mut changed = false;
            for i in (0..len).rev() {
                let nv = v[self.next(i)];
                let x = if until_like {
                    r[i] || (l[i] && nv)
                } else {
                    r[i] && (l[i] || nv)
                };
                if x != v[i] {
                    v[i] = x;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textbook_words() {
        let mut a = Arena::new();
        let p = a.ap("p");
        let q = a.ap("q");
        let fp = a.finally(p);
        let gfp = a.globally(fp);
        let gp = a.globally(p);
        let fgp = a.finally(gp);
        let u = a.until(p, q);
        let (pp, qq, none) = (0b01, 0b10, 0b00);
        // (∅ p)^ω: GF p but not FG p.
        assert!(holds(&a, gfp, &[], &[none, pp]));
        assert!(!holds(&a, fgp, &[], &[none, pp]));
        // ∅ ∅ p^ω: FG p.
        assert!(holds(&a, fgp, &[none, none], &[pp]));
        // p p q ∅^ω: p U q; p ∅ q: not.
        assert!(holds(&a, u, &[pp, pp, qq], &[none]));
        assert!(!holds(&a, u, &[pp, none, qq], &[none]));
        // p^ω: not p U q (q never comes), but p W q.
        assert!(!holds(&a, u, &[], &[pp]));
        let w = a.weak_until(p, q);
        assert!(holds(&a, w, &[], &[pp]));
        // X reads the successor, which wraps to the loop start.
        let xp = a.next(p);
        assert!(holds(&a, xp, &[none], &[pp]));
        let xxp = a.next(xp);
        assert!(!holds(&a, xxp, &[none], &[pp, none]));
    }

    #[test]
    fn release_and_strong_release() {
        let mut a = Arena::new();
        let p = a.ap("p");
        let q = a.ap("q");
        let r = a.release(p, q);
        let m = a.strong_release(p, q);
        // q^ω: p R q (q forever) but not p M q (p never).
        assert!(holds(&a, r, &[], &[0b10]));
        assert!(!holds(&a, m, &[], &[0b10]));
        // q, pq, ∅^ω: both.
        assert!(holds(&a, m, &[0b10, 0b11], &[0]));
        // q, p (without q), ...: p must come with q.
        assert!(!holds(&a, r, &[0b10, 0b01], &[0]));
    }
}
