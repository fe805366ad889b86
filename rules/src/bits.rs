//! A minimal fixed-length bitset.

/// A fixed-length set of bits.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct Bits {
    words: Vec<u64>,
    len: usize,
}

impl Bits {
    /// `len` zero bits.
    pub fn zeros(len: usize) -> Bits {
        Bits {
            words: vec![0; len.div_ceil(64)],
            len,
        }
    }
    /// Number of bits.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Is the set of length 0?
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Bit `i`.
    #[inline]
    pub fn get(&self, i: usize) -> bool {
        self.words[i / 64] >> (i % 64) & 1 == 1
    }
    /// Set bit `i` to `v`.
    #[inline]
    pub fn set(&mut self, i: usize, v: bool) {
        let w = &mut self.words[i / 64];
        if v {
            *w |= 1 << (i % 64);
        } else {
            *w &= !(1 << (i % 64));
        }
    }
    /// Number of set bits.
    pub fn count(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }
    /// Is no bit set?
    pub fn none(&self) -> bool {
        self.words.iter().all(|&w| w == 0)
    }
    /// Is every bit of `self` also set in `other`?
    pub fn is_subset(&self, other: &Bits) -> bool {
        self.words
            .iter()
            .zip(&other.words)
            .all(|(a, b)| a & !b == 0)
    }
    /// Number of bits set in both (`self.and(other).count()` without
    /// building the intersection).
    pub fn and_count(&self, other: &Bits) -> usize {
        self.words
            .iter()
            .zip(&other.words)
            .map(|(a, b)| (a & b).count_ones() as usize)
            .sum()
    }
    /// Bitwise and.
    pub fn and(&self, other: &Bits) -> Bits {
        Bits {
            words: self
                .words
                .iter()
                .zip(&other.words)
                .map(|(a, b)| a & b)
                .collect(),
            len: self.len,
        }
    }
    /// The complement (bits past `len` stay clear).
    pub fn not(&self) -> Bits {
        let mut words: Vec<u64> = self.words.iter().map(|w| !w).collect();
        if let Some(last) = words.last_mut()
            && !self.len.is_multiple_of(64)
        {
            *last &= (1u64 << (self.len % 64)) - 1;
        }
        Bits {
            words,
            len: self.len,
        }
    }
    /// Indices of set bits.
    pub fn ones(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(k, &w)| {
            let mut w = w;
            std::iter::from_fn(move || {
                if w == 0 {
                    None
                } else {
                    let t = w.trailing_zeros() as usize;
                    w &= w - 1;
                    Some(k * 64 + t)
                }
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::Bits;

    #[test]
    fn complement_keeps_the_bits_past_len_clear() {
        for len in [1, 63, 64, 65, 130] {
            let mut b = Bits::zeros(len);
            b.set(0, true);
            b.set(len - 1, true);
            let n = b.not();
            assert_eq!(n.len(), len);
            assert_eq!(n.count(), len - b.count());
            assert!(!n.get(0) && !n.get(len - 1));
            assert!(n.and(&b).none());
            assert_eq!(n.and_count(&b), 0);
            assert_eq!(b.and_count(&b), b.count());
            assert_eq!(n.not(), b);
        }
    }
}
