//! The minimal WDBA of a conjunction of obligations over pairwise disjoint
//! propositions, as the weak product of the operands' minimal WDBAs whose
//! edges are enumerated when asked, never stored: `F a0 & … & F a15` has
//! 2^16 states and 3^16 = 43 M edges, which would take gigabytes as a
//! stored automaton and are only ever needed one state at a time.
//!
//! Why the product needs no minimization: over disjoint propositions a
//! tuple's language is {w : the projection of w on part i is in L(q_i), for
//! every i}. When every L(q_i) is nonempty that set determines each L(q_i),
//! so two such tuples of minimal parts with one language are the same
//! tuple; a tuple with an empty component has the empty language. The
//! minimal WDBA is therefore the product of the parts' live states plus one
//! sink, reached by the letters on which some part enters its own sink.
//! Acceptance is Löding's coloring (IPL 2001) of the product, as the stored
//! route colors it: the sink takes the coloring's maximal odd color, which a
//! state's color ignores, so coloring the live tuples alone gives the same
//! parities.
//!
//! The numbering is the stored route's ([`super::wdba::minimal`]):
//! breadth-first from the initial tuple, each state's edges by least letter.
//! A product edge is one edge per part, its label their conjunction, whose
//! least letter is the sum of theirs (disjoint bits) and which is one cube
//! when each part's label is.
//!
//! Cost: a tuple is a mixed-radix number over the parts' states. Building
//! visits every edge three times (numbering, SCCs, coloring), printing once
//! more; per edge, a sum, an OR of cubes and one hash lookup. With the
//! parts' propositions apart (no two interleave in the variable order, as
//! in `F a0 & … & F a15`), taking the highest part first makes a state's
//! combinations in the order of their least letters; otherwise they are
//! sorted (a quarter of the time of `F a0 & … & F a14`). Memory: the
//! states, a map from tuples to numbers, one state's edges at a time, and
//! the SCCs' forward and reverse rows (8 bytes an edge, so the cube limit
//! bounds them). The caller's limits stop the
//! numbering as they are hit: states past `max_states`, cubes to print past
//! `max_cubes` and edges of one state past [`MAX_STATE_EDGES`] (both known
//! from the parts before a state's edges are enumerated), BDD nodes past
//! the manager's budget (checked at every conjunction).

use rustc_hash::FxHashMap as HashMap;

use super::bdd::{Bdd, Manager};
use super::wdba::{Coloured, Refused};
use super::{Symbolic, cubes, printed_cubes};
use crate::automata::TooLarge;
use crate::automata::dba::wdba::loding_colors;
use crate::automata::graph::sccs;
use crate::automata::labels::Cube;
use crate::automata::letters::Letter;

/// The code of the sink (no tuple's: codes are below the product of the
/// parts' sizes, which fits in a `u64`).
const SINK: u64 = u64::MAX;

/// The most edges one state may have: they are held at once, 40 bytes
/// each (2^22: 160 MiB; `F a0 & … & F a21`'s initial state has 2^22).
pub const MAX_STATE_EDGES: usize = 1 << 22;

/// An edge of a part into a live state.
#[derive(Clone, Copy)]
struct PartEdge {
    label: Bdd,
    dst: u32,
    least: Letter,
    /// The label when it is one cube.
    cube: Option<Cube>,
}

/// One operand's minimal WDBA, as the product reads it.
struct Part {
    /// Per state, its edges into live states (all of them but the sink's).
    edges: Vec<Vec<PartEdge>>,
    accepting: Vec<bool>,
    init: u32,
    /// The state whose language is empty, if the part has one.
    sink: Option<u32>,
    /// Per state, the letters its live edges read.
    alive: Vec<Bdd>,
    /// Per state, whether each of its live edges' labels is one cube.
    cubes_only: Vec<bool>,
    /// Per state, the cubes its live edges print as
    /// ([`super::printed_cubes`]).
    printed: Vec<u64>,
    size: u64,
    /// The part's digit in a tuple's code.
    weight: u64,
}

impl Part {
    fn of(m: &mut Manager, k: usize, c: &Coloured, weight: u64) -> Part {
        let n = c.edges.len();
        // In a minimal complete automaton the empty language is one
        // rejecting state that loops on every letter.
        let sink = (0..n as u32)
            .find(|&q| !c.accepting[q as usize] && c.edges[q as usize] == [(Bdd::TRUE, q)]);
        let mut edges = Vec::with_capacity(n);
        let mut alive = Vec::with_capacity(n);
        let mut cubes_only = Vec::with_capacity(n);
        let mut printed = Vec::with_capacity(n);
        for es in &c.edges {
            let live: Vec<PartEdge> = es
                .iter()
                .filter(|&&(_, d)| Some(d) != sink)
                .map(|&(label, dst)| PartEdge {
                    label,
                    dst,
                    least: m.min_letter(label).expect("edge labels are nonempty"),
                    cube: m.as_cube(label),
                })
                .collect();
            alive.push(live.iter().fold(Bdd::FALSE, |a, e| m.or(a, e.label)));
            cubes_only.push(live.iter().all(|e| e.cube.is_some()));
            printed.push(
                live.iter()
                    .map(|e| printed_cubes(m, k, e.label))
                    .fold(0u64, u64::saturating_add),
            );
            edges.push(live);
        }
        Part {
            edges,
            accepting: c.accepting.clone(),
            init: c.init,
            sink,
            alive,
            cubes_only,
            printed,
            size: n as u64,
            weight,
        }
    }

    fn digit(&self, code: u64) -> usize {
        (code / self.weight % self.size) as usize
    }
}

/// An edge of the product: its least letter, the successor's code, and its
/// label (one cube, or a BDD when some part's label is no cube).
#[derive(Clone, Copy)]
struct Edge {
    least: Letter,
    dst: u64,
    label: Label,
}

#[derive(Clone, Copy)]
enum Label {
    Cube(Cube),
    Bdd(Bdd),
}

/// Whether the product of these parts' sizes fits the codes (a `u64`).
pub(super) fn fits(parts: &[Coloured]) -> bool {
    parts
        .iter()
        .try_fold(1u64, |n, c| n.checked_mul(c.edges.len() as u64))
        .is_some_and(|n| n < SINK)
}

/// The product's live edges out of the tuple `code` into `out`, unsorted.
/// With `m`, labels too (cubes ORed, or BDDs conjoined when some part's
/// label at this tuple is no cube); without, only least letters and
/// successors. False, `out` incomplete, once `m` is exhausted (a state's
/// conjunctions alone may pass the node budget many times over).
#[must_use]
fn live_edges(parts: &[Part], m: Option<&mut Manager>, code: u64, out: &mut Vec<Edge>) -> bool {
    let bdds = m.is_some() && !parts.iter().all(|p| p.cubes_only[p.digit(code)]);
    let mut m = m;
    out.clear();
    out.push(Edge {
        least: 0,
        dst: 0,
        label: if bdds {
            Label::Bdd(Bdd::TRUE)
        } else {
            Label::Cube(Cube { care: 0, value: 0 })
        },
    });
    let mut next: Vec<Edge> = Vec::new();
    for p in parts {
        let es = &p.edges[p.digit(code)];
        next.clear();
        next.reserve(out.len() * es.len());
        for e in out.iter() {
            for pe in es {
                let label = match (e.label, &mut m) {
                    (Label::Cube(c), _) if !bdds => {
                        let pc = pe.cube.unwrap_or(Cube { care: 0, value: 0 });
                        Label::Cube(Cube {
                            care: c.care | pc.care,
                            value: c.value | pc.value,
                        })
                    }
                    (Label::Bdd(b), Some(m)) => {
                        let x = m.and(b, pe.label);
                        if m.exhausted() {
                            return false;
                        }
                        Label::Bdd(x)
                    }
                    (l, _) => l,
                };
                next.push(Edge {
                    least: e.least | pe.least,
                    dst: e.dst + pe.dst as u64 * p.weight,
                    label,
                });
            }
        }
        std::mem::swap(out, &mut next);
    }
    true
}

/// A state's live edges `es` and its edge into the sink, if any, in the
/// order of their least letters. With `ordered` parts the live edges are in
/// that order already (the parts' edges are, and a combination's least
/// letter compares as its parts' do, the highest part first, their bits
/// being apart), so only the sink's edge is placed; otherwise they are
/// sorted.
fn into_order(es: &mut Vec<Edge>, ordered: bool, sink: Option<Edge>) {
    if ordered {
        debug_assert!(es.is_sorted_by_key(|e| e.least), "ordered parts");
    } else {
        es.sort_unstable_by_key(|e| e.least);
    }
    if let Some(sink) = sink {
        es.insert(es.partition_point(|e| e.least < sink.least), sink);
    }
}

/// The product automaton (see the module docs), numbered.
pub struct Product {
    aps: Vec<String>,
    manager: Manager,
    parts: Vec<Part>,
    /// Per state, its tuple's code ([`SINK`] for the sink).
    codes: Vec<u64>,
    index: HashMap<u64, u32>,
    /// Per state, its edge into the sink, if any.
    to_sink: Vec<Option<Edge>>,
    accepting: Vec<bool>,
    cubes: u64,
    /// Whether no two parts' propositions interleave: then a state's
    /// combinations are made in the order of their least letters.
    ordered: bool,
}

impl Product {
    /// The product of `parts` (minimal WDBAs over `m`'s variables, pairwise
    /// disjoint supports, sizes that [`fits`]), numbered, colored, within
    /// `max_states` states and `max_cubes` printed cubes.
    pub(super) fn new(
        aps: Vec<String>,
        mut m: Manager,
        parts: &[Coloured],
        max_states: usize,
        max_cubes: u64,
    ) -> Result<Product, Refused> {
        debug_assert!(fits(parts));
        // The parts with the highest propositions first: when no two parts'
        // propositions interleave, the combinations come out in the order
        // of their least letters (see `ordered`).
        let supports: Vec<u64> = parts
            .iter()
            .map(|c| {
                c.edges
                    .iter()
                    .flatten()
                    .fold(0, |s, &(b, _)| s | m.support(b))
            })
            .collect();
        let mut order: Vec<usize> = (0..parts.len()).collect();
        order.sort_by_key(|&i| std::cmp::Reverse(supports[i]));
        let ordered = order.windows(2).all(|w| {
            let (hi, lo) = (supports[w[0]], supports[w[1]]);
            hi == 0 || lo == 0 || hi.trailing_zeros() > 63 - lo.leading_zeros()
        });
        let mut weight = 1u64;
        let mut ps = Vec::with_capacity(parts.len());
        for &i in &order {
            let p = Part::of(&mut m, aps.len(), &parts[i], weight);
            weight *= p.size;
            ps.push(p);
        }
        let k = aps.len();
        let init = if ps.iter().any(|p| Some(p.init) == p.sink) {
            SINK
        } else {
            ps.iter().map(|p| p.init as u64 * p.weight).sum()
        };
        let mut codes = vec![init];
        let mut index: HashMap<u64, u32> = HashMap::default();
        index.insert(init, 0);
        let mut to_sink = Vec::new();
        let mut self_loop = Vec::new();
        let mut cubes = 0u64;
        let mut es = Vec::new();
        let mut head = 0;
        while head < codes.len() {
            let code = codes[head];
            let q = head as u32;
            head += 1;
            if code == SINK {
                to_sink.push(None);
                self_loop.push(true);
                cubes = cubes.saturating_add(1);
                if cubes > max_cubes {
                    return Err(Refused::Cubes(cubes));
                }
                continue;
            }
            let alive = ps
                .iter()
                .fold(Bdd::TRUE, |a, p| m.and(a, p.alive[p.digit(code)]));
            let into_sink = m.and_not(Bdd::TRUE, alive);
            let sink = (into_sink != Bdd::FALSE).then(|| Edge {
                least: m.min_letter(into_sink).expect("a nonempty label"),
                dst: SINK,
                label: Label::Bdd(into_sink),
            });
            to_sink.push(sink);
            // Refused before a state's edges are enumerated. Its edges print
            // as many cubes as the products of its parts' (exact: the BDD
            // of f(X) ∧ g(Y) over disjoint X, Y has paths(f) · paths(g)
            // paths, a node on v ∈ X being skipped iff f's is), with the
            // sink's label.
            let product = |n: u64, x: u64| n.saturating_mul(x);
            let edges = ps
                .iter()
                .map(|p| p.edges[p.digit(code)].len() as u64)
                .fold(1, product)
                .saturating_add(u64::from(sink.is_some()));
            let mut printed = ps.iter().map(|p| p.printed[p.digit(code)]).fold(1, product);
            if sink.is_some() {
                printed = printed.saturating_add(printed_cubes(&m, k, into_sink));
            }
            cubes = cubes.saturating_add(printed);
            if cubes > max_cubes {
                return Err(Refused::Cubes(cubes));
            }
            if edges > MAX_STATE_EDGES as u64 {
                return Err(Refused::StateEdges(
                    usize::try_from(edges).unwrap_or(usize::MAX),
                ));
            }
            if !live_edges(&ps, Some(&mut m), code, &mut es) {
                return Err(Refused::Labels(m.size()));
            }
            into_order(&mut es, ordered, sink);
            let mut looped = false;
            for e in &es {
                let next = codes.len() as u32;
                let d = *index.entry(e.dst).or_insert(next);
                if d == next {
                    if codes.len() >= max_states {
                        return Err(Refused::Product(TooLarge {
                            states: codes.len() + 1,
                        }));
                    }
                    codes.push(e.dst);
                }
                looped |= d == q;
            }
            self_loop.push(looped);
            if m.exhausted() {
                return Err(Refused::Labels(m.size()));
            }
        }
        let mut p = Product {
            aps,
            manager: m,
            parts: ps,
            codes,
            index,
            to_sink,
            accepting: Vec::new(),
            cubes,
            ordered,
        };
        p.accepting = p.coloring(&self_loop);
        Ok(p)
    }

    /// The successors of state `q` (unordered, the sink included).
    fn successors(&self, q: u32, buf: &mut Vec<Edge>) -> Vec<u32> {
        let code = self.codes[q as usize];
        if code == SINK {
            return vec![q];
        }
        let complete = live_edges(&self.parts, None, code, buf);
        debug_assert!(complete, "no labels, no nodes");
        let mut out: Vec<u32> = buf.iter().map(|e| self.index[&e.dst]).collect();
        if self.to_sink[q as usize].is_some() {
            out.push(self.index[&SINK]);
        }
        out
    }

    /// Per state, whether Löding's coloring of the product makes it
    /// accepting: an SCC accepts when it is a cycle of tuples whose parts
    /// all accept (in a nontrivial SCC of the product each part stays in one
    /// SCC of its own, of one acceptance).
    fn coloring(&self, self_loop: &[bool]) -> Vec<bool> {
        let n = self.codes.len();
        let mut buf = Vec::new();
        let (comp, comps) = sccs(n, |q| self.successors(q, &mut buf));
        let tuple_accepts = |q: u32| {
            let code = self.codes[q as usize];
            code != SINK && self.parts.iter().all(|p| p.accepting[p.digit(code)])
        };
        let accepting: Vec<bool> = comps
            .iter()
            .map(|states| {
                let cyclic = states.len() > 1 || self_loop[states[0] as usize];
                cyclic && tuple_accepts(states[0])
            })
            .collect();
        let (color, useful) = loding_colors(&comp, &comps, &accepting, |q| {
            self.successors(q, &mut Vec::new())
        });
        (0..n)
            .map(|q| {
                let c = comp[q] as usize;
                debug_assert!(useful[c] || self.codes[q] == SINK, "live tuples are useful");
                useful[c] && color[c] % 2 == 0
            })
            .collect()
    }
}

impl Symbolic for Product {
    fn aps(&self) -> &[String] {
        &self.aps
    }

    fn init(&self) -> u32 {
        0
    }

    fn accepting(&self) -> &[bool] {
        &self.accepting
    }

    fn succ(&self, q: u32, l: Letter) -> u32 {
        let code = self.codes[q as usize];
        if code == SINK {
            return q;
        }
        let mut next = 0u64;
        for p in &self.parts {
            let Some(e) = p.edges[p.digit(code)]
                .iter()
                .find(|e| self.manager.contains(e.label, l))
            else {
                return self.index[&SINK];
            };
            next += e.dst as u64 * p.weight;
        }
        self.index[&next]
    }

    fn printed_cubes(&self) -> u64 {
        self.cubes
    }

    fn edges(&mut self, q: u32, f: &mut dyn FnMut(&[Cube], u32)) {
        let code = self.codes[q as usize];
        if code == SINK {
            f(&[Cube { care: 0, value: 0 }], q);
            return;
        }
        let mut es = Vec::new();
        // The conjunctions were made while numbering: no node is new.
        let complete = live_edges(&self.parts, Some(&mut self.manager), code, &mut es);
        debug_assert!(complete, "the labels' nodes exist");
        into_order(&mut es, self.ordered, self.to_sink[q as usize]);
        let k = self.aps.len();
        for e in es {
            let d = self.index[&e.dst];
            match e.label {
                Label::Cube(c) => f(&[c], d),
                Label::Bdd(b) => f(&cubes(&self.manager, k, b), d),
            }
        }
    }

    fn manager(&self) -> &Manager {
        &self.manager
    }
}
