//! Seeded random draws on the raw output of `rand_pcg::Pcg64` (samplers written here, so they never change under us).

use rand_core::Rng;
use rand_pcg::Pcg64;

/// Stream of the packing generator (positions and diameters).
pub const STREAM_PACKING: u128 = 1;
/// Stream of the initial random velocities.
pub const STREAM_VELOCITY: u128 = 2;
/// Stream of test configurations.
pub const STREAM_TEST: u128 = 3;

/// A PCG64 generator with the few samplers the parcels need.
pub struct Random(Pcg64);

impl Random {
    /// Generator for `seed` on `stream` (one stream per purpose, so adding draws to one
    /// purpose never shifts the numbers of another).
    pub fn new(seed: u64, stream: u128) -> Self {
        Self(Pcg64::new(u128::from(seed), stream))
    }

    /// Uniform in [0, 1): the top 53 bits of one raw draw.
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [low, high).
    pub fn uniform_in(&mut self, low: f64, high: f64) -> f64 {
        low + (high - low) * self.uniform()
    }

    /// Uniformly distributed direction on the unit circle (D = 2) or sphere (D = 3),
    /// by rejection from the cube; in 1D, ±1.
    pub fn unit_vector<const D: usize>(&mut self) -> [f64; D] {
        loop {
            let mut v = [0.0; D];
            for c in v.iter_mut() {
                *c = self.uniform_in(-1.0, 1.0);
            }
            let norm2: f64 = v.iter().map(|c| c * c).sum();
            if norm2 > 1e-6 && norm2 <= 1.0 {
                let inv = 1.0 / norm2.sqrt();
                return v.map(|c| c * inv);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Golden first draws: guards against a silent change of rand_pcg's output or of
    /// the sampler (which would change every seeded packing).
    #[test]
    fn first_draws_are_stable() {
        let mut r = Random::new(42, STREAM_PACKING);
        let draws: Vec<f64> = (0..3).map(|_| r.uniform()).collect();
        let golden = GOLDEN;
        for (d, g) in draws.iter().zip(golden) {
            assert_eq!(*d, g, "draws {draws:?}");
        }
    }

    const GOLDEN: [f64; 3] = [0.7190213579507988, 0.3489059796485541, 0.4684861046017852];

    #[test]
    fn uniform_moments() {
        let mut r = Random::new(7, STREAM_TEST);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            s += u;
            s2 += u * u;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // Standard error of the mean is 0.29/sqrt(n) = 6.5e-4.
        assert!((mean - 0.5).abs() < 3e-3, "mean {mean}");
        assert!((var - 1.0 / 12.0).abs() < 2e-3, "variance {var}");
    }
}
