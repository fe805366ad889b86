//! A fast 128-bit fingerprint hasher for cache keys (rules, outcome
//! samples). Two 64-bit lanes, each a multiply-fold chain with its own
//! constants over the input words, finished with a strong avalanche: not
//! for adversarial input, but far cheaper than two SipHash passes.

use std::hash::{Hash, Hasher};

const K1: u64 = 0x9E37_79B9_7F4A_7C15;
const K2: u64 = 0xC2B2_AE3D_27D4_EB4F;
const K3: u64 = 0x1656_67B1_9E37_79F9;
const K4: u64 = 0xD6E8_FEB8_6659_FD93;

#[inline]
fn fold(x: u64, k: u64) -> u64 {
    let r = (x as u128).wrapping_mul(k as u128);
    (r as u64) ^ ((r >> 64) as u64)
}

#[inline]
fn avalanche(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The two-lane hasher; [`Hasher::finish`] gives the first lane,
/// [`Fingerprinter::finish128`] both.
#[derive(Clone, Debug)]
pub struct Fingerprinter {
    a: u64,
    b: u64,
    n: u64,
}

impl Default for Fingerprinter {
    fn default() -> Self {
        Fingerprinter { a: K3, b: K4, n: 0 }
    }
}

impl Fingerprinter {
    #[inline]
    fn word(&mut self, x: u64) {
        self.n = self.n.wrapping_add(1);
        self.a = fold(self.a ^ x, K1).rotate_left(23);
        self.b = fold(self.b ^ x.rotate_left(32) ^ self.n, K2).rotate_left(31);
    }

    /// Both lanes.
    pub fn finish128(&self) -> u128 {
        let a = avalanche(self.a ^ fold(self.n, K2));
        let b = avalanche(self.b.wrapping_add(fold(self.n ^ K3, K1)));
        ((a as u128) << 64) | b as u128
    }

    /// The 128-bit fingerprint of a value.
    pub fn of<T: Hash + ?Sized>(x: &T) -> u128 {
        let mut h = Fingerprinter::default();
        x.hash(&mut h);
        h.finish128()
    }
}

impl Hasher for Fingerprinter {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut it = bytes.chunks_exact(8);
        for c in &mut it {
            self.word(u64::from_le_bytes(c.try_into().expect("8 bytes")));
        }
        let r = it.remainder();
        if !r.is_empty() {
            let mut buf = [0u8; 8];
            buf[..r.len()].copy_from_slice(r);
            self.word(u64::from_le_bytes(buf) ^ ((r.len() as u64) << 59));
        }
    }
    #[inline]
    fn write_u8(&mut self, x: u8) {
        self.word(x as u64 | 0x0100_0000_0000_0000);
    }
    #[inline]
    fn write_u16(&mut self, x: u16) {
        self.word(x as u64 | 0x0200_0000_0000_0000);
    }
    #[inline]
    fn write_u32(&mut self, x: u32) {
        self.word(x as u64 | 0x0400_0000_0000_0000);
    }
    #[inline]
    fn write_u64(&mut self, x: u64) {
        self.word(x);
    }
    #[inline]
    fn write_usize(&mut self, x: usize) {
        self.word(x as u64);
    }
    fn finish(&self) -> u64 {
        (self.finish128() >> 64) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distinct_small_inputs_have_distinct_fingerprints() {
        let mut seen = std::collections::HashSet::new();
        for a in 0u32..200 {
            for b in 0u32..200 {
                assert!(seen.insert(Fingerprinter::of(&(a, b))));
                assert!(seen.insert(Fingerprinter::of(&[a, b, 7][..])));
            }
        }
        assert_ne!(
            Fingerprinter::of(&(1u32, 2u32)),
            Fingerprinter::of(&(2u32, 1u32))
        );
        assert_ne!(
            Fingerprinter::of(&[0u8; 3][..]),
            Fingerprinter::of(&[0u8; 4][..])
        );
    }
}
