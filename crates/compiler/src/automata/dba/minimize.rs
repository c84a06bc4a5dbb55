//! Merging of equivalent states of a complete deterministic automaton: the
//! coarsest partition where equivalent states agree on acceptance and go to
//! equivalent states on every letter (Moore's partition refinement).
//!
//! For a state-based DBA this quotient accepts the same language (it is a
//! bisimulation). It is the minimal *weak* DBA when the input is a weak DBA whose
//! acceptance was normalized by Löding's coloring ([`super::wdba`]); for general
//! DBAs it merges states but is not always minimal (DBA minimization is
//! NP-complete: Schewe, FSTTCS 2010).
//!
//! Cost: O(rounds · |Q| · |Σ|) with hashing; rounds ≤ |Q|.

use rustc_hash::FxHashMap as HashMap;

use super::Dba;
use crate::automata::letters::LetterSet;

/// The classes of the coarsest stable partition refining `initial`.
pub fn refine(initial: &[u32], letters: usize, succ: impl Fn(usize, usize) -> u32) -> Vec<u32> {
    refine_tagged(initial, letters, |q, i| (succ(q, i), false))
}

/// [`refine`] where each edge also carries a tag that equivalent states must
/// agree on, letter by letter (the acceptance of a transition-based DBA's
/// edges): `step(q, i)` is the successor of q on letter i and its tag.
pub fn refine_tagged(
    initial: &[u32],
    letters: usize,
    step: impl Fn(usize, usize) -> (u32, bool),
) -> Vec<u32> {
    refine_by(initial, |class, q| {
        let mut sig = Vec::with_capacity(letters + 1);
        sig.push(class[q]);
        sig.extend((0..letters).map(|i| {
            let (d, tag) = step(q, i);
            class[d as usize] << 1 | u32::from(tag)
        }));
        sig
    })
}

/// Moore's rounds: each round numbers the states by their signature under
/// the current classes (`sig(class, q)`), first state first, until the
/// number of classes stops growing.
fn refine_by<K: std::hash::Hash + Eq>(
    initial: &[u32],
    sig: impl Fn(&[u32], usize) -> K,
) -> Vec<u32> {
    let n = initial.len();
    let mut class: Vec<u32> = initial.to_vec();
    let mut count = {
        let mut c = class.clone();
        c.sort_unstable();
        c.dedup();
        c.len()
    };
    loop {
        let mut ids: HashMap<K, u32> = HashMap::with_capacity_and_hasher(n, Default::default());
        let mut next = vec![0u32; n];
        for (q, slot) in next.iter_mut().enumerate() {
            let k = ids.len() as u32;
            *slot = *ids.entry(sig(&class, q)).or_insert(k);
        }
        let new_count = ids.len();
        class = next;
        if new_count == count {
            return class;
        }
        count = new_count;
    }
}

/// [`refine`] over grouped edges: `groups[q]` lists q's successors, each with
/// the set of letters (by index) that lead there, the sets of one state
/// disjoint and covering the alphabet. A state's signature is its class and,
/// per successor class, the union of the letters that lead into it: equal
/// exactly when [`refine`]'s letter-by-letter signatures are, and classes are
/// numbered in the same order (first state first), so the answer is the same.
/// Cost per round: the groups' letter sets (|Σ| / 64 words each) instead of |Σ|
/// successors per state; cheaper when states have few distinct successors
/// over a large alphabet (a chain of n behaviours: 2 groups, 2^n letters).
pub fn refine_grouped(initial: &[u32], groups: &[Vec<(u32, LetterSet)>]) -> Vec<u32> {
    refine_by(initial, |class, q| {
        let mut sig: Vec<(u32, LetterSet)> = Vec::with_capacity(groups[q].len());
        for (d, set) in &groups[q] {
            let c = class[*d as usize];
            match sig.iter_mut().find(|(x, _)| *x == c) {
                Some((_, s)) => s.or_assign(set),
                None => sig.push((c, set.clone())),
            }
        }
        sig.sort_unstable_by_key(|(c, _)| *c);
        (class[q], sig)
    })
}

/// Each state's successors with the letters (by index) leading to each, when
/// their letter sets are a small fraction of the table (large alphabets, few
/// distinct successors per state); `None` otherwise. The count is
/// [`Dba::num_edges`], one pass over the table.
fn grouped_edges(d: &Dba) -> Option<Vec<Vec<(u32, LetterSet)>>> {
    let (n, l) = (d.num_states(), d.num_letters());
    if l < 256 {
        return None;
    }
    if 8 * d.num_edges() * l.div_ceil(64) >= n * l {
        return None;
    }
    Some(letter_groups(d))
}

/// Each state's successors, each with the set of letters (by index) that lead
/// there, in the order first met.
fn letter_groups(d: &Dba) -> Vec<Vec<(u32, LetterSet)>> {
    let (n, l) = (d.num_states(), d.num_letters());
    // slot[t]: t's group in the current state's list (checked, as it may be
    // left from an earlier state).
    let mut slot = vec![usize::MAX; n];
    (0..n)
        .map(|q| {
            let mut groups: Vec<(u32, LetterSet)> = Vec::new();
            for (i, &t) in d.next[q * l..(q + 1) * l].iter().enumerate() {
                let g = slot[t as usize];
                if g < groups.len() && groups[g].0 == t {
                    groups[g].1.insert(i as u64);
                } else {
                    slot[t as usize] = groups.len();
                    let mut set = LetterSet::empty(l);
                    set.insert(i as u64);
                    groups.push((t, set));
                }
            }
            groups
        })
        .collect()
}

/// The quotient of `dba` by its coarsest bisimulation, with unreachable states
/// removed and states numbered breadth-first. Refines letter by letter, or by
/// grouped edges ([`refine_grouped`]) when the groups' letter sets are fewer
/// words than the table has entries.
pub fn minimize(dba: &Dba) -> Dba {
    let mut d = dba.clone();
    d.trim();
    let l = d.num_letters();
    let initial: Vec<u32> = d.accepting.iter().map(|&a| u32::from(a)).collect();
    let class = match grouped_edges(&d) {
        Some(groups) => refine_grouped(&initial, &groups),
        None => refine(&initial, l, |q, i| d.next[q * l + i]),
    };
    let k = class.iter().copied().max().map_or(0, |m| m as usize + 1);
    let mut next = vec![0u32; k * l];
    let mut accepting = vec![false; k];
    for q in 0..d.num_states() {
        let c = class[q] as usize;
        accepting[c] = d.accepting[q];
        for i in 0..l {
            next[c * l + i] = class[d.next[q * l + i] as usize];
        }
    }
    let mut out = Dba {
        aps: d.aps.clone(),
        letters: d.letters.clone(),
        init: class[d.init as usize],
        next,
        accepting,
    };
    out.canonicalize();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merges_equivalent_states() {
        // Over one AP: states 0,1,2 all accepting with the same behaviour: GF-free
        // "true" automaton written with three states.
        let dba = Dba {
            aps: vec!["p".into()],
            letters: vec![0, 1],
            init: 0,
            next: vec![1, 2, 2, 0, 0, 1],
            accepting: vec![true, true, true],
        };
        let m = minimize(&dba);
        assert_eq!(m.num_states(), 1);
        // GF p: state 1 (just saw p) accepting, 0 not: stays two states.
        let gf = Dba {
            aps: vec!["p".into()],
            letters: vec![0, 1],
            init: 0,
            next: vec![0, 1, 0, 1],
            accepting: vec![false, true],
        };
        assert_eq!(minimize(&gf).num_states(), 2);
    }

    #[test]
    fn grouped_refinement_equals_letter_by_letter() {
        let mut rng = hint2_contract::rng::Rng::new(0x2545_f491_4f6c_dd1d);
        let mut rand = move |m: u64| rng.below(m as usize) as u64;
        for _ in 0..200 {
            let n = 1 + rand(12) as usize;
            let l = 1usize << rand(6);
            // Few distinct successors per state, as in a chain's DBA.
            let next: Vec<u32> = (0..n)
                .flat_map(|_| {
                    let pick = [rand(n as u64) as u32, rand(n as u64) as u32];
                    (0..l).map(|_| pick[rand(2) as usize]).collect::<Vec<_>>()
                })
                .collect();
            let initial: Vec<u32> = (0..n).map(|_| rand(2) as u32).collect();
            let dba = Dba {
                aps: (0..l.trailing_zeros()).map(|i| format!("p{i}")).collect(),
                letters: (0..l as u64).collect(),
                init: 0,
                next: next.clone(),
                accepting: initial.iter().map(|&c| c == 1).collect(),
            };
            let want = refine(&initial, l, |q, i| next[q * l + i]);
            assert_eq!(refine_grouped(&initial, &letter_groups(&dba)), want);
        }
    }
}
