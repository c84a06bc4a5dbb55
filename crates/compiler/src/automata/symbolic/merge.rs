//! Merge-and-verify ([`crate::automata::dba::merge`]) for a DBA with BDD
//! labels, run on its *atoms*: the coarsest partition of the letters that
//! refines every edge label. Letters of one atom take the same edge at
//! every state, so the DBA over atoms (one letter per atom) accepts a word
//! of atoms iff it accepts every word of letters drawn from them; each
//! candidate change keeps the edges unions of atoms, and its language over
//! atoms equals the original's iff its language over letters does. The
//! explicit merge's verified answer over atoms is thus a DBA of the same
//! language over letters, its edges mapped back to unions of atoms.
//!
//! `G (a0 -> F (a1 & X (a1 & … & a16)))`: the parity route's 10 states
//! become 4 (a handful of atoms, whatever the number of propositions).
//!
//! Cost: the atoms ([`super::bdd::Manager::atoms`]: one BDD conjunction
//! per atom and distinct label), the table |Q| × |atoms|, and the explicit
//! merge. Skipped (the automaton is
//! returned as it is) when not one candidate could be checked within the
//! explicit merge's budget ([`crate::automata::dba::merge::WORK_LIMIT`]
//! product transitions, a check costing |Q|² × |atoms|).

use super::SDba;
use super::bdd::Bdd;
use super::wdba::{Coloured, minimal};
use crate::automata::dba::Dba;
use crate::automata::dba::merge::{self, WORK_LIMIT};

/// `d` shrunk by merge-and-verify over its atoms (the module docs); `d`
/// itself when that finds nothing or its budget allows no check.
pub fn reduce(mut d: SDba) -> SDba {
    let n = d.accepting.len();
    let m = &mut d.manager;
    let mut labels: Vec<Bdd> = d.edges.iter().flatten().map(|e| e.0).collect();
    labels.sort_unstable();
    labels.dedup();
    // One check costs |Q|² × |atoms|, and the explicit merge needs room
    // for two.
    let max_atoms = WORK_LIMIT / 2 / n.saturating_mul(n).max(1);
    let mut unbounded = usize::MAX;
    let Ok(atoms) = m.atoms(&labels, max_atoms, &mut unbounded) else {
        return d;
    };
    if m.exhausted() {
        return d;
    }
    // An atom lies inside one label per state: the edges with each label.
    let mut with_label: Vec<Vec<(usize, u32)>> = vec![Vec::new(); labels.len()];
    for (q, es) in d.edges.iter().enumerate() {
        for &(l, dst) in es {
            let j = labels.binary_search(&l).expect("a collected label");
            with_label[j].push((q, dst));
        }
    }
    let k = atoms.len();
    let mut next = vec![u32::MAX; n * k];
    for (i, (_, inside)) in atoms.iter().enumerate() {
        for &j in inside {
            for &(q, dst) in &with_label[j as usize] {
                next[q * k + i] = dst;
            }
        }
    }
    debug_assert!(next.iter().all(|&d| d != u32::MAX), "complete");
    let over_atoms = Dba {
        aps: Vec::new(),
        letters: (0..k as u64).collect(),
        init: d.init,
        next,
        accepting: d.accepting.clone(),
    };
    let r = merge::reduce(&over_atoms);
    if r.num_states() >= n {
        return d;
    }
    // Back to labels: per state, the union of the atoms into each successor.
    let edges: Vec<Vec<(Bdd, u32)>> = (0..r.num_states())
        .map(|q| {
            let mut out: Vec<(Bdd, u32)> = Vec::new();
            for (i, &(a, _)) in atoms.iter().enumerate() {
                let dst = r.next[q * k + i];
                match out.iter_mut().find(|e| e.1 == dst) {
                    Some(e) => e.0 = m.or(e.0, a),
                    None => out.push((a, dst)),
                }
            }
            out
        })
        .collect();
    let c = minimal(
        m,
        &Coloured {
            init: r.init,
            edges,
            accepting: r.accepting,
        },
    );
    if m.exhausted() {
        return d;
    }
    SDba::new(d.aps, d.manager, c.init, c.edges, c.accepting)
}
