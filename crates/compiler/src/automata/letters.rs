//! Letters and sets of letters over an explicit alphabet.
//!
//! A [`Letter`] is a valuation of the atomic propositions: bit `i` is AP `i`.
//! With k propositions there are 2^k letters, numbered by their bit pattern, and a
//! [`LetterSet`] is a bit set over those numbers (a `bitvec`). The compiler caps
//! k at [`MAX_APS`], so a letter set has at most 2^16 bits.
//!
//! An [`Alphabet`] says which letters a translation reads: all 2^k
//! valuations (letter index = valuation), or a listed subset (the env's
//! feasible letters Σ_M × 2^AP_lo, issue 14), where letter index i stands for
//! valuation `listed[i]` and letter sets are bit sets over the indices. Every
//! stage after the tableau works on indices, so it runs unchanged on either.

use bitvec::prelude::*;

/// A valuation of the atomic propositions (bit `i` = AP `i`).
pub type Letter = u64;

/// Largest number of atomic propositions of an explicit alphabet.
pub const MAX_APS: usize = 16;

/// The letters a translation reads (see the module docs): index i is the
/// valuation `valuation(i)`. Cloning shares the list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Alphabet {
    aps: usize,
    listed: Option<std::sync::Arc<[Letter]>>,
}

impl Alphabet {
    /// Every valuation of `aps` propositions (at most [`MAX_APS`]).
    pub fn full(aps: usize) -> Alphabet {
        Alphabet { aps, listed: None }
    }

    /// The valuations `letters` of `aps` propositions, sorted and without
    /// duplicates (so that [`Self::index_of`] can search them); all of them
    /// is the full alphabet.
    pub fn listed(aps: usize, mut letters: Vec<Letter>) -> Alphabet {
        letters.sort_unstable();
        letters.dedup();
        if aps < 64 && letters.len() as u64 == 1u64 << aps {
            return Alphabet::full(aps);
        }
        Alphabet {
            aps,
            listed: Some(letters.into()),
        }
    }

    pub fn num_aps(&self) -> usize {
        self.aps
    }

    /// Whether every valuation is a letter (index = valuation).
    pub fn is_full(&self) -> bool {
        self.listed.is_none()
    }

    pub fn len(&self) -> usize {
        match &self.listed {
            Some(l) => l.len(),
            None => 1 << self.aps,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The valuation of letter index `i`.
    pub fn valuation(&self, i: usize) -> Letter {
        match &self.listed {
            Some(l) => l[i],
            None => i as Letter,
        }
    }

    /// The letter index of valuation `v`, if it is a letter.
    pub fn index_of(&self, v: Letter) -> Option<usize> {
        match &self.listed {
            Some(l) => l.binary_search(&v).ok(),
            None => ((v as usize) < 1 << self.aps).then_some(v as usize),
        }
    }

    /// The valuations of the letters, by index.
    pub fn valuations(&self) -> Vec<Letter> {
        (0..self.len()).map(|i| self.valuation(i)).collect()
    }

    /// The letters where AP `ap` is `positive`.
    pub fn literal(&self, ap: u32, positive: bool) -> LetterSet {
        match &self.listed {
            Some(l) => {
                let mut s = LetterSet::empty(l.len());
                for (i, &v) in l.iter().enumerate() {
                    if (v >> ap & 1 == 1) == positive {
                        s.insert(i as Letter);
                    }
                }
                s
            }
            None => LetterSet::literal(self.len(), ap, positive),
        }
    }
}

/// The letter-set operations the tableau needs, over explicit sets (an
/// [`Alphabet`], labels [`LetterSet`]) or BDDs
/// ([`crate::automata::symbolic::bdd::Manager`]).
pub trait LabelAlgebra {
    type Label: Clone + PartialEq;
    fn full(&mut self) -> Self::Label;
    /// The letters where proposition `ap` is `positive`.
    fn literal(&mut self, ap: u32, positive: bool) -> Self::Label;
    fn and(&mut self, a: &Self::Label, b: &Self::Label) -> Self::Label;
    fn or_assign(&mut self, a: &mut Self::Label, b: &Self::Label);
    fn is_empty(&self, a: &Self::Label) -> bool;
    fn is_subset(&mut self, a: &Self::Label, b: &Self::Label) -> bool;
    /// Bytes a label holds (the tableau's memory budget).
    fn label_bytes(&self) -> usize;
    /// `Some(size)` once the labels' shared store (a BDD manager's nodes)
    /// has outgrown its budget; explicit sets have none.
    fn over_budget(&self) -> Option<usize> {
        None
    }
}

impl LabelAlgebra for Alphabet {
    type Label = LetterSet;
    fn full(&mut self) -> LetterSet {
        LetterSet::full(self.len())
    }
    fn literal(&mut self, ap: u32, positive: bool) -> LetterSet {
        Alphabet::literal(self, ap, positive)
    }
    fn and(&mut self, a: &LetterSet, b: &LetterSet) -> LetterSet {
        a.and(b)
    }
    fn or_assign(&mut self, a: &mut LetterSet, b: &LetterSet) {
        a.or_assign(b)
    }
    fn is_empty(&self, a: &LetterSet) -> bool {
        a.is_empty()
    }
    fn is_subset(&mut self, a: &LetterSet, b: &LetterSet) -> bool {
        a.is_subset(b)
    }
    fn label_bytes(&self) -> usize {
        self.len().div_ceil(64) * 8
    }
}

/// Bit j of letter b within a 64-letter word, for j < 6: `PATTERNS[j]` has
/// bit b set iff bit j of b is (alternating runs of 2^j letters).
pub const PATTERNS: [u64; 6] = [
    0xaaaa_aaaa_aaaa_aaaa,
    0xcccc_cccc_cccc_cccc,
    0xf0f0_f0f0_f0f0_f0f0,
    0xff00_ff00_ff00_ff00,
    0xffff_0000_ffff_0000,
    0xffff_ffff_0000_0000,
];

/// A set of letters of an alphabet with `len` letters.
///
/// Equality, order and hashing go by machine words (bitvec hashes bit by
/// bit), so a set of 2^16 letters hashes as 1,024 words.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct LetterSet {
    bits: BitVec<u64, Lsb0>,
}

impl std::hash::Hash for LetterSet {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        self.bits.len().hash(state);
        self.words().hash(state);
    }
}

impl Ord for LetterSet {
    fn cmp(&self, o: &LetterSet) -> std::cmp::Ordering {
        (self.bits.len(), self.words()).cmp(&(o.bits.len(), o.words()))
    }
}

impl PartialOrd for LetterSet {
    fn partial_cmp(&self, o: &LetterSet) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl LetterSet {
    pub fn empty(len: usize) -> LetterSet {
        LetterSet {
            bits: bitvec![u64, Lsb0; 0; len],
        }
    }

    pub fn full(len: usize) -> LetterSet {
        let mut bits = bitvec![u64, Lsb0; 0; len];
        bits.fill(true);
        LetterSet { bits }
    }

    fn words_mut(&mut self) -> &mut [u64] {
        self.bits.as_raw_mut_slice()
    }

    /// Applies `f` word by word to `self` and `o` (same alphabet); `f` keeps
    /// the bits past the alphabet zero when it maps (0, 0) to 0 or is an
    /// and-not.
    fn zip_assign(&mut self, o: &LetterSet, f: impl Fn(u64, u64) -> u64) {
        for (a, &b) in self.words_mut().iter_mut().zip(o.words()) {
            *a = f(*a, b);
        }
    }

    /// The letters of `len` where `pred` holds.
    pub fn from_fn(len: usize, pred: impl Fn(Letter) -> bool) -> LetterSet {
        let mut s = LetterSet::empty(len);
        for l in 0..len {
            if pred(l as Letter) {
                s.bits.set(l, true);
            }
        }
        s
    }

    /// The letters where AP `ap` is `positive`, built a word at a time
    /// (with [`PATTERNS`]).
    pub fn literal(len: usize, ap: u32, positive: bool) -> LetterSet {
        // Within a word, letter b (0..64) has AP `ap` < 6 set iff bit `ap` of
        // b is; past 5, every letter of word w has it iff bit `ap - 6` of w is.
        let mut s = LetterSet::empty(len);
        for (w, word) in s.words_mut().iter_mut().enumerate() {
            let set = if ap < 6 {
                PATTERNS[ap as usize]
            } else if ap < 70 && (w >> (ap - 6)) & 1 == 1 {
                u64::MAX
            } else {
                0
            };
            *word = if positive { set } else { !set };
        }
        s.clear_tail();
        s
    }

    /// Zeroes the bits past the alphabet in the last word.
    fn clear_tail(&mut self) {
        let rem = self.bits.len() % 64;
        if rem != 0
            && let Some(last) = self.words_mut().last_mut()
        {
            *last &= (1u64 << rem) - 1;
        }
    }

    pub fn single(len: usize, letter: Letter) -> LetterSet {
        let mut s = LetterSet::empty(len);
        s.insert(letter);
        s
    }

    /// The set as machine words (bit `l % 64` of word `l / 64` is letter
    /// `l`). Invariant: the bits past the alphabet are zero (every
    /// constructor and operation keeps them so; `dead_bits_stay_zero`).
    pub fn words(&self) -> &[u64] {
        self.bits.as_raw_slice()
    }

    pub fn len_alphabet(&self) -> usize {
        self.bits.len()
    }

    pub fn insert(&mut self, l: Letter) {
        self.bits.set(l as usize, true);
    }

    pub fn contains(&self, l: Letter) -> bool {
        self.bits.get(l as usize).is_some_and(|b| *b)
    }

    pub fn is_empty(&self) -> bool {
        self.words().iter().all(|&w| w == 0)
    }

    pub fn is_full(&self) -> bool {
        self.count() == self.bits.len()
    }

    pub fn count(&self) -> usize {
        self.words().iter().map(|w| w.count_ones() as usize).sum()
    }

    pub fn and(&self, o: &LetterSet) -> LetterSet {
        let mut r = self.clone();
        r.zip_assign(o, |a, b| a & b);
        r
    }

    pub fn or(&self, o: &LetterSet) -> LetterSet {
        let mut r = self.clone();
        r.or_assign(o);
        r
    }

    pub fn minus(&self, o: &LetterSet) -> LetterSet {
        let mut r = self.clone();
        r.zip_assign(o, |a, b| a & !b);
        r
    }

    pub fn or_assign(&mut self, o: &LetterSet) {
        self.zip_assign(o, |a, b| a | b);
    }

    pub fn intersects(&self, o: &LetterSet) -> bool {
        self.bits
            .as_raw_slice()
            .iter()
            .zip(o.bits.as_raw_slice())
            .any(|(a, b)| a & b != 0)
    }

    pub fn is_subset(&self, o: &LetterSet) -> bool {
        self.bits
            .as_raw_slice()
            .iter()
            .zip(o.bits.as_raw_slice())
            .all(|(a, b)| a & !b == 0)
    }

    /// The letters in the set, increasing (a word at a time).
    pub fn iter(&self) -> impl Iterator<Item = Letter> + '_ {
        self.words().iter().enumerate().flat_map(|(w, &word)| {
            let mut rest = word;
            std::iter::from_fn(move || {
                (rest != 0).then(|| {
                    let b = rest.trailing_zeros() as u64;
                    rest &= rest - 1;
                    (w as u64) << 6 | b
                })
            })
        })
    }

    pub fn first(&self) -> Option<Letter> {
        self.words()
            .iter()
            .position(|&w| w != 0)
            .map(|w| (w as u64) << 6 | self.words()[w].trailing_zeros() as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_algebra() {
        let a = LetterSet::literal(8, 0, true);
        let b = LetterSet::literal(8, 1, true);
        let ab = a.and(&b);
        assert_eq!(ab.iter().collect::<Vec<_>>(), vec![3, 7]);
        assert!(ab.is_subset(&a));
        assert!(!a.is_subset(&ab));
        assert_eq!(a.or(&b).count(), 6);
        assert_eq!(a.minus(&b).iter().collect::<Vec<_>>(), vec![1, 5]);
        assert!(LetterSet::full(8).is_full());
        assert!(!a.intersects(&LetterSet::literal(8, 0, false)));
    }

    #[test]
    fn listed_alphabets_index_their_valuations() {
        // Letters {}, {a}, {b} of a and b (a and b exclusive).
        let s = Alphabet::listed(2, vec![2, 0, 1, 2]);
        assert_eq!(s.valuations(), [0, 1, 2]);
        assert_eq!(s.index_of(2), Some(2));
        assert_eq!(s.index_of(3), None);
        assert_eq!(s.literal(0, true).iter().collect::<Vec<_>>(), [1]);
        assert_eq!(s.literal(1, false).iter().collect::<Vec<_>>(), [0, 1]);
        assert_eq!(Alphabet::listed(2, vec![3, 1, 0, 2]), Alphabet::full(2));
        let f = Alphabet::full(2);
        assert_eq!(f.literal(0, true), LetterSet::literal(4, 0, true));
        assert_eq!(f.index_of(3), Some(3));
        assert_eq!(f.index_of(4), None);
    }

    #[test]
    fn word_operations_agree_with_bit_by_bit() {
        for len in [1usize, 5, 8, 64, 100, 256, 1 << 10] {
            let aps = len.next_power_of_two().trailing_zeros();
            for ap in 0..aps + 1 {
                for positive in [false, true] {
                    let s = LetterSet::literal(len, ap, positive);
                    let want: Vec<Letter> = (0..len as Letter)
                        .filter(|l| (l >> ap & 1 == 1) == positive)
                        .collect();
                    assert_eq!(s.iter().collect::<Vec<_>>(), want, "{len} {ap} {positive}");
                    assert_eq!(s.count(), want.len());
                    assert_eq!(s.first(), want.first().copied());
                    assert_eq!(s.is_empty(), want.is_empty());
                    assert_eq!(s.is_full(), want.len() == len);
                    let full = LetterSet::full(len);
                    let c = full.minus(&s);
                    assert_eq!(c.count(), len - want.len());
                    assert_eq!(c.or(&s), full);
                    assert!(c.and(&s).is_empty());
                }
            }
        }
    }

    #[test]
    fn dead_bits_stay_zero() {
        // 8 letters in one 64-bit word: the 56 bits above must stay zero, or
        // equal sets would hash and compare differently.
        let full = LetterSet::full(8);
        assert_eq!(full.words(), &[0xff]);
        let a = LetterSet::literal(8, 0, true);
        assert_eq!(a.words(), &[0xaa]);
        assert_eq!(full.minus(&a).words(), &[0x55]);
        assert_eq!(full.minus(&a).or(&a).words(), &[0xff]);
    }
}
