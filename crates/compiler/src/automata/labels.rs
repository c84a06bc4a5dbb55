//! Edge labels: a set of letters written as a small Boolean formula.
//!
//! [`cover`] computes a sum of products covering exactly the set: the prime
//! implicants by Quine–McCluskey merging (each cube's partners looked up,
//! not searched for), then essential primes and a greedy cover of the rest.
//! Cost: O(m · k · log m) a merging round for m letters in the set and k
//! propositions, then O(m · p) for p primes. The printers give
//! HOA syntax (`0&!1 | 2`) or names (`a & !b | c`).

use super::letters::LetterSet;

/// A product term: the propositions in `care` must have the values in `value`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cube {
    pub care: u64,
    pub value: u64,
}

impl Cube {
    fn covers(self, letter: u64) -> bool {
        letter & self.care == self.value
    }
}

/// A minimal-ish sum of products for `set` over `k` propositions. Empty for the
/// empty set; one cube with `care == 0` for the full set.
pub fn cover(set: &LetterSet, k: usize) -> Vec<Cube> {
    let full = if k == 64 { u64::MAX } else { (1u64 << k) - 1 };
    let minterms: Vec<u64> = set.iter().collect();
    if minterms.is_empty() {
        return Vec::new();
    }
    if set.is_full() {
        return vec![Cube { care: 0, value: 0 }];
    }
    // A set that is exactly one cube (the bits all its letters share, and
    // as many letters as that cube has) is its own cover: the only prime,
    // so the one Quine–McCluskey would choose, found in O(m).
    let and = minterms.iter().fold(full, |acc, &m| acc & m);
    let or = minterms.iter().fold(0, |acc, &m| acc | m);
    let care = full & !(and ^ or);
    let free = k as u32 - care.count_ones();
    if free < 64 && minterms.len() as u64 == 1u64 << free {
        return vec![Cube {
            care,
            value: and & care,
        }];
    }
    // Prime implicants by repeated merging of cubes that differ in one cared bit.
    let mut current: Vec<Cube> = minterms
        .iter()
        .map(|&m| Cube {
            care: full,
            value: m,
        })
        .collect();
    let mut primes: Vec<Cube> = Vec::new();
    while !current.is_empty() {
        current.sort_unstable();
        current.dedup();
        let mut merged = vec![false; current.len()];
        let mut next: Vec<Cube> = Vec::new();
        // Partners differ in one cared bit: look each one up (current is
        // sorted) instead of comparing all pairs, O(m · k · log m) a round.
        for i in 0..current.len() {
            let a = current[i];
            let mut bits = a.care;
            while bits != 0 {
                let bit = bits & bits.wrapping_neg();
                bits &= bits - 1;
                if a.value & bit != 0 {
                    continue; // each pair once, from its member with the bit clear
                }
                let b = Cube {
                    care: a.care,
                    value: a.value | bit,
                };
                if let Ok(j) = current.binary_search(&b) {
                    merged[i] = true;
                    merged[j] = true;
                    next.push(Cube {
                        care: a.care & !bit,
                        value: a.value & !bit,
                    });
                }
            }
        }
        for (i, c) in current.iter().enumerate() {
            if !merged[i] {
                primes.push(*c);
            }
        }
        current = next;
    }
    primes.sort_unstable();
    primes.dedup();
    // Essential primes, then greedy.
    let mut chosen: Vec<Cube> = Vec::new();
    let mut uncovered: Vec<u64> = minterms.clone();
    for &m in &minterms {
        let covering: Vec<&Cube> = primes.iter().filter(|p| p.covers(m)).collect();
        if covering.len() == 1 && !chosen.contains(covering[0]) {
            chosen.push(*covering[0]);
        }
    }
    uncovered.retain(|&m| !chosen.iter().any(|c| c.covers(m)));
    while !uncovered.is_empty() {
        let best = primes
            .iter()
            .filter(|p| !chosen.contains(p))
            .max_by_key(|p| {
                (
                    uncovered.iter().filter(|&&m| p.covers(m)).count(),
                    std::cmp::Reverse(p.care.count_ones()),
                    std::cmp::Reverse(**p),
                )
            })
            .copied();
        let Some(b) = best else { break };
        chosen.push(b);
        uncovered.retain(|&m| !b.covers(m));
    }
    chosen.sort_by_key(|c| (c.care.count_ones(), c.care, c.value));
    chosen
}

fn write_cube(c: Cube, k: usize, lit: &dyn Fn(usize, bool) -> String, and: &str) -> String {
    let parts: Vec<String> = (0..k)
        .filter(|&i| c.care >> i & 1 == 1)
        .map(|i| lit(i, c.value >> i & 1 == 1))
        .collect();
    parts.join(and)
}

/// HOA label syntax over AP indices: `t`, `f`, `0&!1`, `0 | !1&2`. Written
/// into one string (an automaton with 2^n states prints 3^n labels).
pub fn letters_to_hoa(set: &LetterSet, k: usize) -> String {
    use std::fmt::Write as _;
    let cubes = cover(set, k);
    if cubes.is_empty() {
        return "f".into();
    }
    if cubes.len() == 1 && cubes[0].care == 0 {
        return "t".into();
    }
    let mut out = String::new();
    let several = cubes.len() > 1;
    for (j, c) in cubes.iter().enumerate() {
        if j > 0 {
            out.push_str(" | ");
        }
        let paren = several && c.care.count_ones() > 1;
        if paren {
            out.push('(');
        }
        let mut first = true;
        for i in (0..k).filter(|&i| c.care >> i & 1 == 1) {
            if !first {
                out.push('&');
            }
            first = false;
            if c.value >> i & 1 == 0 {
                out.push('!');
            }
            let _ = write!(out, "{i}");
        }
        if paren {
            out.push(')');
        }
    }
    out
}

/// A readable label over names: `true`, `false`, `a & !b`, `a | !b & c`.
pub fn letters_to_formula(set: &LetterSet, names: &[String]) -> String {
    let k = names.len();
    let cubes = cover(set, k);
    if cubes.is_empty() {
        return "false".into();
    }
    if cubes.len() == 1 && cubes[0].care == 0 {
        return "true".into();
    }
    let lit = |i: usize, pos: bool| {
        let n = crate::ltl::print::atom_name(&names[i]);
        if pos { n } else { format!("!{n}") }
    };
    let terms: Vec<String> = cubes
        .iter()
        .map(|&c| write_cube(c, k, &lit, " & "))
        .collect();
    terms.join(" | ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn covered(cubes: &[Cube], k: usize) -> LetterSet {
        LetterSet::from_fn(1 << k, |l| cubes.iter().any(|c| c.covers(l)))
    }

    #[test]
    fn covers_exactly() {
        for k in 1..=4 {
            let n = 1usize << k;
            // Every subset for k ≤ 3, a sample for k = 4.
            let limit = if k <= 3 { 1u64 << n } else { 5000 };
            for bits in 0..limit {
                let bits = if k == 4 {
                    bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 48
                } else {
                    bits
                };
                let set = LetterSet::from_fn(n, |l| bits >> l & 1 == 1);
                let c = cover(&set, k);
                assert_eq!(covered(&c, k), set, "k={k} bits={bits:b}");
            }
        }
    }

    #[test]
    fn readable_labels() {
        let names: Vec<String> = ["a", "b"].map(String::from).to_vec();
        let a = LetterSet::literal(4, 0, true);
        assert_eq!(letters_to_formula(&a, &names), "a");
        assert_eq!(letters_to_hoa(&a, 2), "0");
        let anb = a.and(&LetterSet::literal(4, 1, false));
        assert_eq!(letters_to_hoa(&anb, 2), "0&!1");
        assert_eq!(letters_to_formula(&LetterSet::full(4), &names), "true");
        let xor = LetterSet::from_fn(4, |l| l == 1 || l == 2);
        assert_eq!(letters_to_hoa(&xor, 2), "(0&!1) | (!0&1)");
    }
}
