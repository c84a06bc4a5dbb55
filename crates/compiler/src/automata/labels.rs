//! Edge labels: a set of letters written as a small Boolean formula.
//!
//! [`cover`] computes a sum of products covering exactly the set: the prime
//! implicants by recursive Shannon expansion over the truth table (one
//! cofactor pair per proposition, stopping at constant, equal or nested
//! halves), then essential primes and a greedy cover of the rest. Cost: at
//! most three cofactor calls per level, each O(2^k / 64) words, and O(p²) to
//! filter p primes, then O(m · p) for the m letters of the set; Quine–McCluskey's
//! merging, which this replaced, listed every implicant (3^(k−1) under the
//! label `!x` alone). The printers give HOA syntax (`0&!1 | 2`) or names
//! (`a & !b | c`).

use super::letters::{Letter, LetterSet};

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

    /// Does this cube contain `p` (every letter of p is one of its)?
    fn contains(self, p: Cube) -> bool {
        self.care & !p.care == 0 && p.value & self.care == self.value
    }
}

/// A minimal-ish sum of products for `set` over `k` propositions. Empty for the
/// empty set; one cube with `care == 0` for the full set.
pub fn cover(set: &LetterSet, k: usize) -> Vec<Cube> {
    let full = if k == 64 { u64::MAX } else { (1u64 << k) - 1 };
    let Some((and, or, count)) = and_or_count(set.words()) else {
        return Vec::new();
    };
    if count == set.len_alphabet() {
        return vec![Cube { care: 0, value: 0 }];
    }
    // A set that is exactly one cube (the bits all its letters share, and
    // as many letters as that cube has) is its own cover: the only prime,
    // so the one Quine–McCluskey would choose, found in O(|Σ| / 64).
    let care = full & !(and ^ or);
    let free = k as u32 - care.count_ones();
    if free < 64 && count as u64 == 1u64 << free {
        return vec![Cube {
            care,
            value: and & care,
        }];
    }
    let minterms: Vec<u64> = set.iter().collect();
    // The prime implicants, sorted (the order the choice below relies on).
    let mut primes = prime_implicants(set.words(), k as u32);
    primes.sort_unstable();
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

/// The bitwise and and or of the letters of a set given as words (bit `b`
/// of word `w` is letter 64·w + b), and their number; `None` for the empty
/// set. A word at a time: a letter's bits above 5 are its word's index, and
/// its bit j < 6 is set iff it lies in the j-th pattern of alternating runs.
fn and_or_count(words: &[u64]) -> Option<(u64, u64, usize)> {
    use crate::automata::letters::PATTERNS;
    let (mut and, mut or, mut count) = (u64::MAX, 0u64, 0usize);
    for (w, &x) in words.iter().enumerate() {
        if x == 0 {
            continue;
        }
        count += x.count_ones() as usize;
        let (mut lo_and, mut lo_or) = (0u64, 0u64);
        for (j, &pat) in PATTERNS.iter().enumerate() {
            if x & !pat == 0 {
                lo_and |= 1 << j;
            }
            if x & pat != 0 {
                lo_or |= 1 << j;
            }
        }
        and &= (w as u64) << 6 | lo_and;
        or |= (w as u64) << 6 | lo_or;
    }
    (count > 0).then_some((and, or, count))
}

/// The prime implicants of the function whose truth table is `f` (bit `l`
/// of the words is letter `l`; 2^`m` letters over propositions 0..m), by
/// Shannon expansion on the highest proposition x: the primes of f are those
/// of f|x=0 ∧ f|x=1 (x does not occur), and !x·p for each prime p of f|x=0
/// that is not an implicant of f|x=1 (no prime of the conjunction contains
/// it), and x·p likewise (the recursive prime generation of Brayton et al.,
/// *Logic Minimization Algorithms for VLSI Synthesis*, 1984). The same set
/// as Quine–McCluskey's merging, which enumerates every implicant (3^k of
/// them under a k-dimensional cube) where this visits cofactors, and stops
/// at constant ones, equal halves and halves contained in one another.
fn prime_implicants(f: &[u64], m: u32) -> Vec<Cube> {
    // A letter set's bits past its alphabet are zero (`LetterSet::words`).
    if m <= 6 {
        return primes_in_word(f[0], m);
    }
    let words = 1usize << (m - 6);
    debug_assert_eq!(f.len(), words, "a truth table of 2^m bits");
    if f.iter().all(|&w| w == 0) {
        return Vec::new();
    }
    if f.iter().all(|&w| w == u64::MAX) {
        return vec![Cube { care: 0, value: 0 }];
    }
    let (f0, f1) = f.split_at(words / 2);
    let both: Vec<u64> = f0.iter().zip(f1).map(|(a, b)| a & b).collect();
    combine(
        m - 1,
        f0 == f1,
        both == f0,
        both == f1,
        || prime_implicants(f0, m - 1),
        || prime_implicants(f1, m - 1),
        || prime_implicants(&both, m - 1),
    )
}

/// [`prime_implicants`] of a truth table of 2^`m` ≤ 64 bits.
fn primes_in_word(f: u64, m: u32) -> Vec<Cube> {
    if f == 0 {
        return Vec::new();
    }
    let full = if m == 6 {
        u64::MAX
    } else {
        (1u64 << (1u32 << m)) - 1
    };
    if f == full {
        return vec![Cube { care: 0, value: 0 }];
    }
    let half = 1u32 << (m - 1);
    let low = (1u64 << half) - 1;
    let (f0, f1) = (f & low, f >> half & low);
    let both = f0 & f1;
    combine(
        m - 1,
        f0 == f1,
        both == f0,
        both == f1,
        || primes_in_word(f0, m - 1),
        || primes_in_word(f1, m - 1),
        || primes_in_word(both, m - 1),
    )
}

/// The primes of f from those of its cofactors on proposition `x` (see
/// [`prime_implicants`]); `same`: f|x=0 = f|x=1, `low_in_high`: f|x=0 ⊆
/// f|x=1, `high_in_low`: the converse. Each cofactor's primes are computed
/// only when needed.
fn combine(
    x: u32,
    same: bool,
    low_in_high: bool,
    high_in_low: bool,
    low: impl FnOnce() -> Vec<Cube>,
    high: impl FnOnce() -> Vec<Cube>,
    both: impl FnOnce() -> Vec<Cube>,
) -> Vec<Cube> {
    let bit = 1u64 << x;
    if same {
        return low();
    }
    if low_in_high {
        // f|x=0 ∧ f|x=1 = f|x=0: no !x·p is prime.
        let mut out = low();
        let ext = with_literal(high(), bit, bit, &out);
        out.extend(ext);
        out
    } else if high_in_low {
        let mut out = high();
        let ext = with_literal(low(), bit, 0, &out);
        out.extend(ext);
        out
    } else {
        let mut out = both();
        let (e0, e1) = (
            with_literal(low(), bit, 0, &out),
            with_literal(high(), bit, bit, &out),
        );
        out.extend(e0);
        out.extend(e1);
        out
    }
}

/// The cubes of `ps` that are not implicants of g (given g's primes: p is
/// one iff a prime of g contains it), each with the literal `bit` = `value`.
fn with_literal(ps: Vec<Cube>, bit: u64, value: u64, g: &[Cube]) -> Vec<Cube> {
    ps.into_iter()
        .filter(|&p| !g.iter().any(|q| q.contains(p)))
        .map(|p| Cube {
            care: p.care | bit,
            value: p.value | value,
        })
        .collect()
}

fn write_cube(c: Cube, k: usize, lit: &dyn Fn(usize, bool) -> String, and: &str) -> String {
    let parts: Vec<String> = (0..k)
        .filter(|&i| c.care >> i & 1 == 1)
        .map(|i| lit(i, c.value >> i & 1 == 1))
        .collect();
    parts.join(and)
}

/// HOA label syntax over AP indices: `t`, `f`, `0&!1`, `0 | !1&2`.
pub fn letters_to_hoa(set: &LetterSet, k: usize) -> String {
    let mut out = String::new();
    push_hoa_label(&mut out, set, k);
    out
}

/// [`letters_to_hoa`] appended to `out` (an automaton with 2^n states
/// prints 3^n labels: no string per label, no formatting machinery).
pub fn push_hoa_label(out: &mut String, set: &LetterSet, k: usize) {
    push_hoa_cubes(out, &cover(set, k));
}

/// A sum of products in HOA label syntax, appended to `out`.
pub fn push_hoa_cubes(out: &mut String, cubes: &[Cube]) {
    if cubes.is_empty() {
        out.push('f');
        return;
    }
    if cubes.len() == 1 && cubes[0].care == 0 {
        out.push('t');
        return;
    }
    let several = cubes.len() > 1;
    for (j, c) in cubes.iter().enumerate() {
        if j > 0 {
            out.push_str(" | ");
        }
        let paren = several && c.care.count_ones() > 1;
        if paren {
            out.push('(');
        }
        let mut care = c.care;
        let mut first = true;
        while care != 0 {
            let i = care.trailing_zeros();
            care &= care - 1;
            if !first {
                out.push('&');
            }
            first = false;
            if c.value >> i & 1 == 0 {
                out.push('!');
            }
            push_index(out, i);
        }
        if paren {
            out.push(')');
        }
    }
}

/// Appends `i` < 100 in decimal.
fn push_index(out: &mut String, i: u32) {
    debug_assert!(i < 100, "propositions are fewer than 64");
    if i >= 10 {
        out.push(char::from(b'0' + (i / 10) as u8));
    }
    out.push(char::from(b'0' + (i % 10) as u8));
}

/// A readable label over names: `true`, `false`, `a & !b`, `a | !b & c`.
pub fn letters_to_formula(set: &LetterSet, names: &[String]) -> String {
    cubes_to_formula(&cover(set, names.len()), names)
}

/// A readable label of the valuations `letters` over `names`, built with no
/// table of 2^|names| letters: one full cube per valuation, for the automaton
/// of a translation over a listed alphabet, whose propositions may be more
/// than a table can hold. Exact over every valuation.
pub fn valuations_to_formula(letters: &[Letter], names: &[String]) -> String {
    let k = names.len();
    let care = if k >= 64 { u64::MAX } else { (1u64 << k) - 1 };
    let cubes: Vec<Cube> = letters.iter().map(|&value| Cube { care, value }).collect();
    cubes_to_formula(&cubes, names)
}

/// The disjunction of `cubes` over `names`, readable.
pub fn cubes_to_formula(cubes: &[Cube], names: &[String]) -> String {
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
        .map(|&c| write_cube(c, names.len(), &lit, " & "))
        .collect();
    terms.join(" | ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valuations_label_exactly_their_letters() {
        let names: Vec<String> = ["a", "b"].iter().map(|s| s.to_string()).collect();
        assert_eq!(valuations_to_formula(&[1, 2], &names), "a & !b | !a & b");
        assert_eq!(valuations_to_formula(&[], &names), "false");
    }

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
    fn word_and_or_count_match_the_letters() {
        let mut rng = hint2_contract::rng::Rng::new(0x9e37_79b9_7f4a_7c15);
        for k in 0..=10usize {
            for round in 0..40 {
                let a = rng.next_u64();
                // Sparse sets (one to a few letters) and dense ones.
                let set = LetterSet::from_fn(1 << k, |l| {
                    let h = (l ^ a).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 58;
                    if round % 2 == 0 { h == 7 } else { h & 1 == 1 }
                });
                let letters: Vec<u64> = set.iter().collect();
                let want = (!letters.is_empty()).then(|| {
                    (
                        letters.iter().fold(u64::MAX, |x, &l| x & l),
                        letters.iter().fold(0, |x, &l| x | l),
                        letters.len(),
                    )
                });
                assert_eq!(and_or_count(set.words()), want, "k={k} round={round}");
            }
        }
    }

    /// The prime implicants by brute force: every cube (3^k of them) that
    /// lies inside the set and is contained in no larger such cube.
    fn primes_by_brute_force(set: &LetterSet, k: usize) -> Vec<Cube> {
        let inside = |c: &Cube| (0..1u64 << k).all(|l| !c.covers(l) || set.contains(l));
        let mut implicants = Vec::new();
        for code in 0..3u64.pow(k as u32) {
            let (mut care, mut value, mut r) = (0, 0, code);
            for i in 0..k {
                match r % 3 {
                    0 => {}
                    1 => care |= 1 << i,
                    _ => {
                        care |= 1 << i;
                        value |= 1 << i;
                    }
                }
                r /= 3;
            }
            let c = Cube { care, value };
            if inside(&c) {
                implicants.push(c);
            }
        }
        let mut primes: Vec<Cube> = implicants
            .iter()
            .filter(|&&p| !implicants.iter().any(|&q| q != p && q.contains(p)))
            .copied()
            .collect();
        primes.sort_unstable();
        primes
    }

    #[test]
    fn prime_implicants_match_brute_force() {
        let mut rng = hint2_contract::rng::Rng::new(0x2545_f491_4f6c_dd1d);
        for k in 0..=8usize {
            for round in 0..60 {
                let a = rng.next_u64();
                let b = a.rotate_left(29);
                // Dense, sparse and structured sets: random bits, their
                // conjunction, and unions of a few literals' sets.
                let set = LetterSet::from_fn(1 << k, |l| {
                    let h = (l ^ a).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 58;
                    match round % 3 {
                        0 => h & 1 == 1,
                        1 => h & 3 == 3,
                        _ => {
                            (l & a & 0xff) != 0
                                || (!l & b & 0xff & ((1 << k) - 1)) == (b & 0xff & ((1 << k) - 1))
                        }
                    }
                });
                let mut ours = prime_implicants(set.words(), k as u32);
                ours.sort_unstable();
                assert_eq!(ours, primes_by_brute_force(&set, k), "k={k} round={round}");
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
