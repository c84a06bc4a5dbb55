//! The DBA of `G F ψ` with ψ a syntactic guarantee, with BDD labels: the
//! minimal WDBA of `F ψ` (terminal: its accepting states form a sink),
//! each edge into the sink redirected to the initial state and made
//! accepting, so that the automaton starts a fresh attempt after each
//! success and accepts iff ψ holds infinitely often (Esparza, Křetínský &
//! Sickert, LICS 2018); made state-based and Moore-minimized. It is the
//! explicit route's `gf_guarantee` candidate over labels
//! (`G F (a0 & X F (a1 & … & a16))`, whose tableau is not deterministic:
//! 3 states).
//!
//! Like [`super::degeneralize`], taken only past 16 propositions (and as
//! `inspect`'s fallback), where the explicit route cannot compare it with
//! its other candidates and merge states
//! (`lasso::symbolic_gf_guarantee_keeps_the_language`).
//!
//! Cost: the obligation route's for `F ψ` (tableau, simulation, powerset,
//! Moore), then one pass over its edges and a state-based copy of at most
//! twice its states.

use super::SDba;
use super::bdd::Manager;
use super::degeneralize::{Dtba, state_based};
use super::wdba::{Refused, weak};
use crate::ltl::{Ap, Arena, Formula};

/// The DBA of `g` (normalized, over `aps`, at most 64) when it is `G F ψ`
/// with ψ a syntactic guarantee; `Ok(None)` otherwise.
pub fn translate(
    arena: &mut Arena,
    g: Formula,
    aps: &[Ap],
    max_states: usize,
) -> Result<Option<SDba>, Refused> {
    let Some(fpsi) = crate::automata::translate::gf_guarantee_body(arena, g) else {
        return Ok(None);
    };
    let mut m = Manager::new(aps.len());
    let w = weak(arena, fpsi, aps, &mut m, max_states)?;
    let terminal = (0..w.edges.len())
        .all(|q| !w.accepting[q] || w.edges[q].iter().all(|e| w.accepting[e.1 as usize]));
    if !terminal {
        return Ok(None);
    }
    let names = aps.iter().map(|&a| arena.ap_name(a).to_string()).collect();
    if w.accepting[w.init as usize] {
        // F ψ is valid, so G F ψ is too.
        let edges = vec![vec![(super::bdd::Bdd::TRUE, 0)]];
        return Ok(Some(SDba::new(names, m, 0, edges, vec![true])));
    }
    // `minimal` numbers the initial state 0, as `state_based` expects.
    debug_assert_eq!(w.init, 0);
    let t: Dtba = w
        .edges
        .iter()
        .map(|es| {
            es.iter()
                .map(|&(l, d)| {
                    if w.accepting[d as usize] {
                        (l, w.init, true)
                    } else {
                        (l, d, false)
                    }
                })
                .collect()
        })
        .collect();
    let s = state_based(&mut m, &t, max_states)?;
    if m.exhausted() {
        return Err(Refused::Labels(m.size()));
    }
    Ok(Some(SDba::new(names, m, s.init, s.edges, s.accepting)))
}
