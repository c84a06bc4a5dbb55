//! LTL formulas as hash-consed nodes in an [`Arena`], built by constructors that
//! apply Spot's trivial identities.
//!
//! Every stage after name resolution works on these. A [`Formula`] is a `u32`
//! handle into its arena; equal handles mean equal formulas (hash-consing), so
//! equality is O(1).
//!
//! Invariants of every node (established by the constructors, which are the only
//! way to make nodes):
//! - the identities of Spot's `fnode` constructors hold (`!!f = f`, `X1 = 1`,
//!   `FFf = Ff`, `f U 1 = 1`, …; listed at each constructor), so the syntactic
//!   class of a node is that of Spot's parsed formula;
//! - `And`/`Or` are flat (no child of the same operator), have at least two
//!   children, no duplicates, no neutral element, and are sorted by handle;
//! - `Xor`/`Equiv` operands are sorted by handle (both are commutative);
//! - the class flags of each node ([`class::Flags`]) are computed once, at creation.
//!
//! Cost: creating a node is one hash lookup plus O(k log k) for a k-ary `And`/`Or`.

pub mod class;
pub mod eval;
pub mod implies;
pub mod normalize;
pub mod print;
pub mod progress;

use rustc_hash::FxHashMap as HashMap;

pub use class::{Class, Flags};

/// A handle to a formula in an [`Arena`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Formula(u32);

impl Formula {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// An atomic proposition's index in its arena (order of first use).
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Ap(pub u32);

#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    True,
    False,
    Ap(Ap),
    Not(Formula),
    Next(Formula),
    Finally(Formula),
    Globally(Formula),
    And(Box<[Formula]>),
    Or(Box<[Formula]>),
    Xor(Formula, Formula),
    Equiv(Formula, Formula),
    Implies(Formula, Formula),
    /// `l U r`: r eventually, l until then.
    Until(Formula, Formula),
    /// `l R r`: r until and including when l, or forever.
    Release(Formula, Formula),
    /// `l W r`: `l U r` or `G l`.
    WeakUntil(Formula, Formula),
    /// `l M r`: `l R r` and `F l`.
    StrongRelease(Formula, Formula),
}

#[derive(Clone, Debug, Default)]
pub struct Arena {
    nodes: Vec<Node>,
    flags: Vec<Flags>,
    sizes: Vec<u32>,
    index: HashMap<Node, Formula>,
    ap_names: Vec<String>,
    ap_index: HashMap<String, Ap>,
}

impl Arena {
    pub fn new() -> Arena {
        Arena::default()
    }

    pub fn node(&self, f: Formula) -> &Node {
        &self.nodes[f.index()]
    }

    pub fn flags(&self, f: Formula) -> Flags {
        self.flags[f.index()]
    }

    /// The most specific syntactic class (Spot's `%h` letter rule).
    pub fn class(&self, f: Formula) -> Class {
        self.flags(f).class()
    }

    /// Number of nodes of the formula as a tree (shared subterms counted each
    /// time), saturating at `u32::MAX`.
    pub fn tree_size(&self, f: Formula) -> u32 {
        self.sizes[f.index()]
    }

    /// Number of distinct nodes in the arena.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn ap_name(&self, ap: Ap) -> &str {
        &self.ap_names[ap.0 as usize]
    }

    /// All atomic propositions registered in the arena, in registration order.
    pub fn ap_names(&self) -> &[String] {
        &self.ap_names
    }

    /// The proposition called `name`, registering it if new.
    pub fn ap_id(&mut self, name: &str) -> Ap {
        if let Some(&a) = self.ap_index.get(name) {
            return a;
        }
        let a = Ap(self.ap_names.len() as u32);
        self.ap_names.push(name.to_string());
        self.ap_index.insert(name.to_string(), a);
        a
    }

    /// The atomic propositions of `f`, in order of first occurrence (left to right).
    pub fn aps_of(&self, f: Formula) -> Vec<Ap> {
        let mut seen = vec![false; self.nodes.len()];
        let mut out = Vec::new();
        let mut stack = vec![f];
        while let Some(g) = stack.pop() {
            if std::mem::replace(&mut seen[g.index()], true) {
                continue;
            }
            match self.node(g) {
                Node::Ap(a) => {
                    if !out.contains(a) {
                        out.push(*a);
                    }
                }
                n => {
                    let mut ch = children(n);
                    ch.reverse();
                    stack.extend(ch);
                }
            }
        }
        out
    }

    fn intern(&mut self, n: Node) -> Formula {
        if let Some(&f) = self.index.get(&n) {
            return f;
        }
        let flags = class::flags_of(&n, |c| self.flags[c.index()]);
        let size = children(&n)
            .iter()
            .fold(1u32, |acc, c| acc.saturating_add(self.sizes[c.index()]));
        let f = Formula(self.nodes.len() as u32);
        self.nodes.push(n.clone());
        self.flags.push(flags);
        self.sizes.push(size);
        self.index.insert(n, f);
        f
    }

    fn is_true(&self, f: Formula) -> bool {
        matches!(self.node(f), Node::True)
    }

    fn is_false(&self, f: Formula) -> bool {
        matches!(self.node(f), Node::False)
    }

    // ---- constructors -------------------------------------------------------

    pub fn tt(&mut self) -> Formula {
        self.intern(Node::True)
    }

    pub fn ff(&mut self) -> Formula {
        self.intern(Node::False)
    }

    pub fn constant(&mut self, b: bool) -> Formula {
        if b { self.tt() } else { self.ff() }
    }

    pub fn ap(&mut self, name: &str) -> Formula {
        let a = self.ap_id(name);
        self.intern(Node::Ap(a))
    }

    /// `!f`, with `!!f = f`, `!1 = 0`, `!0 = 1`.
    pub fn not(&mut self, f: Formula) -> Formula {
        match *self.node(f) {
            Node::True => self.ff(),
            Node::False => self.tt(),
            Node::Not(g) => g,
            _ => self.intern(Node::Not(f)),
        }
    }

    /// `X f`, with `X1 = 1` (`X0` is kept, as in Spot).
    pub fn next(&mut self, f: Formula) -> Formula {
        if self.is_true(f) {
            return f;
        }
        self.intern(Node::Next(f))
    }

    /// `X` applied `n` times.
    pub fn next_n(&mut self, mut f: Formula, n: u32) -> Formula {
        for _ in 0..n {
            f = self.next(f);
        }
        f
    }

    /// `F f`, with `FFf = Ff`, `F1 = 1`, `F0 = 0`.
    pub fn finally(&mut self, f: Formula) -> Formula {
        match self.node(f) {
            Node::True | Node::False | Node::Finally(_) => f,
            _ => self.intern(Node::Finally(f)),
        }
    }

    /// `G f`, with `GGf = Gf`, `G1 = 1`, `G0 = 0`.
    pub fn globally(&mut self, f: Formula) -> Formula {
        match self.node(f) {
            Node::True | Node::False | Node::Globally(_) => f,
            _ => self.intern(Node::Globally(f)),
        }
    }

    /// n-ary `&`: flattened, sorted, deduplicated, `1` dropped, `0` absorbing;
    /// `a & !a` is kept (as in Spot).
    pub fn and(&mut self, fs: impl IntoIterator<Item = Formula>) -> Formula {
        self.multop(fs, true)
    }

    /// n-ary `|`: flattened, sorted, deduplicated, `0` dropped, `1` absorbing.
    pub fn or(&mut self, fs: impl IntoIterator<Item = Formula>) -> Formula {
        self.multop(fs, false)
    }

    pub fn and2(&mut self, a: Formula, b: Formula) -> Formula {
        self.and([a, b])
    }

    pub fn or2(&mut self, a: Formula, b: Formula) -> Formula {
        self.or([a, b])
    }

    fn multop(&mut self, fs: impl IntoIterator<Item = Formula>, is_and: bool) -> Formula {
        let mut out = Vec::new();
        for f in fs {
            match self.node(f) {
                Node::True if is_and => {}
                Node::False if !is_and => {}
                Node::False if is_and => return f,
                Node::True if !is_and => return f,
                Node::And(ch) if is_and => out.extend_from_slice(ch),
                Node::Or(ch) if !is_and => out.extend_from_slice(ch),
                _ => out.push(f),
            }
        }
        out.sort_unstable();
        out.dedup();
        match out.len() {
            0 => self.constant(is_and),
            1 => out[0],
            _ if is_and => self.intern(Node::And(out.into_boxed_slice())),
            _ => self.intern(Node::Or(out.into_boxed_slice())),
        }
    }

    /// `a xor b`, with `1 xor f = !f`, `0 xor f = f`, `f xor f = 0`.
    pub fn xor(&mut self, a: Formula, b: Formula) -> Formula {
        let (a, b) = (a.min(b), a.max(b));
        if a == b {
            return self.ff();
        }
        for (c, o) in [(a, b), (b, a)] {
            if self.is_true(c) {
                return self.not(o);
            }
            if self.is_false(c) {
                return o;
            }
        }
        self.intern(Node::Xor(a, b))
    }

    /// `a <-> b`, with `0 <-> f = !f`, `1 <-> f = f`, `f <-> f = 1`.
    pub fn equiv(&mut self, a: Formula, b: Formula) -> Formula {
        let (a, b) = (a.min(b), a.max(b));
        if a == b {
            return self.tt();
        }
        for (c, o) in [(a, b), (b, a)] {
            if self.is_false(c) {
                return self.not(o);
            }
            if self.is_true(c) {
                return o;
            }
        }
        self.intern(Node::Equiv(a, b))
    }

    /// `a -> b`, with `1 -> f = f`, `0 -> f = 1`, `f -> 1 = 1`, `f -> 0 = !f`, `f -> f = 1`.
    pub fn implies(&mut self, a: Formula, b: Formula) -> Formula {
        if self.is_true(a) {
            return b;
        }
        if self.is_false(a) || self.is_true(b) || a == b {
            return self.tt();
        }
        if self.is_false(b) {
            return self.not(a);
        }
        self.intern(Node::Implies(a, b))
    }

    /// `a U b`, with `f U 1 = 1`, `f U 0 = 0`, `0 U f = f`, `f U f = f`.
    pub fn until(&mut self, a: Formula, b: Formula) -> Formula {
        if self.is_true(b) || self.is_false(b) || self.is_false(a) || a == b {
            return b;
        }
        self.intern(Node::Until(a, b))
    }

    /// `a W b`, with `f W 1 = 1`, `0 W f = f`, `1 W f = 1`, `f W f = f`.
    pub fn weak_until(&mut self, a: Formula, b: Formula) -> Formula {
        if self.is_true(b) || self.is_false(a) || a == b {
            return b;
        }
        if self.is_true(a) {
            return a;
        }
        self.intern(Node::WeakUntil(a, b))
    }

    /// `a R b`, with `f R 1 = 1`, `f R 0 = 0`, `1 R f = f`, `f R f = f`.
    pub fn release(&mut self, a: Formula, b: Formula) -> Formula {
        if self.is_true(b) || self.is_false(b) || self.is_true(a) || a == b {
            return b;
        }
        self.intern(Node::Release(a, b))
    }

    /// `a M b`, with `f M 0 = 0`, `1 M f = f`, `0 M f = 0`, `f M f = f`.
    pub fn strong_release(&mut self, a: Formula, b: Formula) -> Formula {
        if self.is_false(b) || self.is_true(a) || a == b {
            return b;
        }
        if self.is_false(a) {
            return a;
        }
        self.intern(Node::StrongRelease(a, b))
    }
}

/// Does `f` contain `X`, the one operator that can count steps? (Without
/// it the language is stutter-invariant: Peled & Wilke, IPL 1997.)
pub fn has_next(arena: &Arena, f: Formula) -> bool {
    let mut stack = vec![f];
    let mut seen = std::collections::HashSet::new();
    while let Some(g) = stack.pop() {
        if !seen.insert(g) {
            continue;
        }
        let node = arena.node(g);
        if matches!(node, Node::Next(_)) {
            return true;
        }
        stack.extend(children(node));
    }
    false
}

/// The direct children of a node, left to right.
pub fn children(n: &Node) -> Vec<Formula> {
    match n {
        Node::True | Node::False | Node::Ap(_) => Vec::new(),
        Node::Not(f) | Node::Next(f) | Node::Finally(f) | Node::Globally(f) => vec![*f],
        Node::And(ch) | Node::Or(ch) => ch.to_vec(),
        Node::Xor(a, b)
        | Node::Equiv(a, b)
        | Node::Implies(a, b)
        | Node::Until(a, b)
        | Node::Release(a, b)
        | Node::WeakUntil(a, b)
        | Node::StrongRelease(a, b) => vec![*a, *b],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_consing_gives_equal_handles() {
        let mut a = Arena::new();
        let p = a.ap("p");
        let q = a.ap("q");
        let f1 = a.and2(p, q);
        let f2 = a.and2(q, p);
        assert_eq!(f1, f2);
        let g = a.finally(f1);
        assert_eq!(a.finally(g), g);
    }

    #[test]
    fn trivial_identities() {
        let mut a = Arena::new();
        let p = a.ap("p");
        let t = a.tt();
        let f = a.ff();
        let np = a.not(p);
        assert_eq!(a.not(np), p);
        assert_eq!(a.next(t), t);
        assert_ne!(a.next(f), f);
        assert_eq!(a.and([p, t, p]), p);
        assert_eq!(a.and([p, f]), f);
        assert_eq!(a.or([p, t]), t);
        assert_eq!(a.xor(t, p), np);
        assert_eq!(a.xor(p, p), f);
        assert_eq!(a.equiv(p, f), np);
        assert_eq!(a.implies(p, f), np);
        assert_eq!(a.implies(p, p), t);
        assert_eq!(a.until(f, p), p);
        assert_eq!(a.until(p, t), t);
        assert_eq!(a.weak_until(t, p), t);
        assert_eq!(a.release(t, p), p);
        assert_eq!(a.strong_release(f, p), f);
        // `a & !a` is not simplified.
        let c = a.and2(p, np);
        assert!(matches!(a.node(c), Node::And(_)));
        // `1 U f` stays (it is not rewritten to `F f`).
        let u = a.until(t, p);
        assert!(matches!(a.node(u), Node::Until(..)));
    }

    #[test]
    fn and_flattens() {
        let mut a = Arena::new();
        let [p, q, r] = ["p", "q", "r"].map(|n| a.ap(n));
        let pq = a.and2(p, q);
        let all = a.and2(pq, r);
        assert!(matches!(a.node(all), Node::And(ch) if ch.len() == 3));
        assert_eq!(a.tree_size(all), 4);
    }

    #[test]
    fn aps_in_order_of_occurrence() {
        let mut a = Arena::new();
        let q = a.ap("q");
        let p = a.ap("p");
        let f = a.until(q, p);
        let g = a.finally(p);
        let h = a.and2(g, f);
        let names: Vec<&str> = a.aps_of(h).iter().map(|&x| a.ap_name(x)).collect();
        // F(p) was created after q U p, so it sorts second.
        assert_eq!(names, ["q", "p"]);
    }
}
