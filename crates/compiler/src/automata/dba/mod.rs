//! Deterministic Büchi automata (DBA), the compiler's output: complete,
//! deterministic, with state-based acceptance (the paper's F ⊆ Q).
//!
//! The transition function is a table: `next[q * letters.len() + i]` is the
//! successor of q on `letters[i]`. `letters` is the alphabet in use, ascending
//! (all 2^k valuations, or a restriction such as Σ_M).
//!
//! Invariants of a [`Dba`]: every entry of `next` is a state (complete); `init`
//! is a state; `accepting.len()` is the number of states. A run on an infinite
//! word is accepting iff it visits accepting states infinitely often.
//!
//! Files: [`wdba`] builds the minimal weak DBA of an obligation (Dax, Eisinger
//! and Klaedtke; Löding); [`minimize`] merges language-equivalent states; this
//! file has the transition-based form ([`Dtba`]) and its conversion to
//! state-based acceptance, and runs on lasso words.

pub mod merge;
pub mod minimize;
pub mod product;
pub mod wdba;

use rustc_hash::FxHashMap as HashMap;

use super::letters::{Letter, LetterSet};

#[derive(Clone, Debug, PartialEq)]
pub struct Dba {
    pub aps: Vec<String>,
    pub letters: Vec<Letter>,
    pub init: u32,
    pub next: Vec<u32>,
    pub accepting: Vec<bool>,
}

impl Dba {
    pub fn num_states(&self) -> usize {
        self.accepting.len()
    }

    pub fn num_letters(&self) -> usize {
        self.letters.len()
    }

    /// Whether every valuation of the propositions is a letter (the letters
    /// are distinct, so counting them decides it): the automaton of a
    /// translation over 2^AP, not over a listed alphabet.
    pub fn reads_every_valuation(&self) -> bool {
        self.aps.len() < 64 && self.letters.len() as u64 == 1u64 << self.aps.len()
    }

    pub fn succ(&self, q: u32, i: usize) -> u32 {
        self.next[q as usize * self.letters.len() + i]
    }

    /// The edges the writers print: per state, its distinct successors.
    /// One pass over the table with a stamp per state, no hashing.
    pub fn num_edges(&self) -> usize {
        let l = self.letters.len();
        let mut seen = vec![u32::MAX; self.num_states()];
        let mut edges = 0;
        for (q, row) in self.next.chunks(l.max(1)).enumerate() {
            for &d in row {
                if seen[d as usize] != q as u32 {
                    seen[d as usize] = q as u32;
                    edges += 1;
                }
            }
        }
        edges
    }

    /// The automaton on one letter per class of letters that lead every state
    /// to the same successor (the first letter of each class, in alphabet
    /// order): the same behaviour on every word up to renaming letters within
    /// a class. O(|Q| · |Σ|).
    pub fn letter_quotient(&self) -> Dba {
        let (n, l) = (self.num_states(), self.num_letters());
        let mut seen = rustc_hash::FxHashSet::default();
        let mut reps = Vec::new();
        for i in 0..l {
            let column: Vec<u32> = (0..n).map(|q| self.succ(q as u32, i)).collect();
            if seen.insert(column) {
                reps.push(i);
            }
        }
        if reps.len() == l {
            return self.clone();
        }
        let mut next = Vec::with_capacity(n * reps.len());
        for q in 0..n {
            next.extend(reps.iter().map(|&i| self.succ(q as u32, i)));
        }
        Dba {
            aps: self.aps.clone(),
            letters: reps.iter().map(|&i| self.letters[i]).collect(),
            init: self.init,
            next,
            accepting: self.accepting.clone(),
        }
    }

    /// The index of `letter` in the alphabet, if it is in it.
    pub fn letter_index(&self, letter: Letter) -> Option<usize> {
        self.letters.binary_search(&letter).ok()
    }

    /// The edges out of `q`: for each successor, in order of first
    /// appearance, the indices of the letters that lead to it.
    pub fn edges_by_successor(&self, q: usize) -> Vec<(u32, Vec<usize>)> {
        let l = self.num_letters();
        let mut groups: Vec<(u32, Vec<usize>)> = Vec::new();
        let mut slot: HashMap<u32, usize> = HashMap::default();
        // Neighbouring letters mostly share a successor: the last group is
        // tried before the map.
        let mut last: Option<(u32, usize)> = None;
        for i in 0..l {
            let d = self.next[q * l + i];
            if let Some((ld, g)) = last
                && ld == d
            {
                groups[g].1.push(i);
                continue;
            }
            let g = match slot.get(&d) {
                Some(&g) => {
                    groups[g].1.push(i);
                    g
                }
                None => {
                    slot.insert(d, groups.len());
                    groups.push((d, vec![i]));
                    groups.len() - 1
                }
            };
            last = Some((d, g));
        }
        groups
    }

    /// [`Self::edges_by_successor`] with each group as a set of letters over
    /// all 2^|aps| valuations (2^|aps| bits each: for automata over at most
    /// [`crate::automata::letters::MAX_APS`] propositions; the outputs of a
    /// translation over a listed alphabet use [`Self::edges_by_successor`]).
    pub fn edge_sets(&self, q: usize) -> Vec<(u32, LetterSet)> {
        let n_letters = 1usize << self.aps.len();
        let l = self.num_letters();
        let mut groups: Vec<(u32, LetterSet)> = Vec::new();
        let mut slot: HashMap<u32, usize> = HashMap::default();
        let mut last: Option<(u32, usize)> = None;
        for (i, &d) in self.next[q * l..(q + 1) * l].iter().enumerate() {
            let g = match last {
                Some((ld, g)) if ld == d => g,
                _ => *slot.entry(d).or_insert_with(|| {
                    groups.push((d, LetterSet::empty(n_letters)));
                    groups.len() - 1
                }),
            };
            groups[g].1.insert(self.letters[i]);
            last = Some((d, g));
        }
        groups
    }

    pub fn step(&self, q: u32, letter: Letter) -> Option<u32> {
        self.letter_index(letter).map(|i| self.succ(q, i))
    }

    /// Does the DBA accept `prefix · cycle^ω`? `None` if a letter is not in the
    /// alphabet.
    pub fn accepts_lasso(&self, prefix: &[Letter], cycle: &[Letter]) -> Option<bool> {
        lasso_accepted(self.init, &self.accepting, prefix, cycle, |q, l| {
            self.step(q, l)
        })
    }

    /// States reachable from the initial state.
    pub fn reachable(&self) -> Vec<bool> {
        let l = self.num_letters();
        super::graph::reachable(self.num_states(), [self.init], |q| {
            (0..l)
                .map(move |i| self.next[q as usize * l + i])
                .collect::<Vec<_>>()
        })
    }

    /// Keeps the states with `keep[q]`, which must be closed under successors and
    /// contain the initial state.
    fn retain(&mut self, keep: &[bool]) {
        let l = self.num_letters();
        let mut map = vec![u32::MAX; self.num_states()];
        let mut n = 0u32;
        for (q, &k) in keep.iter().enumerate() {
            if k {
                map[q] = n;
                n += 1;
            }
        }
        let mut next = Vec::with_capacity(n as usize * l);
        let mut accepting = Vec::with_capacity(n as usize);
        for q in 0..self.num_states() {
            if keep[q] {
                next.extend(
                    self.next[q * l..(q + 1) * l]
                        .iter()
                        .map(|&d| map[d as usize]),
                );
                accepting.push(self.accepting[q]);
            }
        }
        self.next = next;
        self.accepting = accepting;
        self.init = map[self.init as usize];
    }

    /// Removes unreachable states.
    pub fn trim(&mut self) {
        let keep = self.reachable();
        self.retain(&keep);
    }

    /// Renumbers states in breadth-first order from the initial state (letters in
    /// order), so that equal automata print equally.
    pub fn canonicalize(&mut self) {
        let l = self.num_letters();
        let n = self.num_states();
        let mut order: Vec<u32> = vec![self.init];
        let mut map = vec![u32::MAX; n];
        map[self.init as usize] = 0;
        let mut head = 0;
        while head < order.len() {
            let q = order[head] as usize;
            head += 1;
            for i in 0..l {
                let d = self.next[q * l + i];
                if map[d as usize] == u32::MAX {
                    map[d as usize] = order.len() as u32;
                    order.push(d);
                }
            }
        }
        let mut next = Vec::with_capacity(order.len() * l);
        let mut accepting = Vec::with_capacity(order.len());
        for &q in &order {
            let q = q as usize;
            next.extend(
                self.next[q * l..(q + 1) * l]
                    .iter()
                    .map(|&d| map[d as usize]),
            );
            accepting.push(self.accepting[q]);
        }
        self.next = next;
        self.accepting = accepting;
        self.init = 0;
    }

    /// The states from which an accepting cycle is reachable ("live" states).
    pub fn live(&self) -> Vec<bool> {
        let l = self.num_letters();
        let n = self.num_states();
        let (comp, comps) = super::graph::sccs(n, |q| {
            (0..l)
                .map(move |i| self.next[q as usize * l + i])
                .collect::<Vec<_>>()
        });
        let mut live_comp = vec![false; comps.len()];
        for (c, states) in comps.iter().enumerate() {
            let nontrivial = states.len() > 1
                || (0..l).any(|i| self.next[states[0] as usize * l + i] == states[0]);
            let mut live = nontrivial && states.iter().any(|&q| self.accepting[q as usize]);
            if !live {
                live = states.iter().any(|&q| {
                    (0..l).any(|i| {
                        let d = self.next[q as usize * l + i];
                        comp[d as usize] as usize != c && live_comp[comp[d as usize] as usize]
                    })
                });
            }
            live_comp[c] = live;
        }
        (0..n).map(|q| live_comp[comp[q] as usize]).collect()
    }
}

/// A deterministic automaton with transition-based Büchi acceptance, possibly
/// incomplete (`u32::MAX` is "no successor": the run is rejected).
#[derive(Clone, Debug)]
pub struct Dtba {
    pub letters: Vec<Letter>,
    pub init: u32,
    pub next: Vec<u32>,
    /// Acceptance of each transition, indexed like `next`.
    pub acc: Vec<bool>,
}

pub const NONE: u32 = u32::MAX;

impl Dtba {
    pub fn num_states(&self) -> usize {
        self.next.len() / self.letters.len().max(1)
    }

    /// The transition-based form of a state-based DBA: an edge accepts iff
    /// it enters an accepting state (a run visits accepting states infinitely
    /// often iff it takes such edges infinitely often).
    pub fn from_state_based(d: &Dba) -> Dtba {
        Dtba {
            letters: d.letters.clone(),
            init: d.init,
            next: d.next.clone(),
            acc: d.next.iter().map(|&q| d.accepting[q as usize]).collect(),
        }
    }

    /// Merges states that agree, letter by letter, on the acceptance of their
    /// edges and on the class of their successors (Moore's refinement, as
    /// [`minimize::minimize`] does for state-based DBAs; the same language).
    /// Unreachable states are dropped; `self` must be complete. O(rounds ·
    /// |Q| · |Σ|).
    pub fn minimize(&self) -> Dtba {
        let l = self.letters.len();
        let n = self.num_states();
        let reach = super::graph::reachable(n, std::iter::once(self.init), |q| {
            self.next[q as usize * l..(q as usize + 1) * l].to_vec()
        });
        let class = minimize::refine_tagged(&vec![0; n], l, |q, i| {
            (self.next[q * l + i], self.acc[q * l + i])
        });
        // The reachable states' classes, numbered by first appearance.
        let mut id = vec![u32::MAX; n];
        let mut count = 0usize;
        for q in (0..n).filter(|&q| reach[q]) {
            if id[class[q] as usize] == u32::MAX {
                id[class[q] as usize] = count as u32;
                count += 1;
            }
        }
        let mut next = vec![0u32; count * l];
        let mut acc = vec![false; count * l];
        for q in (0..n).filter(|&q| reach[q]) {
            let c = id[class[q] as usize] as usize;
            for i in 0..l {
                next[c * l + i] = id[class[self.next[q * l + i] as usize] as usize];
                acc[c * l + i] = self.acc[q * l + i];
            }
        }
        Dtba {
            letters: self.letters.clone(),
            init: id[class[self.init as usize] as usize],
            next,
            acc,
        }
    }

    /// The state-based equivalent: states (q, b) where b says the edge entering q
    /// was accepting; (q, true) is accepting. A state whose entering edges from
    /// inside its SCC are all accepting (or all not) is not split: one copy, with
    /// that acceptance (edges from other SCCs are taken at most once, so their
    /// acceptance does not matter). Missing transitions go to a rejecting sink.
    /// Only reachable pairs are built.
    pub fn to_state_based(&self, aps: Vec<String>) -> Dba {
        let l = self.letters.len();
        let n = self.num_states();
        let (comp, _) = super::graph::sccs(n, |q| {
            (0..l)
                .map(move |i| self.next[q as usize * l + i])
                .filter(|&d| d != NONE)
                .collect::<Vec<_>>()
        });
        // A state on no rejecting cycle (a cycle of its SCC avoiding accepting
        // edges) can be accepting outright: every cycle through it accepts. A
        // state on a rejecting cycle needs two copies if an accepting edge of its
        // SCC enters it, else one non-accepting copy.
        let comp_ref = &comp;
        let (rcomp, rcomps) = super::graph::sccs(n, |q| {
            (0..l)
                .filter(move |&i| {
                    let d = self.next[q as usize * l + i];
                    d != NONE
                        && comp_ref[d as usize] == comp_ref[q as usize]
                        && !self.acc[q as usize * l + i]
                })
                .map(move |i| self.next[q as usize * l + i])
                .collect::<Vec<_>>()
        });
        let on_rejecting: Vec<bool> = (0..n)
            .map(|q| {
                let c = &rcomps[rcomp[q] as usize];
                c.len() > 1
                    || (0..l).any(|i| self.next[q * l + i] == q as u32 && !self.acc[q * l + i])
            })
            .collect();
        let in_cycle: Vec<bool> = {
            let (_, comps) = super::graph::sccs(n, |q| {
                (0..l)
                    .map(move |i| self.next[q as usize * l + i])
                    .filter(|&d| d != NONE)
                    .collect::<Vec<_>>()
            });
            let mut v = vec![false; n];
            for c in comps {
                let nontrivial =
                    c.len() > 1 || (0..l).any(|i| self.next[c[0] as usize * l + i] == c[0]);
                for &q in &c {
                    v[q as usize] = nontrivial;
                }
            }
            v
        };
        let mut entered_acc = vec![false; n];
        for q in 0..n {
            for i in 0..l {
                let d = self.next[q * l + i];
                if d != NONE && comp[d as usize] == comp[q] && self.acc[q * l + i] {
                    entered_acc[d as usize] = true;
                }
            }
        }
        // 1: always accepting; 2: never; 3: two copies.
        let kind: Vec<u8> = (0..n)
            .map(|q| {
                if in_cycle[q] && !on_rejecting[q] {
                    1
                } else if on_rejecting[q] && entered_acc[q] {
                    3
                } else {
                    2
                }
            })
            .collect();
        let copy = |d: u32, a: bool| -> (u32, bool) {
            match kind[d as usize] {
                3 => (d, a),
                1 => (d, true),
                _ => (d, false),
            }
        };
        let mut index: HashMap<(u32, bool), u32> = HashMap::default();
        let mut pairs: Vec<(u32, bool)> = Vec::new();
        let mut intern = |p: (u32, bool), pairs: &mut Vec<(u32, bool)>| -> u32 {
            *index.entry(p).or_insert_with(|| {
                pairs.push(p);
                (pairs.len() - 1) as u32
            })
        };
        let init = if self.init == NONE {
            intern((NONE, false), &mut pairs)
        } else {
            intern(copy(self.init, false), &mut pairs)
        };
        let mut next: Vec<u32> = Vec::new();
        let mut head = 0;
        let mut sink: Option<u32> = None;
        while head < pairs.len() {
            let (q, _) = pairs[head];
            let me = head as u32;
            head += 1;
            for i in 0..l {
                if q == NONE {
                    // The rejecting sink (or an empty automaton's only state).
                    next.push(me);
                    continue;
                }
                let d = self.next[q as usize * l + i];
                if d == NONE {
                    let s = *sink.get_or_insert_with(|| intern((NONE, false), &mut pairs));
                    next.push(s);
                } else {
                    let a = self.acc[q as usize * l + i];
                    next.push(intern(copy(d, a), &mut pairs));
                }
            }
        }
        Dba {
            aps,
            letters: self.letters.clone(),
            init,
            next,
            accepting: pairs.iter().map(|&(q, b)| q != NONE && b).collect(),
        }
    }
}

/// Whether a deterministic automaton with state-based acceptance, started in
/// `init` and moved by `step` (`None`: a letter it does not read), accepts
/// `prefix · cycle^ω`: the cycle is iterated until the state at a round's
/// start repeats (those states searched linearly while few, through a map
/// once many), and a round from that repeat on visiting an accepting state
/// decides.
pub fn lasso_accepted(
    init: u32,
    accepting: &[bool],
    prefix: &[Letter],
    cycle: &[Letter],
    step: impl Fn(u32, Letter) -> Option<u32>,
) -> Option<bool> {
    let mut q = init;
    for &l in prefix {
        q = step(q, l)?;
    }
    let mut starts: Vec<u32> = Vec::new();
    let mut seen: HashMap<u32, usize> = HashMap::default();
    let mut visits: Vec<bool> = Vec::new();
    loop {
        let again = if starts.len() <= 32 {
            starts.iter().position(|&s| s == q)
        } else {
            seen.get(&q).copied()
        };
        if let Some(r) = again {
            return Some(visits[r..].iter().any(|&b| b));
        }
        starts.push(q);
        if starts.len() == 33 {
            seen.extend(starts.iter().enumerate().map(|(i, &s)| (s, i)));
        } else if starts.len() > 33 {
            seen.insert(q, starts.len() - 1);
        }
        let mut acc = false;
        for &l in cycle {
            q = step(q, l)?;
            acc |= accepting[q as usize];
        }
        visits.push(acc);
    }
}

/// A random complete DBA with `n` states over `k` propositions, initial state
/// 0 (for the unit tests).
#[cfg(test)]
pub(crate) fn random_dba(rng: &mut hint2_contract::rng::Rng, k: u32, n: usize) -> Dba {
    let l = 1usize << k;
    Dba {
        aps: (0..k).map(|i| format!("p{i}")).collect(),
        letters: (0..l as u64).collect(),
        init: 0,
        next: (0..n * l).map(|_| rng.below(n) as u32).collect(),
        accepting: (0..n).map(|_| rng.coin()).collect(),
    }
}
