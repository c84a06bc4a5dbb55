//! Transition-based generalized Büchi automata (TGBA): the nondeterministic
//! automata that LTL translates to first.
//!
//! A run is accepting iff, for each acceptance set 0..num_sets, it takes edges
//! marked with that set infinitely often (no sets: every infinite run accepts).
//! Several initial states are allowed (the run may start in any).
//!
//! Invariants: edge letter sets are non-empty; marks use bits below `num_sets`
//! (at most 64 sets); `edges.len()` is the number of states.
//!
//! Files: [`couvreur`] builds one from an NNF formula (the translation route),
//! [`gastin_oddoux`] another way (kept as a second translation; the lasso test
//! judges both against the evaluator), `simulation` reduces; this file has the
//! language-preserving reductions (SCC filtering, merging of identical states
//! and parallel edges), the determinism check and degeneralization.

pub mod couvreur;
pub mod gastin_oddoux;
pub mod simulation;

use rustc_hash::FxHashMap as HashMap;

use super::graph::{reachable, sccs};
use super::letters::{Alphabet, Letter, LetterSet};

/// An edge as a hash key: its letters (as words), destination and marks.
type EdgeKey<'a> = (&'a [u64], u32, u64);

#[derive(Clone, Debug, PartialEq)]
pub struct Edge {
    pub letters: LetterSet,
    pub dst: u32,
    /// Acceptance sets of the edge (bit j = set j).
    pub marks: u64,
}

#[derive(Clone, Debug)]
pub struct Tgba {
    /// The letters: indices `0..alphabet.len()` (all 2^|AP| valuations, or
    /// the listed feasible ones).
    pub alphabet: Alphabet,
    pub num_sets: u32,
    pub init: Vec<u32>,
    pub edges: Vec<Vec<Edge>>,
    /// A name per state, for dumps.
    pub names: Vec<String>,
}

impl Tgba {
    pub fn num_letters(&self) -> usize {
        self.alphabet.len()
    }

    pub fn num_states(&self) -> usize {
        self.edges.len()
    }

    pub fn all_marks(&self) -> u64 {
        if self.num_sets == 64 {
            u64::MAX
        } else {
            (1u64 << self.num_sets) - 1
        }
    }

    /// One initial state, and for every state and letter at most one edge.
    pub fn is_deterministic(&self) -> bool {
        if self.init.len() > 1 {
            return false;
        }
        self.edges.iter().all(|es| {
            for (i, a) in es.iter().enumerate() {
                for b in &es[i + 1..] {
                    if a.letters.intersects(&b.letters) {
                        return false;
                    }
                }
            }
            true
        })
    }

    /// Reduces the automaton without changing its language: removes unreachable
    /// and useless states (no accepting cycle reachable), clears marks outside
    /// accepting SCCs, merges parallel edges with equal marks, and merges states
    /// whose outgoing edges are identical (self-loops compared as self-loops),
    /// until nothing changes.
    pub fn reduce(&mut self) {
        for _ in 0..64 {
            let before = (
                self.num_states(),
                self.edges.iter().map(Vec::len).sum::<usize>(),
            );
            self.scc_filter();
            self.merge_parallel_edges();
            self.merge_identical_states();
            let after = (
                self.num_states(),
                self.edges.iter().map(Vec::len).sum::<usize>(),
            );
            if after == before {
                break;
            }
        }
    }

    /// Merges edges with the same destination and marks (OR of letters).
    pub fn merge_parallel_edges(&mut self) {
        for es in &mut self.edges {
            let mut out: Vec<Edge> = Vec::with_capacity(es.len());
            for e in es.drain(..) {
                if let Some(o) = out
                    .iter_mut()
                    .find(|o| o.dst == e.dst && o.marks == e.marks)
                {
                    o.letters.or_assign(&e.letters);
                } else {
                    out.push(e);
                }
            }
            *es = out;
        }
    }

    /// The SCC decomposition, with for each SCC whether it is accepting (has an
    /// internal edge and its internal edges cover every acceptance set).
    pub fn accepting_sccs(&self) -> (Vec<u32>, Vec<Vec<u32>>, Vec<bool>) {
        let (comp, comps) = sccs(self.num_states(), |v| {
            self.edges[v as usize]
                .iter()
                .map(|e| e.dst)
                .collect::<Vec<_>>()
        });
        let mut marks = vec![0u64; comps.len()];
        let mut internal = vec![false; comps.len()];
        for (s, es) in self.edges.iter().enumerate() {
            for e in es {
                if comp[s] == comp[e.dst as usize] {
                    internal[comp[s] as usize] = true;
                    marks[comp[s] as usize] |= e.marks;
                }
            }
        }
        let all = self.all_marks();
        let acc = (0..comps.len())
            .map(|c| internal[c] && marks[c] & all == all)
            .collect();
        (comp, comps, acc)
    }

    /// The SCC of each state.
    pub fn scc_ids(&self) -> Vec<u32> {
        sccs(self.num_states(), |v| {
            self.edges[v as usize]
                .iter()
                .map(|e| e.dst)
                .collect::<Vec<_>>()
        })
        .0
    }

    /// Removes unreachable and useless states and marks outside accepting SCCs.
    pub fn scc_filter(&mut self) {
        let n = self.num_states();
        let reach = reachable(n, self.init.iter().copied(), |v| {
            self.edges[v as usize]
                .iter()
                .map(|e| e.dst)
                .collect::<Vec<_>>()
        });
        let (comp, comps, acc) = self.accepting_sccs();
        // Useful: an accepting SCC is reachable. `comps` is successors-first.
        let mut useful_comp = vec![false; comps.len()];
        for (c, states) in comps.iter().enumerate() {
            let mut u = acc[c];
            if !u {
                u = states.iter().any(|&s| {
                    self.edges[s as usize].iter().any(|e| {
                        comp[e.dst as usize] as usize != c
                            && useful_comp[comp[e.dst as usize] as usize]
                    })
                });
            }
            useful_comp[c] = u;
        }
        let keep: Vec<bool> = (0..n)
            .map(|s| reach[s] && useful_comp[comp[s] as usize])
            .collect();
        // Marks only matter on cycles: an edge between SCCs is taken at most once,
        // so it gets every mark (which helps simulation); inside a non-accepting
        // SCC no cycle can accept, so its edges get none.
        let all = self.all_marks();
        for (s, es) in self.edges.iter_mut().enumerate() {
            for e in es.iter_mut() {
                if comp[s] != comp[e.dst as usize] {
                    e.marks = all;
                } else if !acc[comp[s] as usize] {
                    e.marks = 0;
                }
            }
        }
        self.retain_states(&keep);
    }

    /// Keeps only the states with `keep[s]`, renumbering them (edges to removed
    /// states are dropped).
    pub fn retain_states(&mut self, keep: &[bool]) {
        let mut map = vec![u32::MAX; self.num_states()];
        let mut next = 0u32;
        for (s, &k) in keep.iter().enumerate() {
            if k {
                map[s] = next;
                next += 1;
            }
        }
        let mut edges = Vec::with_capacity(next as usize);
        let mut names = Vec::with_capacity(next as usize);
        for (s, es) in std::mem::take(&mut self.edges).into_iter().enumerate() {
            if !keep[s] {
                continue;
            }
            edges.push(
                es.into_iter()
                    .filter(|e| map[e.dst as usize] != u32::MAX)
                    .map(|e| Edge {
                        dst: map[e.dst as usize],
                        ..e
                    })
                    .collect(),
            );
            names.push(std::mem::take(&mut self.names[s]));
        }
        self.edges = edges;
        self.names = names;
        let mut init: Vec<u32> = self
            .init
            .iter()
            .filter(|&&i| map[i as usize] != u32::MAX)
            .map(|&i| map[i as usize])
            .collect();
        init.sort_unstable();
        init.dedup();
        self.init = init;
    }

    /// Merges states with identical outgoing edges, until a fixpoint.
    pub fn merge_identical_states(&mut self) {
        loop {
            let n = self.num_states();
            let mut repr = vec![0u32; n];
            {
                let mut sig_to: HashMap<Vec<EdgeKey>, u32> = HashMap::default();
                for (s, r) in repr.iter_mut().enumerate() {
                    let mut sig: Vec<EdgeKey> = self.edges[s]
                        .iter()
                        .map(|e| {
                            let dst = if e.dst as usize == s { u32::MAX } else { e.dst };
                            (e.letters.words(), dst, e.marks)
                        })
                        .collect();
                    sig.sort_unstable();
                    *r = *sig_to.entry(sig).or_insert(s as u32);
                }
            }
            if repr.iter().enumerate().all(|(s, &r)| r as usize == s) {
                return;
            }
            for es in &mut self.edges {
                for e in es.iter_mut() {
                    e.dst = repr[e.dst as usize];
                }
            }
            for i in &mut self.init {
                *i = repr[*i as usize];
            }
            let keep: Vec<bool> = (0..n).map(|s| repr[s] as usize == s).collect();
            self.retain_states(&keep);
            self.merge_parallel_edges();
        }
    }

    /// The successors of a set of states on one letter.
    pub fn post(&self, states: &[u32], letter: Letter) -> Vec<u32> {
        let mut out: Vec<u32> = states
            .iter()
            .flat_map(|&s| self.edges[s as usize].iter())
            .filter(|e| e.letters.contains(letter))
            .map(|e| e.dst)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Degeneralizes to a transition-based Büchi automaton (one acceptance set,
    /// bit 0): states (q, j) with j the next set awaited; an edge advances j past
    /// every consecutive set it carries, and is accepting when j wraps around
    /// (Babiak et al., SPIN 2013, level skipping). With no sets, every edge is
    /// accepting.
    pub fn degeneralize(&self) -> Tgba {
        let k = self.num_sets;
        if k <= 1 {
            let mut t = self.clone();
            if k == 0 {
                for es in &mut t.edges {
                    for e in es.iter_mut() {
                        e.marks = 1;
                    }
                }
                t.num_sets = 1;
            }
            return t;
        }
        let mut index: HashMap<(u32, u32), u32> = HashMap::default();
        let mut queue: Vec<(u32, u32)> = Vec::new();
        let mut out = Tgba {
            alphabet: self.alphabet.clone(),
            num_sets: 1,
            init: Vec::new(),
            edges: Vec::new(),
            names: Vec::new(),
        };
        let mut intern = |q: u32, j: u32, out: &mut Tgba, queue: &mut Vec<(u32, u32)>| -> u32 {
            *index.entry((q, j)).or_insert_with(|| {
                out.edges.push(Vec::new());
                out.names.push(format!("{} @{j}", self.names[q as usize]));
                queue.push((q, j));
                (out.edges.len() - 1) as u32
            })
        };
        for &i in &self.init {
            let id = intern(i, 0, &mut out, &mut queue);
            out.init.push(id);
        }
        while let Some((q, j)) = queue.pop() {
            let src = intern(q, j, &mut out, &mut queue);
            for e in &self.edges[q as usize] {
                let mut nj = j;
                while nj < k && e.marks >> nj & 1 == 1 {
                    nj += 1;
                }
                let (nj, acc) = if nj == k {
                    // Wrapped: skip again from 0 on the same marks.
                    let mut r = 0;
                    while r < k && e.marks >> r & 1 == 1 {
                        r += 1;
                    }
                    (r % k, 1)
                } else {
                    (nj, 0)
                };
                let dst = intern(e.dst, nj, &mut out, &mut queue);
                out.edges[src as usize].push(Edge {
                    letters: e.letters.clone(),
                    dst,
                    marks: acc,
                });
            }
        }
        out
    }

    /// A readable dump, one state per line.
    pub fn dump(&self, ap_names: &[String]) -> String {
        let mut s = format!(
            "TGBA: {} states, {} sets, init {:?}\n",
            self.num_states(),
            self.num_sets,
            self.init
        );
        for (q, es) in self.edges.iter().enumerate() {
            s.push_str(&format!("  {q} [{}]\n", self.names[q]));
            for e in es {
                s.push_str(&format!(
                    "    -> {} on {} marks {:b}\n",
                    e.dst,
                    super::labels::letters_to_formula(&e.letters, ap_names),
                    e.marks
                ));
            }
        }
        s
    }
}

impl Tgba {
    /// Does the automaton accept `prefix · cycle^ω`? (A test oracle: the product
    /// of the automaton with the lasso has a reachable cycle through positions of
    /// the loop covering every acceptance set.)
    pub fn accepts_lasso(&self, prefix: &[Letter], cycle: &[Letter]) -> bool {
        let word: Vec<Letter> = prefix.iter().chain(cycle).copied().collect();
        let len = word.len();
        let next_pos = |i: usize| if i + 1 == len { prefix.len() } else { i + 1 };
        let n = self.num_states();
        let id = |q: u32, i: usize| q as usize * len + i;
        let reach = reachable(n * len, self.init.iter().map(|&q| id(q, 0) as u32), |v| {
            let (q, i) = (v as usize / len, v as usize % len);
            self.edges[q]
                .iter()
                .filter(|e| e.letters.contains(word[i]))
                .map(|e| id(e.dst, next_pos(i)) as u32)
                .collect::<Vec<_>>()
        });
        let succ = |v: u32| -> Vec<(u32, u64)> {
            let (q, i) = (v as usize / len, v as usize % len);
            if !reach[v as usize] {
                return Vec::new();
            }
            self.edges[q]
                .iter()
                .filter(|e| e.letters.contains(word[i]))
                .map(|e| (id(e.dst, next_pos(i)) as u32, e.marks))
                .collect()
        };
        let (comp, comps) = sccs(n * len, |v| {
            succ(v).into_iter().map(|x| x.0).collect::<Vec<_>>()
        });
        let mut marks = vec![0u64; comps.len()];
        let mut internal = vec![false; comps.len()];
        for v in 0..(n * len) as u32 {
            for (d, m) in succ(v) {
                if comp[v as usize] == comp[d as usize] {
                    internal[comp[v as usize] as usize] = true;
                    marks[comp[v as usize] as usize] |= m;
                }
            }
        }
        let all = self.all_marks();
        (0..comps.len()).any(|c| internal[c] && marks[c] & all == all)
    }
}

impl Tgba {
    /// State-based degeneralization of a *deterministic* TGBA into a complete
    /// DBA: states (q, j) with j in 0..=k the number of sets seen in order since
    /// the last acceptance; (q, k) is accepting. The level advances past every
    /// consecutive set an edge carries, restarts at 0 after k, and is reset to 0
    /// on edges between SCCs and in non-accepting SCCs, where it cannot matter
    /// (Babiak et al., SPIN 2013). Missing transitions go to a rejecting sink.
    pub fn degeneralize_to_dba(&self, aps: Vec<String>) -> super::dba::Dba {
        let l = self.num_letters();
        let k = self.num_sets;
        let (comp, _, acc) = self.accepting_sccs();
        let mut index: HashMap<(u32, u32), u32> = HashMap::default();
        let mut states: Vec<(u32, u32)> = Vec::new();
        const SINK: u32 = u32::MAX;
        let mut intern = |p: (u32, u32), states: &mut Vec<(u32, u32)>| -> u32 {
            *index.entry(p).or_insert_with(|| {
                states.push(p);
                (states.len() - 1) as u32
            })
        };
        let init = match self.init.first() {
            Some(&i) => intern((i, 0), &mut states),
            None => intern((SINK, 0), &mut states),
        };
        let mut next: Vec<u32> = Vec::new();
        let mut head = 0;
        while head < states.len() {
            let (q, j) = states[head];
            let me = head as u32;
            head += 1;
            let mut row = vec![u32::MAX; l];
            if q != SINK {
                for e in &self.edges[q as usize] {
                    let same = comp[q as usize] == comp[e.dst as usize];
                    let level = if !same || !acc[comp[e.dst as usize] as usize] {
                        0
                    } else {
                        let mut lv = if j == k { 0 } else { j };
                        while lv < k && e.marks >> lv & 1 == 1 {
                            lv += 1;
                        }
                        lv
                    };
                    let level = if k == 0 && same && acc[comp[e.dst as usize] as usize] {
                        0
                    } else {
                        level
                    };
                    let d = intern((e.dst, level), &mut states);
                    for a in e.letters.iter() {
                        row[a as usize] = d;
                    }
                }
            }
            for x in row.iter_mut() {
                if *x == u32::MAX {
                    *x = if q == SINK {
                        me
                    } else {
                        intern((SINK, 0), &mut states)
                    };
                }
            }
            next.extend(row);
        }
        let accepting = states
            .iter()
            .map(|&(q, j)| q != SINK && acc[comp[q as usize] as usize] && (j == k))
            .collect();
        super::dba::Dba {
            aps,
            letters: self.alphabet.valuations(),
            init,
            next,
            accepting,
        }
    }
}
