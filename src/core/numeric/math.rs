//! Small shared helpers: standard gravity, the plane rotation of the dynamics, smoothstep,
//! ballistic flight.

use crate::core::Real;

/// Standard gravity (m/s^2).
pub const G: Real = 9.81;

/// Rotates a plane vector (x, z) by `phi` (counter-clockwise).
pub fn rotate2(phi: Real, v: [Real; 2]) -> [Real; 2] {
    rotate2_sc(phi.sin_cos(), v)
}

/// [`rotate2`] by the angle whose sine and cosine are `(s, c)`: the trigonometry done once
/// for several vectors (the same numbers as [`rotate2`]).
pub fn rotate2_sc((s, c): (Real, Real), v: [Real; 2]) -> [Real; 2] {
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// The cubic smoothstep `3w^2 - 2w^3` of `w` clamped to [0, 1]: 0 and 1 with zero slope at the
/// ends.
pub fn smoothstep(w: Real) -> Real {
    let w = w.clamp(0.0, 1.0);
    w * w * (3.0 - 2.0 * w)
}

/// Height after `tau` seconds of free flight from height `z0` at vertical speed `vz0` (m, m/s).
pub fn ballistic_height(z0: Real, vz0: Real, tau: Real) -> Real {
    z0 + vz0 * tau - 0.5 * G * tau * tau
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers_match_their_closed_forms() {
        let r = rotate2(std::f64::consts::FRAC_PI_2, [1.0, 0.0]);
        assert!((r[0]).abs() < 1e-15 && (r[1] - 1.0).abs() < 1e-15);
        assert_eq!(smoothstep(-1.0), 0.0);
        assert_eq!(smoothstep(0.5), 0.5);
        assert_eq!(smoothstep(2.0), 1.0);
        // Thrown up at sqrt(2 g h) it comes back down after 2 v / g.
        let v = (2.0 * G * 0.1f64).sqrt();
        assert!(ballistic_height(0.0, v, 2.0 * v / G).abs() < 1e-15);
        assert!((ballistic_height(0.0, v, v / G) - 0.1).abs() < 1e-15);
    }
}
