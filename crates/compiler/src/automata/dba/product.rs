//! Products of deterministic Büchi automata: intersection (with a two-phase
//! counter, the usual degeneralization of Inf(A) ∧ Inf(B)), union (accepting
//! when either is), and `X`-shifting. Used to build the DBA of a conjunction,
//! disjunction or `X φ` from the DBAs of its parts.
//!
//! [`intersection_all`] is the n-ary intersection of transition-based DBAs:
//! the generalized Büchi product (one acceptance set per operand),
//! degeneralized to state-based acceptance by a level counter that skips
//! every set an edge carries (Babiak et al., SPIN 2013), so that `G F a0 & … & G F a(n−1)`, whose
//! operands have one state each, has n levels instead of 2^n pairs.
//!
//! Both inputs must be complete, over the same letters. Cost: linear in the
//! reachable product, which is built only up to `max_states` states: past that
//! the construction stops at once with [`TooLarge`].

use rustc_hash::FxHashMap as HashMap;

use super::{Dba, Dtba};
use crate::automata::TooLarge;
use crate::automata::letters::{Alphabet, Letter};

/// The id of product state `key`, numbered in order of discovery; a new
/// state past `max_states` is [`TooLarge`]. (Also the symbolic route's, for
/// its powerset's sets and its products' tuples.)
pub(crate) fn intern<K: Clone + Eq + std::hash::Hash>(
    index: &mut HashMap<K, u32>,
    states: &mut Vec<K>,
    key: K,
    max_states: usize,
) -> Result<u32, TooLarge> {
    if let Some(&id) = index.get(&key) {
        return Ok(id);
    }
    if states.len() >= max_states {
        return Err(TooLarge {
            states: states.len() + 1,
        });
    }
    let id = states.len() as u32;
    index.insert(key.clone(), id);
    states.push(key);
    Ok(id)
}

/// L(a) ∩ L(b), as a transition-based DBA: states (p, q, phase); phase 0 waits
/// for an accepting state of a, phase 1 for one of b; the edge that completes
/// phase 1 is accepting.
pub fn intersection(a: &Dba, b: &Dba, max_states: usize) -> Result<Dtba, TooLarge> {
    assert_eq!(a.letters, b.letters, "same alphabet");
    let l = a.num_letters();
    let mut index: HashMap<(u32, u32, u8), u32> = HashMap::default();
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
            next.push(intern(&mut index, &mut states, (p2, q2, ph2), max_states)?);
            acc.push(done);
        }
    }
    Ok(Dtba {
        letters: a.letters.clone(),
        init: 0,
        next,
        acc,
    })
}

/// The intersection of complete DTBAs over the same letters (see the module
/// docs), as a state-based DBA: states (tuple of the operands' states, level
/// j ∈ 0..=m), j the number of operands, in order, whose acceptance was seen
/// since the last accepting state; level m is accepting. An edge takes the
/// operands' edges and advances j (from 0 again after m) past every operand
/// whose edge accepts. Built up to `max_states` states.
///
/// Each operand reads its own propositions: on letter σ of `alphabet`,
/// operand k reads its letter `proj[k][σ]` (see [`projections`]). The
/// product of the operands' sizes times m + 1 must be at most 2^32 (states
/// are indexed densely).
pub fn intersection_all(
    parts: &[Dtba],
    proj: &[Vec<u32>],
    alphabet: &Alphabet,
    aps: Vec<String>,
    max_states: usize,
) -> Result<Dba, TooLarge> {
    let m = parts.len();
    let operands: Vec<Operand> = parts
        .iter()
        .map(|p| Operand {
            init: p.init,
            next: &p.next,
            letters: p.letters.len(),
            acc: Some(&p.acc),
        })
        .collect();
    let (next, states) = product_rows(&operands, proj, alphabet.len(), max_states)?;
    Ok(Dba {
        letters: alphabet.valuations(),
        aps,
        init: 0,
        next,
        accepting: states.iter().map(|&(_, j)| j as usize == m).collect(),
    })
}

/// The intersection of complete *weak* DBAs, operand k over the propositions
/// `positions[k]` (as in [`intersection_all`]): states are tuples, accepting
/// when every component is. A product SCC lies in one SCC of each operand,
/// so the product is weak too. Built up to `max_states` states. The product
/// of the operands' sizes must be at most 2^32 (tuples are indexed densely).
pub fn intersection_weak(
    parts: &[Dba],
    proj: &[Vec<u32>],
    alphabet: &Alphabet,
    aps: Vec<String>,
    max_states: usize,
) -> Result<Dba, TooLarge> {
    let operands: Vec<Operand> = parts
        .iter()
        .map(|p| Operand {
            init: p.init,
            next: &p.next,
            letters: p.num_letters(),
            acc: None,
        })
        .collect();
    let (next, states) = product_rows(&operands, proj, alphabet.len(), max_states)?;
    let radix = radices(parts.iter().map(Dba::num_states));
    Ok(Dba {
        letters: alphabet.valuations(),
        aps,
        init: 0,
        next,
        accepting: states
            .iter()
            .map(|&(c, _)| {
                parts
                    .iter()
                    .zip(&radix)
                    .all(|(p, &r)| p.accepting[(c / r % p.num_states() as u64) as usize])
            })
            .collect(),
    })
}

/// The table of a product and its states, (tuple code, level) each.
type Rows = (Vec<u32>, Vec<(u64, u32)>);

/// One operand of [`product_rows`]: a complete deterministic table over
/// `letters` letters and, for the generalized product, its accepting edges.
struct Operand<'a> {
    init: u32,
    next: &'a [u32],
    letters: usize,
    acc: Option<&'a [bool]>,
}

/// The reachable product of `parts` over `l` letters (operand i reads its
/// letter `proj[i][σ]` on letter σ): states (mixed-radix code
/// of the tuple, level), numbered breadth-first, and the table. With
/// accepting edges the level counts the operands, in order, whose edges
/// accepted since level m (see [`intersection_all`]); without, it stays 0.
/// Rows are computed operand by operand over all letters, the ids found in
/// a dense index. Stops at `max_states` states.
fn product_rows(
    parts: &[Operand],
    proj: &[Vec<u32>],
    l: usize,
    max_states: usize,
) -> Result<Rows, TooLarge> {
    let m = parts.len();
    assert!(m > 0 && proj.len() == m, "one projection per operand");
    for (pr, p) in proj.iter().zip(parts) {
        assert!(
            pr.len() == l && pr.iter().all(|&x| (x as usize) < p.letters),
            "operand alphabet"
        );
    }
    let sizes: Vec<u64> = parts
        .iter()
        .map(|p| (p.next.len() / p.letters) as u64)
        .collect();
    let radix = radices(sizes.iter().map(|&n| n as usize));
    let levels = if parts.iter().all(|p| p.acc.is_some()) {
        m + 1
    } else {
        1
    };
    let tuples = radix[m - 1].saturating_mul(sizes[m - 1]);
    let space = tuples.saturating_mul(levels as u64);
    assert!(space <= 1 << 32, "the product's states fit a dense table");
    let mut index = vec![u32::MAX; space as usize];
    // A state is (tuple code, level); its slot in `index` is code · levels + level.
    let start: u64 = parts
        .iter()
        .zip(&radix)
        .map(|(p, &r)| p.init as u64 * r)
        .sum();
    index[start as usize * levels] = 0;
    let mut states: Vec<(u64, u32)> = vec![(start, 0)];
    let mut next = Vec::with_capacity(l);
    let mut head = 0;
    let mut codes = vec![0u64; l];
    let mut level = vec![0u32; l];
    while head < states.len() {
        let (from, lv) = states[head];
        head += 1;
        let base = if lv as usize == m { 0 } else { lv };
        codes.fill(0);
        level.fill(base);
        for (i, p) in parts.iter().enumerate() {
            let q = (from / radix[i] % sizes[i]) as usize;
            let row = q * p.letters;
            for ((c, j), &x) in codes.iter_mut().zip(level.iter_mut()).zip(&proj[i]) {
                let e = row + x as usize;
                *c += p.next[e] as u64 * radix[i];
                if let Some(acc) = p.acc
                    && *j as usize == i
                    && acc[e]
                {
                    *j += 1;
                }
            }
        }
        for (&c, &j) in codes.iter().zip(&level) {
            let slot = c as usize * levels + j as usize;
            let id = if index[slot] != u32::MAX {
                index[slot]
            } else {
                if states.len() >= max_states {
                    return Err(TooLarge {
                        states: states.len() + 1,
                    });
                }
                let id = states.len() as u32;
                states.push((c, j));
                index[slot] = id;
                id
            };
            next.push(id);
        }
    }
    Ok((next, states))
}

/// The place values of a mixed-radix number whose digit k ranges over
/// `sizes[k]` (saturating).
fn radices(sizes: impl Iterator<Item = usize>) -> Vec<u64> {
    sizes
        .scan(1u64, |r, n| {
            let here = *r;
            *r = r.saturating_mul(n as u64);
            Some(here)
        })
        .collect()
}

/// The operands' alphabets and projections for a product over `alphabet`
/// whose operand k reads the propositions `positions[k]` (indices into the
/// alphabet's propositions, increasing): operand k's letters are the
/// restrictions of the alphabet's valuations to its propositions (bit j =
/// proposition `positions[k][j]`; all 2^|positions[k]| of them when the
/// alphabet is full), and `proj[k][σ]` is the index among them of letter σ's
/// restriction.
pub fn projections(positions: &[Vec<u32>], alphabet: &Alphabet) -> (Vec<Alphabet>, Vec<Vec<u32>>) {
    let restrict = |pos: &[u32], v: Letter| -> Letter {
        pos.iter()
            .enumerate()
            .map(|(j, &b)| (v >> b & 1) << j)
            .sum()
    };
    positions
        .iter()
        .map(|pos| {
            let own = if alphabet.is_full() {
                Alphabet::full(pos.len())
            } else {
                let vals = (0..alphabet.len()).map(|s| restrict(pos, alphabet.valuation(s)));
                Alphabet::listed(pos.len(), vals.collect())
            };
            let proj = (0..alphabet.len())
                .map(|s| {
                    let r = restrict(pos, alphabet.valuation(s));
                    own.index_of(r)
                        .expect("a restriction is a letter of its operand")
                        as u32
                })
                .collect();
            (own, proj)
        })
        .unzip()
}

/// L(a) ∪ L(b): the product, accepting where either is.
pub fn union(a: &Dba, b: &Dba, max_states: usize) -> Result<Dba, TooLarge> {
    assert_eq!(a.letters, b.letters, "same alphabet");
    let l = a.num_letters();
    let mut index: HashMap<(u32, u32), u32> = HashMap::default();
    let mut states: Vec<(u32, u32)> = vec![(a.init, b.init)];
    index.insert((a.init, b.init), 0);
    let mut next = Vec::new();
    let mut head = 0;
    while head < states.len() {
        let (p, q) = states[head];
        head += 1;
        for i in 0..l {
            let key = (a.succ(p, i), b.succ(q, i));
            next.push(intern(&mut index, &mut states, key, max_states)?);
        }
    }
    Ok(Dba {
        aps: a.aps.clone(),
        letters: a.letters.clone(),
        init: 0,
        next,
        accepting: states
            .iter()
            .map(|&(p, q)| a.accepting[p as usize] || b.accepting[q as usize])
            .collect(),
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A counter modulo `n` over one proposition: `a` moves it on, `!a` keeps
    /// it; accepting at 0.
    fn counter(n: u32) -> Dba {
        let mut next = Vec::new();
        for q in 0..n {
            next.extend([q, (q + 1) % n]);
        }
        Dba {
            aps: vec!["a".into()],
            letters: vec![0, 1],
            init: 0,
            next,
            accepting: (0..n).map(|q| q == 0).collect(),
        }
    }

    #[test]
    fn products_stop_at_the_state_limit() {
        let (a, b) = (counter(3), counter(5));
        // The reachable product of two coprime counters has 15 pairs.
        let u = union(&a, &b, 15).unwrap();
        assert_eq!(u.num_states(), 15);
        assert_eq!(union(&a, &b, 14), Err(TooLarge { states: 15 }));
        let i = intersection(&a, &b, 1000).unwrap();
        let n = i.next.len() / 2;
        assert!(n >= 15, "every pair is reachable: {n}");
        assert_eq!(
            intersection(&a, &b, n - 1).map(|d| d.next.len()),
            Err(TooLarge { states: n })
        );
    }
}
