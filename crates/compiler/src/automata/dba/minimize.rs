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
    let n = initial.len();
    let mut class: Vec<u32> = initial.to_vec();
    let mut count = {
        let mut c = class.clone();
        c.sort_unstable();
        c.dedup();
        c.len()
    };
    loop {
        let mut ids: HashMap<Vec<u32>, u32> =
            HashMap::with_capacity_and_hasher(n, Default::default());
        let mut next = vec![0u32; n];
        for q in 0..n {
            let mut sig = Vec::with_capacity(letters + 1);
            sig.push(class[q]);
            sig.extend((0..letters).map(|i| {
                let (d, tag) = step(q, i);
                class[d as usize] << 1 | u32::from(tag)
            }));
            let k = ids.len() as u32;
            next[q] = *ids.entry(sig).or_insert(k);
        }
        let new_count = ids.len();
        class = next;
        if new_count == count {
            return class;
        }
        count = new_count;
    }
}

/// The quotient of `dba` by its coarsest bisimulation, with unreachable states
/// removed and states numbered breadth-first.
pub fn minimize(dba: &Dba) -> Dba {
    let mut d = dba.clone();
    d.trim();
    let l = d.num_letters();
    let initial: Vec<u32> = d.accepting.iter().map(|&a| u32::from(a)).collect();
    let class = refine(&initial, l, |q, i| d.next[q * l + i]);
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
}
