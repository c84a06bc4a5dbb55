//! Deterministic parity automata (DPA) with colors on transitions, min-parity
//! with odd colors accepting (Spot's `parity min odd`): a run accepts iff the
//! least color it sees infinitely often is odd.
//!
//! Invariants: complete (every state has a successor on every letter); every
//! transition has an explicit color.
//!
//! Files: [`determinize`] builds one from a transition-based Büchi automaton
//! (Safra–Piterman trees, Redziejowski's variant); [`buchi_type`] decides whether
//! its language is DBA-recognizable (Krishnan, Puri & Brayton) and extracts the
//! DBA or a witness that none exists. This file has bisimulation reduction.

pub mod buchi_type;
pub mod determinize;

use rustc_hash::FxHashMap as HashMap;

use super::letters::Letter;

#[derive(Clone, Debug)]
pub struct Dpa {
    pub letters: Vec<Letter>,
    pub init: u32,
    pub next: Vec<u32>,
    pub color: Vec<u32>,
}

impl Dpa {
    pub fn num_letters(&self) -> usize {
        self.letters.len()
    }

    pub fn num_states(&self) -> usize {
        self.next.len() / self.letters.len().max(1)
    }

    /// The quotient by the coarsest bisimulation that respects colors (merges
    /// states with the same colored behaviour); unreachable states removed.
    pub fn reduce(&self) -> Dpa {
        let l = self.num_letters();
        let n = self.num_states();
        let reach = super::graph::reachable(n, [self.init], |q| {
            (0..l)
                .map(move |i| self.next[q as usize * l + i])
                .collect::<Vec<_>>()
        });
        // Refine: signature = (class, [(color, class of successor)]).
        let live: Vec<usize> = (0..n).filter(|&q| reach[q]).collect();
        let (class, count) = super::graph::refine_partition(n, &live, |class, q| {
            let mut sig = vec![class[q]];
            for i in 0..l {
                sig.push(self.color[q * l + i]);
                sig.push(class[self.next[q * l + i] as usize]);
            }
            sig
        });
        let mut next = vec![0u32; count * l];
        let mut color = vec![0u32; count * l];
        for q in 0..n {
            if !reach[q] {
                continue;
            }
            let c = class[q] as usize;
            for i in 0..l {
                next[c * l + i] = class[self.next[q * l + i] as usize];
                color[c * l + i] = self.color[q * l + i];
            }
        }
        Dpa {
            letters: self.letters.clone(),
            init: class[self.init as usize],
            next,
            color,
        }
    }
}

impl Dpa {
    /// Does the DPA accept `prefix · cycle^ω`? (A test oracle.)
    pub fn accepts_lasso(&self, prefix: &[Letter], cycle: &[Letter]) -> bool {
        let l = self.num_letters();
        let idx = |a: Letter| {
            self.letters
                .binary_search(&a)
                .expect("letter of the alphabet")
        };
        let mut q = self.init as usize;
        for &a in prefix {
            q = self.next[q * l + idx(a)] as usize;
        }
        let mut seen: HashMap<usize, usize> = HashMap::default();
        let mut mins: Vec<u32> = Vec::new();
        loop {
            if let Some(&r) = seen.get(&q) {
                return mins[r..].iter().min().is_some_and(|c| c % 2 == 1);
            }
            seen.insert(q, mins.len());
            let mut m = u32::MAX;
            for &a in cycle {
                let t = q * l + idx(a);
                m = m.min(self.color[t]);
                q = self.next[t] as usize;
            }
            mins.push(m);
        }
    }
}

impl Dpa {
    /// A readable dump: per state, its successor and color on each letter.
    pub fn dump(&self, ap_names: &[String]) -> String {
        use super::labels::letters_to_formula;
        use super::letters::LetterSet;
        let l = self.num_letters();
        let n_letters = 1usize << ap_names.len();
        let mut s = format!(
            "DPA (parity min odd): {} states, init {}\n",
            self.num_states(),
            self.init
        );
        for q in 0..self.num_states() {
            s.push_str(&format!("  {q}\n"));
            let mut groups: Vec<((u32, u32), LetterSet)> = Vec::new();
            for i in 0..l {
                let key = (self.next[q * l + i], self.color[q * l + i]);
                match groups.iter_mut().find(|(k, _)| *k == key) {
                    Some((_, set)) => set.insert(self.letters[i]),
                    None => groups.push((key, LetterSet::single(n_letters, self.letters[i]))),
                }
            }
            for ((d, c), set) in groups {
                s.push_str(&format!(
                    "    -> {d} on {} color {c}\n",
                    letters_to_formula(&set, ap_names)
                ));
            }
        }
        s
    }
}
