//! A scalar type the time law and the free-mode dynamics are written over: `f64` in production,
//! [`Dual`] (forward-mode automatic differentiation) to check the optimiser's finite-difference
//! gradients against exact derivatives of the same code.

use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

use crate::core::Real;

/// What the generic code needs of a number.
pub trait Scalar:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A constant.
    fn cst(x: Real) -> Self;
    /// The value (real part).
    fn re(self) -> Real;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// The smaller by value.
    fn min_s(self, other: Self) -> Self {
        if self.re() <= other.re() {
            self
        } else {
            other
        }
    }
    /// The larger by value.
    fn max_s(self, other: Self) -> Self {
        if self.re() >= other.re() {
            self
        } else {
            other
        }
    }
}

impl Scalar for Real {
    fn cst(x: Real) -> Self {
        x
    }
    fn re(self) -> Real {
        self
    }
    fn sqrt(self) -> Self {
        Real::sqrt(self)
    }
    fn sin(self) -> Self {
        Real::sin(self)
    }
    fn cos(self) -> Self {
        Real::cos(self)
    }
}

/// A dual number `v + d eps` with `eps^2 = 0`: carries one directional derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dual {
    /// Value.
    pub v: Real,
    /// Derivative.
    pub d: Real,
}

impl Dual {
    /// A variable: value `v`, derivative 1.
    pub fn var(v: Real) -> Dual {
        Dual { v, d: 1.0 }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        Dual {
            v: self.v / o.v,
            d: (self.d * o.v - self.v * o.d) / (o.v * o.v),
        }
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual {
            v: -self.v,
            d: -self.d,
        }
    }
}

impl Scalar for Dual {
    fn cst(x: Real) -> Self {
        Dual { v: x, d: 0.0 }
    }
    fn re(self) -> Real {
        self.v
    }
    fn sqrt(self) -> Self {
        let s = self.v.sqrt();
        Dual {
            v: s,
            d: if s > 0.0 { self.d / (2.0 * s) } else { 0.0 },
        }
    }
    fn sin(self) -> Self {
        Dual {
            v: self.v.sin(),
            d: self.d * self.v.cos(),
        }
    }
    fn cos(self) -> Self {
        Dual {
            v: self.v.cos(),
            d: -self.d * self.v.sin(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dual_derivatives_match_calculus() {
        // d/dx [sin(x) sqrt(x) / (1 + x^2)] at x = 0.7.
        let f = |x: Dual| x.sin() * x.sqrt() / (Dual::cst(1.0) + x * x);
        let x: Real = 0.7;
        let exact = (x.cos() * x.sqrt() + x.sin() / (2.0 * x.sqrt())) / (1.0 + x * x)
            - x.sin() * x.sqrt() * 2.0 * x / (1.0 + x * x).powi(2);
        let got = f(Dual::var(x));
        assert!((got.d - exact).abs() < 1e-14);
        assert!((got.v - x.sin() * x.sqrt() / (1.0 + x * x)).abs() < 1e-15);
    }
}
