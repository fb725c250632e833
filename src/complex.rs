//! Complex numbers, just what the crate's linear theories need: the roll equation of a ship
//! with tanks (`ship`) and the viscous long wave of `linear_theory`.

use crate::Real;

/// A complex number (re + i·im).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Complex {
    /// Real part.
    pub re: Real,
    /// Imaginary part.
    pub im: Real,
}

impl Complex {
    /// Zero.
    pub const ZERO: Complex = Complex { re: 0.0, im: 0.0 };

    /// re + i·im.
    pub fn new(re: Real, im: Real) -> Self {
        Self { re, im }
    }

    /// Modulus |z|.
    pub fn abs(self) -> Real {
        self.re.hypot(self.im)
    }

    /// Argument arg z in (−π, π].
    pub fn arg(self) -> Real {
        self.im.atan2(self.re)
    }

    /// z times a real factor.
    pub fn scale(self, factor: Real) -> Self {
        Self::new(self.re * factor, self.im * factor)
    }

    /// 1/z.
    pub fn recip(self) -> Self {
        let norm = self.re * self.re + self.im * self.im;
        Self::new(self.re / norm, -self.im / norm)
    }

    /// The principal square root (re ≥ 0), from |z| without cancellation.
    pub fn sqrt(self) -> Self {
        let modulus = self.abs();
        if modulus == 0.0 {
            return Self::ZERO;
        }
        let re = (0.5 * (modulus + self.re.abs())).sqrt();
        let other = 0.5 * self.im / re;
        if self.re >= 0.0 {
            Self::new(re, other)
        } else {
            Self::new(other.abs(), re.copysign(self.im))
        }
    }

    /// tanh z = (1 − e^{−2z})/(1 + e^{−2z}) for re z ≥ 0 (and by oddness below), so that no
    /// exponential overflows; 1 − e^{−2z} through exp_m1 and sin², so that it keeps its
    /// digits for small z.
    pub fn tanh(self) -> Self {
        if self.re < 0.0 {
            return Self::new(-self.re, -self.im).tanh().scale(-1.0);
        }
        let (x, y) = (self.re, self.im);
        // e^{−2z} − 1 = (e^{−2x} − 1) cos 2y + (cos 2y − 1) − i e^{−2x} sin 2y.
        let expm1 = (-2.0 * x).exp_m1();
        let numerator = Complex::new(
            -(expm1 * (2.0 * y).cos() - 2.0 * y.sin().powi(2)),
            (-2.0 * x).exp() * (2.0 * y).sin(),
        );
        numerator * (Complex::new(2.0, 0.0) - numerator).recip()
    }
}

impl std::ops::Add for Complex {
    type Output = Complex;
    fn add(self, other: Complex) -> Complex {
        Complex::new(self.re + other.re, self.im + other.im)
    }
}

impl std::ops::Sub for Complex {
    type Output = Complex;
    fn sub(self, other: Complex) -> Complex {
        Complex::new(self.re - other.re, self.im - other.im)
    }
}

impl std::ops::Mul for Complex {
    type Output = Complex;
    fn mul(self, other: Complex) -> Complex {
        Complex::new(
            self.re * other.re - self.im * other.im,
            self.re * other.im + self.im * other.re,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Complex, b: Complex) -> bool {
        (a - b).abs() < 1e-12 * (1.0 + b.abs())
    }

    #[test]
    fn the_square_root_squares_back_on_every_quadrant_and_the_cut() {
        for (re, im) in [
            (4.0, 0.0),
            (-4.0, 0.0),
            (0.0, 2.0),
            (-3.0, -4.0),
            (3.0, -4.0),
            (-1e-9, 1.0),
        ] {
            let z = Complex::new(re, im);
            let root = z.sqrt();
            assert!(close(root * root, z), "{z:?}: {root:?}");
            assert!(root.re >= 0.0, "{z:?}: {root:?}");
        }
        // On the negative real axis the root is i√|z|.
        assert!(close(
            Complex::new(-4.0, 0.0).sqrt(),
            Complex::new(0.0, 2.0)
        ));
    }

    #[test]
    fn tanh_agrees_with_its_definition_and_its_limits() {
        // tanh z = sinh z / cosh z, with sinh(x+iy) = sinh x cos y + i cosh x sin y and
        // cosh(x+iy) = cosh x cos y + i sinh x sin y.
        for (x, y) in [(0.3, 0.7), (-1.2, 0.4), (2.0, -3.0), (0.0, 1.0)] {
            let sinh = Complex::new(f64::sinh(x) * f64::cos(y), f64::cosh(x) * f64::sin(y));
            let cosh = Complex::new(f64::cosh(x) * f64::cos(y), f64::sinh(x) * f64::sin(y));
            let z = Complex::new(x, y);
            assert!(close(z.tanh(), sinh * cosh.recip()), "{z:?}");
        }
        // Far out it is ±1, where sinh and cosh would overflow.
        assert!(close(
            Complex::new(800.0, 1.0).tanh(),
            Complex::new(1.0, 0.0)
        ));
        assert!(close(
            Complex::new(-800.0, 1.0).tanh(),
            Complex::new(-1.0, 0.0)
        ));
    }
}
