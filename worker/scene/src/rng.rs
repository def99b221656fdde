//! Seeded randomness and digests that give the same bits on every target: the SplitMix64
//! generator (Steele, Lea and Flood 2014; Vigna's `splitmix64.c`), a seeded index from it,
//! and the 64-bit FNV-1a hash. Integer arithmetic only (the float helpers divide a whole
//! number by a power of two, which is exact), so natively and in wasm a seed gives the same
//! sequence.

/// The golden-ratio increment of SplitMix64's state (2^64 / φ, odd).
pub const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// The SplitMix64 generator: a 64-bit state advanced by [`GOLDEN_GAMMA`] and mixed into
/// each output. Tiny, fast and good enough for seeded styles, test data and choices; not
/// for cryptography.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator for `seed`: its state is `seed ^ GOLDEN_GAMMA` (so that seed 0 does not
    /// start from state 0).
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64::from_state(seed ^ GOLDEN_GAMMA)
    }

    /// A generator whose state is `state` as given (the reference `splitmix64.c` seeding:
    /// its first output is [`mix`] of `state + GOLDEN_GAMMA`).
    pub fn from_state(state: u64) -> SplitMix64 {
        SplitMix64 { state }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        mix(self.state)
    }

    /// Uniform in `[0, 1)`: the top 24 bits of [`next_u64`](Self::next_u64) over 2^24.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// Uniform in `[lo, hi)`: `lo + (hi - lo) · next_f32()`.
    #[inline]
    pub fn range_f32(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next_f32()
    }

    /// Uniform in `[-1, 1)`: `2 · next_f32() - 1`.
    #[inline]
    pub fn signed_f32(&mut self) -> f32 {
        2.0 * self.next_f32() - 1.0
    }
}

/// SplitMix64's output function (a variant of MurmurHash3's 64-bit finaliser): a bijection
/// of 64 bits that spreads every input bit over the output.
#[inline]
pub fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// An index below `n` (0 when `n` is 0) chosen by `seed` for the purpose `salt`: the first
/// output of the generator whose state is `seed ^ salt · GOLDEN_GAMMA`, modulo `n`. The same
/// seed and salt give the same index; different salts give independent-looking choices.
#[inline]
pub fn seeded_index(seed: u64, salt: u64, n: usize) -> usize {
    let first = SplitMix64::from_state(seed ^ salt.wrapping_mul(GOLDEN_GAMMA)).next_u64();
    (first % n.max(1) as u64) as usize
}

/// The 64-bit FNV-1a hash (Fowler, Noll and Vo), fed byte by byte: for digests and keys that
/// must be the same on every target and in every run (unlike `std`'s hasher).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fnv1a64 {
    hash: u64,
}

impl Fnv1a64 {
    /// The FNV-1a 64-bit offset basis.
    pub const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
    /// The FNV 64-bit prime.
    pub const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// A hash of nothing yet.
    pub fn new() -> Fnv1a64 {
        Fnv1a64 { hash: Fnv1a64::OFFSET_BASIS }
    }

    /// Feeds `bytes`, in order.
    #[inline]
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.hash ^= u64::from(b);
            self.hash = self.hash.wrapping_mul(Fnv1a64::PRIME);
        }
    }

    /// Feeds the four little-endian bytes of `x`.
    #[inline]
    pub fn write_u32(&mut self, x: u32) {
        self.write(&x.to_le_bytes());
    }

    /// Feeds the eight little-endian bytes of `x`.
    #[inline]
    pub fn write_u64(&mut self, x: u64) {
        self.write(&x.to_le_bytes());
    }

    /// The hash of everything fed so far.
    pub fn finish(&self) -> u64 {
        self.hash
    }
}

impl Default for Fnv1a64 {
    fn default() -> Fnv1a64 {
        Fnv1a64::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // Vigna's splitmix64.c seeded with x = 0, and with x = 1234567.
        let mut g = SplitMix64::from_state(0);
        let firsts: Vec<u64> = (0..3).map(|_| g.next_u64()).collect();
        assert_eq!(firsts, [0xe220_a839_7b1d_cdaf, 0x6e78_9e6a_a1b9_65f4, 0x06c4_5d18_8009_454f]);
        let mut g = SplitMix64::from_state(1_234_567);
        let firsts: Vec<u64> = (0..3).map(|_| g.next_u64()).collect();
        assert_eq!(firsts, [0x599e_d017_fb08_fc85, 0x2c73_f084_5854_0fa5, 0x883e_bce5_a3f2_7c77]);
    }

    #[test]
    fn seeds_and_floats_are_pinned() {
        assert_eq!(SplitMix64::new(7), SplitMix64::from_state(7 ^ GOLDEN_GAMMA));
        let mut g = SplitMix64::new(7);
        assert_eq!([g.next_u64(), g.next_u64()], [0xec77_9c36_93f8_8501, 0xfed9_eeb4_936d_e39d]);
        let x = SplitMix64::new(7).next_f32();
        assert_eq!(x.to_bits(), 0x3f6c_779c);
        assert_eq!(SplitMix64::new(7).range_f32(-2.0, 2.0), -2.0 + 4.0 * x);
        assert_eq!(SplitMix64::new(7).signed_f32(), 2.0 * x - 1.0);
    }

    #[test]
    fn seeded_indices_are_pinned() {
        let picks: Vec<usize> = (0..6).map(|seed| seeded_index(seed, 3, 10)).collect();
        assert_eq!(picks, [4, 2, 5, 4, 1, 5]);
        assert_eq!(seeded_index(5, 1, 0), 0);
        assert_eq!(seeded_index(5, 1, 1), 0);
    }

    #[test]
    fn fnv1a_matches_the_reference_values() {
        let hash = |bytes: &[u8]| {
            let mut h = Fnv1a64::new();
            h.write(bytes);
            h.finish()
        };
        assert_eq!(hash(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(hash(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(hash(b"foobar"), 0x8594_4171_f739_67e8);
        let mut h = Fnv1a64::new();
        h.write_u32(0x6f6f_6601);
        h.write_u64(0);
        let mut bytes = vec![0x01, 0x66, 0x6f, 0x6f];
        bytes.extend([0; 8]);
        assert_eq!(h.finish(), hash(&bytes));
    }
}
