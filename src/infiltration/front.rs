//! The compaction front of the single-phase model: erf profiles of ε and u_p (Eqs. A7-A8).

/// Ratio of the 5-95 % width of `erf(4 s / w)` to `w`: 2 erf⁻¹(0.9) / 4.
pub const WIDTH_5_95_PER_ERF_PARAMETER: f64 = 0.581_5;

/// Offset of the front tail (u_p = 0.95 u_comp) behind the centre, per erf parameter w:
/// erf⁻¹(0.9)/4 (docs/physics.md §2).
pub const TAIL_OFFSET_PER_ERF_PARAMETER: f64 = 0.290_8;

/// Beyond |4 (x − x_CF)/w| ≥ this, `libm::erf` returns exactly ±1 (tested), so ε and u_p
/// take their far-field values bit for bit.
pub const ERF_SATURATION: f64 = 6.0;

/// A front moving at constant speed through the face-attached frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Front {
    /// Porosity behind the front ε_comp = 1 − φ_comp.
    pub porosity_compacted: f64,
    /// Porosity ahead of the front ε0 = 1 − φ0.
    pub porosity_initial: f64,
    /// Lab-frame velocity of the compacted particles u_comp (Eq. 14).
    pub compacted_velocity: f64,
    /// Speed of the front relative to the upstream face, V_CF − u_comp.
    pub relative_speed: f64,
    /// erf parameter w_erf = front.width / 0.5815.
    pub erf_width: f64,
}

impl Front {
    /// A rigid skeleton: uniform porosity, nothing moves.
    pub fn rigid(porosity: f64, erf_width: f64) -> Front {
        Front {
            porosity_compacted: porosity,
            porosity_initial: porosity,
            compacted_velocity: 0.0,
            relative_speed: 0.0,
            erf_width,
        }
    }

    /// Centre of the front x_CF(t) = (V_CF − u_comp) t.
    pub fn position(&self, t: f64) -> f64 {
        self.relative_speed * t
    }

    /// Front tail, where u_p = 0.95 u_comp.
    pub fn tail(&self, t: f64) -> f64 {
        self.position(t) - TAIL_OFFSET_PER_ERF_PARAMETER * self.erf_width
    }

    /// The front's shape erf(4 (x − x_CF(t))/w_erf), from −1 behind to +1 ahead.
    pub fn shape(&self, x: f64, t: f64) -> f64 {
        libm::erf(4.0 * (x - self.position(t)) / self.erf_width)
    }

    /// Eq. A7 for a given shape value.
    pub fn porosity_from_shape(&self, shape: f64) -> f64 {
        let (e0, ec) = (self.porosity_initial, self.porosity_compacted);
        (e0 - ec) / 2.0 * shape + (e0 + ec) / 2.0
    }

    /// Eq. A8 for a given shape value.
    pub fn velocity_from_shape(&self, shape: f64) -> f64 {
        let u = self.compacted_velocity;
        -u / 2.0 * shape + u / 2.0
    }

    /// Eq. A7: porosity ε(x, t).
    pub fn porosity(&self, x: f64, t: f64) -> f64 {
        self.porosity_from_shape(self.shape(x, t))
    }

    /// Eq. A8: lab-frame particle velocity u_p(x, t).
    pub fn particle_velocity(&self, x: f64, t: f64) -> f64 {
        self.velocity_from_shape(self.shape(x, t))
    }

    /// Half-width of the region around the centre where ε and u_p differ from their far values.
    pub fn active_half_width(&self) -> f64 {
        ERF_SATURATION / 4.0 * self.erf_width
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erf_saturates_exactly() {
        for x in [6.0, 6.5, 10.0, 1e3] {
            assert_eq!(libm::erf(x), 1.0);
            assert_eq!(libm::erf(-x), -1.0);
        }
    }

    #[test]
    fn width_and_tail_constants_match_the_erf() {
        // erf(4 s / w) = 0.9 at s = TAIL_OFFSET · w; the 5-95 % width is twice that.
        let s = TAIL_OFFSET_PER_ERF_PARAMETER;
        assert!((libm::erf(4.0 * s) - 0.9).abs() < 2e-4);
        assert!((2.0 * s - WIDTH_5_95_PER_ERF_PARAMETER).abs() < 1e-4);
        let f = Front {
            porosity_compacted: 0.324,
            porosity_initial: 0.5,
            compacted_velocity: 10.0,
            relative_speed: 30.0,
            erf_width: 2.63e-3,
        };
        let t = 1e-3;
        assert!((f.particle_velocity(f.tail(t), t) / 10.0 - 0.95).abs() < 2e-4);
        assert!((f.porosity(f.position(t) - 1.0, t) - 0.324).abs() < 1e-15);
        assert_eq!(f.particle_velocity(f.position(t) + 1.0, t), 0.0);
        assert_eq!(f.particle_velocity(f.position(t) - 1.0, t), 10.0);
    }
}
