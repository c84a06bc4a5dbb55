//! Merge-and-verify: a heuristic that shrinks a DBA further than bisimulation.
//!
//! Minimizing DBAs is NP-complete (Schewe, FSTTCS 2010) and merging two states
//! of equal language is not sound in general (`GF a` has two equivalent states
//! that cannot be merged). So each candidate change is *checked*: merge state q
//! into p (every edge into q goes to p) with some choice of acceptance, or flip
//! one state's acceptance, then Moore-minimize; keep the change only if the
//! result accepts exactly the language of the current automaton
//! ([`crate::automata::equiv::difference`]). Every kept step is verified,
//! so the output is always language-equivalent to the input.
//!
//! A candidate is first run on 64 fixed short lasso words beside the current
//! automaton; one disagreement refutes it without the product check (the
//! answer is the same, found sooner: `G F a0 & … & G F a7`, whose states are
//! all equivalent and none mergeable, 41 → 8 ms whole process). Each failed
//! product check's counterexample ([`difference`]) joins them, in front, for
//! the rest of the search (bench #97: 432 product checks failed of 1,632
//! candidates; 12.4 → 7.0 ms whole process, the same automaton). After a
//! verified change the states' equivalence is carried over from the
//! automaton before it ([`carried_equivalence`]: equal languages have equal
//! residuals) instead of rebuilt on the pair graph (bench #45, fifteen
//! rounds from 78 states: 60 → 46 ms whole process, the same automaton).
//!
//! Cost: O(|Q|²) candidates, each a product check of O(|Q|² · |Σ|); the total
//! is capped at [`WORK_LIMIT`] product transitions, after which the best
//! automaton so far is returned.

use super::Dba;
use super::minimize::minimize;
use crate::automata::equiv::difference;
use crate::automata::graph::{reachable, reverse_rows, sccs};
use hint2_contract::rng::Rng;

/// `eq[p * n + q]`: do states p and q accept the same language? One pass over
/// the self-product: a pair is inequivalent iff it reaches a cycle that visits
/// accepting states of exactly one side. Merging is only tried for equivalent
/// pairs. Cost O(|Q|² · |Σ|).
fn language_equivalence(d: &Dba) -> Vec<bool> {
    let n = d.num_states();
    let l = d.num_letters();
    // The pairs' successors, once each (many letters lead to the same pair:
    // one edge each, found with a stamp per pair), in the order first met (the
    // answer depends on the components' node sets only), as one flat list:
    // pair v's are succs[off[v]..off[v + 1]].
    let nn = n * n;
    let mut stamp = vec![u32::MAX; nn];
    let mut off: Vec<usize> = Vec::with_capacity(nn + 1);
    let mut succs: Vec<u32> = Vec::new();
    off.push(0);
    for v in 0..nn as u32 {
        let (p, q) = (v as usize / n, v as usize % n);
        let (rp, rq) = (&d.next[p * l..(p + 1) * l], &d.next[q * l..(q + 1) * l]);
        for (&a, &b) in rp.iter().zip(rq) {
            let w = a as usize * n + b as usize;
            if stamp[w] != v {
                stamp[w] = v;
                succs.push(w as u32);
            }
        }
        off.push(succs.len());
    }
    let succ = |v: u32| -> &[u32] { &succs[off[v as usize]..off[v as usize + 1]] };
    // Bad for the left side: a cycle that avoids the right side's accepting
    // states and visits the left side's. Swapping the sides, (p, q) ↦ (q, p),
    // maps the pair graph onto itself, so the right side's bad pairs are the
    // left side's swapped: one SCC pass, not two.
    let mut bad = vec![false; nn];
    let other = |v: usize| d.accepting[v % n];
    let (_, comps) = sccs(nn, |v| {
        let out: &[u32] = if other(v as usize) { &[] } else { succ(v) };
        out.iter().copied().filter(|&w| !other(w as usize))
    });
    for c in comps {
        if other(c[0] as usize) {
            continue;
        }
        let nontrivial = c.len() > 1 || succ(c[0]).contains(&c[0]);
        if nontrivial && c.iter().any(|&v| d.accepting[v as usize / n]) {
            for &v in &c {
                let (p, q) = (v as usize / n, v as usize % n);
                bad[v as usize] = true;
                bad[q * n + p] = true;
            }
        }
    }
    // Inequivalent: can reach a bad pair. Reverse reachability from the bad
    // ones, over the reversed flat list.
    let (roff, rev) = reverse_rows(nn, &off, &succs);
    let starts: Vec<u32> = (0..nn as u32).filter(|&v| bad[v as usize]).collect();
    let inequivalent = reachable(nn, starts, |v| {
        rev[roff[v as usize]..roff[v as usize + 1]].iter().copied()
    });
    inequivalent.into_iter().map(|b| !b).collect()
}

/// [`language_equivalence`] of `new` from that of `old` (`eq_old`), when
/// both accept the same language over the same letters and every state of
/// `new` is reachable: a state x of `new` reached by a word u has the
/// residual language u⁻¹L, which is also that of the state `old` reaches on
/// u, so x and y are equivalent iff those two states of `old` are. O(|Q| ·
/// |Σ| + |Q|²) instead of the pair graph's O(|Q|² · |Σ|). `None` if some
/// state of `new` is unreachable.
fn carried_equivalence(old: &Dba, eq_old: &[bool], new: &Dba) -> Option<Vec<bool>> {
    let (n, l, no) = (new.num_states(), new.num_letters(), old.num_states());
    // image[x]: the state of `old` on a word that leads `new` to x.
    let mut image = vec![u32::MAX; n];
    image[new.init as usize] = old.init;
    let mut queue = vec![new.init];
    let mut head = 0;
    while head < queue.len() {
        let x = queue[head] as usize;
        head += 1;
        for i in 0..l {
            let y = new.next[x * l + i] as usize;
            if image[y] == u32::MAX {
                image[y] = old.next[image[x] as usize * l + i];
                queue.push(y as u32);
            }
        }
    }
    if queue.len() < n {
        return None;
    }
    let image: Vec<usize> = image.into_iter().map(|q| q as usize).collect();
    Some(
        (0..n * n)
            .map(|v| eq_old[image[v / n] * no + image[v % n]])
            .collect(),
    )
}

/// Upper bound on the product transitions explored, over all candidates.
/// At 20 M (before) no bench formula came out smaller than at 4 M, and the
/// search cost up to ~100 ms a formula (`G F a0 & … & G F a9`, whose states
/// are all equivalent and none mergeable).
pub const WORK_LIMIT: usize = 4_000_000;

/// State q merged into p with acceptance `acc`, not yet minimized (q is
/// unreachable; the language is the minimized candidate's, so lassos can
/// refute it as it is).
fn merged(d: &Dba, p: usize, q: usize, acc: bool) -> Dba {
    let mut out = d.clone();
    for x in out.next.iter_mut() {
        if *x as usize == q {
            *x = p as u32;
        }
    }
    if out.init as usize == q {
        out.init = p as u32;
    }
    out.accepting[p] = acc;
    out
}

/// Short lasso words over `d`'s letters (a fixed pseudo-random sample), to
/// refute candidates cheaply: a candidate that disagrees with the current
/// automaton on one of them has another language, so the product check
/// would say so too. Refuting first changes no answer, only the time (the
/// work budget is charged as before).
fn sample_lassos(d: &Dba) -> Vec<(Vec<u64>, Vec<u64>)> {
    let mut rng = Rng::new(0x2545_f491_4f6c_dd1d);
    let mut rand = move |m: usize| rng.below(m);
    let l = d.num_letters();
    (0..LASSOS)
        .map(|_| {
            let (np, nc) = (rand(4), 1 + rand(4));
            let prefix = (0..np).map(|_| d.letters[rand(l)]).collect();
            let cycle = (0..nc).map(|_| d.letters[rand(l)]).collect();
            (prefix, cycle)
        })
        .collect()
}

/// How many lassos [`sample_lassos`] draws.
const LASSOS: usize = 64;

/// At most this many learned counterexamples are kept.
const LEARNED: usize = 64;

/// A failed check's counterexample `w` (letter indices of `d`) put first
/// among the lassos, with `d`'s answer. The learned ones stay in front of
/// the sample, at most [`LEARNED`] of them, the newest first.
fn learn(
    lassos: &mut Vec<(Vec<u64>, Vec<u64>)>,
    answers: &mut Vec<Option<bool>>,
    d: &Dba,
    w: (Vec<u32>, Vec<u32>),
) {
    let word = |x: Vec<u32>| x.into_iter().map(|i| d.letters[i as usize]).collect();
    let (p, c): (Vec<u64>, Vec<u64>) = (word(w.0), word(w.1));
    answers.insert(0, d.accepts_lasso(&p, &c));
    lassos.insert(0, (p, c));
    let learned = lassos.len() - LASSOS;
    if learned > LEARNED {
        lassos.remove(LEARNED);
        answers.remove(LEARNED);
    }
}

/// Does `c` disagree with the current automaton's `answers` on a lasso?
fn refuted(c: &Dba, lassos: &[(Vec<u64>, Vec<u64>)], answers: &[Option<bool>]) -> bool {
    lassos
        .iter()
        .zip(answers)
        .any(|((p, q), &a)| c.accepts_lasso(p, q) != a)
}

/// The smallest DBA found by verified merges and acceptance flips.
pub fn reduce(dba: &Dba) -> Dba {
    let mut d = minimize(dba);
    let mut work = 0usize;
    // Counterexamples of earlier product checks, as letters (kept across
    // rounds: a merge keeps the language, so they stay words to test).
    let mut found: Vec<(Vec<u64>, Vec<u64>)> = Vec::new();
    // The automaton before the last verified change, and its equivalence.
    let mut prior: Option<(Dba, Vec<bool>)> = None;
    loop {
        let n = d.num_states();
        if n <= 1 {
            return d;
        }
        // One check explores at most n² product states, |Σ| edges each.
        let check_cost = n * n * d.num_letters();
        let mut better: Option<Dba> = None;
        // The equivalence pass is charged as the pair graph it was, carried
        // over or not, so that the budget, and so the answer, stay the same.
        work += check_cost;
        if work + check_cost > WORK_LIMIT {
            // Not one candidate could be checked: the answer is `d`, so the
            // equivalence pass is not worth running either.
            return d;
        }
        // After a verified change, carried over from the automaton before it.
        let eq = match prior.take() {
            Some((old, eq_old)) => carried_equivalence(&old, &eq_old, &d),
            None => None,
        }
        .unwrap_or_else(|| language_equivalence(&d));
        // The product checks' counterexamples first (they refute the next
        // candidates with the same defect), then the fixed sample.
        let mut lassos = std::mem::take(&mut found);
        lassos.extend(sample_lassos(&d));
        let mut answers: Vec<Option<bool>> =
            lassos.iter().map(|(p, q)| d.accepts_lasso(p, q)).collect();
        'search: for p in 0..n {
            for q in 0..n {
                if p == q || !eq[p * n + q] {
                    continue;
                }
                let options = [d.accepting[p], d.accepting[q], !d.accepting[p]];
                for acc in options {
                    // Minimized, the merge has at most n - 1 states (q is
                    // unreachable), so every merge is a candidate.
                    let raw = merged(&d, p, q, acc);
                    work += check_cost;
                    if work > WORK_LIMIT {
                        return d;
                    }
                    if refuted(&raw, &lassos, &answers) {
                        continue;
                    }
                    let c = minimize(&raw);
                    match difference(&c, &d) {
                        None => {
                            better = Some(c);
                            break 'search;
                        }
                        Some(w) => learn(&mut lassos, &mut answers, &d, w),
                    }
                }
            }
        }
        if better.is_none() {
            for q in 0..n {
                let mut c = d.clone();
                c.accepting[q] = !c.accepting[q];
                let c = minimize(&c);
                if c.num_states() >= n {
                    continue;
                }
                work += check_cost;
                if work > WORK_LIMIT {
                    return d;
                }
                if refuted(&c, &lassos, &answers) {
                    continue;
                }
                match difference(&c, &d) {
                    None => {
                        better = Some(c);
                        break;
                    }
                    Some(w) => learn(&mut lassos, &mut answers, &d, w),
                }
            }
        }
        // Keep the learned ones (in front of the sample).
        found = lassos;
        found.truncate(found.len() - LASSOS);
        match better {
            Some(c) => prior = Some((std::mem::replace(&mut d, c), eq)),
            None => return d,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On random DBAs, every verified merge or flip (the changes `reduce`
    /// keeps): the equivalence carried over from the automaton before it is
    /// the one computed on the pair graph.
    #[test]
    fn carried_equivalence_is_the_pair_graphs() {
        let mut rng = hint2_contract::rng::Rng::new(0x2545_f491_4f6c_dd1d);
        let mut checked = 0;
        for _ in 0..300 {
            let (k, n) = (1 + rng.below(2) as u32, 2 + rng.below(5));
            let d = minimize(&super::super::random_dba(&mut rng, k, n));
            let eq = language_equivalence(&d);
            let n = d.num_states();
            let mut changes: Vec<Dba> = Vec::new();
            for p in 0..n {
                for q in 0..n {
                    if p != q && eq[p * n + q] {
                        for acc in [false, true] {
                            changes.push(minimize(&merged(&d, p, q, acc)));
                        }
                    }
                }
                let mut flip = d.clone();
                flip.accepting[p] = !flip.accepting[p];
                changes.push(minimize(&flip));
            }
            for c in changes {
                if difference(&c, &d).is_some() {
                    continue;
                }
                let carried = carried_equivalence(&d, &eq, &c).expect("minimized: all reachable");
                assert_eq!(carried, language_equivalence(&c), "{d:?} -> {c:?}");
                checked += 1;
            }
        }
        assert!(checked > 100, "{checked} verified changes");
    }
}
