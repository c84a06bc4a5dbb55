//! The minimal weak DBA of an obligation with BDD edge labels: the explicit
//! route's construction ([`crate::automata::dba::wdba`]: Dax, Eisinger &
//! Klaedtke's powerset, ATVA 2007; Löding's coloring and minimization, IPL
//! 2001) where every letter set is a BDD, so no stage enumerates the 2^|AP|
//! letters.
//!
//! 1. Couvreur's tableau with BDD labels ([`couvreur::tableau`]), reduced
//!    by direct simulation ([`simulation`]).
//! 2. Powerset: a D-state's atoms are the classes of letters with the same
//!    set of tableau successors, found by refining `true` with each edge's
//!    label (atoms with equal successor sets merged as they appear).
//! 3. Accepting SCCs of D through the product tableau × D; Löding's colors;
//!    SCCs that reach no accepting SCC into one rejecting sink.
//! 4. Moore's refinement with signatures (class, ⋃ labels per successor
//!    class): BDD handles are canonical, so these are equal iff the
//!    letter-by-letter signatures are.
//! 5. Breadth-first numbering, edges in the order of their least letter.
//!
//! A conjunction of obligations (`G (ψ1 & ψ2)` read as `G ψ1 & G ψ2`) is
//! split as the explicit route splits it (Spot's `ltl-split`): each
//! operand's minimal WDBA over the one manager, their weak product (a tuple
//! accepts when every component does), then steps 3–5 on the product. The
//! tableau of `F a0 & … & F a(n−1)` has 2^n states whose powerset, without
//! the explicit route's simulation reduction, is far larger; the product of
//! n two-state automata is the 2^n-state answer itself.
//!
//! The minimal WDBA is unique (Löding), so for a formula the explicit route
//! can translate, both give the same automaton, state for state
//! (`automata::symbolic_and_explicit_routes_agree` in the tests). It is exact when
//! the formula is an obligation; `translate::translate_symbolic` takes it for
//! syntactic ones.
//!
//! Cost: the powerset is exponential in the tableau in the worst case,
//! bounded by `max_states`; per D-state, O(edges · atoms) BDD operations.
//! The weak product: one BDD conjunction per pair of a partial tuple and a
//! component edge, at most [`MAX_PRODUCT_EDGES`] edges in all (known before
//! the product when the operands' propositions are disjoint). Moore: per
//! round, one sort and one BDD disjunction per edge.

use rustc_hash::FxHashMap as HashMap;

use std::collections::HashSet;

use super::bdd::{self, Bdd, Manager};
use super::product::{self, Product};
use super::{SDba, Symbolic, simulation};
use crate::automata::TooLarge;
use crate::automata::dba::product::intern;
use crate::automata::dba::wdba::{Pairs, loding_colors};
use crate::automata::graph::{self, sccs};
use crate::automata::tgba::couvreur::{self, Limit};
use crate::ltl::{Ap, Arena, Formula, Node};

/// Why no automaton: a state limit, or the BDD nodes' budget
/// ([`super::bdd::MAX_NODES`]; the tableau's own is in [`Limit::Labels`]).
#[derive(Debug, PartialEq)]
pub enum Refused {
    Tableau(Limit),
    Powerset(TooLarge),
    /// A parity automaton (`super::parity`) past the state limit.
    Parity(TooLarge),
    /// A macrostate of `super::parity` split into more than
    /// [`super::parity::MAX_REGIONS`] regions of letters (or a state's
    /// letters into as many atoms).
    Regions(usize),
    /// The atoms of `super::parity`'s Büchi automaton past
    /// [`super::parity::MAX_ATOM_WORK`] refinements.
    Atoms(usize),
    /// A weak product of a conjunction's parts past the state limit.
    Product(TooLarge),
    Labels(usize),
    /// A weak product past [`MAX_PRODUCT_EDGES`] edges.
    Edges(usize),
    /// Labels that would print as more cubes than the caller allows.
    Cubes(u64),
    /// A product state past [`super::product::MAX_STATE_EDGES`] edges.
    StateEdges(usize),
}

/// The minimal WDBA candidate of `f` (in NNF), over the propositions `aps`
/// (BDD variable i = `aps[i]`, at most 64): a superset of L(f), equal to it
/// when L(f) is an obligation (as when `f` is a syntactic one; the caller
/// decides).
pub fn translate(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    max_states: usize,
) -> Result<Box<dyn Symbolic>, Refused> {
    translate_within(arena, f, aps, max_states, bdd::MAX_NODES, u64::MAX)
}

/// [`translate`] with at most about `max_nodes` BDD nodes, and refused when
/// a product's labels would print as more than `max_cubes` cubes (a stored
/// automaton's are the caller's to count).
///
/// A conjunction's operands over shared propositions go through one
/// stored weak product; groups of them over disjoint propositions through
/// [`Product`], whose edges are enumerated, not stored.
pub fn translate_within(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    max_states: usize,
    max_nodes: usize,
    max_cubes: u64,
) -> Result<Box<dyn Symbolic>, Refused> {
    let mut m = Manager::with_max_nodes(aps.len(), max_nodes);
    let names: Vec<String> = aps.iter().map(|&a| arena.ap_name(a).to_string()).collect();
    let parts = conjuncts(arena, f);
    let mut ws = Vec::new();
    for group in independent_groups(arena, parts) {
        let w = if let [p] = group[..] {
            weak(arena, p, aps, &mut m, max_states)?
        } else {
            let mut gs = Vec::with_capacity(group.len());
            for p in group {
                gs.push(weak(arena, p, aps, &mut m, max_states)?);
            }
            stored_product(&mut m, &gs, max_states)?
        };
        ws.push(w);
    }
    if m.exhausted() {
        return Err(Refused::Labels(m.size()));
    }
    if ws.len() >= 2 && product::fits(&ws) {
        return Ok(Box::new(Product::new(
            names, m, &ws, max_states, max_cubes,
        )?));
    }
    let w = match ws.len() {
        1 => ws.pop().expect("one part"),
        _ => stored_product(&mut m, &ws, max_states)?,
    };
    if m.exhausted() {
        return Err(Refused::Labels(m.size()));
    }
    Ok(Box::new(SDba::new(names, m, w.init, w.edges, w.accepting)))
}

/// The minimal WDBA of one operand (numbered, see [`minimal`]): through the
/// tableau and the powerset.
pub(super) fn weak(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    m: &mut Manager,
    max_states: usize,
) -> Result<Coloured, Refused> {
    let (tedges, all, _) = reduced_tableau(arena, f, aps, m, max_states)?;
    let (sets, dedges) = powerset(m, &tedges, max_states)?;
    let dacc = accepting_sccs(m, &tedges, all, &sets, &dedges);
    let c = coloured(m, &dedges, &dacc);
    Ok(minimal(m, &c))
}

/// Couvreur's tableau of `f` with BDD labels, reduced by direct
/// simulation: its edges, the set of every mark and the number of sets.
pub(super) fn reduced_tableau(
    arena: &mut Arena,
    f: Formula,
    aps: &[Ap],
    m: &mut Manager,
    max_states: usize,
) -> Result<(simulation::Edges, u64, u32), Refused> {
    let t = couvreur::tableau(arena, f, aps, m, max_states, couvreur::MAX_LETTER_BYTES)
        .map_err(Refused::Tableau)?;
    let all = t.all_marks();
    let e = simulation::reduce(m, t.edges, all);
    if m.exhausted() {
        return Err(Refused::Labels(m.size()));
    }
    Ok((e, all, t.num_sets))
}

/// The minimal WDBA of the conjunction of minimal WDBAs `ws`: their weak
/// product, stored, colored and minimized.
fn stored_product(
    m: &mut Manager,
    ws: &[Coloured],
    max_states: usize,
) -> Result<Coloured, Refused> {
    let (edges, accepting) = product(m, ws, max_states)?;
    let g = weak_sccs(&edges, &accepting);
    let c = coloured(m, &edges, &g);
    Ok(minimal(m, &c))
}

/// The operands grouped so that no two groups share a proposition (the
/// connected components of "shares a proposition with").
fn independent_groups(arena: &Arena, parts: Vec<Formula>) -> Vec<Vec<Formula>> {
    let mut groups: Vec<(Vec<Formula>, HashSet<Ap>)> = Vec::new();
    for p in parts {
        let support: HashSet<Ap> = arena.aps_of(p).into_iter().collect();
        let mut merged = (vec![p], support);
        let mut i = 0;
        while i < groups.len() {
            if groups[i].1.is_disjoint(&merged.1) {
                i += 1;
                continue;
            }
            let (mut fs, aps) = groups.remove(i);
            fs.extend(merged.0);
            merged.0 = fs;
            merged.1.extend(aps);
        }
        groups.push(merged);
    }
    groups.into_iter().map(|g| g.0).collect()
}

/// The operands of a top-level `&` that are syntactic obligations, with `G
/// (ψ1 & ψ2)` read as `G ψ1 & G ψ2` where both are; one operand (`f`
/// itself) when it is no conjunction or an operand is no obligation.
fn conjuncts(arena: &mut Arena, f: Formula) -> Vec<Formula> {
    let top: Vec<Formula> = match arena.node(f).clone() {
        Node::And(ch) => ch.to_vec(),
        _ => vec![f],
    };
    let mut parts = Vec::with_capacity(top.len());
    for c in top {
        if let Node::Globally(body) = arena.node(c).clone()
            && let Node::And(inner) = arena.node(body).clone()
        {
            let gs: Vec<Formula> = inner.iter().map(|&p| arena.globally(p)).collect();
            if gs.iter().all(|&g| arena.flags(g).obligation) {
                parts.extend(gs);
                continue;
            }
        }
        parts.push(c);
    }
    if parts.len() < 2 || !parts.iter().all(|&p| arena.flags(p).obligation) {
        return vec![f];
    }
    parts
}

/// The most edges a weak product may hold (2^22: 32 MiB of labels and
/// successors, and about as many distinct labels as the BDD nodes allow:
/// `F a0 & … & F a12` has 3^13 = 1.6 M edges, and is built in 3 s; `F a0 &
/// … & F a13`, 3^14 = 4.8 M, is refused at once).
pub const MAX_PRODUCT_EDGES: usize = 1 << 22;

/// A weak product's edges per state and its accepting states.
type WeakProduct = (Vec<Vec<(Bdd, u32)>>, Vec<bool>);

/// The product of complete weak DBAs, reachable part, state 0 the initial
/// tuple: a tuple accepts when every component does (for a nontrivial SCC of
/// the product, each component stays in one of its own, of one acceptance,
/// so the product is weak and accepts their intersection).
fn product(m: &mut Manager, ws: &[Coloured], max_states: usize) -> Result<WeakProduct, Refused> {
    let start: Vec<u32> = ws.iter().map(|w| w.init).collect();
    let mut index: HashMap<Vec<u32>, u32> = HashMap::default();
    index.insert(start.clone(), 0);
    let mut tuples = vec![start];
    let mut edges: Vec<Vec<(Bdd, u32)>> = Vec::new();
    let mut total = 0usize;
    let mut head = 0;
    while head < tuples.len() {
        let tuple = tuples[head].clone();
        head += 1;
        // The letters component by component: each is complete, so every
        // partial label extends, and deterministic, so the tuples differ.
        let mut partial: Vec<(Bdd, Vec<u32>)> = vec![(Bdd::TRUE, Vec::new())];
        for (w, &q) in ws.iter().zip(&tuple) {
            let mut next = Vec::with_capacity(partial.len() * w.edges[q as usize].len());
            for (b, t) in &partial {
                for &(l, d) in &w.edges[q as usize] {
                    let x = m.and(*b, l);
                    if x != Bdd::FALSE {
                        let mut t = t.clone();
                        t.push(d);
                        next.push((x, t));
                    }
                }
            }
            partial = next;
            if m.exhausted() {
                return Err(Refused::Labels(m.size()));
            }
            // Each partial edge extends to at least one edge (completeness).
            if total + partial.len() > MAX_PRODUCT_EDGES {
                return Err(Refused::Edges(total + partial.len()));
            }
        }
        total += partial.len();
        let mut es = Vec::with_capacity(partial.len());
        for (b, t) in partial {
            let id = intern(&mut index, &mut tuples, t, max_states).map_err(Refused::Product)?;
            es.push((b, id));
        }
        edges.push(es);
    }
    let accepting = tuples
        .iter()
        .map(|t| t.iter().zip(ws).all(|(&q, w)| w.accepting[q as usize]))
        .collect();
    Ok((edges, accepting))
}

/// The SCCs of a weak DBA, accepting when nontrivial with accepting states.
fn weak_sccs(edges: &[Vec<(Bdd, u32)>], accepting: &[bool]) -> DSccs {
    let (comp, comps) = sccs(edges.len(), |d| {
        edges[d as usize].iter().map(|e| e.1).collect::<Vec<_>>()
    });
    let accepting = comps
        .iter()
        .map(|states| {
            let q = states[0] as usize;
            let cyclic = states.len() > 1 || edges[q].iter().any(|e| e.1 == q as u32);
            cyclic && accepting[q]
        })
        .collect();
    DSccs {
        comp,
        comps,
        accepting,
    }
}

/// D-states (sorted sets of tableau states, the first initial) and their
/// edges: per atom, its letters and the successor D-state.
type Powerset = (Vec<Vec<u32>>, Vec<Vec<(Bdd, u32)>>);

fn powerset(
    m: &mut Manager,
    tedges: &[Vec<(Bdd, u32, u64)>],
    max_states: usize,
) -> Result<Powerset, Refused> {
    let mut index: HashMap<Vec<u32>, u32> = HashMap::default();
    let mut sets: Vec<Vec<u32>> = vec![vec![0]];
    index.insert(vec![0], 0);
    let mut dedges: Vec<Vec<(Bdd, u32)>> = Vec::new();
    let mut head = 0;
    while head < sets.len() {
        let atoms = atoms(m, tedges, &sets[head])?;
        head += 1;
        let mut es = Vec::with_capacity(atoms.len());
        for (b, d) in atoms {
            let id = intern(&mut index, &mut sets, d, max_states).map_err(Refused::Powerset)?;
            es.push((b, id));
        }
        dedges.push(es);
    }
    Ok((sets, dedges))
}

/// The letters of a D-state grouped by their set of successors (sorted,
/// the empty set included); refused once the manager is exhausted.
fn atoms(
    m: &mut Manager,
    tedges: &[Vec<(Bdd, u32, u64)>],
    set: &[u32],
) -> Result<Vec<(Bdd, Vec<u32>)>, Refused> {
    let mut atoms: Vec<(Bdd, Vec<u32>)> = vec![(Bdd::TRUE, Vec::new())];
    for &s in set {
        for &(label, dst, _) in &tedges[s as usize] {
            let mut split: Vec<(Bdd, Vec<u32>)> = Vec::new();
            let mut changed = false;
            for (a, dsts) in atoms.iter_mut() {
                let Err(at) = dsts.binary_search(&dst) else {
                    continue;
                };
                let inside = m.and(*a, label);
                if inside == Bdd::FALSE {
                    continue;
                }
                changed = true;
                let mut d = dsts.clone();
                d.insert(at, dst);
                if inside == *a {
                    *dsts = d;
                } else {
                    *a = m.and_not(*a, label);
                    split.push((inside, d));
                }
            }
            if !changed {
                continue;
            }
            atoms.extend(split);
            let mut at: HashMap<Vec<u32>, usize> = HashMap::default();
            let mut merged: Vec<(Bdd, Vec<u32>)> = Vec::with_capacity(atoms.len());
            for (a, d) in atoms {
                match at.get(&d) {
                    Some(&i) => merged[i].0 = m.or(merged[i].0, a),
                    None => {
                        at.insert(d.clone(), merged.len());
                        merged.push((a, d));
                    }
                }
            }
            atoms = merged;
            if m.exhausted() {
                return Err(Refused::Labels(m.size()));
            }
        }
    }
    Ok(atoms)
}

/// Per SCC of D (in the order of `sccs`), whether it is accepting: some SCC
/// of the product tableau × D inside it is a cycle that carries every
/// acceptance set. Returns the SCCs of D with it.
struct DSccs {
    comp: Vec<u32>,
    comps: Vec<Vec<u32>>,
    accepting: Vec<bool>,
}

fn accepting_sccs(
    m: &mut Manager,
    tedges: &[Vec<(Bdd, u32, u64)>],
    all: u64,
    sets: &[Vec<u32>],
    dedges: &[Vec<(Bdd, u32)>],
) -> DSccs {
    let (dcomp, dcomps) = sccs(sets.len(), |d| {
        dedges[d as usize].iter().map(|e| e.1).collect::<Vec<_>>()
    });
    let pairs = Pairs::of(sets);
    let pair_id = |t: u32, d: u32| pairs.id(sets, t, d);
    let mut padj: Vec<Vec<(u32, u64)>> = vec![Vec::new(); pairs.pairs.len()];
    for (p, &(t, d)) in pairs.pairs.iter().enumerate() {
        for &(label, dst, marks) in &tedges[t as usize] {
            for &(dl, dn) in &dedges[d as usize] {
                if m.intersects(label, dl) {
                    padj[p].push((pair_id(dst, dn), marks));
                }
            }
        }
    }
    let (_, pcomps, pacc) = graph::accepting_sccs(&padj, all);
    let mut accepting = vec![false; dcomps.len()];
    for (states, acc) in pcomps.iter().zip(pacc) {
        if acc {
            let d = pairs.pairs[states[0] as usize].1;
            accepting[dcomp[d as usize] as usize] = true;
        }
    }
    DSccs {
        comp: dcomp,
        comps: dcomps,
        accepting,
    }
}

/// D with Löding's coloring as acceptance (even colors accepting) and the
/// states that reach no accepting SCC merged into a rejecting sink (the
/// last state); initial state 0 (or the sink).
pub(super) struct Coloured {
    pub(super) init: u32,
    pub(super) edges: Vec<Vec<(Bdd, u32)>>,
    pub(super) accepting: Vec<bool>,
}

fn coloured(m: &mut Manager, dedges: &[Vec<(Bdd, u32)>], g: &DSccs) -> Coloured {
    let n = dedges.len();
    let (color, useful) = loding_colors(&g.comp, &g.comps, &g.accepting, |d| {
        dedges[d as usize].iter().map(|e| e.1)
    });
    let sink = n as u32;
    let is_useful = |d: u32| useful[g.comp[d as usize] as usize];
    let mut edges = Vec::with_capacity(n + 1);
    let mut accepting = Vec::with_capacity(n + 1);
    for (d, es) in dedges.iter().enumerate() {
        if !is_useful(d as u32) {
            edges.push(vec![(Bdd::TRUE, sink)]);
            accepting.push(false);
            continue;
        }
        // Successors are distinct (deterministic edges grouped by
        // destination); only those into the sink merge.
        let mut out: Vec<(Bdd, u32)> = Vec::with_capacity(es.len());
        let mut to_sink = Bdd::FALSE;
        for &(b, dn) in es {
            if is_useful(dn) {
                out.push((b, dn));
            } else {
                to_sink = m.or(to_sink, b);
            }
        }
        if to_sink != Bdd::FALSE {
            out.push((to_sink, sink));
        }
        edges.push(out);
        accepting.push(color[g.comp[d] as usize] % 2 == 0);
    }
    edges.push(vec![(Bdd::TRUE, sink)]);
    accepting.push(false);
    Coloured {
        init: if is_useful(0) { 0 } else { sink },
        edges,
        accepting,
    }
}

/// Moore's coarsest stable partition of the reachable states (signatures
/// per successor class, see the module docs), the quotient, numbered
/// breadth-first from 0 with edges in the order of their least letter.
pub(super) fn minimal(m: &mut Manager, a: &Coloured) -> Coloured {
    let n = a.edges.len();
    let reach = crate::automata::graph::reachable(n, [a.init], |q| {
        a.edges[q as usize].iter().map(|e| e.1).collect::<Vec<_>>()
    });
    let states: Vec<usize> = (0..n).filter(|&q| reach[q]).collect();
    let mut class = vec![u32::MAX; n];
    for &q in &states {
        class[q] = u32::from(a.accepting[q]);
    }
    let mut count = {
        let mut c: Vec<u32> = states.iter().map(|&q| class[q]).collect();
        c.sort_unstable();
        c.dedup();
        c.len()
    };
    // The signature of q under `class`: its class, then per successor class
    // the union of the labels into it, sorted by class.
    let signature = |m: &mut Manager, class: &[u32], q: usize| {
        let mut by_class: Vec<(u32, Bdd)> = a.edges[q]
            .iter()
            .map(|&(b, d)| (class[d as usize], b))
            .collect();
        by_class.sort_unstable_by_key(|e| e.0);
        let mut sig: Vec<(u32, Bdd)> = Vec::with_capacity(by_class.len());
        for (c, b) in by_class {
            match sig.last_mut() {
                Some(e) if e.0 == c => e.1 = m.or(e.1, b),
                _ => sig.push((c, b)),
            }
        }
        (class[q], sig)
    };
    loop {
        let mut ids: HashMap<(u32, Vec<(u32, Bdd)>), u32> = HashMap::default();
        let mut next = vec![u32::MAX; n];
        for &q in &states {
            let k = ids.len() as u32;
            let s = signature(m, &class, q);
            next[q] = *ids.entry(s).or_insert(k);
        }
        let new_count = ids.len();
        class = next;
        if new_count == count {
            break;
        }
        count = new_count;
    }
    // One representative per class; its edges grouped by successor class.
    let mut rep = vec![usize::MAX; count];
    for &q in &states {
        if rep[class[q] as usize] == usize::MAX {
            rep[class[q] as usize] = q;
        }
    }
    let quotient: Vec<Vec<(Bdd, u32)>> = rep
        .iter()
        .map(|&q| {
            let (_, sig) = signature(m, &class, q);
            sig.into_iter().map(|(c, b)| (b, c)).collect()
        })
        .collect();
    // Breadth-first numbering, each state's edges by least letter.
    let least = |m: &Manager, b: Bdd| m.min_letter(b).expect("edge labels are nonempty");
    let start = class[a.init as usize];
    let mut map = vec![u32::MAX; count];
    let mut order = vec![start];
    map[start as usize] = 0;
    let mut edges: Vec<Vec<(Bdd, u32)>> = Vec::with_capacity(count);
    let mut head = 0;
    while head < order.len() {
        let c = order[head] as usize;
        head += 1;
        let mut es: Vec<(u64, Bdd, u32)> = quotient[c]
            .iter()
            .map(|&(b, d)| (least(m, b), b, d))
            .collect();
        es.sort_unstable_by_key(|e| e.0);
        for &(_, _, d) in &es {
            if map[d as usize] == u32::MAX {
                map[d as usize] = order.len() as u32;
                order.push(d);
            }
        }
        edges.push(
            es.into_iter()
                .map(|(_, b, d)| (b, map[d as usize]))
                .collect(),
        );
    }
    let accepting = order
        .iter()
        .map(|&c| a.accepting[rep[c as usize]])
        .collect();
    Coloured {
        init: 0,
        edges,
        accepting,
    }
}
