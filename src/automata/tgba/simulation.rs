//! Reduction of TGBAs by direct simulation: Babiak, Badie, Duret-Lutz,
//! Křetínský & Strejček, "Compositional approach to suspension and other
//! improvements to LTL translation", SPIN 2013 (§ simulation-based reductions),
//! as Spot applies it before determinization.
//!
//! q *simulates* p (p ≼ q) when every edge (p, α, M, p') is matched, letter by
//! letter, by edges (q, β, M', q') with M ⊆ M' and p' ≼ q'; then L(p) ⊆ L(q).
//! The relation is the greatest fixpoint of that rule, computed by refinement.
//! Two uses, both language-preserving:
//! - *little brothers*: at one state, drop from an edge to p' the letters that an
//!   edge to a simulating q' with at least its marks also reads;
//! - *quotient*: states that simulate each other are merged.
//!
//! Cost: each refinement round is O(|Q|² · |E|²) letter-set operations; rounds
//! ≤ |Q|². Used only on TGBAs below [`MAX_STATES`] states.

use super::{Edge, Tgba};
use crate::automata::letters::LetterSet;

/// Larger automata are left alone (the quadratic relation would cost too much).
pub const MAX_STATES: usize = 400;

impl Tgba {
    /// `sim[p * n + q]` is true iff q simulates p.
    pub fn direct_simulation(&self) -> Vec<bool> {
        let n = self.num_states();
        let mut sim = vec![true; n * n];
        loop {
            let mut changed = false;
            for p in 0..n {
                for q in 0..n {
                    if p == q || !sim[p * n + q] {
                        continue;
                    }
                    let ok = self.edges[p].iter().all(|e| {
                        let mut cover = LetterSet::empty(self.num_letters());
                        for f in &self.edges[q] {
                            if e.marks & f.marks == e.marks
                                && sim[e.dst as usize * n + f.dst as usize]
                            {
                                cover.or_assign(&f.letters);
                            }
                        }
                        e.letters.is_subset(&cover)
                    });
                    if !ok {
                        sim[p * n + q] = false;
                        changed = true;
                    }
                }
            }
            if !changed {
                return sim;
            }
        }
    }

    /// Little-brother pruning and the quotient by simulation equivalence, then the
    /// usual reductions; repeated while it helps.
    pub fn simulation_reduce(&mut self) {
        for _ in 0..8 {
            let n = self.num_states();
            if n == 0 || n > MAX_STATES {
                return;
            }
            let before: usize = self
                .edges
                .iter()
                .map(|es| es.iter().map(|e| e.letters.count()).sum::<usize>())
                .sum();
            let sim = self.direct_simulation();
            let le = |p: u32, q: u32| sim[p as usize * n + q as usize];
            // Quotient: map each state to the smallest state equivalent to it.
            let repr: Vec<u32> = (0..n as u32)
                .map(|p| (0..n as u32).find(|&q| le(p, q) && le(q, p)).unwrap_or(p))
                .collect();
            for es in &mut self.edges {
                prune_little_brothers(es, &le);
                for e in es.iter_mut() {
                    e.dst = repr[e.dst as usize];
                }
            }
            // Initial states simulated by another initial state are redundant.
            let init = self.init.clone();
            self.init = init
                .iter()
                .copied()
                .filter(|&p| {
                    !init
                        .iter()
                        .any(|&q| q != p && le(p, q) && (!le(q, p) || q < p))
                })
                .map(|p| repr[p as usize])
                .collect();
            self.init.sort_unstable();
            self.init.dedup();
            self.reduce();
            let after: usize = self
                .edges
                .iter()
                .map(|es| es.iter().map(|e| e.letters.count()).sum::<usize>())
                .sum();
            if self.num_states() == n && after == before {
                return;
            }
        }
    }
}

/// Removes from each edge the letters read by a better edge of the same state:
/// one to a simulating destination with at least the same marks (of two equal
/// edges, the later one loses).
fn prune_little_brothers(es: &mut Vec<Edge>, le: &impl Fn(u32, u32) -> bool) {
    let snapshot: Vec<Edge> = es.clone();
    for (i, e) in es.iter_mut().enumerate() {
        let mut remove = LetterSet::empty(e.letters.len_alphabet());
        for (j, f) in snapshot.iter().enumerate() {
            if i == j || e.marks & f.marks != e.marks || !le(e.dst, f.dst) {
                continue;
            }
            let mutual = f.marks == e.marks && le(f.dst, e.dst);
            if mutual && j > i {
                continue;
            }
            remove.or_assign(&f.letters);
        }
        e.letters = e.letters.minus(&remove);
    }
    es.retain(|e| !e.letters.is_empty());
}
