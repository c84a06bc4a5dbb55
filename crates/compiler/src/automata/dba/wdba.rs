//! The minimal weak DBA of an obligation property: the powerset construction of
//! Dax, Eisinger & Klaedtke ("Mechanizing the powerset construction for
//! restricted classes of ω-automata", ATVA 2007) and the minimization of weak
//! DBAs by Löding ("Efficient minimization of deterministic weak ω-automata",
//! IPL 79, 2001).
//!
//! 1. D = the subset construction of the TGBA, ignoring acceptance (∅ is a dead
//!    state).
//! 2. An SCC of D is accepting iff the product TGBA × D has an SCC that carries
//!    every acceptance set and whose D-part lies in it.
//! 3. Löding's coloring, successors first: K even > #SCCs; l = the least color
//!    of a successor SCC (K+1 if none); a trivial SCC gets l, an accepting SCC
//!    the largest even ≤ l, a rejecting one the largest odd ≤ l. SCCs from which
//!    no accepting SCC is reachable become one rejecting sink.
//! 4. Moore minimization with even colors final; final states are the Büchi
//!    states of the result.
//!
//! The result always accepts a superset of the TGBA's language, and exactly its
//! language when that language is an obligation; the caller decides (see
//! `automata::translate`).
//!
//! Cost: the powerset is exponential in the TGBA in the worst case, bounded by
//! `max_states`; the rest is linear in D × TGBA.

use rustc_hash::FxHashMap as HashMap;

use super::minimize::minimize;
use super::{Dba, Dtba};
use crate::automata::graph::sccs;
use crate::automata::letters::{Letter, LetterSet};
use crate::automata::tgba::Tgba;

pub use crate::automata::TooLarge;

/// The minimal WDBA candidate for the TGBA's language (see the module docs).
pub fn minimal_wdba(tgba: &Tgba, aps: Vec<String>, max_states: usize) -> Result<Dba, TooLarge> {
    let l = tgba.num_letters();
    let letters: Vec<Letter> = tgba.alphabet.valuations();
    // 1. Powerset.
    let mut index: HashMap<Vec<u32>, u32> = HashMap::default();
    let mut sets: Vec<Vec<u32>> = Vec::new();
    let mut start = tgba.init.clone();
    start.sort_unstable();
    index.insert(start.clone(), 0);
    sets.push(start);
    let mut next: Vec<u32> = Vec::new();
    // Per D-state, its letters grouped by D-successor, in the order of each
    // group's first letter (for the product in step 2).
    let mut classes: Vec<Vec<(u32, LetterSet)>> = Vec::new();
    let mut head = 0;
    while head < sets.len() {
        let atoms = atoms_symbolic(tgba, &sets[head], l)
            .unwrap_or_else(|| atoms_explicit(tgba, &sets[head], l));
        head += 1;
        // Discover successors in letter order, as a letter-by-letter
        // construction would (the numbering of D-states depends on it).
        let mut atoms: Vec<(Letter, LetterSet, Vec<u32>)> = atoms
            .into_iter()
            .filter_map(|(a, d)| a.first().map(|f| (f, a, d)))
            .collect();
        atoms.sort_unstable_by_key(|x| x.0);
        let row = next.len();
        next.resize(row + l, 0);
        let mut cs: Vec<(u32, LetterSet)> = Vec::new();
        for (_, a, d) in atoms {
            let id = match index.get(d.as_slice()) {
                Some(&id) => id,
                None => {
                    if sets.len() >= max_states {
                        return Err(TooLarge {
                            states: sets.len() + 1,
                        });
                    }
                    let id = sets.len() as u32;
                    index.insert(d.clone(), id);
                    sets.push(d);
                    id
                }
            };
            for i in a.iter() {
                next[row + i as usize] = id;
            }
            // The atoms have distinct successor sets, hence distinct ids.
            cs.push((id, a));
        }
        classes.push(cs);
    }
    let n = sets.len();
    // 2. Accepting SCCs of D, through the product TGBA × D.
    let nx = &next;
    let (dcomp, dcomps) = sccs(n, |d| {
        (0..l)
            .map(move |i| nx[d as usize * l + i])
            .collect::<Vec<_>>()
    });
    let pairs = Pairs::of(&sets);
    let pair_id = |t: u32, d: u32| pairs.id(&sets, t, d);
    let mut padj: Vec<Vec<(u32, u64)>> = vec![Vec::new(); pairs.pairs.len()];
    for (p, &(t, d)) in pairs.pairs.iter().enumerate() {
        for e in &tgba.edges[t as usize] {
            for (dn, set) in &classes[d as usize] {
                if e.letters.intersects(set) {
                    padj[p].push((pair_id(e.dst, *dn), e.marks));
                }
            }
        }
    }
    let (_, pcomps, pacc) = crate::automata::graph::accepting_sccs(&padj, tgba.all_marks());
    let mut dacc = vec![false; dcomps.len()];
    for (states, acc) in pcomps.iter().zip(pacc) {
        if acc {
            let d = pairs.pairs[states[0] as usize].1;
            dacc[dcomp[d as usize] as usize] = true;
        }
    }
    Ok(coloured_minimum(
        &next,
        l,
        Sccs {
            init: 0,
            comp: dcomp,
            comps: dcomps,
        },
        &dacc,
        aps,
        letters,
    ))
}

/// The initial state and the SCCs (successors first) of an automaton.
struct Sccs {
    init: u32,
    comp: Vec<u32>,
    comps: Vec<Vec<u32>>,
}

/// The pairs (t, d) of the product tableau × powerset with t ∈ sets[d]
/// (sorted sets), numbered by offset[d] + t's position in sets[d].
pub(crate) struct Pairs {
    pub(crate) pairs: Vec<(u32, u32)>,
    offset: Vec<u32>,
}

impl Pairs {
    pub(crate) fn of(sets: &[Vec<u32>]) -> Pairs {
        let mut offset = Vec::with_capacity(sets.len());
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        for (d, set) in sets.iter().enumerate() {
            offset.push(pairs.len() as u32);
            pairs.extend(set.iter().map(|&t| (t, d as u32)));
        }
        Pairs { pairs, offset }
    }

    /// The number of (t, d); `t` must be in `sets[d]`.
    pub(crate) fn id(&self, sets: &[Vec<u32>], t: u32, d: u32) -> u32 {
        let pos = sets[d as usize]
            .binary_search(&t)
            .expect("t in its D-state");
        self.offset[d as usize] + pos as u32
    }
}

/// The minimal WDBA of a complete *weak* DBA (every SCC's states all
/// accepting or all rejecting), such as the product of two weak DBAs with
/// both accepting: steps 3 and 4 of the module docs, an SCC being accepting
/// iff its states are. O(|Q| · |Σ|) and the minimization.
pub fn minimal_wdba_of_weak(d: &Dba) -> Dba {
    let (n, l) = (d.num_states(), d.num_letters());
    let (comp, comps) = sccs(n, |q| d.next[q as usize * l..(q as usize + 1) * l].to_vec());
    let dacc: Vec<bool> = comps.iter().map(|c| d.accepting[c[0] as usize]).collect();
    coloured_minimum_of(d, comp, comps, &dacc)
}

/// [`coloured_minimum`] of a complete DBA `d` whose SCCs are (`comp`,
/// `comps`) and accepting SCCs `dacc`.
fn coloured_minimum_of(d: &Dba, comp: Vec<u32>, comps: Vec<Vec<u32>>, dacc: &[bool]) -> Dba {
    coloured_minimum(
        &d.next,
        d.num_letters(),
        Sccs {
            init: d.init,
            comp,
            comps,
        },
        dacc,
        d.aps.clone(),
        d.letters.clone(),
    )
}

/// The minimal WDBA of L(d) for a complete state-based DBA `d`, when that
/// language is an obligation; `None` when it is not. By Landweber's theorem
/// (a language recognized by a deterministic Büchi automaton is also
/// co-Büchi, hence an obligation, iff no accepting loop contains a
/// rejecting one) L(d) is an obligation iff no SCC of `d` has both a cycle
/// through an accepting state and a cycle avoiding them; then an SCC is
/// accepting iff it has the former, and steps 3 and 4 give the minimal WDBA.
/// O(|Q| · |Σ|) and the minimization.
pub fn minimal_wdba_of_dba(d: &Dba) -> Option<Dba> {
    let (n, l) = (d.num_states(), d.num_letters());
    let row = |q: u32| &d.next[q as usize * l..(q as usize + 1) * l];
    let (comp, comps) = sccs(n, |q| row(q).to_vec());
    // Cycles inside one SCC that avoid the accepting states: nontrivial SCCs
    // of the graph restricted to rejecting states and to SCC-internal edges.
    let (_, rcomps) = sccs(n, |q| {
        if d.accepting[q as usize] {
            Vec::new()
        } else {
            row(q)
                .iter()
                .copied()
                .filter(|&r| !d.accepting[r as usize] && comp[r as usize] == comp[q as usize])
                .collect()
        }
    });
    // A component (of either graph) has a cycle iff it has two states or a
    // self-loop; an accepting state's self-loop is no edge of the second.
    let cyclic = |states: &[u32]| states.len() > 1 || row(states[0]).contains(&states[0]);
    let mut rejecting_cycle = vec![false; comps.len()];
    for states in &rcomps {
        let q = states[0];
        if !d.accepting[q as usize] && cyclic(states) {
            rejecting_cycle[comp[q as usize] as usize] = true;
        }
    }
    let mut dacc = vec![false; comps.len()];
    for (c, states) in comps.iter().enumerate() {
        let accepting_cycle = cyclic(states) && states.iter().any(|&q| d.accepting[q as usize]);
        if accepting_cycle && rejecting_cycle[c] {
            return None;
        }
        dacc[c] = accepting_cycle;
    }
    Some(coloured_minimum_of(d, comp, comps, &dacc))
}

/// Löding's coloring of a deterministic automaton (IPL 2001) by its SCCs
/// `comps` (successors first; `comp[q]` the SCC of q), `accepting` saying
/// which are: per SCC its color (even when accepting, the least of its
/// successors' adjusted to its parity, a trivial SCC taking its successors'
/// least) and whether it can reach an accepting SCC. `succs(q)` lists q's
/// successors. O(states + edges).
pub(crate) fn loding_colors<I: IntoIterator<Item = u32>>(
    comp: &[u32],
    comps: &[Vec<u32>],
    accepting: &[bool],
    succs: impl Fn(u32) -> I,
) -> (Vec<u32>, Vec<bool>) {
    let k = 2 * (comps.len() as u32 + 1);
    let mut color = vec![0u32; comps.len()];
    let mut useful = vec![false; comps.len()];
    for (c, states) in comps.iter().enumerate() {
        let mut low = k + 1;
        let mut any_useful_succ = false;
        let mut trivial = states.len() == 1;
        for &d in states {
            for dn in succs(d) {
                let cn = comp[dn as usize] as usize;
                if cn == c {
                    trivial = false;
                } else {
                    low = low.min(color[cn]);
                    any_useful_succ |= useful[cn];
                }
            }
        }
        useful[c] = accepting[c] || any_useful_succ;
        color[c] = if trivial {
            low
        } else if accepting[c] {
            if low % 2 == 0 { low } else { low - 1 }
        } else if low % 2 == 1 {
            low
        } else {
            low - 1
        };
    }
    (color, useful)
}

/// Steps 3 and 4: Löding's coloring of a complete deterministic automaton
/// (`next`, `l` letters) whose accepting SCCs are `dacc`, then Moore
/// minimization.
fn coloured_minimum(
    next: &[u32],
    l: usize,
    g: Sccs,
    dacc: &[bool],
    aps: Vec<String>,
    letters: Vec<Letter>,
) -> Dba {
    let Sccs {
        init: init0,
        comp: dcomp,
        comps: dcomps,
    } = g;
    let n = dcomp.len();
    // 3. Löding's coloring.
    let (color, useful) = loding_colors(&dcomp, &dcomps, dacc, |d| {
        (0..l).map(move |i| next[d as usize * l + i])
    });
    // 4. Useless states into one sink, then Moore minimization.
    let sink = n as u32;
    let mut table: Vec<u32> = Vec::with_capacity((n + 1) * l);
    let mut accepting = Vec::with_capacity(n + 1);
    for d in 0..n {
        let c = dcomp[d] as usize;
        if !useful[c] {
            table.extend(std::iter::repeat_n(sink, l));
            accepting.push(false);
            continue;
        }
        for i in 0..l {
            let dn = next[d * l + i];
            table.push(if useful[dcomp[dn as usize] as usize] {
                dn
            } else {
                sink
            });
        }
        accepting.push(color[c] % 2 == 0);
    }
    table.extend(std::iter::repeat_n(sink, l));
    accepting.push(false);
    let init = if useful[dcomp[init0 as usize] as usize] {
        init0
    } else {
        sink
    };
    let raw = Dba {
        aps,
        letters,
        init,
        next: table,
        accepting,
    };
    minimize(&raw)
}

// The atoms of a D-state (a set of TGBA states): its letters grouped by
// their set of successors (sorted, deduplicated; the empty set included).
// Two ways to compute them, with the same result.

/// The atoms, symbolically: refine the full alphabet by each edge's letters,
/// each atom keeping its successors sorted and deduplicated, and merging
/// atoms whose successors agree (the partition by successor set is reached
/// whatever the order of merging, as an edge adds the same successor to every
/// letter it reads). O(edges · atoms) letter-set operations, so it gives up
/// (`None`) once that exceeds the letter-by-letter cost, as it does when the
/// D-state has many successors (`F a0 & … & F a7`).
fn atoms_symbolic(tgba: &Tgba, set: &[u32], l: usize) -> Option<Vec<(LetterSet, Vec<u32>)>> {
    let words = l.div_ceil(64);
    let budget: usize = l + set
        .iter()
        .flat_map(|&s| &tgba.edges[s as usize])
        .map(|e| e.letters.count())
        .sum::<usize>();
    let mut spent = 0usize;
    let mut atoms: Vec<(LetterSet, Vec<u32>)> = vec![(LetterSet::full(l), Vec::new())];
    let with = |dsts: &[u32], t: u32| -> Option<Vec<u32>> {
        match dsts.binary_search(&t) {
            Ok(_) => None,
            Err(at) => {
                let mut d = Vec::with_capacity(dsts.len() + 1);
                d.extend_from_slice(&dsts[..at]);
                d.push(t);
                d.extend_from_slice(&dsts[at..]);
                Some(d)
            }
        }
    };
    for &s in set {
        for e in &tgba.edges[s as usize] {
            spent += atoms.len() * words;
            if spent > budget {
                return None;
            }
            let mut split: Vec<(LetterSet, Vec<u32>)> = Vec::new();
            let mut changed = false;
            for (a, dsts) in atoms.iter_mut() {
                if !a.intersects(&e.letters) {
                    continue;
                }
                let Some(d) = with(dsts, e.dst) else {
                    continue;
                };
                changed = true;
                if a.is_subset(&e.letters) {
                    *dsts = d;
                    continue;
                }
                let inside = a.and(&e.letters);
                *a = a.minus(&e.letters);
                split.push((inside, d));
            }
            if !changed {
                continue;
            }
            atoms.extend(split);
            // Atoms that reached the same successors are one atom.
            let mut at: HashMap<Vec<u32>, usize> = HashMap::default();
            let mut merged: Vec<(LetterSet, Vec<u32>)> = Vec::with_capacity(atoms.len());
            for (a, d) in atoms {
                match at.get(&d) {
                    Some(&i) => merged[i].0.or_assign(&a),
                    None => {
                        at.insert(d.clone(), merged.len());
                        merged.push((a, d));
                    }
                }
            }
            atoms = merged;
        }
    }
    Some(atoms)
}

/// The atoms letter by letter: the successors of each letter, then letters grouped by
/// them. O(Σ |letters of an edge| + |Σ|) hash operations.
fn atoms_explicit(tgba: &Tgba, set: &[u32], l: usize) -> Vec<(LetterSet, Vec<u32>)> {
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); l];
    for &s in set {
        for e in &tgba.edges[s as usize] {
            for a in e.letters.iter() {
                buckets[a as usize].push(e.dst);
            }
        }
    }
    let mut at: HashMap<Vec<u32>, usize> = HashMap::default();
    let mut res: Vec<(LetterSet, Vec<u32>)> = Vec::new();
    for (i, mut b) in buckets.into_iter().enumerate() {
        b.sort_unstable();
        b.dedup();
        match at.get(&b) {
            Some(&j) => res[j].0.insert(i as Letter),
            None => {
                at.insert(b.clone(), res.len());
                res.push((LetterSet::single(l, i as Letter), b));
            }
        }
    }
    res
}

/// A complete deterministic TGBA as a [`Dtba`] after degeneralization, for the
/// deterministic route. `tgba` must be deterministic.
pub fn deterministic_tgba_to_dtba(tgba: &Tgba) -> Dtba {
    let tba = tgba.degeneralize();
    let l = tba.num_letters();
    let n = tba.num_states();
    let mut next = vec![super::NONE; n.max(1) * l];
    let mut acc = vec![false; n.max(1) * l];
    for (q, es) in tba.edges.iter().enumerate() {
        for e in es {
            for a in e.letters.iter() {
                next[q * l + a as usize] = e.dst;
                acc[q * l + a as usize] = e.marks & 1 == 1;
            }
        }
    }
    Dtba {
        letters: tba.alphabet.valuations(),
        init: tba.init.first().copied().unwrap_or(super::NONE),
        next,
        acc,
    }
}
