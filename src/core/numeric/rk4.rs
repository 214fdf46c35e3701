//! The classical fourth-order Runge-Kutta step for a second-order equation, generic over the
//! scalar so that the same arithmetic gives exact derivatives with dual numbers.

use super::scalar::Scalar;

/// One classical RK4 step of `phi'' = f(t, phi, phi')` from `(t, p, w)` over `h`.
pub fn rk4_step<S: Scalar>(f: impl Fn(S, S, S) -> S, t: S, p: S, w: S, h: S) -> (S, S) {
    let (half, two, sixth) = (S::cst(0.5), S::cst(2.0), S::cst(1.0 / 6.0));
    let k1p = w;
    let k1w = f(t, p, w);
    let k2p = w + half * h * k1w;
    let k2w = f(t + half * h, p + half * h * k1p, k2p);
    let k3p = w + half * h * k2w;
    let k3w = f(t + half * h, p + half * h * k2p, k3p);
    let k4p = w + h * k3w;
    let k4w = f(t + h, p + h * k3p, k4p);
    (
        p + h * sixth * (k1p + two * k2p + two * k3p + k4p),
        w + h * sixth * (k1w + two * k2w + two * k3w + k4w),
    )
}
