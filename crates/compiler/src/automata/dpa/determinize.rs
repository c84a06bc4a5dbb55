//! Büchi to deterministic parity: Safra trees in Piterman's compact form
//! ("From nondeterministic Büchi and Streett automata to deterministic parity
//! automata", LMCS 2007), in Redziejowski's brace formulation ("An improved
//! construction of deterministic omega-automaton using derivatives", Fundam.
//! Inform. 2012), for transition-based acceptance.
//!
//! A macrostate places each present NBA state at its innermost brace, or at top
//! level. Braces are numbered in creation order (older is smaller); a brace's
//! parent is older than it. The successor on a letter:
//!
//! 1. Branch and step: for each placed state q (brace b), its successors by
//!    non-accepting edges go to b; its successors by accepting edges go to one
//!    new brace, child of b, numbered after all existing braces.
//! 2. Horizontal merge: a state placed several times keeps one place: comparing
//!    the brace chains from the top, at the first difference the older brace
//!    wins; if one chain extends the other, the deeper place wins.
//! 3. Remove empty braces; an old brace removed is *red* at its number i.
//! 4. Vertical merge: an old brace holding no state directly (all its states are
//!    in sub-braces) is *green* at i: its descendants' states move up to it and
//!    the descendants are removed.
//! 5. Renumber the braces 0.. keeping their order.
//!
//! The transition's color is the least of 2i (red at i) and 2i+1 (green at i),
//! or 2K (K = NBA states + 1) with no event: min-parity, odd accepting. A run
//! accepts iff some brace is eventually never removed and green infinitely often.
//!
//! SCC-aware (as Spot's `tgba_determinize`): a successor across an SCC boundary
//! of the input starts afresh, at top level, or in a new top-level brace when its
//! SCC can accept, since the nesting built in the old SCC cannot matter to it.
//!
//! Cost: at most n^O(n) macrostates for n NBA states (Piterman's bound),
//! bounded by `max_states`.

use rustc_hash::FxHashMap as HashMap;

use super::Dpa;
use crate::automata::letters::Letter;
use crate::automata::tgba::Tgba;

pub use crate::automata::TooLarge;

const TOP: u32 = u32::MAX;

/// A macrostate: `place[k] = (nba state, brace or TOP)`, sorted by state;
/// `parent[b]` is the parent brace of brace b (or TOP).
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub(crate) struct Macro {
    place: Vec<(u32, u32)>,
    parent: Vec<u32>,
}

impl Macro {
    /// The initial macrostate: the NBA's initial states at top level.
    pub(crate) fn start(init: impl IntoIterator<Item = u32>) -> Macro {
        let mut place: Vec<(u32, u32)> = init.into_iter().map(|q| (q, TOP)).collect();
        place.sort_unstable();
        place.dedup();
        Macro {
            place,
            parent: Vec::new(),
        }
    }

    /// The NBA states it holds, in increasing order.
    pub(crate) fn states(&self) -> impl Iterator<Item = u32> + '_ {
        self.place.iter().map(|&(q, _)| q)
    }
}

/// Determinizes a transition-based Büchi automaton (acceptance = mark bit 0).
pub fn determinize(tba: &Tgba, max_states: usize) -> Result<Dpa, TooLarge> {
    let l = tba.num_letters();
    let k = tba.num_states() as u32 + 1;
    let no_event = 2 * k;
    let start = Macro::start(tba.init.iter().copied());
    let mut index: HashMap<Macro, u32> = HashMap::default();
    let mut states: Vec<Macro> = Vec::new();
    index.insert(start.clone(), 0);
    states.push(start);
    let (comp, _, accepting) = tba.accepting_sccs();
    let sccs = Sccs { comp, accepting };
    let edge = |q: u32, i: u32| {
        let e = &tba.edges[q as usize][i as usize];
        (e.dst, e.marks & 1 == 1)
    };
    // The classes table is states × letters; past 2^24 entries (64 MiB) the
    // letters are stepped one by one instead.
    let classes = (tba.num_states().saturating_mul(l) <= 1 << 24).then(|| letter_classes(tba));
    let mut next = Vec::new();
    let mut color = Vec::new();
    let mut head = 0;
    // The letters of one macrostate, grouped by the edges they enable at each
    // of its states; `done[g]` is group g's successor, computed at its first
    // letter (so states are numbered as if every letter were stepped).
    let mut group = vec![0u32; l];
    let mut refine: HashMap<(u32, u32), u32> = HashMap::default();
    let mut done: Vec<Option<(u32, u32)>> = Vec::new();
    let mut scratch = Scratch::default();
    let mut lists: Vec<Vec<u32>> = Vec::new();
    while head < states.len() {
        let m = states[head].clone();
        head += 1;
        let groups = match &classes {
            Some(LetterClasses { classes, .. }) => {
                group.fill(0);
                let mut groups = 1u32;
                for &(q, _) in &m.place {
                    refine.clear();
                    let cls = &classes[q as usize];
                    for (a, g) in group.iter_mut().enumerate() {
                        let n = refine.len() as u32;
                        *g = *refine.entry((*g, cls[a])).or_insert(n);
                    }
                    groups = refine.len() as u32;
                }
                groups
            }
            None => {
                for (a, g) in group.iter_mut().enumerate() {
                    *g = a as u32;
                }
                l as u32
            }
        };
        done.clear();
        done.resize(groups as usize, None);
        for a in 0..l as Letter {
            if let Some((id, c)) = done[group[a as usize] as usize] {
                next.push(id);
                color.push(c);
                continue;
            }
            let (succ, c) = match &classes {
                Some(lc) => {
                    let on = |k: usize| {
                        let q = m.place[k].0 as usize;
                        lc.enabled[q][lc.classes[q][a as usize] as usize].as_slice()
                    };
                    step(edge, &sccs, &m, on, no_event, &mut scratch)
                }
                None => {
                    // The edges letter a enables, tested one by one (into
                    // buffers kept across letters).
                    lists.resize_with(lists.len().max(m.place.len()), Vec::new);
                    for (list, &(q, _)) in lists.iter_mut().zip(&m.place) {
                        let edges = &tba.edges[q as usize];
                        list.clear();
                        list.extend(
                            (0..edges.len() as u32)
                                .filter(|&i| edges[i as usize].letters.contains(a)),
                        );
                    }
                    step(
                        edge,
                        &sccs,
                        &m,
                        |k| lists[k].as_slice(),
                        no_event,
                        &mut scratch,
                    )
                }
            };
            let id = match index.get(&succ) {
                Some(&id) => id,
                None => {
                    if states.len() >= max_states {
                        return Err(TooLarge {
                            states: states.len() + 1,
                        });
                    }
                    let id = states.len() as u32;
                    index.insert(succ.clone(), id);
                    states.push(succ);
                    id
                }
            };
            done[group[a as usize] as usize] = Some((id, c));
            next.push(id);
            color.push(c);
        }
    }
    Ok(Dpa {
        letters: tba.alphabet.valuations(),
        init: 0,
        next,
        color,
    })
}

/// `classes[q][a]`: letter a's class at state q, letters with the same
/// enabled edges sharing one; `enabled[q][c]`: the edges of q that class c
/// enables. [`step`] reads a letter only through the edges it enables at
/// each placed state, so letters whose classes agree at every state of a
/// macrostate have the same successor and color there.
struct LetterClasses {
    classes: Vec<Vec<u32>>,
    enabled: Vec<Vec<Vec<u32>>>,
}

fn letter_classes(tba: &Tgba) -> LetterClasses {
    let l = tba.num_letters();
    let mut ids: HashMap<Vec<u32>, u32> = HashMap::default();
    let mut enabled: Vec<u32> = Vec::new();
    let mut lists: Vec<Vec<Vec<u32>>> = Vec::with_capacity(tba.num_states());
    let classes = (0..tba.num_states())
        .map(|q| {
            ids.clear();
            let mut list: Vec<Vec<u32>> = Vec::new();
            let row = (0..l as Letter)
                .map(|a| {
                    enabled.clear();
                    enabled.extend(
                        tba.edges[q]
                            .iter()
                            .enumerate()
                            .filter(|(_, e)| e.letters.contains(a))
                            .map(|(i, _)| i as u32),
                    );
                    if let Some(&c) = ids.get(&enabled) {
                        return c;
                    }
                    let c = ids.len() as u32;
                    ids.insert(enabled.clone(), c);
                    list.push(enabled.clone());
                    c
                })
                .collect();
            lists.push(list);
            row
        })
        .collect();
    LetterClasses {
        classes,
        enabled: lists,
    }
}

/// How many braces lead from the top down to `b` (0 for TOP).
fn depth(parent: &[u32], mut b: u32) -> usize {
    let mut d = 0;
    while b != TOP {
        d += 1;
        b = parent[b as usize];
    }
    d
}

/// Does placement at brace `a` win over placement at brace `b`? Comparing
/// their chains of braces from the top: at the first difference the older
/// (smaller) brace wins; if one chain extends the other, the longer wins.
/// Walked up from both ends, without building the chains.
fn wins(parent: &[u32], a: u32, b: u32) -> bool {
    let (da, db) = (depth(parent, a), depth(parent, b));
    let (mut x, mut y) = (a, b);
    for _ in db..da {
        x = parent[x as usize];
    }
    for _ in da..db {
        y = parent[y as usize];
    }
    if x == y {
        return da > db;
    }
    // Same depth, different braces: climb to the children of the common
    // ancestor (the first difference of the chains).
    while parent[x as usize] != parent[y as usize] {
        x = parent[x as usize];
        y = parent[y as usize];
    }
    x < y
}

/// SCC information of the input automaton: each state's SCC, and
/// whether each SCC can accept.
pub(crate) struct Sccs {
    pub comp: Vec<u32>,
    pub accepting: Vec<bool>,
}

/// Buffers of [`step`], reused across its calls: `placed[q]` is NBA state
/// q's brace in the successor (or [`UNPLACED`]), `touched` the states placed.
#[derive(Default)]
pub(crate) struct Scratch {
    placed: Vec<u32>,
    touched: Vec<u32>,
}

/// Not (yet) placed in the successor macrostate.
const UNPLACED: u32 = u32::MAX - 1;

/// The successor of macrostate `m` and its color on a letter that enables,
/// at the k-th state placed in `m`, the edges `on(k)` (indices into that
/// state's edges); `edge(q, i)` is edge i of NBA state q: its destination
/// and whether it accepts. The letter is read only through `on`, so the
/// explicit route passes each letter's enabled edges and the symbolic one
/// each region of letters that enable the same edges.
pub(crate) fn step<'s>(
    edge: impl Fn(u32, u32) -> (u32, bool),
    sccs: &Sccs,
    m: &Macro,
    on: impl Fn(usize) -> &'s [u32],
    no_event: u32,
    scratch: &mut Scratch,
) -> (Macro, u32) {
    let mut parent = m.parent.clone();
    // 1. Branch and step. `placed[q] = brace`.
    let Scratch { placed, touched } = scratch;
    // One entry per NBA state (each has its SCC).
    placed.resize(sccs.comp.len(), UNPLACED);
    touched.clear();
    for (k, &(q, b)) in m.place.iter().enumerate() {
        branch(&edge, sccs, (q, b), on(k), &mut parent, placed, touched);
    }
    finish(m.parent.len() as u32, parent, placed, touched, no_event)
}

/// Phase 1 for one placed state (q at brace b) on the edges `on`: each
/// successor placed (an older or deeper place wins), accepting edges into
/// one new brace below b, edges leaving q's SCC into one new top-level
/// brace (or at top level when that SCC cannot accept).
fn branch(
    edge: &impl Fn(u32, u32) -> (u32, bool),
    sccs: &Sccs,
    (q, b): (u32, u32),
    on: &[u32],
    parent: &mut Vec<u32>,
    placed: &mut [u32],
    touched: &mut Vec<u32>,
) {
    let mut put = |q: u32, b: u32, parent: &[u32]| {
        let cur = placed[q as usize];
        if cur == UNPLACED {
            touched.push(q);
            placed[q as usize] = b;
        } else if wins(parent, b, cur) {
            placed[q as usize] = b;
        }
    };
    let mut fresh: Option<u32> = None;
    let mut fresh_top: Option<u32> = None;
    for &i in on {
        let (dst, accepting) = edge(q, i);
        let target_scc = sccs.comp[dst as usize];
        if sccs.comp[q as usize] != target_scc {
            // Leaving the SCC: the history of q's SCC does not matter for q'.
            // It starts afresh, at top level, or in a new top-level brace if
            // its SCC can accept.
            if sccs.accepting[target_scc as usize] {
                let nb = *fresh_top.get_or_insert_with(|| {
                    parent.push(TOP);
                    (parent.len() - 1) as u32
                });
                put(dst, nb, parent);
            } else {
                put(dst, TOP, parent);
            }
        } else if accepting {
            let nb = *fresh.get_or_insert_with(|| {
                parent.push(b);
                (parent.len() - 1) as u32
            });
            put(dst, nb, parent);
        } else {
            put(dst, b, parent);
        }
    }
}

/// Phases 2–5 on the branched successor (`placed` of the states in
/// `touched`, braces `parent`, the first `old` of them the macrostate's):
/// the successor macrostate and the transition's color. Leaves every
/// entry of `placed` unplaced.
fn finish(
    old: u32,
    parent: Vec<u32>,
    placed: &mut [u32],
    touched: &[u32],
    no_event: u32,
) -> (Macro, u32) {
    // 2. (Horizontal merge happened in `put`.) Count states at or below braces.
    let nb = parent.len();
    let mut direct = vec![0usize; nb];
    let mut below = vec![0usize; nb];
    for &q in touched.iter() {
        let b = placed[q as usize];
        if b != TOP {
            direct[b as usize] += 1;
            let mut x = b;
            while x != TOP {
                below[x as usize] += 1;
                x = parent[x as usize];
            }
        }
    }
    let mut event = no_event;
    // 3. Remove empty braces: an old one removed is red.
    let alive: Vec<bool> = (0..nb).map(|b| below[b] > 0).collect();
    for b in 0..old as usize {
        if !alive[b] {
            event = event.min(2 * b as u32);
        }
    }
    // 4. Vertical merge, parents first (a parent is older, so numbered lower):
    // an old brace with no state directly at it is green and absorbs its
    // descendants.
    let mut green = vec![false; nb];
    let mut absorbed_by = vec![TOP; nb];
    for b in 0..nb {
        if !alive[b] {
            continue;
        }
        let p = parent[b];
        if p != TOP && (green[p as usize] || absorbed_by[p as usize] != TOP) {
            absorbed_by[b] = if green[p as usize] {
                p
            } else {
                absorbed_by[p as usize]
            };
            continue;
        }
        if (b as u32) < old && direct[b] == 0 {
            green[b] = true;
            event = event.min(2 * b as u32 + 1);
        }
    }
    // 5. Renumber the remaining braces in order.
    let mut renum = vec![TOP; nb];
    let mut new_parent = Vec::new();
    for b in 0..nb {
        if alive[b] && absorbed_by[b] == TOP {
            renum[b] = new_parent.len() as u32;
            let p = parent[b];
            new_parent.push(if p == TOP { TOP } else { renum[p as usize] });
        }
    }
    let home = |b: u32| -> u32 {
        if b == TOP {
            TOP
        } else if absorbed_by[b as usize] != TOP {
            renum[absorbed_by[b as usize] as usize]
        } else {
            renum[b as usize]
        }
    };
    let mut place: Vec<(u32, u32)> = touched
        .iter()
        .map(|&q| {
            let b = std::mem::replace(&mut placed[q as usize], UNPLACED);
            (q, home(b))
        })
        .collect();
    place.sort_unstable();
    (
        Macro {
            place,
            parent: new_parent,
        },
        event,
    )
}
