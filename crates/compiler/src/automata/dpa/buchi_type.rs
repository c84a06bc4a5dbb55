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
//! The test reads a parity automaton only as a graph of transitions
//! ([`Transitions`]): the explicit [`Dpa`] (a transition per state and
//! letter) and the symbolic one with BDD labels
//! (`crate::automata::symbolic::parity`) share it.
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

/// A deterministic parity automaton as the test reads it: its transitions
/// numbered 0.., those out of a state consecutive.
pub trait Transitions {
    fn num_states(&self) -> usize;
    fn init(&self) -> u32;
    fn num_transitions(&self) -> usize;
    /// The transitions out of `q`.
    fn out(&self, q: u32) -> std::ops::Range<usize>;
    fn src(&self, t: usize) -> u32;
    fn dst(&self, t: usize) -> u32;
    fn color(&self, t: usize) -> u32;
}

impl Transitions for Dpa {
    fn num_states(&self) -> usize {
        Dpa::num_states(self)
    }
    fn init(&self) -> u32 {
        self.init
    }
    fn num_transitions(&self) -> usize {
        self.next.len()
    }
    fn out(&self, q: u32) -> std::ops::Range<usize> {
        let l = self.num_letters();
        q as usize * l..(q as usize + 1) * l
    }
    fn src(&self, t: usize) -> u32 {
        (t / self.num_letters()) as u32
    }
    fn dst(&self, t: usize) -> u32 {
        self.next[t]
    }
    fn color(&self, t: usize) -> u32 {
        self.color[t]
    }
}

/// The same transitions with every color shifted by one: the complement.
pub struct Complement<'a, T: Transitions>(pub &'a T);

impl<T: Transitions> Transitions for Complement<'_, T> {
    fn num_states(&self) -> usize {
        self.0.num_states()
    }
    fn init(&self) -> u32 {
        self.0.init()
    }
    fn num_transitions(&self) -> usize {
        self.0.num_transitions()
    }
    fn out(&self, q: u32) -> std::ops::Range<usize> {
        self.0.out(q)
    }
    fn src(&self, t: usize) -> u32 {
        self.0.src(t)
    }
    fn dst(&self, t: usize) -> u32 {
        self.0.dst(t)
    }
    fn color(&self, t: usize) -> u32 {
        self.0.color(t) + 1
    }
}

/// A [`Witness`] as transitions: `prefix · cycle^ω` accepted,
/// `prefix · (cycle^k · spoiler)^ω` rejected for every k ≥ 1.
#[derive(Clone, Debug, PartialEq)]
pub struct WitnessPaths {
    pub prefix: Vec<usize>,
    pub cycle: Vec<usize>,
    pub spoiler: Vec<usize>,
}

/// The DBA (as a DTBA on the DPA's structure), or a witness that none exists.
pub fn to_dtba(dpa: &Dpa) -> Result<Dtba, Witness> {
    let l = dpa.num_letters();
    let letters = |ts: Vec<usize>| ts.iter().map(|&t| dpa.letters[t % l]).collect();
    match buchi_set(dpa) {
        Ok(acc) => Ok(Dtba {
            letters: dpa.letters.clone(),
            init: dpa.init,
            next: dpa.next.clone(),
            acc,
        }),
        Err(w) => Err(Witness {
            prefix: letters(w.prefix),
            cycle: letters(w.cycle),
            spoiler: letters(w.spoiler),
        }),
    }
}

/// The Büchi transitions (the module docs' set B) when the automaton is
/// DBA-realizable on its own structure, or a witness that no DBA exists.
pub fn buchi_set<A: Transitions>(dpa: &A) -> Result<Vec<bool>, WitnessPaths> {
    let n = dpa.num_states();
    let t_count = dpa.num_transitions();
    let mut colors: Vec<u32> = (0..t_count).map(|t| dpa.color(t)).collect();
    colors.sort_unstable();
    colors.dedup();
    // SCCs of the subgraph of transitions satisfying `keep`; returns, per
    // transition, the SCC id if both ends are in the same SCC.
    let inner = |keep: &dyn Fn(usize) -> bool| -> Vec<Option<u32>> {
        let (comp, _) = sccs(n, |q| {
            dpa.out(q)
                .filter(|&t| keep(t))
                .map(|t| dpa.dst(t))
                .collect::<Vec<_>>()
        });
        (0..t_count)
            .map(|t| {
                let s = comp[dpa.src(t) as usize];
                (keep(t) && s == comp[dpa.dst(t) as usize]).then_some(s)
            })
            .collect()
    };
    // 1. Transitions on rejecting cycles.
    let mut on_rejecting = vec![false; t_count];
    for &c in colors.iter().filter(|c| *c % 2 == 0) {
        let sub = inner(&|t| dpa.color(t) >= c);
        let mut has_c = rustc_hash::FxHashSet::default();
        for t in 0..t_count {
            if let Some(s) = sub[t]
                && dpa.color(t) == c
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
        let keep = |t: usize| !in_b[t] && dpa.color(t) >= c;
        let sub = inner(&keep);
        if let Some(t0) = (0..t_count).find(|&t| sub[t].is_some() && dpa.color(t) == c) {
            return Err(witness(dpa, t0, &keep, &sub));
        }
    }
    Ok(in_b)
}

/// Shortest path of transitions from state `from` to state `to` using only
/// transitions allowed by `ok`; `None` if unreachable.
fn path<A: Transitions>(
    dpa: &A,
    from: u32,
    to: u32,
    ok: &dyn Fn(usize) -> bool,
) -> Option<Vec<usize>> {
    crate::automata::graph::shortest_path(dpa.num_states(), from, to, |q, out| {
        out.extend(dpa.out(q).filter(|&t| ok(t)).map(|t| (dpa.dst(t), t)))
    })
}

fn witness<A: Transitions>(
    dpa: &A,
    t0: usize,
    keep: &dyn Fn(usize) -> bool,
    sub: &[Option<u32>],
) -> WitnessPaths {
    let (s0, d0) = (dpa.src(t0), dpa.dst(t0));
    let prefix = path(dpa, dpa.init(), s0, &|_| true).unwrap_or_default();
    // v: t0, then back to s0 inside the same SCC of the kept subgraph.
    let scc = sub[t0];
    let in_scc = |t: usize| keep(t) && sub[t] == scc;
    let mut cycle = vec![t0];
    cycle.extend(path(dpa, d0, s0, &in_scc).unwrap_or_default());
    // w: a rejecting closed walk through t0 with an even color e < c.
    let c = dpa.color(t0);
    let mut spoiler = Vec::new();
    let mut es: Vec<u32> = (0..dpa.num_transitions())
        .map(|t| dpa.color(t))
        .filter(|e| e % 2 == 0 && *e < c)
        .collect();
    es.sort_unstable();
    es.dedup();
    'outer: for e in es {
        let ok = |t: usize| dpa.color(t) >= e;
        // Find a transition t1 of color e with s0 → src(t1) and dst(t1) → s0
        // inside `color ≥ e`, t0's destination leading back.
        for t1 in (0..dpa.num_transitions()).filter(|&t| dpa.color(t) == e) {
            let (s1, d1) = (dpa.src(t1), dpa.dst(t1));
            if let (Some(a), Some(b)) = (path(dpa, d0, s1, &ok), path(dpa, d1, s0, &ok)) {
                spoiler.push(t0);
                spoiler.extend(a);
                spoiler.push(t1);
                spoiler.extend(b);
                break 'outer;
            }
        }
    }
    WitnessPaths {
        prefix,
        cycle,
        spoiler,
    }
}
