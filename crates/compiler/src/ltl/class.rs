//! Syntactic classes of the Manna–Pnueli hierarchy, by the rules of Černá and
//! Pelánek ("Relating hierarchy of temporal properties to model checking",
//! MFCS 2003), exactly as Spot computes them (`fnode::setup_props`).
//!
//! Each node gets five flags, S (safety), G (guarantee), O (obligation),
//! R (recurrence), P (persistence), bottom-up from its children. Invariants (by
//! induction on the rules): S ⇒ O, G ⇒ O, O ⇔ R ∧ P. The class letter is the most
//! specific: B (S and G), S, G, O, R, P, else T (reactivity). These are *syntactic*:
//! `GF a | FG a` is T here although its language is a recurrence property.

use super::{Formula, Node};

/// The five syntactic class flags of a formula.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Flags {
    pub safety: bool,
    pub guarantee: bool,
    pub obligation: bool,
    pub recurrence: bool,
    pub persistence: bool,
}

/// A class letter of the hierarchy, as Spot's `%h`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Class {
    /// Both safety and guarantee.
    Bottom,
    Safety,
    Guarantee,
    Obligation,
    Recurrence,
    Persistence,
    Reactivity,
}

impl Class {
    pub fn letter(self) -> char {
        match self {
            Class::Bottom => 'B',
            Class::Safety => 'S',
            Class::Guarantee => 'G',
            Class::Obligation => 'O',
            Class::Recurrence => 'R',
            Class::Persistence => 'P',
            Class::Reactivity => 'T',
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Class::Bottom => "safety and guarantee",
            Class::Safety => "safety",
            Class::Guarantee => "guarantee",
            Class::Obligation => "obligation",
            Class::Recurrence => "recurrence",
            Class::Persistence => "persistence",
            Class::Reactivity => "reactivity",
        }
    }
}

impl Flags {
    const ALL: Flags = Flags {
        safety: true,
        guarantee: true,
        obligation: true,
        recurrence: true,
        persistence: true,
    };

    const NONE: Flags = Flags {
        safety: false,
        guarantee: false,
        obligation: false,
        recurrence: false,
        persistence: false,
    };

    fn and(self, o: Flags) -> Flags {
        Flags {
            safety: self.safety && o.safety,
            guarantee: self.guarantee && o.guarantee,
            obligation: self.obligation && o.obligation,
            recurrence: self.recurrence && o.recurrence,
            persistence: self.persistence && o.persistence,
        }
    }

    /// The letters among S, G, O, R, P that hold, in that order (e.g. `"SORP"`).
    pub fn letters(self) -> String {
        [
            (self.safety, 'S'),
            (self.guarantee, 'G'),
            (self.obligation, 'O'),
            (self.recurrence, 'R'),
            (self.persistence, 'P'),
        ]
        .into_iter()
        .filter_map(|(b, c)| b.then_some(c))
        .collect()
    }

    /// The most specific class: B if S and G, else S, G, O, R, P, else T.
    pub fn class(self) -> Class {
        if self.safety && self.guarantee {
            Class::Bottom
        } else if self.safety {
            Class::Safety
        } else if self.guarantee {
            Class::Guarantee
        } else if self.obligation {
            Class::Obligation
        } else if self.recurrence {
            Class::Recurrence
        } else if self.persistence {
            Class::Persistence
        } else {
            Class::Reactivity
        }
    }
}

/// The flags of node `n`, given its children's flags through `of`.
pub(crate) fn flags_of(n: &Node, of: impl Fn(Formula) -> Flags) -> Flags {
    match *n {
        Node::True | Node::False | Node::Ap(_) => Flags::ALL,
        Node::Not(c) => {
            let c = of(c);
            Flags {
                safety: c.guarantee,
                guarantee: c.safety,
                obligation: c.obligation,
                recurrence: c.persistence,
                persistence: c.recurrence,
            }
        }
        Node::Next(c) => of(c),
        Node::Finally(c) => {
            let c = of(c);
            Flags {
                safety: false,
                guarantee: c.guarantee,
                obligation: c.guarantee,
                recurrence: c.guarantee,
                persistence: c.persistence,
            }
        }
        Node::Globally(c) => {
            let c = of(c);
            Flags {
                safety: c.safety,
                guarantee: false,
                obligation: c.safety,
                recurrence: c.recurrence,
                persistence: c.safety,
            }
        }
        Node::And(ref ch) | Node::Or(ref ch) => {
            ch.iter().fold(Flags::ALL, |acc, &c| acc.and(of(c)))
        }
        Node::Implies(l, r) => {
            let (l, r) = (of(l), of(r));
            Flags {
                safety: l.guarantee && r.safety,
                guarantee: l.safety && r.guarantee,
                obligation: l.obligation && r.obligation,
                recurrence: l.persistence && r.recurrence,
                persistence: l.recurrence && r.persistence,
            }
        }
        Node::Equiv(l, r) | Node::Xor(l, r) => {
            let (l, r) = (of(l), of(r));
            if l.obligation && r.obligation {
                let sg = l.safety && l.guarantee && r.safety && r.guarantee;
                Flags {
                    safety: sg,
                    guarantee: sg,
                    obligation: true,
                    recurrence: true,
                    persistence: true,
                }
            } else {
                Flags::NONE
            }
        }
        Node::Until(l, r) => {
            let (l, r) = (of(l), of(r));
            Flags {
                safety: false,
                guarantee: l.guarantee && r.guarantee,
                obligation: l.obligation && r.guarantee,
                recurrence: l.recurrence && r.guarantee,
                persistence: l.persistence && r.persistence,
            }
        }
        Node::WeakUntil(l, r) => {
            let (l, r) = (of(l), of(r));
            Flags {
                safety: l.safety && r.safety,
                guarantee: false,
                obligation: l.safety && r.obligation,
                recurrence: l.recurrence && r.recurrence,
                persistence: l.safety && r.persistence,
            }
        }
        Node::Release(l, r) => {
            let (l, r) = (of(l), of(r));
            Flags {
                safety: l.safety && r.safety,
                guarantee: false,
                obligation: l.obligation && r.safety,
                recurrence: l.recurrence && r.recurrence,
                persistence: l.persistence && r.safety,
            }
        }
        Node::StrongRelease(l, r) => {
            let (l, r) = (of(l), of(r));
            Flags {
                safety: false,
                guarantee: l.guarantee && r.guarantee,
                obligation: l.guarantee && r.obligation,
                recurrence: l.guarantee && r.recurrence,
                persistence: l.persistence && r.persistence,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::ltl::Arena;

    #[test]
    fn textbook_classes() {
        let mut a = Arena::new();
        let p = a.ap("p");
        let q = a.ap("q");
        let gp = a.globally(p);
        let fp = a.finally(p);
        let gfp = a.globally(fp);
        let fgp = a.finally(gp);
        let fq = a.finally(q);
        let obl = a.and2(gp, fq);
        let react = a.or2(gfp, fgp);
        assert_eq!(a.class(p).letter(), 'B');
        assert_eq!(a.class(gp).letter(), 'S');
        assert_eq!(a.class(fp).letter(), 'G');
        assert_eq!(a.class(obl).letter(), 'O');
        assert_eq!(a.class(gfp).letter(), 'R');
        assert_eq!(a.class(fgp).letter(), 'P');
        assert_eq!(a.class(react).letter(), 'T');
        assert_eq!(a.flags(obl).letters(), "ORP");
        assert_eq!(a.flags(p).letters(), "SGORP");
        assert_eq!(a.flags(react).letters(), "");
    }

    #[test]
    fn equivalence_of_obligations_is_obligation() {
        let mut a = Arena::new();
        let p = a.ap("p");
        let q = a.ap("q");
        let gp = a.globally(p);
        let e = a.equiv(gp, q);
        assert_eq!(a.class(e).letter(), 'O');
        let fp = a.finally(p);
        let gfp = a.globally(fp);
        let fq = a.finally(q);
        let gfq = a.globally(fq);
        let e2 = a.equiv(gfp, gfq);
        assert_eq!(a.class(e2).letter(), 'T');
    }
}
