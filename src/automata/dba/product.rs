//! Products of deterministic Büchi automata: intersection (with a two-phase
//! counter, the usual degeneralization of Inf(A) ∧ Inf(B)), union (accepting
//! when either is), and `X`-shifting. Used to build the DBA of a conjunction,
//! disjunction or `X φ` from the DBAs of its parts.
//!
//! Both inputs must be complete, over the same letters. Cost: linear in the
//! reachable product.

use std::collections::HashMap;

use super::{Dba, Dtba};

/// L(a) ∩ L(b), as a transition-based DBA: states (p, q, phase); phase 0 waits
/// for an accepting state of a, phase 1 for one of b; the edge that completes
/// phase 1 is accepting.
pub fn intersection(a: &Dba, b: &Dba) -> Dtba {
    assert_eq!(a.letters, b.letters, "same alphabet");
    let l = a.num_letters();
    let mut index: HashMap<(u32, u32, u8), u32> = HashMap::new();
    let mut states: Vec<(u32, u32, u8)> = vec![(a.init, b.init, 0)];
    index.insert((a.init, b.init, 0), 0);
    let mut next = Vec::new();
    let mut acc = Vec::new();
    let mut head = 0;
    while head < states.len() {
        let (p, q, ph) = states[head];
        head += 1;
        for i in 0..l {
            let (p2, q2) = (a.succ(p, i), b.succ(q, i));
            let (a_acc, b_acc) = (a.accepting[p2 as usize], b.accepting[q2 as usize]);
            let (ph2, done) = match (ph, a_acc, b_acc) {
                (0, true, true) | (1, _, true) => (0, true),
                (0, true, false) => (1, false),
                (0, false, _) => (0, false),
                _ => (1, false),
            };
            let key = (p2, q2, ph2);
            let id = *index.entry(key).or_insert_with(|| {
                states.push(key);
                (states.len() - 1) as u32
            });
            next.push(id);
            acc.push(done);
        }
    }
    Dtba {
        letters: a.letters.clone(),
        init: 0,
        next,
        acc,
    }
}

/// L(a) ∪ L(b): the product, accepting where either is.
pub fn union(a: &Dba, b: &Dba) -> Dba {
    assert_eq!(a.letters, b.letters, "same alphabet");
    let l = a.num_letters();
    let mut index: HashMap<(u32, u32), u32> = HashMap::new();
    let mut states: Vec<(u32, u32)> = vec![(a.init, b.init)];
    index.insert((a.init, b.init), 0);
    let mut next = Vec::new();
    let mut head = 0;
    while head < states.len() {
        let (p, q) = states[head];
        head += 1;
        for i in 0..l {
            let key = (a.succ(p, i), b.succ(q, i));
            let id = *index.entry(key).or_insert_with(|| {
                states.push(key);
                (states.len() - 1) as u32
            });
            next.push(id);
        }
    }
    Dba {
        aps: a.aps.clone(),
        letters: a.letters.clone(),
        init: 0,
        next,
        accepting: states
            .iter()
            .map(|&(p, q)| a.accepting[p as usize] || b.accepting[q as usize])
            .collect(),
    }
}

/// L(X φ) from L(φ): a new initial state that moves to the old one on every letter.
pub fn next(a: &Dba) -> Dba {
    let l = a.num_letters();
    let n = a.num_states() as u32;
    let mut out = a.clone();
    out.next.extend(std::iter::repeat_n(a.init, l));
    out.accepting.push(false);
    out.init = n;
    out
}
