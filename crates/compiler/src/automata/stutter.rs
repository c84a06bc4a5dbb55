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
//! DBA states are all rejecting. Cost: O(|Q|² · |Σ|²).
//!
//! Env-relative (Definition 1): δ(δ(q, σ), σ) = δ(q, σ) for every reachable q and
//! letter σ of the (restricted) alphabet. Cost: O(|Q| · |Σ|).

use std::collections::HashMap;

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
pub fn classic(d: &Dba) -> Result<(), StutterWitness> {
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
    let mut index: HashMap<P, u32> = HashMap::new();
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
