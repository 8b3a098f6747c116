//! A deterministic generator (xorshift) for the benches' input rings: the same inputs on every
//! run, so that runs compare.

/// xorshift64 state.
pub struct Rng(pub u64);

impl Rng {
    /// A uniform value in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        a + (b - a) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}
