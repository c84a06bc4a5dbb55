//! Stutter invariance of a DBA's language: the classic notion (Peled & Wilke,
//! "Stutter-invariant temporal properties are expressible without the
//! next-time operator", IPL 1997) and the env-relative one of Definition 1 of
//! the hint² paper.
//!
//! Classic: L is stutter-invariant iff it is closed under repeating a letter
//! and under removing a repetition. The *stutter closure* automaton reads a
//! word w' and guesses a word w of L it stutters to: on a letter equal to the
//! previous one it may stay put (w' repeats a letter w did not), and it may run
//! the DBA k ≥ 2 times on one letter (w repeats a letter w' does not). Then L is
//! stutter-invariant iff the closure accepts nothing outside L: the product of
//! the closure with the DBA has no cycle with an accepting closure edge whose
//! DBA states are all rejecting. Cost: O(|Q|² · |Σ|²). The same is decided on
//! words cut into blocks of one letter, over pairs of DBA states (no letter in
//! the product state; [`classic_blocks`]): cheaper with many letters, dearer
//! on long chains of states. [`classic`] takes the smaller product; the tests
//! check the two against each other.
//!
//! Env-relative (Definition 1): δ(δ(q, σ), σ) = δ(q, σ) for every reachable q and
//! letter σ of the (restricted) alphabet. Cost: O(|Q| · |Σ|).

use rustc_hash::FxHashMap as HashMap;

use super::dba::Dba;
use super::graph::sccs;
use super::letters::Letter;

/// A word in the stutter closure of L but not in L: `prefix · cycle^ω`.
#[derive(Clone, Debug, PartialEq)]
pub struct StutterWitness {
    pub prefix: Vec<Letter>,
    pub cycle: Vec<Letter>,
}

const NO_LETTER: u32 = u32::MAX;

/// Is the language of `d` classically stutter-invariant? `Err` gives a word
/// that stutters to a word of L but is not in L.
///
/// Runs on the automaton's letter classes ([`Dba::letter_quotient`]):
/// letters that lead every state to the same successor are interchangeable
/// in every word, so L is stutter-invariant iff its restriction to one
/// letter per class is (a word over the representatives that stutters out
/// of L is a witness for L itself; conversely any witness maps to one over
/// the representatives, letter by letter, keeping its repetitions). Then
/// with the block product ([`classic_blocks`]) or the explicit closure
/// ([`classic_explicit`]), whichever has fewer edges.
pub fn classic(d: &Dba) -> Result<(), StutterWitness> {
    let q = d.letter_quotient();
    let pw = powers(&q);
    // Both products decide the same; take the one with fewer edges. With
    // S_a = Σ_q (distinct powers of letter a from q): the block product has
    // at most Σ_a S_a² edges, the explicit closure about |Q| · |Σ| · Σ_a S_a.
    // Many letters favour blocks; long chains of states (a bounded window
    // `F[0,255] p`: 257 states, 2 letters) favour the explicit closure.
    let (n, l) = (q.num_states() as u128, q.num_letters());
    let s: Vec<u128> = (0..l)
        .map(|i| {
            (0..q.num_states())
                .map(|x| pw[x * l + i].len() as u128)
                .sum()
        })
        .collect();
    let blocks: u128 = s.iter().map(|x| x * x).sum();
    let explicit: u128 = n * l as u128 * s.iter().sum::<u128>() + n * n * (l * l) as u128;
    if blocks <= explicit {
        classic_blocks(&q, &pw)
    } else {
        classic_explicit(&q)
    }
}

/// One block step of the pair product: from (q, r), read letter `letter`
/// m ≥ 1 times on the closure's side (q) and `copies` = m′ ≥ 1 times on the
/// word's side (r).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
struct Block {
    to: u32,
    /// The closure's run passed an accepting state inside the block.
    acc_q: bool,
    /// The word's run passed an accepting state inside the block.
    acc_r: bool,
    letter: u32,
    copies: u32,
}

/// For each state and letter, the distinct (δ^m(q, a), accepting state
/// passed along δ^1..δ^m, smallest m) for m ≥ 1.
fn powers(d: &Dba) -> Vec<Vec<(u32, bool, u32)>> {
    let l = d.num_letters();
    let mut out = vec![Vec::new(); d.num_states() * l];
    for q in 0..d.num_states() {
        for i in 0..l {
            let mut seen: Vec<(u32, bool, u32)> = Vec::new();
            let (mut s, mut acc) = (q as u32, false);
            // δ^m is eventually periodic with period and preperiod ≤ |Q|;
            // the accepting flag only grows: 2|Q| + 2 powers cover both.
            for m in 1..=(2 * d.num_states() as u32 + 2) {
                s = d.succ(s, i);
                acc |= d.accepting[s as usize];
                if !seen.iter().any(|&(t, a, _)| (t, a) == (s, acc)) {
                    seen.push((s, acc, m));
                }
            }
            out[q * l + i] = seen;
        }
    }
    out
}

/// [`classic`] on words cut into blocks: L is not stutter-invariant iff
/// some word w of L and some w′ outside L are both i₁^{m₁} i₂^{m₂} … and
/// i₁^{m′₁} i₂^{m′₂} … (stutter-equivalent exactly when they can be cut so).
/// The product of the DBA with itself on such blocks has the pairs (q, r) as
/// states, w's run q and w′'s run r; a witness is a reachable cycle whose
/// blocks pass an accepting state on q's side and none on r's. O(|Q|² · |Σ| ·
/// P²) edges before deduplication, P ≤ 2|Q| the distinct powers of a
/// letter: no factor |Σ| in the states, as the explicit closure has.
fn classic_blocks(d: &Dba, pw: &[Vec<(u32, bool, u32)>]) -> Result<(), StutterWitness> {
    let (n, l) = (d.num_states(), d.num_letters());
    let id = |q: u32, r: u32| q as usize * n + r as usize;
    // Reachable pairs from (init, init) and their deduplicated blocks.
    let mut adj: Vec<Vec<Block>> = vec![Vec::new(); n * n];
    let mut seen = vec![false; n * n];
    let start = id(d.init, d.init);
    seen[start] = true;
    let mut queue = vec![start];
    let mut stamp = vec![0u32; n * n * 4];
    let mut best = vec![(0u32, 0u32); n * n * 4];
    let mut touched: Vec<u32> = Vec::new();
    while let Some(v) = queue.pop() {
        let (q, r) = ((v / n) as u32, (v % n) as u32);
        // One block per (destination, flags): the fewest copies, then the
        // first letter. Kept in a table indexed by (destination, flags) while
        // the letters are walked (up to 2^|AP| of them, few distinct
        // blocks; the table is 4 slots a pair, as `adj` is one list a pair),
        // then sorted.
        touched.clear();
        for i in 0..l {
            for &(q2, acc_q, _) in &pw[q as usize * l + i] {
                for &(r2, acc_r, copies) in &pw[r as usize * l + i] {
                    let key = id(q2, r2) * 4 + 2 * acc_q as usize + acc_r as usize;
                    let here = (copies, i as u32);
                    if stamp[key] != v as u32 + 1 {
                        stamp[key] = v as u32 + 1;
                        best[key] = here;
                        touched.push(key as u32);
                    } else if here < best[key] {
                        best[key] = here;
                    }
                }
            }
        }
        let mut out: Vec<Block> = touched
            .iter()
            .map(|&key| {
                let (copies, letter) = best[key as usize];
                Block {
                    to: key / 4,
                    acc_q: key & 2 != 0,
                    acc_r: key & 1 != 0,
                    letter,
                    copies,
                }
            })
            .collect();
        out.sort_unstable_by_key(|b| (b.to, b.acc_q, b.acc_r));
        for b in &out {
            if !seen[b.to as usize] {
                seen[b.to as usize] = true;
                queue.push(b.to as usize);
            }
        }
        adj[v] = out;
    }
    // Cycles through blocks that pass no accepting state of w′'s run.
    let quiet = |v: u32| {
        adj[v as usize]
            .iter()
            .filter(|b| !b.acc_r)
            .map(|b| b.to)
            .collect::<Vec<_>>()
    };
    let (comp, comps) = sccs(n * n, quiet);
    for (c, members) in comps.iter().enumerate() {
        let found = members.iter().find_map(|&v| {
            adj[v as usize]
                .iter()
                .find(|b| b.acc_q && !b.acc_r && comp[b.to as usize] as usize == c)
                .map(|b| (v, *b))
        });
        let Some((v, edge)) = found else { continue };
        let word = |blocks: Vec<Block>| -> Vec<Letter> {
            blocks
                .iter()
                .flat_map(|b| std::iter::repeat_n(d.letters[b.letter as usize], b.copies as usize))
                .collect()
        };
        let block_path = |from: u32, to: u32, inside: bool| -> Vec<Block> {
            crate::automata::graph::shortest_path(n * n, from, to, |x, out| {
                out.extend(
                    adj[x as usize]
                        .iter()
                        .filter(|b| !inside || (!b.acc_r && comp[b.to as usize] as usize == c))
                        .map(|b| (b.to, *b)),
                )
            })
            .unwrap_or_default()
        };
        let prefix = word(block_path(start as u32, v, false));
        let mut cycle_blocks = vec![edge];
        cycle_blocks.extend(block_path(edge.to, v, true));
        return Err(StutterWitness {
            prefix,
            cycle: word(cycle_blocks),
        });
    }
    Ok(())
}

/// [`classic`] by the explicit stutter-closure product (the module docs).
pub fn classic_explicit(d: &Dba) -> Result<(), StutterWitness> {
    let l = d.num_letters();
    // For each (q, letter): the states δ^k(q, a), k ≥ 2, with "an accepting state
    // was visited along δ^1..δ^k".
    let mut repeats: Vec<Vec<(u32, bool)>> = vec![Vec::new(); d.num_states() * l];
    for q in 0..d.num_states() {
        for i in 0..l {
            let mut out: Vec<(u32, bool)> = Vec::new();
            let mut s = d.succ(q as u32, i);
            let mut acc = d.accepting[s as usize];
            for _ in 0..=2 * d.num_states() + 1 {
                s = d.succ(s, i);
                acc |= d.accepting[s as usize];
                if !out.contains(&(s, acc)) {
                    out.push((s, acc));
                }
            }
            repeats[q * l + i] = out;
        }
    }
    // Product states: (closure state (q, last letter), DBA state).
    type P = (u32, u32, u32);
    let mut index: HashMap<P, u32> = HashMap::default();
    let mut states: Vec<P> = vec![(d.init, NO_LETTER, d.init)];
    index.insert(states[0], 0);
    // Edges: (destination, letter index, closure edge accepting).
    let mut adj: Vec<Vec<(u32, u32, bool)>> = Vec::new();
    let mut head = 0;
    while head < states.len() {
        let (q, last, r) = states[head];
        head += 1;
        let mut out = Vec::new();
        for i in 0..l {
            let r2 = d.succ(r, i);
            let mut moves: Vec<(u32, bool)> =
                vec![(d.succ(q, i), d.accepting[d.succ(q, i) as usize])];
            if last == i as u32 {
                moves.push((q, false));
            }
            moves.extend(repeats[q as usize * l + i].iter().copied());
            for (q2, acc) in moves {
                let key = (q2, i as u32, r2);
                let id = *index.entry(key).or_insert_with(|| {
                    states.push(key);
                    (states.len() - 1) as u32
                });
                out.push((id, i as u32, acc));
            }
        }
        adj.push(out);
    }
    // A cycle through rejecting DBA states with an accepting closure edge.
    let rejecting = |v: u32| !d.accepting[states[v as usize].2 as usize];
    let (comp, comps) = sccs(states.len(), |v| {
        if !rejecting(v) {
            return Vec::new();
        }
        adj[v as usize]
            .iter()
            .map(|e| e.0)
            .filter(|&w| rejecting(w))
            .collect::<Vec<_>>()
    });
    for (c, members) in comps.iter().enumerate() {
        if !rejecting(members[0]) {
            continue;
        }
        let edge = members.iter().find_map(|&v| {
            adj[v as usize]
                .iter()
                .find(|e| e.2 && comp[e.0 as usize] as usize == c)
                .map(|e| (v, *e))
        });
        let Some((v, (w, letter, _))) = edge else {
            continue;
        };
        let prefix = path(&adj, 0, v, |_| true);
        let mut cycle = vec![letter];
        cycle.extend(path(&adj, w, v, |x| {
            comp[x as usize] as usize == c && rejecting(x)
        }));
        let to_letters = |xs: Vec<u32>| xs.into_iter().map(|i| d.letters[i as usize]).collect();
        return Err(StutterWitness {
            prefix: to_letters(prefix),
            cycle: to_letters(cycle),
        });
    }
    Ok(())
}

/// Letter indices along a shortest path from `from` to `to` through allowed
/// states (empty if there is none).
fn path(adj: &[Vec<(u32, u32, bool)>], from: u32, to: u32, ok: impl Fn(u32) -> bool) -> Vec<u32> {
    crate::automata::graph::shortest_path(adj.len(), from, to, |v, out| {
        out.extend(
            adj[v as usize]
                .iter()
                .filter(|e| ok(e.0))
                .map(|&(w, letter, _)| (w, letter)),
        )
    })
    .unwrap_or_default()
}

/// A violation of Definition 1: from `state`, reading `letter` twice does not
/// end where reading it once does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EnvViolation {
    pub state: u32,
    /// Index into the automaton's alphabet.
    pub letter: usize,
    pub once: u32,
    pub twice: u32,
}

/// Definition 1 on the reachable states of `d` over its alphabet: the first
/// violation in state, then letter order.
pub fn env_relative(d: &Dba) -> Result<(), EnvViolation> {
    let reach = d.reachable();
    for q in 0..d.num_states() {
        if !reach[q] {
            continue;
        }
        for i in 0..d.num_letters() {
            let once = d.succ(q as u32, i);
            let twice = d.succ(once, i);
            if once != twice {
                return Err(EnvViolation {
                    state: q as u32,
                    letter: i,
                    once,
                    twice,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dba(next: Vec<u32>, accepting: Vec<bool>) -> Dba {
        Dba {
            aps: vec!["a".into()],
            letters: vec![0, 1],
            init: 0,
            next,
            accepting,
        }
    }

    /// The block product on the quotient decides what the explicit closure
    /// decides: on random automata whose letters come in duplicated columns,
    /// `classic_blocks` (and `classic`, whichever it picks) agree with
    /// `classic_explicit`, and a block witness is a word the automaton rejects.
    #[test]
    fn the_letter_quotient_keeps_the_verdict() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut disagreements = 0;
        let mut invariant = 0;
        for _ in 0..400 {
            let n = 1 + (next() % 4) as usize;
            let classes = 1 + (next() % 3) as usize;
            let columns: Vec<Vec<u32>> = (0..classes)
                .map(|_| (0..n).map(|_| (next() % n as u64) as u32).collect())
                .collect();
            // Four letters (two APs), each a copy of one of the columns.
            let pick: Vec<usize> = (0..4).map(|_| (next() % classes as u64) as usize).collect();
            let mut nx = vec![0; n * 4];
            for q in 0..n {
                for (i, &c) in pick.iter().enumerate() {
                    nx[q * 4 + i] = columns[c][q];
                }
            }
            let d = Dba {
                aps: vec!["a".into(), "b".into()],
                letters: vec![0, 1, 2, 3],
                init: 0,
                next: nx,
                accepting: (0..n).map(|_| next() % 2 == 0).collect(),
            };
            let quotient = d.letter_quotient();
            let b = classic_blocks(&quotient, &powers(&quotient));
            let e = classic_explicit(&d);
            disagreements += usize::from(b.is_ok() != e.is_ok());
            disagreements += usize::from(classic(&d).is_ok() != e.is_ok());
            if let Err(w) = &b {
                assert_eq!(
                    d.accepts_lasso(&w.prefix, &w.cycle),
                    Some(false),
                    "{d:?} {w:?}"
                );
            }
            invariant += usize::from(e.is_ok());
        }
        assert_eq!(disagreements, 0);
        // Both verdicts occur.
        assert!(invariant > 20 && invariant < 380, "{invariant}");
    }

    #[test]
    fn gf_a_is_stutter_invariant_x_a_is_not() {
        // G F a: 0 -a-> 1 (accepting), either -!a-> 0.
        let gfa = dba(vec![0, 1, 0, 1], vec![false, true]);
        assert_eq!(classic(&gfa), Ok(()));
        // X a: 0 -*-> 1; 1 -a-> 2 (accepting sink), 1 -!a-> 3 (rejecting sink).
        let xa = Dba {
            aps: vec!["a".into()],
            letters: vec![0, 1],
            init: 0,
            next: vec![1, 1, 3, 2, 2, 2, 3, 3],
            accepting: vec![false, false, true, false],
        };
        let w = classic(&xa).unwrap_err();
        // The witness stutters to a word of X a but is not in it.
        assert!(
            xa.accepts_lasso(&w.prefix, &w.cycle) == Some(false),
            "{w:?}"
        );
        // G F a satisfies Definition 1? Reading a twice from 0: 0 -a-> 1 -a-> 1. Yes.
        assert_eq!(env_relative(&gfa), Ok(()));
        // X a does not: 0 -a-> 1 -a-> 2.
        assert!(env_relative(&xa).is_err());
    }
}
