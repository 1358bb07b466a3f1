//! Small numerical tools shared across layers.

use serde::Serialize;

/// Bisection for where a monotone condition turns true: `past(x)` is false below the point
/// and true above it. Halves [lo, hi] `iterations` times and returns the final bracket.
pub fn bisect(
    mut lo: f64,
    mut hi: f64,
    iterations: usize,
    past: impl Fn(f64) -> bool,
) -> (f64, f64) {
    for _ in 0..iterations {
        let mid = 0.5 * (lo + hi);
        if past(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (lo, hi)
}

/// Statistics of one number over a sample (an ensemble's members, a steady window's
/// records), counting only its finite values.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Statistics {
    /// Finite values.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator); null for n < 2.
    pub std: f64,
    /// Standard error of the mean, std/√n; null for n < 2.
    pub stderr: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
}

impl Statistics {
    /// The statistics of the finite values among `values`.
    pub fn of(values: &[f64]) -> Statistics {
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        let n = finite.len();
        if n == 0 {
            return Statistics {
                n,
                mean: f64::NAN,
                std: f64::NAN,
                stderr: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
            };
        }
        let mean = finite.iter().sum::<f64>() / n as f64;
        let std = if n > 1 {
            (finite.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            f64::NAN
        };
        Statistics {
            n,
            mean,
            std,
            stderr: std / (n as f64).sqrt(),
            min: finite.iter().copied().fold(f64::INFINITY, f64::min),
            max: finite.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn finds_the_square_root_of_two() {
        let (lo, hi) = super::bisect(1.0, 2.0, 60, |x| x * x > 2.0);
        assert!(lo <= 2f64.sqrt() && 2f64.sqrt() <= hi && hi - lo < 1e-15);
    }
}
