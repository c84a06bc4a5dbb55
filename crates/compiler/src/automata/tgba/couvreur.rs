//! LTL to TGBA by tableau expansion with promises: Couvreur, "On-the-fly
//! verification of linear temporal logic", FM 1999, with the state
//! simplification of Duret-Lutz's "LTL translation improvements in Spot 1.0"
//! (IJCCBS 2014) — states are formulas, simplified, so that equivalent
//! obligations (`F p ∧ G F p` and `G F p`) are one state.
//!
//! Each state is an NNF formula. Its one-step expansion is a set of terms
//! (letters, next formula, promises), built by
//!
//! ```text
//! exp(ℓ) = {(ℓ, 1, ∅)}       exp(X g) = {(Σ, g, ∅)}
//! exp(f ∧ g) = exp(f) ⊗ exp(g)      exp(f ∨ g) = exp(f) ∪ exp(g)
//! exp(a U b) = exp(b) ∪ exp(a) ⊗ {(Σ, a U b, {b})}     exp(F b) = exp(b) ∪ {(Σ, F b, {b})}
//! exp(a W b) = exp(b) ∪ exp(a) ⊗ {(Σ, a W b, ∅)}
//! exp(a R b) = exp(b) ⊗ (exp(a) ∪ {(Σ, a R b, ∅)})      exp(G b) = exp(b) ⊗ {(Σ, G b, ∅)}
//! exp(a M b) = exp(b) ⊗ (exp(a) ∪ {(Σ, a M b, {a})})
//! ```
//!
//! where ⊗ intersects letters, conjoins next formulas and unites promises. A
//! promise {b} says "b is still owed". There is one acceptance set per promised
//! formula b; an edge is in it iff it does not promise b. The next formula is
//! simplified (`ltl::normalize::simplify_state`, which never drops an obligation
//! because another one implies it: that can lose an eventuality) before it
//! becomes a state.
//!
//! Terms with equal next formula and promises are merged (acceptance depends on
//! promises only); a term is dropped when another has more letters, the same
//! next formula and fewer promises.
//!
//! Cost: exponential in the formula in the worst case, bounded by `max_states`.

use rustc_hash::FxHashMap as HashMap;

use super::{Edge, Tgba};
use crate::automata::letters::{Alphabet, LabelAlgebra};
use crate::ltl::normalize::{simplify, simplify_state};
use crate::ltl::{Ap, Arena, Formula, Node};

/// A term: letters, conjunction of next obligations, promises (bit set).
#[derive(Clone)]
struct Term<L> {
    letters: L,
    next: Vec<Formula>,
    promises: u64,
}

/// Why a tableau was not built: it would have more than `max_states` states
/// (`States`, with the count reached), or one of its states more than
/// `max_states` edges (`Edges`: `F a0 & … & F a15` expands to 2^16 terms
/// before any successor is counted), or its edges' letter sets more than
/// [`MAX_LETTER_BYTES`] (`Bytes`: the tableau of `F (a0 & x) & … & F (a12 &
/// x)`, which the split of conjunctions now avoids, has 2^13 states of up to
/// 2^13 edges, each a 2 KiB set, within both other limits).
#[derive(Debug, Clone, PartialEq)]
pub enum Limit {
    States(usize),
    Edges(usize),
    Bytes(usize),
    /// The labels' shared store outgrew its budget (BDD nodes).
    Labels(usize),
}

/// The most bytes of letter sets a tableau's edges may hold (128 MiB: 16,384
/// edges over 16 propositions; no bench formula's tableau comes near).
pub const MAX_LETTER_BYTES: usize = 1 << 27;

/// Builds the TGBA of the NNF formula `f`, letter bit `i` = `aps[i]`.
pub fn translate(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    max_states: usize,
) -> Result<Tgba, Limit> {
    let all = Alphabet::full(aps.len());
    translate_within(arena, f, aps, &all, max_states, MAX_LETTER_BYTES)
}

/// [`translate`] over the letters `alphabet` (valuations of `aps`): the
/// tableau reads only those, so its letter sets have `alphabet.len()` bits.
pub fn translate_over(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    alphabet: &Alphabet,
    max_states: usize,
) -> Result<Tgba, Limit> {
    translate_within(arena, f, aps, alphabet, max_states, MAX_LETTER_BYTES)
}

/// [`translate_over`] with the letter sets' memory bounded by `max_bytes`.
pub fn translate_within(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    alphabet: &Alphabet,
    max_states: usize,
    max_bytes: usize,
) -> Result<Tgba, Limit> {
    assert_eq!(alphabet.num_aps(), aps.len(), "the alphabet's propositions");
    let mut alphabet = alphabet.clone();
    let t = tableau(arena, f, aps, &mut alphabet, max_states, max_bytes)?;
    let edges: Vec<Vec<Edge>> = t
        .edges
        .into_iter()
        .map(|es| {
            es.into_iter()
                .map(|(letters, dst, marks)| Edge {
                    letters,
                    dst,
                    marks,
                })
                .collect()
        })
        .collect();
    Ok(Tgba {
        alphabet,
        num_sets: t.num_sets,
        init: vec![0],
        edges,
        names: t.names,
    })
}

/// A tableau over any letter-set algebra (explicit sets or BDDs): its states'
/// edges (letters, destination, acceptance marks within
/// [`Tableau::all_marks`]), state 0 initial.
pub struct Tableau<L> {
    pub edges: Vec<Vec<(L, u32, u64)>>,
    pub num_sets: u32,
    /// Each state's formula, readable.
    pub names: Vec<String>,
}

impl<L> Tableau<L> {
    pub fn all_marks(&self) -> u64 {
        if self.num_sets == 64 {
            u64::MAX
        } else {
            (1u64 << self.num_sets) - 1
        }
    }
}

/// The tableau of the NNF formula `f` with letter sets of `alg` (letter
/// bit i = `aps[i]`), within `max_states` states and `max_bytes` bytes of
/// letter sets.
pub fn tableau<A: LabelAlgebra>(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    alg: &mut A,
    max_states: usize,
    max_bytes: usize,
) -> Result<Tableau<A::Label>, Limit> {
    let mut fm = Fm {
        bit: aps
            .iter()
            .enumerate()
            .map(|(i, &a)| (a, i as u32))
            .collect(),
        alg,
        memo: HashMap::default(),
        promise_of: HashMap::default(),
        max_states,
        max_bytes,
    };
    fm.build(arena, f)
}

struct Fm<'g, A: LabelAlgebra> {
    bit: HashMap<Ap, u32>,
    alg: &'g mut A,
    memo: HashMap<Formula, Vec<Term<A::Label>>>,
    /// Promised formula → acceptance set.
    promise_of: HashMap<Formula, u32>,
    /// Most states of the tableau, and most terms (edges) of one expansion.
    max_states: usize,
    /// Most bytes of letter sets over all edges.
    max_bytes: usize,
}

fn union_sorted(a: &[Formula], b: &[Formula]) -> Vec<Formula> {
    let mut u: Vec<Formula> = a.iter().chain(b).copied().collect();
    u.sort_unstable();
    u.dedup();
    u
}

fn tidy<A: LabelAlgebra>(alg: &mut A, ts: Vec<Term<A::Label>>) -> Vec<Term<A::Label>> {
    // Terms with the same successor and promises merge (their letters
    // united), found through a map rather than a search: a conjunction of
    // k eventualities expands to 2^k terms.
    let mut merged: Vec<Term<A::Label>> = Vec::with_capacity(ts.len());
    let mut at: rustc_hash::FxHashMap<(Vec<Formula>, u64), usize> =
        rustc_hash::FxHashMap::default();
    for t in ts {
        if alg.is_empty(&t.letters) {
            continue;
        }
        match at.entry((t.next.clone(), t.promises)) {
            std::collections::hash_map::Entry::Occupied(e) => {
                alg.or_assign(&mut merged[*e.get()].letters, &t.letters);
            }
            std::collections::hash_map::Entry::Vacant(e) => {
                e.insert(merged.len());
                merged.push(t);
            }
        }
    }
    // A term is dropped when another with the same successor, fewer
    // promises and more letters subsumes it; only terms of one successor
    // are compared.
    let keep: Vec<bool> = {
        let mut by_next: rustc_hash::FxHashMap<&[Formula], Vec<usize>> =
            rustc_hash::FxHashMap::default();
        for (i, t) in merged.iter().enumerate() {
            by_next.entry(t.next.as_slice()).or_default().push(i);
        }
        (0..merged.len())
            .map(|i| {
                let t = &merged[i];
                !by_next[t.next.as_slice()].iter().any(|&j| {
                    let o = &merged[j];
                    j != i
                        && o.promises & t.promises == o.promises
                        && alg.is_subset(&t.letters, &o.letters)
                        && (o.promises != t.promises || o.letters != t.letters || j < i)
                })
            })
            .collect()
    };
    merged
        .into_iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|(t, _)| t)
        .collect()
}

/// The conjunction of two expansions; more than `max_terms` terms (before
/// merging) stop it.
fn product<A: LabelAlgebra>(
    alg: &mut A,
    a: &[Term<A::Label>],
    b: &[Term<A::Label>],
    max_terms: usize,
) -> Result<Vec<Term<A::Label>>, Limit> {
    let mut out = Vec::with_capacity((a.len() * b.len()).min(max_terms));
    for x in a {
        for y in b {
            let letters = alg.and(&x.letters, &y.letters);
            if !alg.is_empty(&letters) {
                if out.len() >= max_terms {
                    return Err(Limit::Edges(out.len() + 1));
                }
                out.push(Term {
                    letters,
                    next: union_sorted(&x.next, &y.next),
                    promises: x.promises | y.promises,
                });
            }
        }
    }
    Ok(tidy(alg, out))
}

impl<A: LabelAlgebra> Fm<'_, A> {
    fn full(&mut self) -> A::Label {
        self.alg.full()
    }

    fn promise(&mut self, b: Formula) -> u64 {
        let k = self.promise_of.len() as u32;
        let id = *self.promise_of.entry(b).or_insert(k);
        if id >= 64 { 0 } else { 1 << id }
    }

    fn stay(&mut self, f: Formula, promises: u64) -> Vec<Term<A::Label>> {
        vec![Term {
            letters: self.full(),
            next: vec![f],
            promises,
        }]
    }

    fn expand(&mut self, a: &mut Arena, f: Formula) -> Result<Vec<Term<A::Label>>, Limit> {
        if let Some(t) = self.memo.get(&f) {
            return Ok(t.clone());
        }
        let m = self.max_states;
        let out = match a.node(f).clone() {
            Node::True => vec![Term {
                letters: self.full(),
                next: Vec::new(),
                promises: 0,
            }],
            Node::False => Vec::new(),
            Node::Ap(p) => vec![Term {
                letters: self.alg.literal(self.bit[&p], true),
                next: Vec::new(),
                promises: 0,
            }],
            Node::Not(g) => match a.node(g) {
                Node::Ap(p) => vec![Term {
                    letters: self.alg.literal(self.bit[p], false),
                    next: Vec::new(),
                    promises: 0,
                }],
                _ => panic!("translate needs a formula in negation normal form"),
            },
            Node::And(ch) => {
                let mut acc = vec![Term {
                    letters: self.full(),
                    next: Vec::new(),
                    promises: 0,
                }];
                for c in ch.iter() {
                    let e = self.expand(a, *c)?;
                    acc = product(self.alg, &acc, &e, m)?;
                    if acc.is_empty() {
                        break;
                    }
                }
                acc
            }
            Node::Or(ch) => {
                let mut acc = Vec::new();
                for c in ch.iter() {
                    acc.extend(self.expand(a, *c)?);
                }
                tidy(self.alg, acc)
            }
            Node::Next(g) => vec![Term {
                letters: self.full(),
                next: vec![g],
                promises: 0,
            }],
            Node::Until(x, b) => {
                let p = self.promise(b);
                let mut out = self.expand(a, b)?;
                let ex = self.expand(a, x)?;
                let stay = self.stay(f, p);
                out.extend(product(self.alg, &ex, &stay, m)?);
                tidy(self.alg, out)
            }
            Node::Finally(b) => {
                let p = self.promise(b);
                let mut out = self.expand(a, b)?;
                out.extend(self.stay(f, p));
                tidy(self.alg, out)
            }
            Node::WeakUntil(x, b) => {
                let mut out = self.expand(a, b)?;
                let ex = self.expand(a, x)?;
                let stay = self.stay(f, 0);
                out.extend(product(self.alg, &ex, &stay, m)?);
                tidy(self.alg, out)
            }
            Node::Release(x, b) => {
                let eb = self.expand(a, b)?;
                let mut alt = self.expand(a, x)?;
                alt.extend(self.stay(f, 0));
                let alt = tidy(self.alg, alt);
                product(self.alg, &eb, &alt, m)?
            }
            Node::Globally(b) => {
                let eb = self.expand(a, b)?;
                let stay = self.stay(f, 0);
                product(self.alg, &eb, &stay, m)?
            }
            Node::StrongRelease(x, b) => {
                let p = self.promise(x);
                let eb = self.expand(a, b)?;
                let mut alt = self.expand(a, x)?;
                alt.extend(self.stay(f, p));
                let alt = tidy(self.alg, alt);
                product(self.alg, &eb, &alt, m)?
            }
            Node::Xor(..) | Node::Equiv(..) | Node::Implies(..) => {
                panic!("translate needs a formula in negation normal form")
            }
        };
        self.memo.insert(f, out.clone());
        Ok(out)
    }

    fn build(&mut self, a: &mut Arena, f: Formula) -> Result<Tableau<A::Label>, Limit> {
        let max_states = self.max_states;
        let mut index: HashMap<Formula, u32> = HashMap::default();
        let mut states: Vec<Formula> = Vec::new();
        let init = simplify(a, f);
        index.insert(init, 0);
        states.push(init);
        let mut raw: Vec<Vec<(A::Label, u32, u64)>> = Vec::new();
        let mut next_memo: HashMap<Vec<Formula>, Formula> = HashMap::default();
        let set_bytes = self.alg.label_bytes();
        let mut bytes = 0usize;
        let mut head = 0;
        while head < states.len() {
            let s = states[head];
            head += 1;
            let terms = self.expand(a, s)?;
            bytes = bytes.saturating_add(terms.len().saturating_mul(set_bytes));
            if bytes > self.max_bytes {
                return Err(Limit::Bytes(bytes));
            }
            if let Some(nodes) = self.alg.over_budget() {
                return Err(Limit::Labels(nodes));
            }
            let mut es = Vec::with_capacity(terms.len());
            for t in terms {
                let nf = match next_memo.get(&t.next) {
                    Some(&x) => x,
                    None => {
                        let conj = a.and(t.next.iter().copied());
                        let x = simplify_state(a, conj);
                        next_memo.insert(t.next.clone(), x);
                        x
                    }
                };
                if matches!(a.node(nf), Node::False) {
                    continue;
                }
                let id = match index.get(&nf) {
                    Some(&id) => id,
                    None => {
                        if states.len() >= max_states {
                            return Err(Limit::States(states.len() + 1));
                        }
                        let id = states.len() as u32;
                        index.insert(nf, id);
                        states.push(nf);
                        id
                    }
                };
                es.push((t.letters, id, t.promises));
            }
            raw.push(es);
        }
        let num_sets = self.promise_of.len().min(64) as u32;
        if self.promise_of.len() > 64 {
            return Err(Limit::States(states.len()));
        }
        let mut t = Tableau {
            edges: Vec::new(),
            num_sets,
            names: states
                .iter()
                .map(|&s| crate::ltl::print::readable(a, s))
                .collect(),
        };
        // Marks: the sets not promised.
        let all = t.all_marks();
        t.edges = raw
            .into_iter()
            .map(|es| {
                es.into_iter()
                    .map(|(letters, dst, promises)| (letters, dst, all & !promises))
                    .collect()
            })
            .collect();
        Ok(t)
    }
}

#[cfg(test)]
mod limit_tests {
    use super::*;
    use crate::ltl::normalize::normalize;

    #[test]
    fn the_letter_sets_memory_is_bounded() {
        // F (a0 & x) & … & F (a5 & x): 2^6 + 1 terms in the first state, each
        // a set of 2^7 letters (16 bytes); 1 KiB holds 64 of them.
        let mut a = Arena::new();
        let x = a.ap("x");
        let parts: Vec<Formula> = (0..6)
            .map(|i| {
                let p = a.ap(&format!("a{i}"));
                let c = a.and([p, x]);
                a.finally(c)
            })
            .collect();
        let f = a.and(parts);
        let g = normalize(&mut a, f);
        let aps: Vec<Ap> = std::iter::once("x".to_string())
            .chain((0..6).map(|i| format!("a{i}")))
            .map(|n| a.ap_id(&n))
            .collect();
        assert!(matches!(
            translate_within(&mut a, g, &aps, &Alphabet::full(aps.len()), 20_000, 1024),
            Err(Limit::Bytes(b)) if b > 1024
        ));
        // The same within the default bound: built.
        let t = translate(&mut a, g, &aps, 20_000).unwrap();
        assert!(t.num_states() > 1);
    }
}
