//! The parity route over BDD labels: a recurrence formula whose reduced
//! tableau is not deterministic is determinized to a parity automaton, and
//! its Büchi-typeness decides between a DBA and a witness that none exists
//! (the explicit route's last step, `translate::translate_over`, without a
//! table of 2^|AP| letters; `G (a0 -> F (a1 & X (a1 & … & a16)))`).
//!
//! 1. Couvreur's tableau, reduced by direct simulation
//!    ([`super::wdba::reduced_tableau`]), degeneralized to one acceptance
//!    set (the explicit `Tgba::degeneralize`) and reduced by simulation
//!    again.
//! 2. Safra–Piterman determinization ([`crate::automata::dpa::determinize`],
//!    its `step` shared): a macrostate's letters are split into *regions*,
//!    the nonempty intersections of one *atom* per placed state, an atom
//!    being a set of letters that enables the same edges at that state.
//!    `step` reads a letter only through the edges it enables, so each
//!    region has one successor and color; regions with the same ones are
//!    one edge.
//! 3. The quotient by the coarsest color-respecting bisimulation (the
//!    explicit `Dpa::reduce`: a state's signature is its class and, per
//!    (color, class of the successor), the union of the labels).
//! 4. Krishnan, Puri & Brayton's test on the transitions
//!    ([`crate::automata::dpa::buchi_type::buchi_set`]): the Büchi
//!    transitions, made state-based and Moore-minimized
//!    ([`super::degeneralize::state_based`]), or a witness (each transition
//!    read as its label's least letter) and the class: persistence when the
//!    complement is Büchi-type, reactivity otherwise.
//!
//! [`crate::automata::translate::translate_symbolic`] takes this route past
//! 16 propositions only, after the other symbolic routes; within them the
//! explicit route runs the same determinization over letters, then
//! merge-and-verify (`lasso::symbolic_parity_route_keeps_the_language` checks the language,
//! the class and the witness against the explicit route within 16, and
//! lassos past them).
//!
//! Invariant: the regions partition a macrostate's letters as the explicit
//! route's letter groups do (letters in one region enable the same edges
//! at every placed state), so over the same Büchi automaton, numbered
//! alike, both build the same macrostates. The Büchi automata are numbered
//! differently (the explicit degeneralization explores depth-first, this
//! one breadth-first), and brace order follows state order, so the parity
//! automata's sizes can differ.
//!
//! Cost: the atoms, at most [`MAX_ATOM_WORK`] refinements in all; per
//! macrostate, one BDD conjunction per (region, atom) pair, the regions at
//! most the letters and at most [`MAX_REGIONS`]; macrostates at most
//! `max_states`.

use rustc_hash::FxHashMap as HashMap;

use super::SDba;
use super::bdd::{Bdd, Manager};
use super::degeneralize::{Dtba, state_based, transition_based};
use super::simulation;
use super::wdba::{Refused, reduced_tableau};
use crate::automata::dba::product::intern;
use crate::automata::dpa::buchi_type::{self, Complement, Transitions, Witness};
use crate::automata::dpa::determinize::{Macro, Sccs, Scratch, step};
use crate::automata::graph::{accepting_sccs, refine_partition};
use crate::ltl::{Ap, Arena, Class, Formula};

/// The most regions of letters one macrostate is split into (each is
/// stepped on its own; within 16 propositions the explicit route's letter
/// groups are at most its 2^16 letters).
pub const MAX_REGIONS: usize = 1 << 16;

/// The most (atom, edge) refinements of all the Büchi automaton's states'
/// atoms together (each a BDD conjunction and difference):
/// `G F ((a0 & X F b0) | … | (a8 & X F b8))` has 512 states of about 100
/// edges, whose atoms took 85 s before this bound (1.1 s to refuse now).
pub const MAX_ATOM_WORK: usize = 1 << 18;

/// What the parity route decides.
pub enum Outcome {
    /// The DBA; `dpa_states` the reduced parity automaton's size.
    Dba { dba: SDba, dpa_states: usize },
    /// No DBA exists: the language's class (persistence or reactivity) and
    /// a witness over letters.
    NoDba {
        class: Class,
        witness: Witness,
        dpa_states: usize,
    },
}

/// The parity route for `g` (normalized) over `aps` (at most 64).
pub fn translate(
    arena: &mut Arena,
    g: Formula,
    aps: &[Ap],
    max_states: usize,
) -> Result<Outcome, Refused> {
    let mut m = Manager::new(aps.len());
    let (e, _, k) = reduced_tableau(arena, g, aps, &mut m, max_states)?;
    let tba: simulation::Edges = transition_based(&e, k, max_states)?
        .into_iter()
        .map(|es| {
            es.into_iter()
                .map(|(l, d, a)| (l, d, u64::from(a)))
                .collect()
        })
        .collect();
    let tba = simulation::reduce(&mut m, tba, 1);
    let dpa = determinize(&mut m, &tba, max_states)?;
    let dpa = reduce(&mut m, &dpa);
    if m.exhausted() {
        return Err(Refused::Labels(m.size()));
    }
    let dpa_states = dpa.edges.len();
    let graph = Flat::new(&dpa);
    match buchi_type::buchi_set(&graph) {
        Ok(in_b) => {
            let t: Dtba = (0..dpa_states as u32)
                .map(|q| {
                    graph
                        .out(q)
                        .map(|t| (graph.label[t], graph.dst[t], in_b[t]))
                        .collect()
                })
                .collect();
            let w = state_based(&mut m, &t, max_states)?;
            if m.exhausted() {
                return Err(Refused::Labels(m.size()));
            }
            let names = aps.iter().map(|&a| arena.ap_name(a).to_string()).collect();
            Ok(Outcome::Dba {
                dba: SDba::new(names, m, w.init, w.edges, w.accepting),
                dpa_states,
            })
        }
        Err(w) => {
            let class = if buchi_type::buchi_set(&Complement(&graph)).is_ok() {
                Class::Persistence
            } else {
                Class::Reactivity
            };
            let letters = |ts: Vec<usize>| -> Vec<u64> {
                ts.iter()
                    .map(|&t| m.min_letter(graph.label[t]).expect("a nonempty label"))
                    .collect()
            };
            let witness = Witness {
                prefix: letters(w.prefix),
                cycle: letters(w.cycle),
                spoiler: letters(w.spoiler),
            };
            Ok(Outcome::NoDba {
                class,
                witness,
                dpa_states,
            })
        }
    }
}

/// A deterministic, complete parity automaton with BDD labels: per state,
/// (label, successor, color), the labels a partition of the letters;
/// state 0 initial. Colors as [`crate::automata::dpa::Dpa`]'s.
struct SDpa {
    edges: Vec<Vec<(Bdd, u32, u32)>>,
}

/// Safra–Piterman determinization of the transition-based Büchi automaton
/// `tba` (one acceptance set, bit 0; state 0 initial), over regions of
/// letters (the module docs).
fn determinize(
    m: &mut Manager,
    tba: &simulation::Edges,
    max_states: usize,
) -> Result<SDpa, Refused> {
    let n = tba.len();
    let adj: Vec<Vec<(u32, u64)>> = tba
        .iter()
        .map(|es| es.iter().map(|x| (x.1, x.2)).collect())
        .collect();
    let (comp, _, accepting) = accepting_sccs(&adj, 1);
    let sccs = Sccs { comp, accepting };
    let edge = |q: u32, i: u32| {
        let x = tba[q as usize][i as usize];
        (x.1, x.2 & 1 == 1)
    };
    let no_event = 2 * (n as u32 + 1);
    let mut budget = MAX_ATOM_WORK;
    let atoms: Vec<Regions> = tba
        .iter()
        .map(|es| atoms_of(m, es, &mut budget))
        .collect::<Result<_, _>>()?;
    let mut index: HashMap<Macro, u32> = HashMap::default();
    let mut states: Vec<Macro> = Vec::new();
    let start = Macro::start((n > 0).then_some(0));
    intern(&mut index, &mut states, start, max_states).map_err(Refused::Parity)?;
    let mut edges: Vec<Vec<(Bdd, u32, u32)>> = Vec::new();
    let mut scratch = Scratch::default();
    // The regions depend on the placed states only, not on their braces:
    // macrostates with the same states share them.
    let mut cache: HashMap<Vec<u32>, std::rc::Rc<Regions>> = HashMap::default();
    let mut head = 0;
    while head < states.len() {
        let mac = states[head].clone();
        head += 1;
        let qs: Vec<u32> = mac.states().collect();
        let regions = match cache.get(&qs) {
            Some(r) => r.clone(),
            None => {
                let r = std::rc::Rc::new(regions_of(m, &atoms, &qs)?);
                cache.insert(qs.clone(), r.clone());
                r
            }
        };
        // Regions with the same successor and color are one edge: their
        // letters are collected and joined once.
        let mut out: Vec<(Vec<Bdd>, u32, u32)> = Vec::new();
        let mut edge_of: HashMap<(u32, u32), usize> = HashMap::default();
        for (r, chosen) in regions.iter() {
            let on = |k: usize| atoms[qs[k] as usize][chosen[k] as usize].1.as_slice();
            let (succ, color) = step(edge, &sccs, &mac, on, no_event, &mut scratch);
            let id = intern(&mut index, &mut states, succ, max_states).map_err(Refused::Parity)?;
            let e = *edge_of.entry((id, color)).or_insert_with(|| {
                out.push((Vec::new(), id, color));
                out.len() - 1
            });
            out[e].0.push(*r);
        }
        edges.push(
            out.into_iter()
                .map(|(rs, id, color)| (m.or_all(&rs), id, color))
                .collect(),
        );
    }
    Ok(SDpa { edges })
}

/// Regions of letters: each with the atom it lies in at each placed state.
type Regions = Vec<(Bdd, Vec<u32>)>;

/// A state's class and, per (color, class of the successor), its letters.
type Signature = (u32, Vec<(u32, u32, Bdd)>);

/// The regions of letters of a macrostate placing the states `qs`: the
/// nonempty intersections of one atom per state, each with the atom
/// chosen at each state.
fn regions_of(
    m: &mut Manager,
    atoms: &[Vec<(Bdd, Vec<u32>)>],
    qs: &[u32],
) -> Result<Regions, Refused> {
    let mut regions: Regions = vec![(Bdd::TRUE, Vec::new())];
    // States whose atoms are the same sets (in the same order) as an
    // earlier placed state's choose the same atom in every region.
    let mut same: HashMap<Vec<Bdd>, usize> = HashMap::default();
    for (k, &q) in qs.iter().enumerate() {
        let key: Vec<Bdd> = atoms[q as usize].iter().map(|a| a.0).collect();
        if let Some(&j) = same.get(&key) {
            for (_, chosen) in &mut regions {
                chosen.push(chosen[j]);
            }
            continue;
        }
        same.insert(key, k);
        let mut refined = Vec::new();
        for (r, chosen) in &regions {
            for (i, &(a, _)) in atoms[q as usize].iter().enumerate() {
                let x = m.and(*r, a);
                if x == Bdd::FALSE {
                    continue;
                }
                if refined.len() >= MAX_REGIONS {
                    return Err(Refused::Regions(refined.len() + 1));
                }
                let mut c = chosen.clone();
                c.push(i as u32);
                refined.push((x, c));
                if x == *r {
                    // Inside this atom: the others are disjoint from it.
                    break;
                }
            }
        }
        regions = refined;
        if m.exhausted() {
            return Err(Refused::Labels(m.size()));
        }
    }
    Ok(regions)
}

/// The atoms of one state's edges ([`Manager::atoms`] of their labels: a
/// region lies in one atom per placed state). `budget` is shared by every
/// state, [`MAX_ATOM_WORK`] refinements in all; at most [`MAX_REGIONS`]
/// atoms at one state.
fn atoms_of(
    m: &mut Manager,
    es: &[(Bdd, u32, u64)],
    budget: &mut usize,
) -> Result<Regions, Refused> {
    let labels: Vec<Bdd> = es.iter().map(|e| e.0).collect();
    let atoms = m.atoms(&labels, MAX_REGIONS, budget).map_err(|n| {
        if n > MAX_REGIONS {
            Refused::Regions(n)
        } else {
            Refused::Atoms(MAX_ATOM_WORK - *budget + n)
        }
    })?;
    if m.exhausted() {
        return Err(Refused::Labels(m.size()));
    }
    Ok(atoms)
}

/// The quotient of `a` by the coarsest bisimulation that respects colors
/// (every state of `a` is reachable).
fn reduce(m: &mut Manager, a: &SDpa) -> SDpa {
    let n = a.edges.len();
    // Per state, (color, class of the successor) → the union of labels.
    let merged = |m: &mut Manager, class: &[u32], q: usize| -> Vec<(u32, u32, Bdd)> {
        let mut out: Vec<(u32, u32, Bdd)> = Vec::new();
        for &(l, d, c) in &a.edges[q] {
            let cd = class[d as usize];
            match out.iter_mut().find(|x| x.0 == c && x.1 == cd) {
                Some(x) => x.2 = m.or(x.2, l),
                None => out.push((c, cd, l)),
            }
        }
        out.sort_unstable_by_key(|x| (x.0, x.1));
        out
    };
    let live: Vec<usize> = (0..n).collect();
    let (class, count) = refine_partition(n, &live, |class, q| -> Signature {
        (class[q], merged(m, class, q))
    });
    // Classes are numbered by their first state, so state 0 stays initial.
    let mut edges: Vec<Vec<(Bdd, u32, u32)>> = vec![Vec::new(); count];
    let mut done = vec![false; count];
    for q in 0..n {
        let c = class[q] as usize;
        if done[c] {
            continue;
        }
        done[c] = true;
        edges[c] = merged(m, &class, q)
            .into_iter()
            .map(|(color, d, l)| (l, d, color))
            .collect();
    }
    SDpa { edges }
}

/// An [`SDpa`]'s transitions numbered state by state, as
/// [`buchi_type::buchi_set`] reads them.
struct Flat {
    start: Vec<usize>,
    src: Vec<u32>,
    dst: Vec<u32>,
    color: Vec<u32>,
    label: Vec<Bdd>,
}

impl Flat {
    fn new(a: &SDpa) -> Flat {
        let mut f = Flat {
            start: vec![0],
            src: Vec::new(),
            dst: Vec::new(),
            color: Vec::new(),
            label: Vec::new(),
        };
        for (q, es) in a.edges.iter().enumerate() {
            for &(l, d, c) in es {
                f.src.push(q as u32);
                f.dst.push(d);
                f.color.push(c);
                f.label.push(l);
            }
            f.start.push(f.dst.len());
        }
        f
    }
}

impl Transitions for Flat {
    fn num_states(&self) -> usize {
        self.start.len() - 1
    }
    fn init(&self) -> u32 {
        0
    }
    fn num_transitions(&self) -> usize {
        self.dst.len()
    }
    fn out(&self, q: u32) -> std::ops::Range<usize> {
        self.start[q as usize]..self.start[q as usize + 1]
    }
    fn src(&self, t: usize) -> u32 {
        self.src[t]
    }
    fn dst(&self, t: usize) -> u32 {
        self.dst[t]
    }
    fn color(&self, t: usize) -> u32 {
        self.color[t]
    }
}
