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
/// At 250 (the old bound) `F a0 & … & F a7`'s 256-state tableau was left
/// nondeterministic, and its powerset took 0.6 s; reduced, 50 ms. The
/// 1,024-state tableau of `F a0 & … & F a9` takes 2 s here.
pub const MAX_STATES: usize = 5000;

impl Tgba {
    /// `sim[p * n + q]` is true iff q simulates p: the greatest fixpoint, by
    /// rounds of refinement, with letter sets as machine words.
    pub fn direct_simulation(&self) -> Vec<bool> {
        let n = self.num_states();
        let mut sim = vec![true; n * n];
        let words = self.num_letters().div_ceil(64);
        let edges: Vec<Vec<(Vec<u64>, usize, u64)>> = self
            .edges
            .iter()
            .map(|es| {
                es.iter()
                    .map(|e| (e.letters.words().to_vec(), e.dst as usize, e.marks))
                    .collect()
            })
            .collect();
        let mut rest = vec![0u64; words];
        // A pair needs rechecking only if, in the last round, some successor of
        // p lost a pair as the simulated side and some successor of q lost one
        // as the simulating side.
        let succs: Vec<Vec<usize>> = edges
            .iter()
            .map(|es| es.iter().map(|e| e.1).collect())
            .collect();
        let mut lost_left = vec![true; n];
        let mut lost_right = vec![true; n];
        loop {
            let mut changed = false;
            let mut next_left = vec![false; n];
            let mut next_right = vec![false; n];
            for p in 0..n {
                if !succs[p].iter().any(|&d| lost_left[d]) {
                    continue;
                }
                for q in 0..n {
                    if p == q || !sim[p * n + q] || !succs[q].iter().any(|&d| lost_right[d]) {
                        continue;
                    }
                    // Each edge of p: the letters no matching edge of q has
                    // read yet (`rest`), until none are left.
                    let ok = edges[p].iter().all(|(el, ed, em)| {
                        rest.copy_from_slice(el);
                        for (fl, fd, fm) in &edges[q] {
                            if em & fm == *em && sim[ed * n + fd] {
                                let mut left = 0u64;
                                for (r, f) in rest.iter_mut().zip(fl) {
                                    *r &= !f;
                                    left |= *r;
                                }
                                if left == 0 {
                                    return true;
                                }
                            }
                        }
                        rest.iter().all(|&r| r == 0)
                    });
                    if !ok {
                        sim[p * n + q] = false;
                        next_left[p] = true;
                        next_right[q] = true;
                        changed = true;
                    }
                }
            }
            if !changed {
                return sim;
            }
            lost_left = next_left;
            lost_right = next_right;
        }
    }

    /// Gives every edge between two SCCs the marks `marks`. Such an edge is taken
    /// at most once by any run, so its marks do not change the language; but they
    /// change which states simulate which, so reduction tries both extremes.
    fn set_transient_marks(&mut self, marks: u64) {
        let comp = crate::automata::graph::sccs(self.num_states(), |v| {
            self.edges[v as usize]
                .iter()
                .map(|e| e.dst)
                .collect::<Vec<_>>()
        })
        .0;
        for (q, es) in self.edges.iter_mut().enumerate() {
            for e in es.iter_mut() {
                if comp[q] != comp[e.dst as usize] {
                    e.marks = marks;
                }
            }
        }
    }

    /// Little-brother pruning and the quotient by simulation equivalence, then the
    /// usual reductions; repeated while it helps.
    pub fn simulation_reduce(&mut self) {
        self.bisimulation_reduce();
        if self.is_deterministic() {
            // Nothing to prune; the DBA is minimized later anyway.
            return;
        }
        for round in 0..16 {
            // Alternate the marks of edges between SCCs: none (so that a state
            // leaving its SCC is easy to simulate) and all (so that such an edge
            // is a strong big brother). Each pass is sound on its own automaton,
            // and both automata accept the same language.
            self.set_transient_marks(if round % 2 == 0 { 0 } else { self.all_marks() });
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
            if self.num_states() == n && after == before && round % 2 == 1 {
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

impl Tgba {
    /// The quotient by the coarsest bisimulation: states are equivalent when,
    /// for every (class of destination, marks), they read the same letters.
    /// Language-preserving, and much cheaper than simulation (partition
    /// refinement, O(rounds · |E|)), so it runs first.
    pub fn bisimulation_reduce(&mut self) {
        let n = self.num_states();
        if n == 0 {
            return;
        }
        let mut class = vec![0u32; n];
        let mut count = 1usize;
        loop {
            let mut ids: rustc_hash::FxHashMap<Vec<(u32, u64, LetterSet)>, u32> =
                rustc_hash::FxHashMap::default();
            let mut next = vec![0u32; n];
            for q in 0..n {
                let mut groups: Vec<(u32, u64, LetterSet)> = Vec::new();
                for e in &self.edges[q] {
                    let c = class[e.dst as usize];
                    match groups
                        .iter_mut()
                        .find(|(gc, gm, _)| *gc == c && *gm == e.marks)
                    {
                        Some((_, _, l)) => l.or_assign(&e.letters),
                        None => groups.push((c, e.marks, e.letters.clone())),
                    }
                }
                let mut sig: Vec<(u32, u64, LetterSet)> = groups;
                sig.sort_unstable_by_key(|g| (g.0, g.1));
                sig.insert(0, (class[q], 0, LetterSet::empty(0)));
                let k = ids.len() as u32;
                next[q] = *ids.entry(sig).or_insert(k);
            }
            let new_count = ids.len();
            class = next;
            if new_count == count {
                break;
            }
            count = new_count;
        }
        if count == n {
            return;
        }
        // Representative: the first state of each class.
        let mut repr = vec![u32::MAX; count];
        for q in 0..n {
            if repr[class[q] as usize] == u32::MAX {
                repr[class[q] as usize] = q as u32;
            }
        }
        for es in &mut self.edges {
            for e in es.iter_mut() {
                e.dst = repr[class[e.dst as usize] as usize];
            }
        }
        for i in &mut self.init {
            *i = repr[class[*i as usize] as usize];
        }
        let keep: Vec<bool> = (0..n)
            .map(|q| repr[class[q] as usize] == q as u32)
            .collect();
        self.retain_states(&keep);
        self.merge_parallel_edges();
    }
}
