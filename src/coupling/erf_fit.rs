//! Least-squares fit of Eq. 17's front profile, f(x) = a + b erf(4 (x − x_c)/w), to a
//! span-averaged profile (docs/physics.md §3.5, Diagnostics).
//!
//! For a given centre and width the profile is linear in a and b, so they are solved for
//! exactly (variable projection) and only (x_c, ln w) are searched, by Nelder-Mead: the
//! misfit is smooth in both, two unknowns need no gradient, and the search is a few dozen
//! evaluations of a window of tens of cells. (A general least-squares crate would bring a
//! linear-algebra stack for a two-parameter problem.)

/// s at which erf(4 s) = 0.9: the 95 % and 5 % levels of the profile lie at x_c ∓ s w, so
/// the 5-95 % width is 2 s w = 0.5815 w (SPEC: "0.5815 w_erf").
pub const TAIL_OFFSET: f64 = 0.290_771_788_419_168_6;

/// A fitted front: f(x) = a + b erf(4 (x − centre)/width).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErfFit {
    /// x_c (m): where the profile is half way.
    pub centre: f64,
    /// w_erf (m).
    pub width: f64,
    /// The value far behind (x → −∞): a − b.
    pub behind: f64,
    /// The value far ahead (x → +∞): a + b.
    pub ahead: f64,
    /// Root-mean-square misfit over the fitted points.
    pub rms: f64,
}

impl ErfFit {
    /// The 5-95 % width, 0.5815 w_erf (m).
    pub fn width_5_95(&self) -> f64 {
        2.0 * TAIL_OFFSET * self.width
    }

    /// Where the profile is 95 % of the way from ahead to behind (the front's tail when the
    /// behind side is upstream).
    pub fn tail(&self) -> f64 {
        self.centre - TAIL_OFFSET * self.width
    }

    /// Where it is 5 % of the way (the head).
    pub fn head(&self) -> f64 {
        self.centre + TAIL_OFFSET * self.width
    }
}

/// Fits Eq. 17's profile to the points (x, y), x increasing, starting from `centre` and
/// `width`. Widths are kept at or above `min_width` (below a cell the profile is a step the
/// points cannot resolve) and below the points' extent (which cannot tell a wider front
/// from a slope). None with fewer than 4 points, no jump (b = 0), or a fit that reaches the
/// widest width or puts its centre outside the points.
pub fn fit(x: &[f64], y: &[f64], centre: f64, width: f64, min_width: f64) -> Option<ErfFit> {
    if x.len() < 4 || x.len() != y.len() || width.is_nan() || width <= 0.0 || !centre.is_finite() {
        return None;
    }
    let (first, last) = (x[0], x[x.len() - 1]);
    let max_width = last - first;
    if max_width.is_nan() || max_width <= min_width {
        return None;
    }
    let bounded = |log_width: f64| log_width.exp().clamp(min_width, max_width);
    let misfit = |p: [f64; 2]| linear_part(x, y, p[0], bounded(p[1])).2;
    let start = [centre, width.clamp(min_width, max_width).ln()];
    let best = nelder_mead(misfit, start, [0.25 * width.max(min_width), 0.3]);
    let width = bounded(best[1]);
    let inside = best[0] >= first && best[0] <= last && width < 0.99 * max_width;
    let (a, b, sum_squares) = linear_part(x, y, best[0], width);
    (inside && b != 0.0 && b.is_finite()).then(|| ErfFit {
        centre: best[0],
        width,
        behind: a - b,
        ahead: a + b,
        rms: (sum_squares / x.len() as f64).sqrt(),
    })
}

/// The least-squares a and b for a centre and width, and the sum of squared residuals.
fn linear_part(x: &[f64], y: &[f64], centre: f64, width: f64) -> (f64, f64, f64) {
    let shape: Vec<f64> = x
        .iter()
        .map(|xi| libm::erf(4.0 * (xi - centre) / width))
        .collect();
    let n = x.len() as f64;
    let (s, ss) = shape
        .iter()
        .fold((0.0, 0.0), |(s, ss), v| (s + v, ss + v * v));
    let (ys, sy) = y
        .iter()
        .zip(&shape)
        .fold((0.0, 0.0), |(ys, sy), (yi, v)| (ys + yi, sy + yi * v));
    let det = n * ss - s * s;
    if det.abs() <= 1e-12 * n * n {
        // every point on one flat side: only the mean is defined
        let mean = ys / n;
        let sum_squares = y.iter().map(|yi| (yi - mean).powi(2)).sum();
        return (mean, 0.0, sum_squares);
    }
    let b = (n * sy - s * ys) / det;
    let a = (ys - b * s) / n;
    let sum_squares = y
        .iter()
        .zip(&shape)
        .map(|(yi, v)| (yi - a - b * v).powi(2))
        .sum();
    (a, b, sum_squares)
}

/// Minimises `f` over two unknowns by Nelder-Mead from `start` with initial steps `step`
/// (standard coefficients: reflection 1, expansion 2, contraction and shrink ½); stops when
/// the simplex has shrunk below 1e-6 of the steps, or after 400 evaluations.
fn nelder_mead(f: impl Fn([f64; 2]) -> f64, start: [f64; 2], step: [f64; 2]) -> [f64; 2] {
    let mut simplex = [
        start,
        [start[0] + step[0], start[1]],
        [start[0], start[1] + step[1]],
    ];
    let mut values = simplex.map(&f);
    let along =
        |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    for _ in 0..400 {
        // order best (0) to worst (2)
        let mut order = [0, 1, 2];
        order.sort_by(|&i, &j| values[i].total_cmp(&values[j]));
        simplex = order.map(|i| simplex[i]);
        values = order.map(|i| values[i]);
        let size = (0..2)
            .map(|k| {
                (simplex[1][k] - simplex[0][k])
                    .abs()
                    .max((simplex[2][k] - simplex[0][k]).abs())
                    / step[k]
            })
            .fold(0.0, f64::max);
        if size < 1e-6 {
            break;
        }
        let centroid = along(simplex[0], simplex[1], 0.5);
        let reflected = along(centroid, simplex[2], -1.0);
        let value = f(reflected);
        if value < values[0] {
            let expanded = along(centroid, simplex[2], -2.0);
            let expanded_value = f(expanded);
            (simplex[2], values[2]) = if expanded_value < value {
                (expanded, expanded_value)
            } else {
                (reflected, value)
            };
        } else if value < values[1] {
            (simplex[2], values[2]) = (reflected, value);
        } else {
            let contracted = along(centroid, simplex[2], 0.5);
            let contracted_value = f(contracted);
            if contracted_value < values[2] {
                (simplex[2], values[2]) = (contracted, contracted_value);
            } else {
                for i in 1..3 {
                    simplex[i] = along(simplex[0], simplex[i], 0.5);
                    values[i] = f(simplex[i]);
                }
            }
        }
    }
    simplex[0]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(centre: f64, width: f64, behind: f64, ahead: f64) -> (Vec<f64>, Vec<f64>) {
        let x: Vec<f64> = (0..60).map(|i| 0.01 + 0.001 * i as f64).collect();
        let (a, b) = (0.5 * (ahead + behind), 0.5 * (ahead - behind));
        let y = x
            .iter()
            .map(|xi| a + b * libm::erf(4.0 * (xi - centre) / width))
            .collect();
        (x, y)
    }

    /// An exact erf profile is recovered from a poor first guess.
    #[test]
    fn recovers_an_exact_profile() {
        let (x, y) = profile(0.0437, 0.0091, 9.3, 0.0);
        let f = fit(&x, &y, 0.035, 0.02, 1e-4).unwrap();
        assert!((f.centre - 0.0437).abs() < 1e-7, "{f:?}");
        assert!((f.width - 0.0091).abs() < 1e-7, "{f:?}");
        assert!(
            (f.behind - 9.3).abs() < 1e-6 && f.ahead.abs() < 1e-6,
            "{f:?}"
        );
        assert!(f.rms < 1e-6, "{f:?}");
        // the 95 % and 5 % levels are where the definitions put them
        let level = |x: f64| {
            let (a, b) = (0.5 * (f.ahead + f.behind), 0.5 * (f.ahead - f.behind));
            (a + b * libm::erf(4.0 * (x - f.centre) / f.width) - f.ahead) / (f.behind - f.ahead)
        };
        assert!((level(f.tail()) - 0.95).abs() < 1e-9);
        assert!((level(f.head()) - 0.05).abs() < 1e-9);
        assert!((f.width_5_95() - 0.5815 * f.width).abs() < 1e-4 * f.width);
    }

    /// Noise of zero mean moves the fit by far less than it moves a level crossing.
    #[test]
    fn noise_averages_out() {
        let (x, mut y) = profile(0.04, 0.012, 0.62, 0.55);
        let mut state = 12345u64;
        for v in &mut y {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *v += 0.005 * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
        }
        let f = fit(&x, &y, 0.04, 0.012, 1e-4).unwrap();
        assert!((f.centre - 0.04).abs() < 2e-4, "{f:?}");
        assert!((f.width - 0.012).abs() < 1e-3, "{f:?}");
    }

    #[test]
    fn a_flat_profile_has_no_front() {
        let x: Vec<f64> = (0..10).map(|i| i as f64).collect();
        assert!(fit(&x, &[1.0; 10], 5.0, 2.0, 0.1).is_none());
        assert!(fit(&x[..3], &[1.0, 0.5, 0.0], 1.0, 1.0, 0.1).is_none());
    }
}
