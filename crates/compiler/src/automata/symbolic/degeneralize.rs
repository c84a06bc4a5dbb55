//! The DBA of a formula whose tableau, reduced by direct simulation, is
//! deterministic, with BDD labels: the smaller of the explicit route's two
//! candidates for such a tableau, over labels instead of a table of 2^|AP|
//! letters (`G (a0 -> F (a1 & … & a16))`: two tableau states, whatever the
//! number of propositions), each Moore-minimized:
//!
//! - the transition-based degeneralization (`Tgba::degeneralize`: the next
//!   set awaited, an edge accepting when it completes the round) made
//!   state-based (`Dtba::to_state_based`: a state on no rejecting cycle
//!   accepting outright, two copies only where an accepting edge of its
//!   SCC enters a state on a rejecting cycle);
//! - state-based degeneralization by a level counter that advances past
//!   every consecutive acceptance set an edge carries and is reset between
//!   SCCs and inside rejecting ones (`Tgba::degeneralize_to_dba`; Babiak,
//!   Badie, Duret-Lutz, Křetínský & Strejček, SPIN 2013).
//!
//! The explicit route offers this automaton among others and keeps the
//! smallest, then runs merge-and-verify, so within 16 propositions its
//! answer can have fewer states:
//! [`crate::automata::translate::translate_symbolic`] takes this route only
//! past 16, where the explicit route cannot run
//! (`lasso::symbolic_degeneralization_keeps_the_language` checks the
//! language against the explicit route's within 16 and lassos past them).
//!
//! Invariant: the result accepts the tableau's language, which is the
//! formula's: each run of a deterministic automaton is the only one on its
//! word, and the level reaches k (every set seen, in order) infinitely often
//! iff the run sees every set infinitely often inside an accepting SCC.
//!
//! Cost: the tableau and its simulation (as on the obligation route), the
//! determinism check (one BDD conjunction per pair of a state's edges),
//! then per candidate at most k + 1 copies of each tableau state, one edge
//! per tableau edge and one into the sink; Moore.

use rustc_hash::FxHashMap as HashMap;

use super::SDba;
use super::bdd::{Bdd, Manager};
use super::simulation;
use super::wdba::{Coloured, Refused, minimal, reduced_tableau};
use crate::automata::dba::product::intern;
use crate::automata::graph::{accepting_sccs, sccs};
use crate::ltl::{Ap, Arena, Formula};

/// The DBA of `g` (normalized) over `aps` (at most 64) when its reduced
/// tableau is deterministic; `Ok(None)` when it is not.
pub fn translate(
    arena: &mut Arena,
    g: Formula,
    aps: &[Ap],
    max_states: usize,
) -> Result<Option<SDba>, Refused> {
    let mut m = Manager::new(aps.len());
    let (e, all, k) = reduced_tableau(arena, g, aps, &mut m, max_states)?;
    if !deterministic(&mut m, &e) {
        return Ok(None);
    }
    // As the explicit route offers them: the first unless the second is
    // smaller; one past the state limit leaves the other.
    let a = transition_based(&e, k, max_states).and_then(|t| state_based(&mut m, &t, max_states));
    let b = level_counter(&mut m, &e, k, all, max_states);
    let w = match (a, b) {
        (Ok(a), Ok(b)) if b.edges.len() < a.edges.len() => b,
        (Ok(a), _) => a,
        (Err(_), Ok(b)) => b,
        (Err(e), Err(_)) => return Err(e),
    };
    if m.exhausted() {
        return Err(Refused::Labels(m.size()));
    }
    let names = aps.iter().map(|&a| arena.ap_name(a).to_string()).collect();
    Ok(Some(SDba::new(names, m, w.init, w.edges, w.accepting)))
}

/// The sink's tableau state.
const SINK: u32 = u32::MAX;

/// State-based degeneralization with a level counter (the module docs),
/// Moore-minimized.
fn level_counter(
    m: &mut Manager,
    e: &simulation::Edges,
    k: u32,
    all: u64,
    max_states: usize,
) -> Result<Coloured, Refused> {
    let adj: Vec<Vec<(u32, u64)>> = e
        .iter()
        .map(|es| es.iter().map(|x| (x.1, x.2)).collect())
        .collect();
    let (comp, _, acc) = accepting_sccs(&adj, all);
    let init = if e.is_empty() { (SINK, 0) } else { (0, 0) };
    let (comp, acc) = (&comp, &acc);
    let step = |q: u32, j: u32| {
        e[q as usize].iter().map(move |&(l, d, marks)| {
            let inside = comp[q as usize] == comp[d as usize] && acc[comp[d as usize] as usize];
            let level = if !inside || k == 0 {
                0
            } else {
                let mut lv = if j == k { 0 } else { j };
                while lv < k && marks >> lv & 1 == 1 {
                    lv += 1;
                }
                lv
            };
            (l, (d, level))
        })
    };
    let accepts = |(q, j): (u32, u32)| q != SINK && acc[comp[q as usize] as usize] && j == k;
    explore(m, init, 0, step, accepts, max_states)
}

/// The complete automaton reached from `init` over keys (tableau state,
/// tag): `step` gives a key's edges (label, successor key), the letters no
/// edge reads go to the rejecting sink `(SINK, sink_tag)`, which loops;
/// edges to one key merged; accepting where `accepts` says; at most
/// `max_states` keys; then Moore.
fn explore<T, I>(
    m: &mut Manager,
    init: (u32, T),
    sink_tag: T,
    step: impl Fn(u32, T) -> I,
    accepts: impl Fn((u32, T)) -> bool,
    max_states: usize,
) -> Result<Coloured, Refused>
where
    T: Copy + Eq + std::hash::Hash,
    I: Iterator<Item = (Bdd, (u32, T))>,
{
    let mut index: HashMap<(u32, T), u32> = HashMap::default();
    let mut states: Vec<(u32, T)> = Vec::new();
    intern(&mut index, &mut states, init, max_states).map_err(Refused::Product)?;
    let mut edges: Vec<Vec<(Bdd, u32)>> = Vec::new();
    let mut head = 0;
    while head < states.len() {
        let (q, tag) = states[head];
        head += 1;
        if q == SINK {
            edges.push(vec![(Bdd::TRUE, (head - 1) as u32)]);
            continue;
        }
        let mut out: Vec<(Bdd, u32)> = Vec::new();
        let mut covered = Bdd::FALSE;
        for (l, key) in step(q, tag) {
            let id = intern(&mut index, &mut states, key, max_states).map_err(Refused::Product)?;
            covered = m.or(covered, l);
            match out.iter_mut().find(|x| x.1 == id) {
                Some(x) => x.0 = m.or(x.0, l),
                None => out.push((l, id)),
            }
        }
        let rest = m.and_not(Bdd::TRUE, covered);
        if rest != Bdd::FALSE {
            let id = intern(&mut index, &mut states, (SINK, sink_tag), max_states)
                .map_err(Refused::Product)?;
            out.push((rest, id));
        }
        edges.push(out);
        if m.exhausted() {
            return Err(Refused::Labels(m.size()));
        }
    }
    let accepting = states.iter().map(|&s| accepts(s)).collect();
    Ok(minimal(
        m,
        &Coloured {
            init: 0,
            edges,
            accepting,
        },
    ))
}

/// A deterministic transition-based Büchi automaton: per state, (label,
/// successor, accepting); state 0 initial; missing letters go nowhere.
pub(super) type Dtba = Vec<Vec<(Bdd, u32, bool)>>;

/// The tableau as a transition-based Büchi automaton (the explicit route's
/// `Tgba::degeneralize`): states (q, j), j the next set awaited; an edge
/// advances j past every consecutive set it carries and accepts when j
/// wraps around (then skips again from 0). With at most one set, the
/// tableau itself (with none, every edge accepts).
pub(super) fn transition_based(
    e: &simulation::Edges,
    k: u32,
    max_states: usize,
) -> Result<Dtba, Refused> {
    if k <= 1 {
        return Ok(e
            .iter()
            .map(|es| {
                es.iter()
                    .map(|&(l, d, marks)| (l, d, k == 0 || marks & 1 == 1))
                    .collect()
            })
            .collect());
    }
    if e.is_empty() {
        return Ok(Vec::new());
    }
    let mut index: HashMap<(u32, u32), u32> = HashMap::default();
    let mut states: Vec<(u32, u32)> = Vec::new();
    let mut id = |p: (u32, u32), states: &mut Vec<(u32, u32)>| {
        intern(&mut index, states, p, max_states).map_err(Refused::Product)
    };
    id((0, 0), &mut states)?;
    let mut out: Dtba = Vec::new();
    let mut head = 0;
    while head < states.len() {
        let (q, j) = states[head];
        head += 1;
        let mut row = Vec::with_capacity(e[q as usize].len());
        for &(l, d, marks) in &e[q as usize] {
            let mut nj = j;
            while nj < k && marks >> nj & 1 == 1 {
                nj += 1;
            }
            let (nj, acc) = if nj == k {
                let mut r = 0;
                while r < k && marks >> r & 1 == 1 {
                    r += 1;
                }
                (r % k, true)
            } else {
                (nj, false)
            };
            row.push((l, id((d, nj), &mut states)?, acc));
        }
        out.push(row);
    }
    Ok(out)
}

/// The state-based form of a DTBA (the explicit route's
/// `Dtba::to_state_based`): states (q, b), b whether the entering edge
/// accepted, (q, true) accepting; a state on no rejecting cycle of its SCC
/// is accepting outright, one that no accepting edge of its SCC enters is
/// one rejecting copy. Missing letters go to a rejecting sink. Then Moore.
pub(super) fn state_based(
    m: &mut Manager,
    t: &Dtba,
    max_states: usize,
) -> Result<Coloured, Refused> {
    let n = t.len();
    let (comp, comps) = sccs(n, |q| t[q as usize].iter().map(|x| x.1).collect::<Vec<_>>());
    let (rcomp, rcomps) = sccs(n, |q| {
        t[q as usize]
            .iter()
            .filter(|x| comp[x.1 as usize] == comp[q as usize] && !x.2)
            .map(|x| x.1)
            .collect::<Vec<_>>()
    });
    let on_rejecting: Vec<bool> = (0..n)
        .map(|q| {
            rcomps[rcomp[q] as usize].len() > 1 || t[q].iter().any(|x| x.1 == q as u32 && !x.2)
        })
        .collect();
    let mut in_cycle = vec![false; n];
    for c in &comps {
        let nontrivial = c.len() > 1 || t[c[0] as usize].iter().any(|x| x.1 == c[0]);
        for &q in c {
            in_cycle[q as usize] = nontrivial;
        }
    }
    let mut entered_acc = vec![false; n];
    for (q, es) in t.iter().enumerate() {
        for x in es {
            if comp[x.1 as usize] == comp[q] && x.2 {
                entered_acc[x.1 as usize] = true;
            }
        }
    }
    let copy = |d: u32, a: bool| -> (u32, bool) {
        if in_cycle[d as usize] && !on_rejecting[d as usize] {
            (d, true)
        } else if on_rejecting[d as usize] && entered_acc[d as usize] {
            (d, a)
        } else {
            (d, false)
        }
    };
    let init = if t.is_empty() {
        (SINK, false)
    } else {
        copy(0, false)
    };
    let step = |q: u32, _: bool| t[q as usize].iter().map(move |&(l, d, a)| (l, copy(d, a)));
    let accepts = |(q, b): (u32, bool)| q != SINK && b;
    explore(m, init, false, step, accepts, max_states)
}

/// Whether no two edges of a state share a letter (state 0 is the only
/// initial state of a tableau).
fn deterministic(m: &mut Manager, e: &simulation::Edges) -> bool {
    e.iter().all(|es| {
        es.iter()
            .enumerate()
            .all(|(i, a)| es[i + 1..].iter().all(|b| !m.intersects(a.0, b.0)))
    })
}
