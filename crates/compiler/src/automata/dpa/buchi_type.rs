//! Is a DPA's language DBA-recognizable? Krishnan, Puri & Brayton,
//! "Deterministic ω-automata vis-a-vis deterministic Büchi automata", ISAAC
//! 1994; the witness follows Landweber, "Decision problems for ω-automata",
//! Math. Systems Theory 1969.
//!
//! A "cycle" is a strongly connected set of transitions; its color is its least
//! color (even: rejecting).
//! 1. For each even c, the transitions of color ≥ c that lie in an SCC (of that
//!    subgraph) containing a transition of color c are on a rejecting cycle.
//! 2. B = the transitions inside an SCC of the whole graph on no rejecting cycle.
//! 3. For each odd c: if the transitions of color ≥ c not in B have an SCC with
//!    a transition t0 of color c, an accepting cycle avoids B and the language is
//!    not DBA-recognizable. Otherwise the same graph with Büchi transitions B
//!    recognizes it (KPB: a deterministic automaton is DBA-realizable iff it is
//!    Büchi-type on its own structure).
//! 4. Witness: u reaches t0, v is a closed walk through t0 inside that SCC
//!    (accepting), w a closed walk through t0 and an even color e < c; then
//!    u·v^ω is in the language and u·(v^k·w)^ω is not, for every k ≥ 1, so no
//!    DBA exists.
//!
//! Cost: O(#colors · |transitions|).

use super::Dpa;
use crate::automata::dba::Dtba;
use crate::automata::graph::sccs;
use crate::automata::letters::Letter;

/// Why no DBA exists: `prefix · cycle^ω` is accepted, and
/// `prefix · (cycle^k · spoiler)^ω` is rejected for every k ≥ 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Witness {
    pub prefix: Vec<Letter>,
    pub cycle: Vec<Letter>,
    pub spoiler: Vec<Letter>,
}

/// The DBA (as a DTBA on the DPA's structure), or a witness that none exists.
pub fn to_dtba(dpa: &Dpa) -> Result<Dtba, Witness> {
    let l = dpa.num_letters();
    let n = dpa.num_states();
    let t_count = n * l;
    let src = |t: usize| t / l;
    let dst = |t: usize| dpa.next[t] as usize;
    let mut colors: Vec<u32> = dpa.color.clone();
    colors.sort_unstable();
    colors.dedup();
    // SCCs of the subgraph of transitions satisfying `keep`; returns, per
    // transition, the SCC id if both ends are in the same SCC.
    let inner = |keep: &dyn Fn(usize) -> bool| -> Vec<Option<u32>> {
        let (comp, _) = sccs(n, |q| {
            (0..l)
                .map(move |i| q as usize * l + i)
                .filter(|&t| keep(t))
                .map(|t| dpa.next[t])
                .collect::<Vec<_>>()
        });
        (0..t_count)
            .map(|t| (keep(t) && comp[src(t)] == comp[dst(t)]).then_some(comp[src(t)]))
            .collect()
    };
    // 1. Transitions on rejecting cycles.
    let mut on_rejecting = vec![false; t_count];
    for &c in colors.iter().filter(|c| *c % 2 == 0) {
        let sub = inner(&|t| dpa.color[t] >= c);
        let mut has_c = rustc_hash::FxHashSet::default();
        for t in 0..t_count {
            if let Some(s) = sub[t]
                && dpa.color[t] == c
            {
                has_c.insert(s);
            }
        }
        for t in 0..t_count {
            if let Some(s) = sub[t]
                && has_c.contains(&s)
            {
                on_rejecting[t] = true;
            }
        }
    }
    // 2. The Büchi set.
    let whole = inner(&|_| true);
    let in_b: Vec<bool> = (0..t_count)
        .map(|t| whole[t].is_some() && !on_rejecting[t])
        .collect();
    // 3. The test.
    for &c in colors.iter().filter(|c| *c % 2 == 1) {
        let keep = |t: usize| !in_b[t] && dpa.color[t] >= c;
        let sub = inner(&keep);
        if let Some(t0) = (0..t_count).find(|&t| sub[t].is_some() && dpa.color[t] == c) {
            return Err(witness(dpa, t0, &keep, &sub));
        }
    }
    Ok(Dtba {
        letters: dpa.letters.clone(),
        init: dpa.init,
        next: dpa.next.clone(),
        acc: in_b,
    })
}

/// Shortest path of transitions from state `from` to state `to` using only
/// transitions allowed by `ok`; `None` if unreachable.
fn path(dpa: &Dpa, from: usize, to: usize, ok: &dyn Fn(usize) -> bool) -> Option<Vec<usize>> {
    let l = dpa.num_letters();
    crate::automata::graph::shortest_path(dpa.num_states(), from as u32, to as u32, |q, out| {
        let q = q as usize;
        out.extend(
            (q * l..(q + 1) * l)
                .filter(|&t| ok(t))
                .map(|t| (dpa.next[t], t)),
        )
    })
}

fn letters_of(dpa: &Dpa, ts: &[usize]) -> Vec<Letter> {
    let l = dpa.num_letters();
    ts.iter().map(|&t| dpa.letters[t % l]).collect()
}

fn witness(dpa: &Dpa, t0: usize, keep: &dyn Fn(usize) -> bool, sub: &[Option<u32>]) -> Witness {
    let l = dpa.num_letters();
    let (s0, d0) = (t0 / l, dpa.next[t0] as usize);
    let prefix = path(dpa, dpa.init as usize, s0, &|_| true).unwrap_or_default();
    // v: t0, then back to s0 inside the same SCC of the kept subgraph.
    let scc = sub[t0];
    let in_scc = |t: usize| keep(t) && sub[t] == scc;
    let mut cycle = vec![t0];
    cycle.extend(path(dpa, d0, s0, &in_scc).unwrap_or_default());
    // w: a rejecting closed walk through t0 with an even color e < c.
    let c = dpa.color[t0];
    let mut spoiler = Vec::new();
    let mut es: Vec<u32> = dpa
        .color
        .iter()
        .copied()
        .filter(|e| e % 2 == 0 && *e < c)
        .collect();
    es.sort_unstable();
    es.dedup();
    'outer: for e in es {
        let ok = |t: usize| dpa.color[t] >= e;
        // Find a transition t1 of color e with s0 → src(t1) and dst(t1) → s0
        // inside `color ≥ e`, t0's destination leading back.
        for t1 in (0..dpa.color.len()).filter(|&t| dpa.color[t] == e) {
            let (s1, d1) = (t1 / l, dpa.next[t1] as usize);
            if let (Some(a), Some(b)) = (path(dpa, d0, s1, &ok), path(dpa, d1, s0, &ok)) {
                spoiler.push(t0);
                spoiler.extend(a);
                spoiler.push(t1);
                spoiler.extend(b);
                break 'outer;
            }
        }
    }
    Witness {
        prefix: letters_of(dpa, &prefix),
        cycle: letters_of(dpa, &cycle),
        spoiler: letters_of(dpa, &spoiler),
    }
}
