//! The DBA of a conjunction past the explicit route's 16 propositions whose
//! operands each read few of them (`G (x0 -> F y0) & … & G (x8 -> F y8)`,
//! `G F a0 & … & G F a9 & G (b0 -> X c0) & …`): each operand translated by
//! the explicit route over its own propositions, then their n-ary
//! generalized product with BDD labels, degeneralized by the level counter
//! that skips every operand whose edge accepts (Babiak, Badie, Duret-Lutz,
//! Křetínský & Strejček, SPIN 2013), and Moore-minimized.
//!
//! It is the explicit route's [`crate::automata::dba::product::intersection_all`]
//! followed by [`crate::automata::dba::minimize::minimize`], over labels
//! instead of a table of 2^|AP| letters: the same reachable states (tuple
//! of the operands' states, level), the same transitions letter for letter,
//! so the same automaton after Moore and the same numbering
//! (`lasso::symbolic_conjunctions_of_translated_parts_are_the_explicit_product`
//! compares the HOA text within 16 propositions). The explicit route then
//! also runs merge-and-verify, which can find fewer states; that is why
//! [`crate::automata::translate::translate_symbolic`] takes this route only
//! past 16 propositions, where the explicit route cannot run at all.
//!
//! Invariant: the language is the conjunction's, whether or not the operands
//! share propositions (a product of deterministic automata reads each
//! letter in every operand at once; labels whose conjunction is empty are
//! left out).
//!
//! Cost: the operands' translations (each over at most 2^16 letters), then
//! per product state one BDD conjunction per partial combination of its
//! operands' edges; at most `max_states` states and
//! [`super::wdba::MAX_PRODUCT_EDGES`] edges, stopped as either is hit.
//! Moore: per round, one sort and one BDD disjunction per edge.

use rustc_hash::FxHashMap as HashMap;

use super::SDba;
use super::bdd::{Bdd, Manager};
use super::wdba::{Coloured, MAX_PRODUCT_EDGES, Refused, minimal};
use crate::automata::dba::Dtba;
use crate::automata::dba::product::intern;
use crate::automata::labels::cover;
use crate::automata::letters::{Alphabet, LetterSet, MAX_APS};
use crate::automata::translate::{self, Error, TranslateOptions};
use crate::ltl::{Ap, Arena, Class, Formula};

/// One operand: its transition-based DBA over its own propositions (letter
/// bit j = proposition `positions[j]`) and those propositions' indices in
/// the conjunction's, increasing.
#[derive(Clone, Debug)]
pub struct Part {
    pub dtba: Dtba,
    pub positions: Vec<u32>,
}

/// The operands of `g` (normalized, over `aps`), each with its DBA from the
/// explicit route over its own propositions, minimized as a DTBA (as the
/// explicit route's split does): `None` when `g` has fewer than two
/// operands, an operand reads more than [`MAX_APS`] propositions, one has
/// no DBA (the explicit route says why), or the product of their sizes
/// passes 2^128. An operand's own refusal (a state
/// limit) is the conjunction's.
pub fn parts(
    arena: &mut Arena,
    g: Formula,
    aps: &[Ap],
    opts: TranslateOptions,
) -> Result<Option<Vec<Part>>, Error> {
    let ops = translate::split_operands(arena, g);
    if ops.len() < 2 {
        return Ok(None);
    }
    // Every operand's propositions first: one over too many is known
    // before any is translated.
    let mut owned = Vec::with_capacity(ops.len());
    for &c in &ops {
        let (own, positions) = translate::own_aps(aps, &arena.aps_of(c));
        if own.len() > MAX_APS {
            return Ok(None);
        }
        owned.push((c, own, positions));
    }
    let mut out = Vec::with_capacity(ops.len());
    for (c, own, positions) in owned {
        let t = translate::translate_over(arena, c, &own, &Alphabet::full(own.len()), opts)?;
        match t.semantic_class {
            // A valid or empty operand (class B) is a one-state part.
            Class::Recurrence
            | Class::Safety
            | Class::Guarantee
            | Class::Obligation
            | Class::Bottom => {}
            _ => return Ok(None),
        }
        let Ok(d) = t.result else { return Ok(None) };
        out.push(Part {
            dtba: Dtba::from_state_based(&d).minimize(),
            positions,
        });
    }
    // Tuples are numbers below the product of the parts' sizes.
    let tuples = out
        .iter()
        .try_fold(1u128, |t, p| t.checked_mul(p.dtba.num_states() as u128));
    Ok(tuples.map(|_| out))
}

/// [`parts`], then [`product`] over `max_states` states: `None` where
/// [`parts`] gives none.
pub fn translate(
    arena: &mut Arena,
    g: Formula,
    aps: &[Ap],
    opts: TranslateOptions,
) -> Result<Option<Result<SDba, Refused>>, Error> {
    let Some(ps) = parts(arena, g, aps, opts)? else {
        return Ok(None);
    };
    let names = aps.iter().map(|&a| arena.ap_name(a).to_string()).collect();
    Ok(Some(product(&ps, names, opts.max_states, true)))
}

/// An operand's edges per state, as BDDs over the conjunction's variables:
/// (label, successor, accepting), one per (successor, acceptance), and
/// (label, successor), one per successor (for a level its acceptance
/// cannot move).
struct PartEdges {
    tagged: Vec<Vec<(Bdd, u32, bool)>>,
    untagged: Vec<Vec<(Bdd, u32)>>,
}

fn part_edges(m: &mut Manager, p: &Part) -> PartEdges {
    let l = p.dtba.letters.len();
    let k = p.positions.len();
    let label = |m: &mut Manager, set: &LetterSet| {
        let mut label = Bdd::FALSE;
        for c in cover(set, k) {
            let mut cube = Bdd::TRUE;
            for (j, &v) in p.positions.iter().enumerate() {
                if c.care >> j & 1 == 1 {
                    let lit = m.literal(v, c.value >> j & 1 == 1);
                    cube = m.and(cube, lit);
                }
            }
            label = m.or(label, cube);
        }
        label
    };
    let mut tagged = Vec::with_capacity(p.dtba.num_states());
    let mut untagged = Vec::with_capacity(p.dtba.num_states());
    for q in 0..p.dtba.num_states() {
        let mut groups: Vec<((u32, bool), LetterSet)> = Vec::new();
        for i in 0..l {
            let key = (p.dtba.next[q * l + i], p.dtba.acc[q * l + i]);
            let at = match groups.iter().position(|g| g.0 == key) {
                Some(at) => at,
                None => {
                    groups.push((key, LetterSet::empty(l)));
                    groups.len() - 1
                }
            };
            // Over a full alphabet letter i is valuation i.
            groups[at].1.insert(p.dtba.letters[i]);
        }
        let mut by_dst: Vec<(u32, LetterSet)> = Vec::new();
        for ((d, _), set) in &groups {
            match by_dst.iter_mut().find(|g| g.0 == *d) {
                Some(g) => g.1.or_assign(set),
                None => by_dst.push((*d, set.clone())),
            }
        }
        tagged.push(
            groups
                .iter()
                .map(|((d, acc), set)| (label(m, set), *d, *acc))
                .collect(),
        );
        untagged.push(by_dst.iter().map(|(d, set)| (label(m, set), *d)).collect());
    }
    PartEdges { tagged, untagged }
}

/// The intersection of the parts (each complete, over all valuations of
/// its propositions) as a state-based DBA with BDD labels over `aps`: states
/// (tuple, level j ∈ 0..=m), level m accepting; an edge takes one edge per
/// part, its label their conjunction, and advances j (from 0 again after
/// m) past every part, in order, whose edge accepts. Moore-minimized and
/// numbered as [`minimal`] numbers.
///
/// A state's edges are built part by part from the last: a partial
/// combination of parts i … m−1 is (label, successors, run), the run the
/// number of consecutive parts from i whose edges accept, and partial
/// combinations with the same successors and run are merged (their labels
/// ORed) as they appear. From level j the new level is j plus the run from
/// part j, so parts below j contribute their successors only. Going from
/// the last part also builds each label below the next part's variables
/// where the parts' propositions come in order, so conjoining a part adds
/// its own nodes only.
///
/// With `one_sink`, every tuple with a part in its rejecting sink (its
/// only edge a rejecting loop) is one rejecting sink: the same language
/// (no run through such a tuple accepts forever), and `b0 & … & b16 & G F
/// a` does not number 2^17 of them first. Without it the automaton is the
/// explicit product's exactly: there such a tuple can still be accepting
/// once (the level passed the dead part earlier in the round), so Moore
/// keeps it apart.
pub fn product(
    parts: &[Part],
    aps: Vec<String>,
    max_states: usize,
    one_sink: bool,
) -> Result<SDba, Refused> {
    assert!(parts.len() >= 2, "a conjunction");
    let all: Vec<u32> = parts.iter().flat_map(|p| p.positions.clone()).collect();
    assert!(
        all.iter().all(|&v| (v as usize) < aps.len()),
        "a part's propositions are the conjunction's"
    );
    let mut m = Manager::new(aps.len());
    let pe: Vec<PartEdges> = parts.iter().map(|p| part_edges(&mut m, p)).collect();
    let n = parts.len() as u32;
    // A tuple is a mixed-radix number over the parts' states.
    let sizes: Vec<u128> = parts.iter().map(|p| p.dtba.num_states() as u128).collect();
    let mut radix = Vec::with_capacity(sizes.len());
    let mut r: u128 = 1;
    for &z in &sizes {
        radix.push(r);
        r = r
            .checked_mul(z)
            .expect("parts() keeps the product of the sizes within a u128");
    }
    let component = |code: u128, i: usize| (code / radix[i] % sizes[i]) as usize;
    // With `one_sink`, the tuples where a part is in its rejecting sink
    // are this one code (tuples are below the product of the sizes).
    const SINK: u128 = u128::MAX;
    let dead: Vec<Vec<bool>> = pe
        .iter()
        .map(|e| {
            e.tagged
                .iter()
                .enumerate()
                .map(|(q, es)| {
                    one_sink && matches!(es[..], [(l, d, false)] if l == Bdd::TRUE && d == q as u32)
                })
                .collect()
        })
        .collect();
    let start: u128 = if parts
        .iter()
        .enumerate()
        .any(|(i, p)| dead[i][p.dtba.init as usize])
    {
        SINK
    } else {
        parts
            .iter()
            .zip(&radix)
            .map(|(p, &r)| p.dtba.init as u128 * r)
            .sum()
    };
    let mut index: HashMap<(u128, u32), u32> = HashMap::default();
    index.insert((start, 0), 0);
    let mut states = vec![(start, 0u32)];
    let mut edges: Vec<Vec<(Bdd, u32)>> = Vec::new();
    let mut total = 0usize;
    let mut head = 0;
    let mut at: HashMap<(u128, u32), usize> = HashMap::default();
    while head < states.len() {
        let (tuple, level) = states[head];
        head += 1;
        if tuple == SINK {
            edges.push(vec![(Bdd::TRUE, (head - 1) as u32)]);
            continue;
        }
        let base = if level == n { 0 } else { level };
        let mut partial: Vec<(Bdd, u128, u32)> = vec![(Bdd::TRUE, tuple, 0)];
        for i in (0..parts.len()).rev() {
            let q = component(tuple, i);
            let here = q as u128 * radix[i];
            at.clear();
            let mut next: Vec<(Bdd, u128, u32)> = Vec::with_capacity(partial.len());
            let mut add = |m: &mut Manager, x: Bdd, key: (u128, u32)| match at.get(&key) {
                Some(&k) => next[k].0 = m.or(next[k].0, x),
                None => {
                    at.insert(key, next.len());
                    next.push((x, key.0, key.1));
                }
            };
            for &(b, t, run) in &partial {
                if t == SINK {
                    // Whatever this part reads (it is complete).
                    add(&mut m, b, (SINK, 0));
                    continue;
                }
                let t = t - here;
                let to = |d: u32, run: u32| {
                    if dead[i][d as usize] {
                        (SINK, 0)
                    } else {
                        (t + d as u128 * radix[i], run)
                    }
                };
                if i as u32 >= base {
                    for &(l, d, a) in &pe[i].tagged[q] {
                        let x = m.and(l, b);
                        if x != Bdd::FALSE {
                            add(&mut m, x, to(d, if a { run + 1 } else { 0 }));
                        }
                    }
                } else {
                    for &(l, d) in &pe[i].untagged[q] {
                        let x = m.and(l, b);
                        if x != Bdd::FALSE {
                            add(&mut m, x, to(d, run));
                        }
                    }
                }
            }
            partial = next;
            if m.exhausted() {
                return Err(Refused::Labels(m.size()));
            }
            // Each partial edge extends to at least one (completeness);
            // partial edges that differ only in their run may still merge
            // later, so this can stop a little early, never late.
            if total + partial.len() > MAX_PRODUCT_EDGES {
                return Err(Refused::Edges(total + partial.len()));
            }
        }
        total += partial.len();
        // Distinct (successors, run) are distinct states: one edge each.
        let mut es: Vec<(Bdd, u32)> = Vec::with_capacity(partial.len());
        for (b, t, run) in partial {
            let key = if t == SINK {
                (SINK, 0)
            } else {
                (t, base + run)
            };
            let id = intern(&mut index, &mut states, key, max_states).map_err(Refused::Product)?;
            es.push((b, id));
        }
        edges.push(es);
    }
    let accepting = states.iter().map(|s| s.0 != SINK && s.1 == n).collect();
    let w = minimal(
        &mut m,
        &Coloured {
            init: 0,
            edges,
            accepting,
        },
    );
    if m.exhausted() {
        return Err(Refused::Labels(m.size()));
    }
    Ok(SDba::new(aps, m, w.init, w.edges, w.accepting))
}
