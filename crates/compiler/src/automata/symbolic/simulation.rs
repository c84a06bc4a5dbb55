//! Reduction of a tableau with BDD labels by direct simulation (Babiak,
//! Badie, Duret-Lutz, Křetínský & Strejček, SPIN 2013), before the powerset:
//! the explicit route's [`crate::automata::tgba::simulation`] with letter
//! sets as BDDs.
//!
//! q simulates p (p ≼ q) when every edge (p, α, M, p') is matched, letter by
//! letter, by edges (q, β, M', q') with M ⊆ M' and p' ≼ q' (the greatest
//! fixpoint, by rounds of refinement); then L(p) ⊆ L(q). Language-preserving
//! uses: little brothers (drop from an edge to p' the letters an edge to a
//! simulating q' with at least its marks reads) and the quotient by mutual
//! simulation. Between rounds: unreachable and useless states (no accepting
//! SCC ahead) removed, marks inside rejecting SCCs cleared, parallel edges
//! merged, and the marks of edges between SCCs (taken at most once by a
//! run) alternately cleared and set, which changes which states simulate
//! which and not the language.
//!
//! Invariant: state 0 is the initial state, before and after.
//!
//! Cost: a refinement round is O(|Q|² · |E|²) BDD differences, so tableaux
//! over [`MAX_STATES`] states or [`MAX_EDGES`] edges are only trimmed. Without this step the
//! powerset of `(((p1 U p2) U p3) U p4) U p5` (16 states) took 13 ms instead
//! of 2.

use super::bdd::{Bdd, Manager};
use crate::automata::graph::{accepting_sccs, sccs};

/// Edges per state: (label, successor, marks).
pub type Edges = Vec<Vec<(Bdd, u32, u64)>>;

/// Larger tableaux are trimmed but not reduced by simulation.
pub const MAX_STATES: usize = 1000;

/// So are tableaux with more edges: a round compares every pair of
/// states' edges, O(|E|²) label differences. `G F ((a0 & X F b0) | … |
/// (a7 & X F b7))`'s tableau has 256 states and 47,858 edges (the bench
/// formulas at most 116).
pub const MAX_EDGES: usize = 4096;

/// The reduced tableau (the same language from state 0); `all` is the set
/// of every acceptance mark.
pub fn reduce(m: &mut Manager, edges: Edges, all: u64) -> Edges {
    let mut e = trim(m, edges, 0, all);
    for round in 0..16 {
        if e.len() > MAX_STATES
            || e.iter().map(Vec::len).sum::<usize>() > MAX_EDGES
            || m.exhausted()
        {
            break;
        }
        set_transient_marks(&mut e, if round % 2 == 0 { 0 } else { all });
        let before = e.clone();
        let n = e.len();
        let sim = direct_simulation(m, &e);
        let le = |p: u32, q: u32| sim[p as usize * n + q as usize];
        let repr: Vec<u32> = (0..n as u32)
            .map(|p| (0..n as u32).find(|&q| le(p, q) && le(q, p)).unwrap_or(p))
            .collect();
        for es in &mut e {
            prune_little_brothers(m, es, &le);
            for x in es.iter_mut() {
                x.1 = repr[x.1 as usize];
            }
        }
        let init = repr[0];
        e = trim(m, e, init, all);
        if round % 2 == 1 && e == before {
            break;
        }
    }
    e
}

/// `sim[p * n + q]`: whether q simulates p.
fn direct_simulation(m: &mut Manager, e: &Edges) -> Vec<bool> {
    let n = e.len();
    let mut sim = vec![true; n * n];
    // A pair needs rechecking only if, in the last round, a successor of p
    // lost a pair as the simulated side and one of q as the simulating side.
    let mut lost_left = vec![true; n];
    let mut lost_right = vec![true; n];
    loop {
        let mut changed = false;
        let mut next_left = vec![false; n];
        let mut next_right = vec![false; n];
        for p in 0..n {
            if !e[p].iter().any(|x| lost_left[x.1 as usize]) {
                continue;
            }
            for q in 0..n {
                if p == q || !sim[p * n + q] || !e[q].iter().any(|x| lost_right[x.1 as usize]) {
                    continue;
                }
                if !matched(m, &e[p], &e[q], |a, b| sim[a as usize * n + b as usize]) {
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

/// Whether every edge of `ps` is matched letter by letter by edges of `qs`
/// with at least its marks into simulating successors.
fn matched(
    m: &mut Manager,
    ps: &[(Bdd, u32, u64)],
    qs: &[(Bdd, u32, u64)],
    le: impl Fn(u32, u32) -> bool,
) -> bool {
    'edges: for &(el, ed, em) in ps {
        let mut rest = el;
        for &(fl, fd, fm) in qs {
            if em & fm == em && le(ed, fd) {
                rest = m.and_not(rest, fl);
                if rest == Bdd::FALSE {
                    continue 'edges;
                }
            }
        }
        return false;
    }
    true
}

/// Removes from each edge the letters a better edge of the same state reads:
/// one into a simulating successor with at least its marks (of two equal
/// edges, the later one loses).
fn prune_little_brothers(
    m: &mut Manager,
    es: &mut Vec<(Bdd, u32, u64)>,
    le: &impl Fn(u32, u32) -> bool,
) {
    let snapshot = es.clone();
    for (i, e) in es.iter_mut().enumerate() {
        let mut remove = Bdd::FALSE;
        for (j, f) in snapshot.iter().enumerate() {
            if i == j || e.2 & f.2 != e.2 || !le(e.1, f.1) {
                continue;
            }
            if f.2 == e.2 && le(f.1, e.1) && j > i {
                continue;
            }
            remove = m.or(remove, f.0);
        }
        e.0 = m.and_not(e.0, remove);
    }
    es.retain(|e| e.0 != Bdd::FALSE);
}

/// Edges between two SCCs get the marks `marks`.
fn set_transient_marks(e: &mut Edges, marks: u64) {
    let (comp, _) = sccs(e.len(), |q| {
        e[q as usize].iter().map(|x| x.1).collect::<Vec<_>>()
    });
    for (q, es) in e.iter_mut().enumerate() {
        for x in es.iter_mut() {
            if comp[q] != comp[x.1 as usize] {
                x.2 = marks;
            }
        }
    }
}

/// The states reachable from `init` that can reach an accepting SCC (init
/// kept, edgeless, when none can), renumbered breadth-first from `init` = 0,
/// the marks inside rejecting SCCs cleared and parallel edges (same
/// successor and marks) merged in the order of their first appearance.
fn trim(m: &mut Manager, e: Edges, init: u32, all: u64) -> Edges {
    let n = e.len();
    let adj: Vec<Vec<(u32, u64)>> = e
        .iter()
        .map(|es| es.iter().map(|x| (x.1, x.2)).collect())
        .collect();
    // Successor SCCs come first in `comps`.
    let (comp, comps, accepting) = accepting_sccs(&adj, all);
    let mut useful = vec![false; comps.len()];
    for (c, states) in comps.iter().enumerate() {
        useful[c] = accepting[c]
            || states.iter().any(|&q| {
                e[q as usize].iter().any(|x| {
                    comp[x.1 as usize] as usize != c && useful[comp[x.1 as usize] as usize]
                })
            });
    }
    let keep = |q: u32| useful[comp[q as usize] as usize];
    let mut map = vec![u32::MAX; n];
    map[init as usize] = 0;
    let mut order = vec![init];
    let mut out: Edges = Vec::new();
    let mut head = 0;
    while head < order.len() {
        let q = order[head] as usize;
        head += 1;
        let mut es: Vec<(Bdd, u32, u64)> = Vec::with_capacity(e[q].len());
        if keep(q as u32) {
            for &(b, d, mk) in &e[q] {
                if !keep(d) {
                    continue;
                }
                // No accepting run stays in a rejecting SCC: its marks go.
                let c = comp[q] as usize;
                let mk = if comp[d as usize] as usize == c && !accepting[c] {
                    0
                } else {
                    mk
                };
                if map[d as usize] == u32::MAX {
                    map[d as usize] = order.len() as u32;
                    order.push(d);
                }
                let d = map[d as usize];
                match es.iter_mut().find(|x| x.1 == d && x.2 == mk) {
                    Some(x) => x.0 = m.or(x.0, b),
                    None => es.push((b, d, mk)),
                }
            }
        }
        out.push(es);
    }
    out
}
