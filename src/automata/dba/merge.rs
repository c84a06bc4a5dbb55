//! Merge-and-verify: a heuristic that shrinks a DBA further than bisimulation.
//!
//! Minimizing DBAs is NP-complete (Schewe, FSTTCS 2010) and merging two states
//! of equal language is not sound in general (`GF a` has two equivalent states
//! that cannot be merged). So each candidate change is *checked*: merge state q
//! into p (every edge into q goes to p) with some choice of acceptance, or flip
//! one state's acceptance, then Moore-minimize; keep the change only if the
//! result accepts exactly the language of the current automaton
//! ([`crate::automata::equiv::same_language`]). Every kept step is verified,
//! so the output is always language-equivalent to the input.
//!
//! Cost: O(|Q|²) candidates, each a product check of O(|Q|² · |Σ|); the total
//! is capped at [`WORK_LIMIT`] product transitions, after which the best
//! automaton so far is returned.

use super::Dba;
use super::minimize::minimize;
use crate::automata::equiv::same_language;

/// Upper bound on the product transitions explored, over all candidates.
pub const WORK_LIMIT: usize = 20_000_000;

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
    // q is now unreachable; minimize trims it.
    minimize(&out)
}

/// The smallest DBA found by verified merges and acceptance flips.
pub fn reduce(dba: &Dba) -> Dba {
    let mut d = minimize(dba);
    let mut work = 0usize;
    loop {
        let n = d.num_states();
        if n <= 1 {
            return d;
        }
        // One check explores at most n² product states, |Σ| edges each.
        let check_cost = n * n * d.num_letters();
        let mut better: Option<Dba> = None;
        'search: for p in 0..n {
            for q in 0..n {
                if p == q {
                    continue;
                }
                let options = [d.accepting[p], d.accepting[q], !d.accepting[p]];
                for acc in options {
                    let c = merged(&d, p, q, acc);
                    if c.num_states() >= n {
                        continue;
                    }
                    work += check_cost;
                    if work > WORK_LIMIT {
                        return d;
                    }
                    if same_language(&c, &d) {
                        better = Some(c);
                        break 'search;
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
                if same_language(&c, &d) {
                    better = Some(c);
                    break;
                }
            }
        }
        match better {
            Some(c) => d = c,
            None => return d,
        }
    }
}
