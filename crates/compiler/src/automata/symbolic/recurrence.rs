//! The DBA of a conjunction of recurrences `G F ψ1 & … & G F ψm`, each ψi
//! propositional, over pairwise disjoint propositions, with BDD labels: the
//! level counter of degeneralization (Gastin & Oddoux, CAV 2001, §4; the
//! counter the explicit route reaches through the generalized product of the
//! parts' one-state automata and `Dtba::to_state_based`), built directly.
//!
//! Levels 0 … m−1 wait for ψ at that level; a letter advances the level over
//! every ψ it satisfies in order, and one that completes the round enters an
//! accepting copy of level 0. Edges of level i: ψi ∧ … ∧ ψ(k−1) ∧ ¬ψk to
//! level k (i ≤ k < m), ψi ∧ … ∧ ψ(m−1) to the accepting state; complete and
//! deterministic. Then [`super::wdba::minimal`] numbers it as the explicit
//! route does (the tests compare the HOA text of both routes).
//!
//! Taken with disjoint propositions and every ψ neither valid nor
//! unsatisfiable: there the m + 1 states are what the explicit route keeps.
//! With shared propositions the counter is as correct (degeneralization
//! does not care what the ψ share; a level's labels that are empty, as
//! `ψ1 ∧ ψ2` for ψ2 = ¬ψ1, are left out), but the explicit route's
//! merge-and-verify can find fewer states, so [`translate_shared`] is for
//! formulas past the explicit route's 16 propositions only.
//!
//! Cost: O(m²) BDD conjunctions, no letter enumerated.

use std::collections::HashSet;

use super::SDba;
use super::bdd::{Bdd, Manager};
use super::wdba::{Coloured, minimal};
use crate::ltl::{Ap, Arena, Formula, Node};

/// The DBA of `f` (normalized) over `aps` (at most 64) when it is such a
/// conjunction over disjoint propositions; `None` otherwise.
pub fn translate(arena: &Arena, f: Formula, aps: &[Ap]) -> Option<SDba> {
    counter(arena, f, aps, false)
}

/// [`translate`] whether or not the ψ share propositions: the level
/// counter, language-equivalent to `f`, with m + 1 states at most (merged
/// by Moore where levels coincide), not always the fewest.
pub fn translate_shared(arena: &Arena, f: Formula, aps: &[Ap]) -> Option<SDba> {
    counter(arena, f, aps, true)
}

fn counter(arena: &Arena, f: Formula, aps: &[Ap], shared: bool) -> Option<SDba> {
    let mut m = Manager::new(aps.len());
    let w = gf_conjunction(arena, f, aps, &mut m, shared)?;
    Some(SDba::new(
        aps.iter().map(|&a| arena.ap_name(a).to_string()).collect(),
        m,
        w.init,
        w.edges,
        w.accepting,
    ))
}

/// The automaton of `f` (normalized) when it is such a conjunction, its
/// operands in the order of `f`'s; `None` otherwise. BDD variable i is
/// `aps[i]`.
fn gf_conjunction(
    arena: &Arena,
    f: Formula,
    aps: &[Ap],
    m: &mut Manager,
    shared: bool,
) -> Option<Coloured> {
    let Node::And(parts) = arena.node(f) else {
        return None;
    };
    let mut seen: HashSet<Ap> = HashSet::new();
    let mut psis: Vec<Bdd> = Vec::with_capacity(parts.len());
    for &p in parts.iter() {
        let Node::Globally(x) = arena.node(p) else {
            return None;
        };
        let Node::Finally(y) = arena.node(*x) else {
            return None;
        };
        if !arena.aps_of(*y).into_iter().all(|a| seen.insert(a)) && !shared {
            return None;
        }
        let b = propositional(arena, *y, aps, m)?;
        if b == Bdd::FALSE || b == Bdd::TRUE {
            return None;
        }
        psis.push(b);
    }
    let k = psis.len();
    if k < 2 {
        return None;
    }
    // States 0 … k−1 the levels, k the accepting copy of level 0.
    let mut edges: Vec<Vec<(Bdd, u32)>> = Vec::with_capacity(k + 1);
    for level in (0..k).chain(std::iter::once(0)) {
        let mut es = Vec::with_capacity(k - level + 1);
        let mut held = Bdd::TRUE;
        for (j, &psi) in psis.iter().enumerate().skip(level) {
            let stop = m.and_not(held, psi);
            if stop != Bdd::FALSE {
                es.push((stop, j as u32));
            }
            held = m.and(held, psi);
        }
        if held != Bdd::FALSE {
            es.push((held, k as u32));
        }
        edges.push(es);
    }
    let mut accepting = vec![false; k + 1];
    accepting[k] = true;
    Some(minimal(
        m,
        &Coloured {
            init: 0,
            edges,
            accepting,
        },
    ))
}

/// The BDD of a propositional formula; `None` when `f` has a temporal
/// operator.
fn propositional(arena: &Arena, f: Formula, aps: &[Ap], m: &mut Manager) -> Option<Bdd> {
    Some(match arena.node(f) {
        Node::True => Bdd::TRUE,
        Node::False => Bdd::FALSE,
        Node::Ap(a) => {
            let v = aps.iter().position(|x| x == a)?;
            m.literal(v as u32, true)
        }
        Node::Not(x) => {
            let b = propositional(arena, *x, aps, m)?;
            m.and_not(Bdd::TRUE, b)
        }
        Node::And(xs) => {
            let mut acc = Bdd::TRUE;
            for &x in xs.iter() {
                let b = propositional(arena, x, aps, m)?;
                acc = m.and(acc, b);
            }
            acc
        }
        Node::Or(xs) => {
            let mut acc = Bdd::FALSE;
            for &x in xs.iter() {
                let b = propositional(arena, x, aps, m)?;
                acc = m.or(acc, b);
            }
            acc
        }
        _ => return None,
    })
}
