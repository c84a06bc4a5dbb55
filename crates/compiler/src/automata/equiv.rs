//! Language equivalence of two deterministic Büchi automata, with a
//! counterexample: the oracle that compares the compiler's DBAs with reference
//! automata (Spot's).
//!
//! The product of two deterministic automata over the union of their
//! propositions: a reachable cycle that visits accepting states of exactly one
//! of them is a lasso word accepted by one and rejected by the other. Missing
//! transitions of the reference go to a rejecting sink.
//!
//! Cost: linear in the product (states × letters).

use rustc_hash::FxHashMap as HashMap;

use super::dba::Dba;
use super::graph::sccs;
use super::hoa::Hoa;
use super::letters::Letter;

/// `None` if `ours` (over its own letters, by index) and `reference` accept the
/// same language on the words over `ours`' alphabet; `reference_letter(i)` is
/// the reference's letter for our letter index i. For automata over a
/// restricted alphabet (Σ_M), this compares the reference restricted to it.
/// The counterexample's letters are our letter indices.
pub fn compare_on_alphabet(
    ours: &Dba,
    reference: &Hoa,
    reference_letter: &dyn Fn(usize) -> Letter,
) -> Option<Counterexample> {
    let l = ours.num_letters();
    let refl: Vec<Letter> = (0..l).map(reference_letter).collect();
    type P = (u32, u32, bool);
    let mut index: HashMap<P, u32> = HashMap::default();
    let start: P = (
        ours.init,
        reference.start.first().copied().unwrap_or(SINK),
        false,
    );
    let mut states: Vec<P> = vec![start];
    index.insert(start, 0);
    let mut adj: Vec<Vec<(u32, usize)>> = Vec::new();
    let mut head = 0;
    while head < states.len() {
        let (q, r, _) = states[head];
        head += 1;
        let mut row = Vec::with_capacity(l);
        for (i, &rl) in refl.iter().enumerate() {
            let q2 = ours.succ(q, i);
            let (r2, acc) = if r == SINK {
                (SINK, false)
            } else {
                reference.succ(r, rl).unwrap_or((SINK, false))
            };
            let key: P = (q2, r2, acc);
            let id = *index.entry(key).or_insert_with(|| {
                states.push(key);
                (states.len() - 1) as u32
            });
            row.push((id, i));
        }
        adj.push(row);
    }
    let ours_acc = |v: usize| ours.accepting[states[v].0 as usize];
    let ref_acc = |v: usize| {
        let (_, r, acc) = states[v];
        r != SINK && (reference.accepting_state[r as usize] || acc)
    };
    for ours_side in [true, false] {
        let allowed = |v: usize| if ours_side { !ref_acc(v) } else { !ours_acc(v) };
        let (comp, comps) = sccs(states.len(), |v| {
            if !allowed(v as usize) {
                return Vec::new();
            }
            adj[v as usize]
                .iter()
                .map(|x| x.0)
                .filter(|&d| allowed(d as usize))
                .collect::<Vec<_>>()
        });
        for (c, members) in comps.iter().enumerate() {
            if !allowed(members[0] as usize) {
                continue;
            }
            let nontrivial = members.len() > 1
                || adj[members[0] as usize]
                    .iter()
                    .any(|&(d, _)| d == members[0]);
            let hit = members.iter().copied().find(|&v| {
                if ours_side {
                    ours_acc(v as usize)
                } else {
                    ref_acc(v as usize)
                }
            });
            if let (true, Some(hit)) = (nontrivial, hit) {
                let prefix = bfs(&adj, 0, hit, |_| true);
                let in_c = |v: u32| comp[v as usize] as usize == c;
                let (d, i) = adj[hit as usize]
                    .iter()
                    .copied()
                    .find(|&(d, _)| in_c(d))
                    .expect("nontrivial");
                let mut cycle = vec![i as Letter];
                cycle.extend(bfs(&adj, d, hit, in_c));
                return Some(Counterexample {
                    aps: ours.aps.clone(),
                    prefix,
                    cycle,
                    ours_accepts: ours_side,
                });
            }
        }
    }
    None
}

/// A word on which the two automata disagree: `prefix · cycle^ω` over the
/// union of the propositions (bit i = `aps[i]`), accepted by `ours` iff
/// `ours_accepts`.
#[derive(Clone, Debug, PartialEq)]
pub struct Counterexample {
    pub aps: Vec<String>,
    pub prefix: Vec<Letter>,
    pub cycle: Vec<Letter>,
    pub ours_accepts: bool,
}

const SINK: u32 = u32::MAX;

/// `None` if `ours` and `reference` accept the same language; else a word on
/// which they differ. `reference` must be deterministic (at most one edge per
/// letter); its acceptance may be on states or edges.
pub fn compare(ours: &Dba, reference: &Hoa) -> Option<Counterexample> {
    let mut aps: Vec<String> = ours.aps.clone();
    for a in &reference.aps {
        if !aps.contains(a) {
            aps.push(a.clone());
        }
    }
    let k = aps.len();
    let proj = |letter: Letter, names: &[String]| -> Letter {
        names
            .iter()
            .enumerate()
            .filter(|(_, n)| {
                let i = aps.iter().position(|a| a == *n).expect("in the union");
                letter >> i & 1 == 1
            })
            .fold(0, |acc, (j, _)| acc | 1 << j)
    };
    let letters: Vec<Letter> = (0..1u64 << k).collect();
    let ours_l: Vec<Letter> = letters.iter().map(|&l| proj(l, &ours.aps)).collect();
    let ref_l: Vec<Letter> = letters.iter().map(|&l| proj(l, &reference.aps)).collect();
    // Product states: (our state, reference state or SINK, reference edge acc).
    type P = (u32, u32, bool);
    let mut index: HashMap<P, u32> = HashMap::default();
    let mut states: Vec<P> = Vec::new();
    let mut adj: Vec<Vec<(u32, usize)>> = Vec::new();
    let start: P = (
        ours.init,
        reference.start.first().copied().unwrap_or(SINK),
        false,
    );
    index.insert(start, 0);
    states.push(start);
    adj.push(Vec::new());
    let mut head = 0;
    while head < states.len() {
        let (q, r, _) = states[head];
        for (i, _) in letters.iter().enumerate() {
            let q2 = ours
                .step(q, ours_l[i])
                .expect("a complete DBA over its propositions");
            let (r2, acc) = if r == SINK {
                (SINK, false)
            } else {
                reference.succ(r, ref_l[i]).unwrap_or((SINK, false))
            };
            let p: P = (q2, r2, acc);
            let id = match index.get(&p) {
                Some(&id) => id,
                None => {
                    let id = states.len() as u32;
                    index.insert(p, id);
                    states.push(p);
                    adj.push(Vec::new());
                    id
                }
            };
            adj[head].push((id, i));
        }
        head += 1;
    }
    let ours_acc = |p: &P| ours.accepting[p.0 as usize];
    let ref_acc = |p: &P| p.1 != SINK && (reference.accepting_state[p.1 as usize] || p.2);
    // A cycle accepted by one side only lies, for some side X, in an SCC of the
    // product restricted to states where the other side is not accepting, and
    // visits an X-accepting state.
    for ours_side in [true, false] {
        let allowed: Vec<bool> = states
            .iter()
            .map(|p| if ours_side { !ref_acc(p) } else { !ours_acc(p) })
            .collect();
        let (comp, comps) = sccs(states.len(), |v| {
            if !allowed[v as usize] {
                return Vec::new();
            }
            adj[v as usize]
                .iter()
                .map(|x| x.0)
                .filter(|&d| allowed[d as usize])
                .collect::<Vec<_>>()
        });
        for (c, members) in comps.iter().enumerate() {
            if !allowed[members[0] as usize] {
                continue;
            }
            let nontrivial = members.len() > 1
                || adj[members[0] as usize]
                    .iter()
                    .any(|&(d, _)| d == members[0]);
            if !nontrivial {
                continue;
            }
            let Some(&hit) = members.iter().find(|&&v| {
                if ours_side {
                    ours_acc(&states[v as usize])
                } else {
                    ref_acc(&states[v as usize])
                }
            }) else {
                continue;
            };
            let prefix = bfs(&adj, 0, hit, |_| true);
            let in_c = |v: u32| comp[v as usize] as usize == c;
            // Close the cycle at `hit` inside the SCC.
            let mut cycle = Vec::new();
            let (d, i) = adj[hit as usize]
                .iter()
                .copied()
                .find(|&(d, _)| in_c(d))
                .expect("nontrivial");
            cycle.push(letters[i]);
            cycle.extend(bfs(&adj, d, hit, in_c));
            return Some(Counterexample {
                aps: aps.clone(),
                prefix: prefix.into_iter().collect(),
                cycle,
                ours_accepts: ours_side,
            });
        }
    }
    None
}

/// Letters along a shortest path from `from` to `to` through states allowed
/// by `ok` (empty if there is none).
fn bfs(adj: &[Vec<(u32, usize)>], from: u32, to: u32, ok: impl Fn(u32) -> bool) -> Vec<Letter> {
    crate::automata::graph::shortest_path(adj.len(), from, to, |v, out| {
        out.extend(
            adj[v as usize]
                .iter()
                .filter(|e| ok(e.0))
                .map(|&(d, i)| (d, i as Letter)),
        )
    })
    .unwrap_or_default()
}

/// Do two complete DBAs over the same propositions and letters accept the same
/// language? (The product has no reachable cycle accepted by exactly one.)
pub fn same_language(a: &Dba, b: &Dba) -> bool {
    difference(a, b).is_none()
}

/// A lasso on which two complete DBAs over the same letters disagree, as
/// letter indices (`prefix`, `cycle`), or `None` if they accept the same
/// language: a reachable cycle of their product that visits accepting states
/// of exactly one, the prefix a shortest path to one of its states accepting
/// on that side, the cycle a shortest way around inside the cycle's SCC.
pub fn difference(a: &Dba, b: &Dba) -> Option<(Vec<u32>, Vec<u32>)> {
    debug_assert_eq!(a.letters, b.letters);
    let l = a.num_letters();
    let nb = b.num_states();
    // A dense index of the pairs (|A| · |B| entries): no hashing per letter.
    // Its one caller, `dba::merge`, only checks when |A| · |B| · |Σ| is within
    // its work limit, so the index stays under 80 MB.
    let mut index: Vec<u32> = vec![u32::MAX; a.num_states() * nb];
    let mut states: Vec<(u32, u32)> = vec![(a.init, b.init)];
    index[a.init as usize * nb + b.init as usize] = 0;
    let mut adj: Vec<Vec<u32>> = Vec::new();
    let mut head = 0;
    while head < states.len() {
        let (p, q) = states[head];
        head += 1;
        let mut row = Vec::with_capacity(l.min(64));
        for i in 0..l {
            let key = (a.succ(p, i), b.succ(q, i));
            let slot = &mut index[key.0 as usize * nb + key.1 as usize];
            if *slot == u32::MAX {
                *slot = states.len() as u32;
                states.push(key);
            }
            row.push(*slot);
        }
        // Many letters lead to the same pair: one edge each.
        row.sort_unstable();
        row.dedup();
        adj.push(row);
    }
    for a_side in [true, false] {
        let other_acc = |v: usize| {
            let (p, q) = states[v];
            if a_side {
                b.accepting[q as usize]
            } else {
                a.accepting[p as usize]
            }
        };
        let own_acc = |v: usize| {
            let (p, q) = states[v];
            if a_side {
                a.accepting[p as usize]
            } else {
                b.accepting[q as usize]
            }
        };
        let (comp, comps) = sccs(states.len(), |v| {
            if other_acc(v as usize) {
                return Vec::new();
            }
            adj[v as usize]
                .iter()
                .copied()
                .filter(|&d| !other_acc(d as usize))
                .collect::<Vec<_>>()
        });
        for (c, members) in comps.iter().enumerate() {
            if other_acc(members[0] as usize) {
                continue;
            }
            let nontrivial = members.len() > 1 || adj[members[0] as usize].contains(&members[0]);
            if !nontrivial {
                continue;
            }
            let Some(&hit) = members.iter().find(|&&v| own_acc(v as usize)) else {
                continue;
            };
            // The witness, over the product's edges letter by letter.
            let path = |from: u32, to: u32, inside: bool| -> Vec<u32> {
                crate::automata::graph::shortest_path(states.len(), from, to, |v, out| {
                    let (p, q) = states[v as usize];
                    for i in 0..l {
                        let (p2, q2) = (a.succ(p, i), b.succ(q, i));
                        let d = index[p2 as usize * nb + q2 as usize];
                        if !inside || comp[d as usize] as usize == c {
                            out.push((d, i as Letter));
                        }
                    }
                })
                .unwrap_or_default()
                .into_iter()
                .map(|x| x as u32)
                .collect()
            };
            let prefix = path(0, hit, false);
            let (p, q) = states[hit as usize];
            let (first, d) = (0..l)
                .map(|i| (i, index[a.succ(p, i) as usize * nb + b.succ(q, i) as usize]))
                .find(|&(_, d)| comp[d as usize] as usize == c)
                .expect("a nontrivial component");
            let mut cycle = vec![first as u32];
            cycle.extend(path(d, hit, true));
            return Some((prefix, cycle));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random complete DBAs over 1 to 3 propositions, compared pairwise: a
    /// difference is a lasso on which the two disagree, and none is found
    /// between an automaton and its Moore minimization (same language).
    #[test]
    fn differences_are_words_the_automata_disagree_on() {
        use crate::automata::dba::random_dba;
        let mut rng = hint2_contract::rng::Rng::new(0x9e37_79b9_7f4a_7c15);
        let (mut differ, mut agree) = (0, 0);
        for _ in 0..300 {
            let k = 1 + rng.below(2) as u32;
            let l = 1u64 << k;
            let (na, nb) = (1 + rng.below(5), 1 + rng.below(5));
            let (a, b) = (random_dba(&mut rng, k, na), random_dba(&mut rng, k, nb));
            match difference(&a, &b) {
                Some((p, c)) => {
                    differ += 1;
                    assert!(!c.is_empty(), "a cycle has a letter");
                    let word =
                        |x: &[u32]| x.iter().map(|&i| a.letters[i as usize]).collect::<Vec<_>>();
                    let (p, c) = (word(&p), word(&c));
                    assert_ne!(
                        a.accepts_lasso(&p, &c),
                        b.accepts_lasso(&p, &c),
                        "{a:?} {b:?} {p:?} {c:?}"
                    );
                }
                None => {
                    agree += 1;
                    // Then no lasso tells them apart.
                    for _ in 0..20 {
                        let mut word = |min: usize| -> Vec<u64> {
                            (0..min + rng.below(3))
                                .map(|_| rng.next_u64() % l)
                                .collect()
                        };
                        let (p, c) = (word(0), word(1));
                        assert_eq!(a.accepts_lasso(&p, &c), b.accepts_lasso(&p, &c));
                    }
                }
            }
            assert_eq!(
                difference(&a, &crate::automata::dba::minimize::minimize(&a)),
                None
            );
        }
        // Both answers occur.
        assert!(differ > 50 && agree > 10, "{differ} differ, {agree} agree");
    }
}
