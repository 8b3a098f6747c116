//! A small deterministic PRNG for restarts: SplitMix64 (Steele, Lea and Flood 2014), seeded
//! from the bits of the query so that the same target and seed give the same restarts.

/// SplitMix64.
pub(super) struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator whose state mixes every value of `values` (their bit patterns).
    pub(super) fn from_values<'a>(values: impl IntoIterator<Item = &'a f64>) -> SplitMix64 {
        let mut rng = SplitMix64(0x6b69_6e73_796d_0001);
        for v in values {
            // -0.0 and 0.0 are the same query.
            let bits = if *v == 0.0 { 0 } else { v.to_bits() };
            rng.0 ^= bits;
            rng.next_u64();
        }
        rng
    }

    /// The next 64 random bits.
    pub(super) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A uniform number in [0, 1).
    pub(super) fn unit(&mut self) -> f64 {
        // The top 53 bits as the mantissa of a number in [0, 1).
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}
