//! LTL to TGBA through a very weak alternating automaton: Gastin & Oddoux, "Fast
//! LTL to Büchi automata translation", CAV 2001.
//!
//! Input: a formula in NNF (`ltl::normalize`). The VWAA's states are the
//! formula's literals and temporal subformulas; a transition is a pair (letters,
//! conjunction of VWAA states). `⟦f⟧` is the set of conjunctions for f (`f ∧ g`
//! pairwise unions, `f ∨ g` union, anything else `{{f}}`), and
//!
//! ```text
//! δ(ℓ) = {(letters of ℓ, ∅)}            δ(X f) = {(Σ, e) : e ∈ ⟦f⟧}
//! δ(f ∧ g) = δ(f) ⊗ δ(g)                δ(f ∨ g) = δ(f) ∪ δ(g)
//! δ(f U g) = δ(f W g) = δ(g) ∪ (δ(f) ⊗ {(Σ, {self})})
//! δ(f R g) = δ(f M g) = δ(g) ⊗ (δ(f) ∪ {(Σ, {self})})
//! F g = 1 U g,  G f = 0 R f;   U, M, F are final (a run may not stay in them)
//! ```
//!
//! TGBA states are sets of VWAA states; the transitions of S are ⊗ over s ∈ S of
//! δ(s); one acceptance set T_u per final u: (S, α, S') ∈ T_u iff u ∉ S', or some
//! (β, e) ∈ δ(u) has α ⊆ β, u ∉ e, e ⊆ S'. Transitions dominated by another (more
//! letters, smaller target, more marks) are dropped, as GO do.
//!
//! Cost: exponential in the number of temporal subformulas in the worst case;
//! bounded by `max_states`.

use rustc_hash::FxHashMap as HashMap;

use super::{Edge, Tgba};
use crate::automata::letters::LetterSet;
use crate::ltl::{Ap, Arena, Formula, Node};

/// A conjunction of VWAA states (sorted, no duplicates).
type Conj = Vec<Formula>;

/// A VWAA transition.
type Trans = (LetterSet, Conj);

pub use crate::automata::TooLarge;

/// Builds the TGBA of the NNF formula `f`, with letter bit `i` = `aps[i]`.
pub fn translate(
    arena: &Arena,
    f: Formula,
    aps: &[Ap],
    max_states: usize,
) -> Result<Tgba, TooLarge> {
    let mut go = Go {
        arena,
        bit: aps
            .iter()
            .enumerate()
            .map(|(i, &a)| (a, i as u32))
            .collect(),
        n: 1 << aps.len(),
        delta: HashMap::default(),
        conj: HashMap::default(),
    };
    go.build(f, max_states)
}

struct Go<'a> {
    arena: &'a Arena,
    bit: HashMap<Ap, u32>,
    n: usize,
    delta: HashMap<Formula, Vec<Trans>>,
    conj: HashMap<Formula, Vec<Conj>>,
}

fn union(a: &Conj, b: &Conj) -> Conj {
    let mut u: Conj = a.iter().chain(b).copied().collect();
    u.sort_unstable();
    u.dedup();
    u
}

fn is_subset(a: &Conj, b: &Conj) -> bool {
    a.iter().all(|x| b.binary_search(x).is_ok())
}

/// Merges transitions with the same conjunction and drops dominated ones.
fn simplify(ts: Vec<Trans>) -> Vec<Trans> {
    let mut by_conj: Vec<Trans> = Vec::with_capacity(ts.len());
    for (l, c) in ts {
        if l.is_empty() {
            continue;
        }
        if let Some(x) = by_conj.iter_mut().find(|(_, c2)| *c2 == c) {
            x.0.or_assign(&l);
        } else {
            by_conj.push((l, c));
        }
    }
    let keep: Vec<bool> = (0..by_conj.len())
        .map(|i| {
            let (li, ci) = &by_conj[i];
            !by_conj.iter().enumerate().any(|(j, (lj, cj))| {
                j != i && li.is_subset(lj) && is_subset(cj, ci) && (cj != ci || lj != li || j < i)
            })
        })
        .collect();
    by_conj
        .into_iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|(t, _)| t)
        .collect()
}

/// δ-level product (VWAA transitions of a conjunction): merged and simplified.
fn product(a: &[Trans], b: &[Trans]) -> Vec<Trans> {
    simplify(product_raw(a, b))
}

/// The plain product. At the TGBA level transitions must not be merged before
/// their marks are computed: a mark depends on which VWAA transition of each
/// final state was chosen, and merging two choices would lose it.
fn product_raw(a: &[Trans], b: &[Trans]) -> Vec<Trans> {
    let mut out = Vec::with_capacity(a.len() * b.len());
    for (la, ca) in a {
        for (lb, cb) in b {
            let l = la.and(lb);
            if !l.is_empty() {
                out.push((l, union(ca, cb)));
            }
        }
    }
    out
}

impl Go<'_> {
    fn full(&self) -> LetterSet {
        LetterSet::full(self.n)
    }

    fn is_final(&self, f: Formula) -> bool {
        matches!(
            self.arena.node(f),
            Node::Until(..) | Node::StrongRelease(..) | Node::Finally(_)
        )
    }

    /// ⟦f⟧
    fn conjs(&mut self, f: Formula) -> Vec<Conj> {
        if let Some(c) = self.conj.get(&f) {
            return c.clone();
        }
        let out = match self.arena.node(f).clone() {
            Node::True => vec![Vec::new()],
            Node::False => Vec::new(),
            Node::And(ch) => {
                let mut acc: Vec<Conj> = vec![Vec::new()];
                for c in ch.iter() {
                    let cs = self.conjs(*c);
                    let mut next = Vec::new();
                    for a in &acc {
                        for b in &cs {
                            next.push(union(a, b));
                        }
                    }
                    next.sort();
                    next.dedup();
                    acc = next;
                }
                acc
            }
            Node::Or(ch) => {
                let mut acc: Vec<Conj> = Vec::new();
                for c in ch.iter() {
                    acc.extend(self.conjs(*c));
                }
                acc.sort();
                acc.dedup();
                acc
            }
            _ => vec![vec![f]],
        };
        self.conj.insert(f, out.clone());
        out
    }

    /// δ(f)
    fn delta(&mut self, f: Formula) -> Vec<Trans> {
        if let Some(d) = self.delta.get(&f) {
            return d.clone();
        }
        let out: Vec<Trans> = match self.arena.node(f).clone() {
            Node::True => vec![(self.full(), Vec::new())],
            Node::False => Vec::new(),
            Node::Ap(a) => vec![(LetterSet::literal(self.n, self.bit[&a], true), Vec::new())],
            Node::Not(g) => match self.arena.node(g) {
                Node::Ap(a) => vec![(LetterSet::literal(self.n, self.bit[a], false), Vec::new())],
                _ => panic!("translate needs a formula in negation normal form"),
            },
            Node::And(ch) => {
                let mut acc = vec![(self.full(), Vec::new())];
                for c in ch.iter() {
                    let d = self.delta(*c);
                    acc = product(&acc, &d);
                }
                acc
            }
            Node::Or(ch) => {
                let mut acc = Vec::new();
                for c in ch.iter() {
                    acc.extend(self.delta(*c));
                }
                simplify(acc)
            }
            Node::Next(g) => {
                let full = self.full();
                self.conjs(g)
                    .into_iter()
                    .map(|e| (full.clone(), e))
                    .collect()
            }
            Node::Until(l, r) | Node::WeakUntil(l, r) => {
                let dl = self.delta(l);
                let mut out = self.delta(r);
                out.extend(product(&dl, &[(self.full(), vec![f])]));
                simplify(out)
            }
            Node::Release(l, r) | Node::StrongRelease(l, r) => {
                let mut dl = self.delta(l);
                dl.push((self.full(), vec![f]));
                let dr = self.delta(r);
                product(&dr, &simplify(dl))
            }
            Node::Finally(g) => {
                let mut out = self.delta(g);
                out.push((self.full(), vec![f]));
                simplify(out)
            }
            Node::Globally(g) => {
                let dg = self.delta(g);
                product(&dg, &[(self.full(), vec![f])])
            }
            Node::Xor(..) | Node::Equiv(..) | Node::Implies(..) => {
                panic!("translate needs a formula in negation normal form")
            }
        };
        self.delta.insert(f, out.clone());
        out
    }

    fn build(&mut self, f: Formula, max_states: usize) -> Result<Tgba, TooLarge> {
        let mut index: HashMap<Conj, u32> = HashMap::default();
        let mut states: Vec<Conj> = Vec::new();
        let mut queue: Vec<u32> = Vec::new();
        let mut init = Vec::new();
        for c in self.conjs(f) {
            let id = *index.entry(c.clone()).or_insert_with(|| {
                states.push(c.clone());
                queue.push((states.len() - 1) as u32);
                (states.len() - 1) as u32
            });
            init.push(id);
        }
        // Transitions (letters, target conjunction) per TGBA state.
        let mut trans: Vec<Vec<Trans>> = Vec::new();
        let mut head = 0;
        while head < states.len() {
            let s = states[head].clone();
            head += 1;
            let mut acc: Vec<Trans> = vec![(self.full(), Vec::new())];
            for &v in &s {
                let d = self.delta(v);
                acc = product_raw(&acc, &d);
                if acc.is_empty() {
                    break;
                }
            }
            for (_, c) in &acc {
                if !index.contains_key(c) {
                    if states.len() >= max_states {
                        return Err(TooLarge {
                            states: states.len() + 1,
                        });
                    }
                    index.insert(c.clone(), states.len() as u32);
                    states.push(c.clone());
                }
            }
            trans.push(acc);
        }
        // Final VWAA states, one acceptance set each.
        let mut finals: Vec<Formula> = states
            .iter()
            .flatten()
            .copied()
            .filter(|&v| self.is_final(v))
            .collect();
        finals.sort_unstable();
        finals.dedup();
        if finals.len() > 64 {
            return Err(TooLarge {
                states: states.len(),
            });
        }
        let final_delta: Vec<Vec<Trans>> = finals.iter().map(|&u| self.delta(u)).collect();
        let mut edges: Vec<Vec<Edge>> = Vec::with_capacity(states.len());
        for ts in &trans {
            let mut es: Vec<(Edge, &Conj)> = Vec::with_capacity(ts.len());
            for (alpha, target) in ts {
                let mut marks = 0u64;
                for (j, &u) in finals.iter().enumerate() {
                    let ok = target.binary_search(&u).is_err()
                        || final_delta[j].iter().any(|(beta, e)| {
                            alpha.is_subset(beta)
                                && e.binary_search(&u).is_err()
                                && is_subset(e, target)
                        });
                    if ok {
                        marks |= 1 << j;
                    }
                }
                es.push((
                    Edge {
                        letters: alpha.clone(),
                        dst: index[target],
                        marks,
                    },
                    target,
                ));
            }
            // GO's reduction: drop an edge when another has more letters, a
            // smaller target and more marks.
            let keep: Vec<bool> = (0..es.len())
                .map(|i| {
                    let (ei, ti) = &es[i];
                    !es.iter().enumerate().any(|(j, (ej, tj))| {
                        j != i
                            && ei.letters.is_subset(&ej.letters)
                            && is_subset(tj, ti)
                            && ej.marks & ei.marks == ei.marks
                            && (ej.letters != ei.letters
                                || *tj != *ti
                                || ej.marks != ei.marks
                                || j < i)
                    })
                })
                .collect();
            edges.push(
                es.into_iter()
                    .zip(keep)
                    .filter(|(_, k)| *k)
                    .map(|((e, _), _)| e)
                    .collect(),
            );
        }
        let names = states.iter().map(|c| conj_name(self.arena, c)).collect();
        init.sort_unstable();
        init.dedup();
        Ok(Tgba {
            alphabet: crate::automata::letters::Alphabet::full(self.bit.len()),
            num_sets: finals.len() as u32,
            init,
            edges,
            names,
        })
    }
}

fn conj_name(arena: &Arena, c: &Conj) -> String {
    if c.is_empty() {
        return "true".into();
    }
    c.iter()
        .map(|&f| crate::ltl::print::readable(arena, f))
        .collect::<Vec<_>>()
        .join(" & ")
}
