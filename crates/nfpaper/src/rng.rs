//! SplitMix64: a small, seedable generator for the random initial centres of §7, identical on every target.

/// The SplitMix64 generator (Steele, Lea and Flood, 2014).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform sample of `[lo, hi)`, from the top 53 bits.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_are_uniform_in_the_interval() {
        let mut rng = SplitMix64::new(0);
        let samples: std::vec::Vec<f64> = (0..10_000).map(|_| rng.uniform(-12.0, 12.0)).collect();
        assert!(samples.iter().all(|&s| (-12.0..12.0).contains(&s)));
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        // The mean of 10⁴ uniform samples has standard deviation 24/sqrt(12·10⁴) ≈ 0.069.
        assert!(mean.abs() < 0.3, "{mean}");
    }
}
