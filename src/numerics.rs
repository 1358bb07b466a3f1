//! Small numerical tools shared across layers.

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

#[cfg(test)]
mod tests {
    #[test]
    fn finds_the_square_root_of_two() {
        let (lo, hi) = super::bisect(1.0, 2.0, 60, |x| x * x > 2.0);
        assert!(lo <= 2f64.sqrt() && 2f64.sqrt() <= hi && hi - lo < 1e-15);
    }
}
