//! Automata whose edge labels are BDDs over the propositions instead of
//! sets of 2^|AP| explicit letters (issue 14): no stage enumerates letters,
//! so the number of propositions is bounded by 64, not by
//! [`crate::automata::letters::MAX_APS`].
//!
//! Files: [`bdd`] the decision diagrams; [`simulation`] the tableau's
//! reduction by direct simulation; [`wdba`] the minimal weak DBA of a
//! syntactic obligation (tableau, powerset, Löding's coloring, Moore; a
//! conjunction by the weak product of its operands'), the explicit route's
//! [`crate::automata::dba::wdba`] with labels as BDDs; [`product`] the weak
//! product of operands over disjoint propositions, its edges enumerated,
//! not stored; [`recurrence`] the level counter of `G F ψ1 & … & G F ψm`
//! over disjoint propositions; [`conjunction`] the generalized product of a
//! conjunction's operands, each translated by the explicit route over its
//! own propositions; [`degeneralize`] the DBA of a deterministic reduced
//! tableau; [`gf_guarantee`] `G F ψ` by the restarted minimal WDBA of `F ψ`;
//! [`parity`] determinization to a parity automaton and its Büchi-type
//! test, for the rest. [`Symbolic`] is what the writers read of
//! either kind of automaton ([`SDba`] stored, [`product::Product`]
//! enumerated).
//!
//! Invariants of an [`SDba`]: each state's edge labels are nonempty,
//! pairwise disjoint, cover every letter (complete and deterministic), and
//! go to distinct states; edges are listed in the order of their least
//! letter and states are numbered breadth-first in that order — the
//! numbering [`crate::automata::dba::Dba::canonicalize`] gives the same
//! automaton, so both print the same HOA (`hoa::write_symbolic`).

pub mod bdd;
pub mod conjunction;
pub mod degeneralize;
pub mod gf_guarantee;
pub mod merge;
pub mod parity;
pub mod product;
pub mod recurrence;
pub mod simulation;
pub mod wdba;

use bdd::{Bdd, Manager};
use rustc_hash::FxHashMap as HashMap;

use crate::automata::labels::Cube;
use crate::automata::letters::{LabelAlgebra, Letter, MAX_APS};

impl LabelAlgebra for Manager {
    type Label = Bdd;
    fn full(&mut self) -> Bdd {
        Bdd::TRUE
    }
    fn literal(&mut self, ap: u32, positive: bool) -> Bdd {
        Manager::literal(self, ap, positive)
    }
    fn and(&mut self, a: &Bdd, b: &Bdd) -> Bdd {
        Manager::and(self, *a, *b)
    }
    fn or_assign(&mut self, a: &mut Bdd, b: &Bdd) {
        *a = self.or(*a, *b);
    }
    fn is_empty(&self, a: &Bdd) -> bool {
        *a == Bdd::FALSE
    }
    fn is_subset(&mut self, a: &Bdd, b: &Bdd) -> bool {
        Manager::is_subset(self, *a, *b)
    }
    fn label_bytes(&self) -> usize {
        std::mem::size_of::<Bdd>()
    }
    fn over_budget(&self) -> Option<usize> {
        self.exhausted().then(|| self.size())
    }
}

/// What the writers and the checks read of a deterministic Büchi automaton
/// with symbolic labels (the invariants in the module docs): states,
/// acceptance, successors letter by letter, and each state's edges in order
/// as printed labels. Implemented by [`SDba`] (edges stored) and
/// [`product::Product`] (edges enumerated when asked).
pub trait Symbolic {
    /// The propositions, bit i of a letter = `aps()[i]`.
    fn aps(&self) -> &[String];
    fn init(&self) -> u32;
    /// Per state, whether it is accepting (its length is the number of states).
    fn accepting(&self) -> &[bool];
    /// The successor of `q` on letter `l` (bit i = proposition i).
    fn succ(&self, q: u32, l: Letter) -> u32;
    /// How many cubes the edge labels print as in all (saturating), for
    /// a caller to bound the HOA or DOT text before writing it: each edge
    /// counts one within [`MAX_APS`] propositions (a prime cover of at most
    /// 2^16 letters), its BDD's paths beyond (a parity over 40 propositions
    /// is a small BDD with 2^39 paths).
    fn printed_cubes(&self) -> u64;
    /// Calls `f` on each edge of `q` in order: its label as a sum of
    /// products ([`cubes`]) and its successor.
    fn edges(&mut self, q: u32, f: &mut dyn FnMut(&[Cube], u32));
    /// The manager of the labels (its size is the BDD nodes used).
    fn manager(&self) -> &Manager;

    fn num_states(&self) -> usize {
        self.accepting().len()
    }

    /// Whether the lasso word prefix · cycle^ω is accepted (letters are
    /// valuations, bit i = proposition i).
    fn accepts_lasso(&self, prefix: &[Letter], cycle: &[Letter]) -> bool {
        crate::automata::dba::lasso_accepted(
            self.init(),
            self.accepting(),
            prefix,
            cycle,
            |q, l| Some(self.succ(q, l)),
        )
        .expect("a complete automaton reads every letter")
    }

    /// The explicit automaton over all 2^|aps| letters (|aps| ≤ [`MAX_APS`]),
    /// for checks against the explicit route.
    fn to_explicit(&self) -> crate::automata::dba::Dba {
        let k = self.aps().len();
        assert!(
            k <= MAX_APS,
            "an explicit alphabet holds 2^{MAX_APS} letters"
        );
        let l = 1usize << k;
        let mut next = vec![0u32; self.num_states() * l];
        for q in 0..self.num_states() {
            for letter in 0..l {
                next[q * l + letter] = self.succ(q as u32, letter as Letter);
            }
        }
        crate::automata::dba::Dba {
            aps: self.aps().to_vec(),
            letters: (0..l as u64).collect(),
            init: self.init(),
            next,
            accepting: self.accepting().to_vec(),
        }
    }
}

/// A label as a sum of products over `k` propositions: within [`MAX_APS`]
/// the explicit route's cover of the same letters (so both routes print the
/// same labels); beyond, the label itself when it is one cube, else its
/// BDD's paths (disjoint, not minimal).
pub fn cubes(m: &Manager, k: usize, b: Bdd) -> Vec<Cube> {
    if let Some(c) = m.as_cube(b) {
        return vec![c];
    }
    if k <= MAX_APS {
        return crate::automata::labels::cover(&m.to_letter_set(b), k);
    }
    m.paths(b)
}

/// The cubes one label counts in [`Symbolic::printed_cubes`].
pub fn printed_cubes(m: &Manager, k: usize, b: Bdd) -> u64 {
    if k <= MAX_APS { 1 } else { m.count_paths(b) }
}

/// A complete deterministic Büchi automaton with state-based acceptance and
/// BDD edge labels, its edges stored (see the module docs for its
/// invariants). Built by [`SDba::new`] and read, not changed, afterwards:
/// the printed covers it keeps are those of its labels over its `aps`.
pub struct SDba {
    pub aps: Vec<String>,
    pub manager: Manager,
    pub init: u32,
    /// Per state, (label, successor), in the order of each label's least letter.
    pub edges: Vec<Vec<(Bdd, u32)>>,
    pub accepting: Vec<bool>,
    /// The printed cover of each label seen so far, within [`MAX_APS`]
    /// propositions (where a cover is a prime cover of up to 2^16
    /// letters, the cost of printing): a product's labels repeat (eight
    /// `G (x_i -> F y_i)`: 65,536 labels on 295,168 edges). At most
    /// [`MAX_CACHED_CUBES`] cubes are kept.
    covers: HashMap<Bdd, Vec<Cube>>,
    cached: usize,
}

/// The most cubes [`SDba`] keeps of its labels' covers (16 bytes each).
pub const MAX_CACHED_CUBES: usize = 1 << 22;

impl SDba {
    pub fn new(
        aps: Vec<String>,
        manager: Manager,
        init: u32,
        edges: Vec<Vec<(Bdd, u32)>>,
        accepting: Vec<bool>,
    ) -> SDba {
        SDba {
            aps,
            manager,
            init,
            edges,
            accepting,
            covers: HashMap::default(),
            cached: 0,
        }
    }
}

impl Symbolic for SDba {
    fn aps(&self) -> &[String] {
        &self.aps
    }

    fn init(&self) -> u32 {
        self.init
    }

    fn accepting(&self) -> &[bool] {
        &self.accepting
    }

    fn succ(&self, q: u32, l: Letter) -> u32 {
        self.edges[q as usize]
            .iter()
            .find(|(b, _)| self.manager.contains(*b, l))
            .map(|&(_, d)| d)
            .expect("a complete automaton")
    }

    fn printed_cubes(&self) -> u64 {
        let k = self.aps.len();
        self.edges
            .iter()
            .flatten()
            .map(|&(b, _)| printed_cubes(&self.manager, k, b))
            .fold(0u64, u64::saturating_add)
    }

    fn edges(&mut self, q: u32, f: &mut dyn FnMut(&[Cube], u32)) {
        let k = self.aps.len();
        for &(b, d) in &self.edges[q as usize] {
            if k > MAX_APS || self.manager.as_cube(b).is_some() {
                f(&cubes(&self.manager, k, b), d);
                continue;
            }
            if let Some(c) = self.covers.get(&b) {
                f(c, d);
                continue;
            }
            let c = cubes(&self.manager, k, b);
            f(&c, d);
            if self.cached + c.len() <= MAX_CACHED_CUBES {
                self.cached += c.len();
                self.covers.insert(b, c);
            }
        }
    }

    fn manager(&self) -> &Manager {
        &self.manager
    }

    /// The table filled label by label (each label's letters once, its
    /// BDD's disjoint paths expanded), not letter by letter through
    /// [`Symbolic::succ`]: O(|Q| · 2^|aps|) in all.
    fn to_explicit(&self) -> crate::automata::dba::Dba {
        let k = self.aps.len();
        assert!(
            k <= MAX_APS,
            "an explicit alphabet holds 2^{MAX_APS} letters"
        );
        let l = 1usize << k;
        let mut next = vec![u32::MAX; self.edges.len() * l];
        for (q, es) in self.edges.iter().enumerate() {
            for &(b, d) in es {
                for letter in self.manager.to_letter_set(b).iter() {
                    next[q * l + letter as usize] = d;
                }
            }
        }
        debug_assert!(next.iter().all(|&d| d != u32::MAX), "complete");
        crate::automata::dba::Dba {
            aps: self.aps.clone(),
            letters: (0..l as u64).collect(),
            init: self.init,
            next,
            accepting: self.accepting.clone(),
        }
    }
}
