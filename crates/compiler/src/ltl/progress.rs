//! Formula progression: what remains of a formula after reading one letter
//! (Bacchus & Kabanza, "Using temporal logics to express search control
//! knowledge for planning", AIJ 2000). Used to explain an automaton state by its
//! residual obligation: the progression of the spec along a word reaching it.
//!
//! `prog(f, σ)` holds on w iff f holds on σ·w:
//! `prog(p) = [p ∈ σ]`, `prog(X f) = f`, `prog(F f) = prog(f) | F f`,
//! `prog(G f) = prog(f) & G f`, `prog(f U g) = prog(g) | (prog(f) & f U g)`,
//! `prog(f W g)` likewise with W, `prog(f R g) = prog(g) & (prog(f) | f R g)`,
//! `prog(f M g)` likewise with M; Boolean operators pointwise. The input must be
//! in NNF; the result is simplified.

use super::normalize::simplify;
use super::{Arena, Formula, Node};

/// What remains of the NNF formula `f` after the letter (bit i = `Ap(i)`).
pub fn progress(a: &mut Arena, f: Formula, letter: u64) -> Formula {
    let r = prog(a, f, letter);
    simplify(a, r)
}

/// Progression along a finite word.
pub fn progress_word(a: &mut Arena, mut f: Formula, word: &[u64]) -> Formula {
    for &l in word {
        f = progress(a, f, l);
    }
    f
}

fn prog(a: &mut Arena, f: Formula, letter: u64) -> Formula {
    match a.node(f).clone() {
        Node::True | Node::False => f,
        Node::Ap(p) => a.constant(letter >> p.0 & 1 == 1),
        Node::Not(g) => {
            let x = prog(a, g, letter);
            a.not(x)
        }
        Node::Next(g) => g,
        Node::Finally(g) => {
            let x = prog(a, g, letter);
            a.or2(x, f)
        }
        Node::Globally(g) => {
            let x = prog(a, g, letter);
            a.and2(x, f)
        }
        Node::And(ch) => {
            let parts: Vec<Formula> = ch.iter().map(|&c| prog(a, c, letter)).collect();
            a.and(parts)
        }
        Node::Or(ch) => {
            let parts: Vec<Formula> = ch.iter().map(|&c| prog(a, c, letter)).collect();
            a.or(parts)
        }
        Node::Until(l, r) | Node::WeakUntil(l, r) => {
            let (pl, pr) = (prog(a, l, letter), prog(a, r, letter));
            let stay = a.and2(pl, f);
            a.or2(pr, stay)
        }
        Node::Release(l, r) | Node::StrongRelease(l, r) => {
            let (pl, pr) = (prog(a, l, letter), prog(a, r, letter));
            let go = a.or2(pl, f);
            a.and2(pr, go)
        }
        Node::Xor(x, y) => {
            let (px, py) = (prog(a, x, letter), prog(a, y, letter));
            a.xor(px, py)
        }
        Node::Equiv(x, y) => {
            let (px, py) = (prog(a, x, letter), prog(a, y, letter));
            a.equiv(px, py)
        }
        Node::Implies(x, y) => {
            let (px, py) = (prog(a, x, letter), prog(a, y, letter));
            a.implies(px, py)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::eval::holds;

    #[test]
    fn progression_matches_the_semantics() {
        let mut a = Arena::new();
        let p = a.ap("p");
        let q = a.ap("q");
        let fq = a.finally(q);
        let pxfq = a.and2(p, fq);
        let xs = a.next(fq);
        let chain = a.and2(p, xs);
        let f = a.finally(chain);
        let gf = a.globally(f);
        for formula in [pxfq, f, gf] {
            for letter in 0..4u64 {
                let r = progress(&mut a, formula, letter);
                for cyc in [[0u64], [1], [2], [3]] {
                    for pre in [&[][..], &[1u64][..], &[2, 1][..]] {
                        let mut w = vec![letter];
                        w.extend_from_slice(pre);
                        assert_eq!(holds(&a, formula, &w, &cyc), holds(&a, r, pre, &cyc));
                    }
                }
            }
        }
    }
}
