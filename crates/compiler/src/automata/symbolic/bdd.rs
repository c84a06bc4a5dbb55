//! Reduced ordered binary decision diagrams (Bryant, "Graph-based algorithms
//! for Boolean function manipulation", IEEE ToC 1986): the symbolic edge
//! labels of [`super`].
//!
//! A [`Manager`] owns every node; a [`Bdd`] is a node index. Nodes are
//! hash-consed (one node per (variable, low, high) triple, none with low =
//! high), so **two handles of one manager are equal iff their functions
//! are**: equality and hashing are O(1), which the powerset's atoms and
//! Moore's signatures rely on. Variable i is proposition i (bit i of a
//! letter), variable 0 at the root.
//!
//! Cost: `and`, `or`, `and_not` are O(|a| · |b|) with a computed table;
//! no node is ever freed (a manager lives for one translation). Memory is
//! bounded by the callers: they stop once [`Manager::exhausted`] (more than
//! [`MAX_NODES`] nodes); the computed table is a cache, emptied whenever it
//! reaches [`MAX_COMPUTED`] entries.

use rustc_hash::FxHashMap as HashMap;

use crate::automata::labels::Cube;
use crate::automata::letters::{Letter, LetterSet};

/// The most nodes a manager holds before it is [`Manager::exhausted`]
/// (2^22: about 150 MiB with the unique table).
pub const MAX_NODES: usize = 1 << 22;

/// The computed table's most entries before it is emptied.
pub const MAX_COMPUTED: usize = 1 << 22;

/// A function of the manager's variables (an index into its nodes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Bdd(u32);

impl Bdd {
    pub const FALSE: Bdd = Bdd(0);
    pub const TRUE: Bdd = Bdd(1);
}

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Op {
    And,
    Or,
    AndNot,
}

/// The node store and the computed tables.
pub struct Manager {
    vars: u32,
    max_nodes: usize,
    /// (variable, low, high); the two terminals have variable `u32::MAX`.
    nodes: Vec<(u32, Bdd, Bdd)>,
    unique: HashMap<(u32, Bdd, Bdd), Bdd>,
    computed: HashMap<(Op, Bdd, Bdd), Bdd>,
}

impl Manager {
    /// A manager over `vars` ≤ 64 variables, [`MAX_NODES`] its budget.
    pub fn new(vars: usize) -> Manager {
        Manager::with_max_nodes(vars, MAX_NODES)
    }

    /// A manager over `vars` ≤ 64 variables, exhausted past `max_nodes`.
    pub fn with_max_nodes(vars: usize, max_nodes: usize) -> Manager {
        assert!(vars <= 64, "letters are 64-bit valuations");
        Manager {
            vars: vars as u32,
            max_nodes,
            nodes: vec![
                (u32::MAX, Bdd::FALSE, Bdd::FALSE),
                (u32::MAX, Bdd::TRUE, Bdd::TRUE),
            ],
            unique: HashMap::default(),
            computed: HashMap::default(),
        }
    }

    /// Nodes created so far (terminals included).
    pub fn size(&self) -> usize {
        self.nodes.len()
    }

    /// Whether more nodes were made than the budget ([`MAX_NODES`] unless
    /// set): the translation using this manager should stop (its results
    /// stay correct).
    pub fn exhausted(&self) -> bool {
        self.nodes.len() > self.max_nodes
    }

    fn var(&self, f: Bdd) -> u32 {
        self.nodes[f.0 as usize].0
    }

    fn mk(&mut self, v: u32, lo: Bdd, hi: Bdd) -> Bdd {
        if lo == hi {
            return lo;
        }
        if let Some(&b) = self.unique.get(&(v, lo, hi)) {
            return b;
        }
        let b = Bdd(self.nodes.len() as u32);
        self.nodes.push((v, lo, hi));
        self.unique.insert((v, lo, hi), b);
        b
    }

    /// The letters where proposition `v` is `positive`.
    pub fn literal(&mut self, v: u32, positive: bool) -> Bdd {
        assert!(v < self.vars, "a variable of the manager");
        if positive {
            self.mk(v, Bdd::FALSE, Bdd::TRUE)
        } else {
            self.mk(v, Bdd::TRUE, Bdd::FALSE)
        }
    }

    /// The letters of the cube: propositions in `care` at their `value`.
    #[cfg(test)]
    fn cube(&mut self, c: Cube) -> Bdd {
        let mut f = Bdd::TRUE;
        for v in (0..self.vars).rev() {
            if c.care >> v & 1 == 1 {
                f = if c.value >> v & 1 == 1 {
                    self.mk(v, Bdd::FALSE, f)
                } else {
                    self.mk(v, f, Bdd::FALSE)
                };
            }
        }
        f
    }

    fn cofactors(&self, f: Bdd, v: u32) -> (Bdd, Bdd) {
        let (fv, lo, hi) = self.nodes[f.0 as usize];
        if fv == v { (lo, hi) } else { (f, f) }
    }

    fn apply(&mut self, op: Op, a: Bdd, b: Bdd) -> Bdd {
        match op {
            Op::And => {
                if a == Bdd::FALSE || b == Bdd::FALSE {
                    return Bdd::FALSE;
                }
                if a == Bdd::TRUE || a == b {
                    return b;
                }
                if b == Bdd::TRUE {
                    return a;
                }
            }
            Op::Or => {
                if a == Bdd::TRUE || b == Bdd::TRUE {
                    return Bdd::TRUE;
                }
                if a == Bdd::FALSE || a == b {
                    return b;
                }
                if b == Bdd::FALSE {
                    return a;
                }
            }
            Op::AndNot => {
                if a == Bdd::FALSE || b == Bdd::TRUE || a == b {
                    return Bdd::FALSE;
                }
                if b == Bdd::FALSE {
                    return a;
                }
            }
        }
        // And and Or commute: one table entry for both orders.
        let key = if op != Op::AndNot && b < a {
            (op, b, a)
        } else {
            (op, a, b)
        };
        if let Some(&r) = self.computed.get(&key) {
            return r;
        }
        let v = self.var(a).min(self.var(b));
        let (a0, a1) = self.cofactors(a, v);
        let (b0, b1) = self.cofactors(b, v);
        let lo = self.apply(op, a0, b0);
        let hi = self.apply(op, a1, b1);
        let r = self.mk(v, lo, hi);
        if self.computed.len() >= MAX_COMPUTED {
            self.computed.clear();
        }
        self.computed.insert(key, r);
        r
    }

    pub fn and(&mut self, a: Bdd, b: Bdd) -> Bdd {
        self.apply(Op::And, a, b)
    }

    pub fn or(&mut self, a: Bdd, b: Bdd) -> Bdd {
        self.apply(Op::Or, a, b)
    }

    /// The union of `fs`, joined pairwise (a balanced tree of
    /// disjunctions: intermediate unions stay small).
    pub fn or_all(&mut self, fs: &[Bdd]) -> Bdd {
        let mut v = fs.to_vec();
        while v.len() > 1 {
            let next = v
                .chunks(2)
                .map(|c| {
                    if c.len() == 2 {
                        self.or(c[0], c[1])
                    } else {
                        c[0]
                    }
                })
                .collect();
            v = next;
        }
        v.first().copied().unwrap_or(Bdd::FALSE)
    }

    /// The atoms of `labels`: the nonempty sets of letters that lie inside
    /// exactly the listed labels (their indices, in order), together
    /// covering every letter. Refining one atom by one label spends one
    /// unit of `budget`; when it would be overspent (the budget left is
    /// less than the atoms, which are at most `max`) or past `max` atoms,
    /// the refinement stops with `Err` (the atoms reached).
    pub fn atoms(
        &mut self,
        labels: &[Bdd],
        max: usize,
        budget: &mut usize,
    ) -> Result<Vec<(Bdd, Vec<u32>)>, usize> {
        let mut atoms: Vec<(Bdd, Vec<u32>)> = vec![(Bdd::TRUE, Vec::new())];
        for (i, &l) in labels.iter().enumerate() {
            if *budget < atoms.len() {
                return Err(atoms.len());
            }
            *budget -= atoms.len();
            let mut next = Vec::with_capacity(atoms.len() * 2);
            for (a, on) in atoms {
                let inside = self.and(a, l);
                let outside = self.and_not(a, l);
                if inside != Bdd::FALSE {
                    let mut with = on.clone();
                    with.push(i as u32);
                    next.push((inside, with));
                }
                if outside != Bdd::FALSE {
                    next.push((outside, on));
                }
            }
            atoms = next;
            if atoms.len() > max {
                return Err(atoms.len());
            }
        }
        Ok(atoms)
    }

    /// a ∧ ¬b.
    pub fn and_not(&mut self, a: Bdd, b: Bdd) -> Bdd {
        self.apply(Op::AndNot, a, b)
    }

    pub fn is_subset(&mut self, a: Bdd, b: Bdd) -> bool {
        self.and_not(a, b) == Bdd::FALSE
    }

    pub fn intersects(&mut self, a: Bdd, b: Bdd) -> bool {
        self.and(a, b) != Bdd::FALSE
    }

    /// Whether letter `l` is in `f`.
    pub fn contains(&self, f: Bdd, l: Letter) -> bool {
        let mut f = f;
        loop {
            let (v, lo, hi) = self.nodes[f.0 as usize];
            if v == u32::MAX {
                return f == Bdd::TRUE;
            }
            f = if l >> v & 1 == 1 { hi } else { lo };
        }
    }

    /// The least letter of `f` as a number (bit i = proposition i), the
    /// order in which an explicit alphabet lists letters; `None` when `f`
    /// is empty. Variables off a path are 0; at a node on variable v the
    /// low branch gives the smaller numbers unless it is empty, as every
    /// number through the high one has bit v set and those below the
    /// node are higher bits. O(|f|) with a memo.
    pub fn min_letter(&self, f: Bdd) -> Option<Letter> {
        fn go(m: &Manager, f: Bdd, memo: &mut HashMap<Bdd, Option<Letter>>) -> Option<Letter> {
            if f == Bdd::FALSE {
                return None;
            }
            if f == Bdd::TRUE {
                return Some(0);
            }
            if let Some(&r) = memo.get(&f) {
                return r;
            }
            let (v, lo, hi) = m.nodes[f.0 as usize];
            let a = go(m, lo, memo);
            let b = go(m, hi, memo).map(|x| x | 1 << v);
            let r = match (a, b) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
            memo.insert(f, r);
            r
        }
        go(self, f, &mut HashMap::default())
    }

    /// The variables `f` depends on, as a bit set. O(|f|).
    pub fn support(&self, f: Bdd) -> u64 {
        let mut seen = std::collections::HashSet::new();
        let mut stack = vec![f];
        let mut vars = 0u64;
        while let Some(g) = stack.pop() {
            if g == Bdd::FALSE || g == Bdd::TRUE || !seen.insert(g) {
                continue;
            }
            let (v, lo, hi) = self.nodes[g.0 as usize];
            vars |= 1 << v;
            stack.push(lo);
            stack.push(hi);
        }
        vars
    }

    /// The cube `f` is, if it is one (one path to TRUE: every node has an
    /// empty branch).
    pub fn as_cube(&self, f: Bdd) -> Option<Cube> {
        if f == Bdd::FALSE {
            return None;
        }
        let mut c = Cube { care: 0, value: 0 };
        let mut f = f;
        while f != Bdd::TRUE {
            let (v, lo, hi) = self.nodes[f.0 as usize];
            c.care |= 1 << v;
            if lo == Bdd::FALSE {
                c.value |= 1 << v;
                f = hi;
            } else if hi == Bdd::FALSE {
                f = lo;
            } else {
                return None;
            }
        }
        Some(c)
    }

    /// The number of paths of `f` to TRUE (what [`Manager::paths`] lists),
    /// saturating; O(nodes of `f`).
    pub fn count_paths(&self, f: Bdd) -> u64 {
        fn go(m: &Manager, f: Bdd, memo: &mut HashMap<Bdd, u64>) -> u64 {
            if f == Bdd::FALSE {
                return 0;
            }
            if f == Bdd::TRUE {
                return 1;
            }
            if let Some(&n) = memo.get(&f) {
                return n;
            }
            let (_, lo, hi) = m.nodes[f.0 as usize];
            let n = go(m, lo, memo).saturating_add(go(m, hi, memo));
            memo.insert(f, n);
            n
        }
        go(self, f, &mut HashMap::default())
    }

    /// The paths of `f` to TRUE, as disjoint cubes whose union is `f`.
    pub fn paths(&self, f: Bdd) -> Vec<Cube> {
        let mut out = Vec::new();
        let mut stack = vec![(f, Cube { care: 0, value: 0 })];
        while let Some((f, c)) = stack.pop() {
            if f == Bdd::FALSE {
                continue;
            }
            if f == Bdd::TRUE {
                out.push(c);
                continue;
            }
            let (v, lo, hi) = self.nodes[f.0 as usize];
            let care = c.care | 1 << v;
            stack.push((
                hi,
                Cube {
                    care,
                    value: c.value | 1 << v,
                },
            ));
            stack.push((
                lo,
                Cube {
                    care,
                    value: c.value,
                },
            ));
        }
        out
    }

    /// `f` as an explicit set over all 2^vars letters (vars ≤
    /// [`crate::automata::letters::MAX_APS`]): each path's letters.
    pub fn to_letter_set(&self, f: Bdd) -> LetterSet {
        let k = self.vars;
        assert!(k as usize <= crate::automata::letters::MAX_APS);
        let mut set = LetterSet::empty(1 << k);
        let all = (1u64 << k) - 1;
        for c in self.paths(f) {
            // Every letter that agrees with the cube: its free bits range
            // over their submasks.
            let free = all & !c.care;
            let mut sub = free;
            loop {
                set.insert(c.value | sub);
                if sub == 0 {
                    break;
                }
                sub = (sub - 1) & free;
            }
        }
        set
    }

    /// The function of an explicit set over 2^vars letters (the tests'
    /// check that handles are canonical).
    #[cfg(test)]
    fn of_letter_set(&mut self, set: &LetterSet) -> Bdd {
        let mut f = Bdd::FALSE;
        let all = if self.vars == 64 {
            u64::MAX
        } else {
            (1u64 << self.vars) - 1
        };
        for l in set.iter() {
            let c = self.cube(Cube {
                care: all,
                value: l,
            });
            f = self.or(f, c);
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random functions over k variables, built from literals by and, or,
    /// and-not, each beside its truth table (the oracle).
    fn random_pairs(
        m: &mut Manager,
        rng: &mut hint2_contract::rng::Rng,
        k: u32,
    ) -> Vec<(Bdd, LetterSet)> {
        let n = 1usize << k;
        let mut pool: Vec<(Bdd, LetterSet)> = vec![
            (Bdd::FALSE, LetterSet::empty(n)),
            (Bdd::TRUE, LetterSet::full(n)),
        ];
        for v in 0..k {
            for positive in [false, true] {
                pool.push((m.literal(v, positive), LetterSet::literal(n, v, positive)));
            }
        }
        for _ in 0..60 {
            let (a, sa) = pool[rng.below(pool.len())].clone();
            let (b, sb) = pool[rng.below(pool.len())].clone();
            pool.push(match rng.below(3) {
                0 => (m.and(a, b), sa.and(&sb)),
                1 => (m.or(a, b), sa.or(&sb)),
                _ => (m.and_not(a, b), sa.minus(&sb)),
            });
        }
        pool
    }

    /// `Manager::atoms` against truth tables: each letter lies in exactly
    /// one atom, whose list is the labels holding that letter; `max` and
    /// the budget stop it.
    #[test]
    fn atoms_partition_the_letters_by_the_labels_holding_them() {
        let mut rng = hint2_contract::rng::Rng::new(0xa7_0350);
        for k in 1..=5u32 {
            let mut m = Manager::new(k as usize);
            let pool = random_pairs(&mut m, &mut rng, k);
            let picked: Vec<(Bdd, LetterSet)> = (0..6)
                .map(|_| pool[rng.below(pool.len())].clone())
                .collect();
            let labels: Vec<Bdd> = picked.iter().map(|p| p.0).collect();
            let atoms = m
                .atoms(&labels, usize::MAX, &mut usize::MAX.clone())
                .unwrap();
            for letter in 0..1u64 << k {
                let holding: Vec<u32> = (0..picked.len() as u32)
                    .filter(|&j| picked[j as usize].1.contains(letter))
                    .collect();
                let inside: Vec<_> = atoms.iter().filter(|a| m.contains(a.0, letter)).collect();
                assert_eq!(inside.len(), 1, "k={k}: letter {letter} in one atom");
                assert_eq!(inside[0].1, holding, "k={k}: letter {letter}");
            }
            if atoms.len() > 1 {
                assert!(
                    m.atoms(&labels, atoms.len() - 1, &mut usize::MAX.clone())
                        .is_err()
                );
                assert!(m.atoms(&labels, usize::MAX, &mut 0).is_err());
            }
        }
    }

    #[test]
    fn operations_agree_with_truth_tables_and_handles_are_canonical() {
        let mut rng = hint2_contract::rng::Rng::new(0x5eed_bdd0);
        for k in 1..=6u32 {
            let mut m = Manager::new(k as usize);
            let pool = random_pairs(&mut m, &mut rng, k);
            for (f, set) in &pool {
                assert_eq!(m.to_letter_set(*f), *set, "k={k}");
                assert_eq!(m.of_letter_set(set), *f, "one handle per function");
                for l in 0..1u64 << k {
                    assert_eq!(m.contains(*f, l), set.contains(l));
                }
                assert_eq!(m.min_letter(*f), set.first());
                // A cube exactly when the set is one (its cover is then that
                // one cube).
                let cover = crate::automata::labels::cover(set, k as usize);
                assert_eq!(
                    m.as_cube(*f).map(|c| vec![c]),
                    (cover.len() == 1).then_some(cover)
                );
            }
            for (a, sa) in &pool {
                for (b, sb) in pool.iter().take(12) {
                    assert_eq!(*a == *b, sa == sb, "equal handles iff equal functions");
                    assert_eq!(m.is_subset(*a, *b), sa.is_subset(sb));
                    assert_eq!(m.intersects(*a, *b), sa.intersects(sb));
                }
            }
        }
    }
}
