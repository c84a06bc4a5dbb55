//! Automata whose edge labels are BDDs over the propositions instead of
//! sets of 2^|AP| explicit letters (issue 14): no stage enumerates letters,
//! so the number of propositions is bounded by 64, not by
//! [`crate::automata::letters::MAX_APS`].
//!
//! Files: [`bdd`] the decision diagrams; [`simulation`] the tableau's
//! reduction by direct simulation; [`wdba`] the minimal weak DBA of a
//! syntactic obligation (tableau, powerset, Löding's coloring, Moore; a
//! conjunction by the weak product of its operands'), the explicit route's
//! [`crate::automata::dba::wdba`] with labels as BDDs; [`recurrence`] the
//! level counter of `G F ψ1 & … & G F ψm` over disjoint propositions.
//!
//! Invariants of an [`SDba`]: each state's edge labels are nonempty,
//! pairwise disjoint, cover every letter (complete and deterministic), and
//! go to distinct states; edges are listed in the order of their least
//! letter and states are numbered breadth-first in that order — the
//! numbering [`crate::automata::dba::Dba::canonicalize`] gives the same
//! automaton, so both print the same HOA (`hoa::write_symbolic`).

pub mod bdd;
pub mod recurrence;
pub mod simulation;
pub mod wdba;

use bdd::{Bdd, Manager};

use crate::automata::letters::LabelAlgebra;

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

/// A complete deterministic Büchi automaton with state-based acceptance and
/// BDD edge labels (see the module docs for its invariants).
pub struct SDba {
    pub aps: Vec<String>,
    pub manager: Manager,
    pub init: u32,
    /// Per state, (label, successor), in the order of each label's least letter.
    pub edges: Vec<Vec<(Bdd, u32)>>,
    pub accepting: Vec<bool>,
}

impl SDba {
    pub fn num_states(&self) -> usize {
        self.accepting.len()
    }

    /// The successor of `q` on letter `l`.
    pub fn succ(&self, q: u32, l: crate::automata::letters::Letter) -> u32 {
        self.edges[q as usize]
            .iter()
            .find(|(b, _)| self.manager.contains(*b, l))
            .map(|&(_, d)| d)
            .expect("a complete automaton")
    }

    /// The label of an edge as a sum of products: over at most
    /// [`crate::automata::letters::MAX_APS`] propositions the explicit
    /// route's cover of the same letters (so both print the same labels);
    /// beyond, the label itself when it is one cube, else its BDD's paths
    /// (disjoint, not minimal).
    pub fn cubes(&self, b: Bdd) -> Vec<crate::automata::labels::Cube> {
        if let Some(c) = self.manager.as_cube(b) {
            return vec![c];
        }
        if self.aps.len() <= crate::automata::letters::MAX_APS {
            return crate::automata::labels::cover(&self.manager.to_letter_set(b), self.aps.len());
        }
        self.manager.paths(b)
    }

    /// How many cubes [`SDba::cubes`] gives over all edges (saturating): the
    /// size of the HOA or DOT text, which a caller bounds before printing
    /// (a parity over 40 propositions is a small BDD with 2^39 paths).
    pub fn printed_cubes(&self) -> u64 {
        self.edges
            .iter()
            .flatten()
            .map(|&(b, _)| {
                if self.aps.len() <= crate::automata::letters::MAX_APS {
                    // A prime cover of at most 2^16 letters.
                    1
                } else {
                    self.manager.count_paths(b)
                }
            })
            .fold(0u64, u64::saturating_add)
    }

    /// Whether the lasso word prefix · cycle^ω is accepted (letters are
    /// valuations, bit i = proposition i).
    pub fn accepts_lasso(
        &self,
        prefix: &[crate::automata::letters::Letter],
        cycle: &[crate::automata::letters::Letter],
    ) -> bool {
        crate::automata::dba::lasso_accepted(self.init, &self.accepting, prefix, cycle, |q, l| {
            Some(self.succ(q, l))
        })
        .expect("a complete automaton reads every letter")
    }

    /// The explicit automaton over all 2^|aps| letters (|aps| ≤
    /// [`crate::automata::letters::MAX_APS`]), for checks against the
    /// explicit route.
    pub fn to_explicit(&self) -> crate::automata::dba::Dba {
        let k = self.aps.len();
        let l = 1usize << k;
        let mut next = vec![0u32; self.num_states() * l];
        for (q, es) in self.edges.iter().enumerate() {
            for &(b, d) in es {
                for letter in self.manager.to_letter_set(b).iter() {
                    next[q * l + letter as usize] = d;
                }
            }
        }
        crate::automata::dba::Dba {
            aps: self.aps.clone(),
            letters: (0..l as u64).collect(),
            init: self.init,
            next,
            accepting: self.accepting.clone(),
        }
    }
}
