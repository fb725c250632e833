//! Cubic spline kernel (Monaghan 1992, 2005) in 2D, eqs. (1)-(3), and its gradient tabulated
//! for the pair loop. (The boundary profile of eqs. 9-11 lives with the walls that use it,
//! `walls::repulsive`.)

use crate::Real;
use std::f64::consts::PI;

/// 2D normalisation of the cubic spline, σ = 10/(7π) (Monaghan 2005, eq. 2.6 in 2D).
const SIGMA_2D: Real = 10.0 / (7.0 * PI);

/// Cubic spline kernel W(r, h) with compact support 2h, used in eqs. (2)-(5).
#[derive(Debug, Clone, Copy)]
pub struct CubicSpline {
    smoothing_length: Real,
    /// σ/h², the factor in front of W.
    value_factor: Real,
    /// σ/h³, the factor in front of dW/dr.
    gradient_factor: Real,
    /// 1/h, so that q = r/h is a multiplication in the pair loop.
    inverse_smoothing_length: Real,
}

impl CubicSpline {
    /// Kernel with smoothing length `smoothing_length` (m).
    pub fn new(smoothing_length: Real) -> Self {
        let h = smoothing_length;
        Self {
            smoothing_length: h,
            value_factor: SIGMA_2D / (h * h),
            gradient_factor: SIGMA_2D / (h * h * h),
            inverse_smoothing_length: 1.0 / h,
        }
    }

    /// Smoothing length h (m).
    pub fn smoothing_length(&self) -> Real {
        self.smoothing_length
    }

    /// Support radius 2h (m): W and its gradient vanish beyond it.
    pub fn support_radius(&self) -> Real {
        2.0 * self.smoothing_length
    }

    /// W(r) (1/m²): σ/h² [1 − 3/2 q² + 3/4 q³] for q < 1, σ/h² (2 − q)³/4 for 1 ≤ q < 2, q = r/h.
    pub fn value(&self, distance: Real) -> Real {
        let q = distance / self.smoothing_length;
        if q < 1.0 {
            self.value_factor * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let s = 2.0 - q;
            self.value_factor * 0.25 * s * s * s
        } else {
            0.0
        }
    }

    /// dW/dr (1/m³), the radial derivative; ∇_i W_ij = (r_ij/|r_ij|) dW/dr.
    pub fn derivative(&self, distance: Real) -> Real {
        let q = distance / self.smoothing_length;
        if q < 1.0 {
            self.gradient_factor * (-3.0 * q + 2.25 * q * q)
        } else if q < 2.0 {
            let s = 2.0 - q;
            -self.gradient_factor * 0.75 * s * s
        } else {
            0.0
        }
    }

    /// (dW/dr)/r (1/m⁴), so that ∇_i W_ij = r_ij · this; finite at r = 0.
    /// Written without branches (both pieces computed, one selected): in the pair loop the
    /// q < 1 test is unpredictable and a mispredicted branch costs more than the arithmetic.
    #[inline]
    pub fn derivative_over_distance(&self, distance: Real) -> Real {
        let q = distance * self.inverse_smoothing_length;
        let outer_distance = (2.0 - q).max(0.0);
        let inner = -3.0 + 2.25 * q;
        let outer = -0.75 * outer_distance * outer_distance / q;
        self.gradient_factor * self.inverse_smoothing_length * if q < 1.0 { inner } else { outer }
    }
}

/// (dW/dr)/r of the cubic spline tabulated against r² and interpolated linearly, for the pair
/// loop: a multiplication, two loads and an interpolation instead of a square root and a division
/// (the pair loop's bottleneck). With 4096 intervals on [0, 4h²] the error is below 1e-6 of the
/// kernel's largest value from r = h/2 on (1e-5 from h/4), far below the method's own.
#[derive(Debug, Clone, Default)]
pub struct GradientTable {
    /// Values at r² = k·step, k = 0..=INTERVALS, then a zero beyond the support.
    values: Vec<Real>,
    /// 1/step (1/m²).
    inverse_step: Real,
}

impl GradientTable {
    /// Intervals over the support.
    const INTERVALS: usize = 4096;

    /// The table of `kernel`'s (dW/dr)/r.
    pub fn new(kernel: &CubicSpline) -> Self {
        let support_squared = kernel.support_radius().powi(2);
        let step = support_squared / Self::INTERVALS as Real;
        let mut values: Vec<Real> = (0..=Self::INTERVALS)
            .map(|k| kernel.derivative_over_distance((k as Real * step).sqrt()))
            .collect();
        // The last node is at 2h exactly, where the derivative vanishes; one more zero lets
        // every distance beyond the support interpolate between zeros without a branch.
        values[Self::INTERVALS] = 0.0;
        values.push(0.0);
        Self {
            values,
            inverse_step: 1.0 / step,
        }
    }

    /// (dW/dr)/r (1/m⁴) at the squared distance `distance_squared` (m²); zero beyond 2h.
    #[inline]
    pub fn at(&self, distance_squared: Real) -> Real {
        let position = (distance_squared * self.inverse_step).min(Self::INTERVALS as Real);
        // floor(position) without a saturating float-to-integer conversion: adding 1.5·2^52
        // rounds position − ½ to an integer held in the low mantissa bits (position is in
        // [0, INTERVALS]; at a tie the interval below is taken with fraction 1, the same value).
        const SHIFT: Real = 6_755_399_441_055_744.0;
        let shifted = (position - 0.5) + SHIFT;
        let k = (shifted.to_bits() & 0x3fff) as usize;
        let fraction = position - (shifted - SHIFT);
        let (low, high) = (self.values[k], self.values[k + 1]);
        low + fraction * (high - low)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫W dA over the support by the midpoint rule in polar coordinates.
    fn radial_integral(kernel: &CubicSpline, f: impl Fn(Real) -> Real) -> Real {
        let n = 200_000;
        let dr = kernel.support_radius() / n as Real;
        (0..n)
            .map(|k| {
                let r = (k as Real + 0.5) * dr;
                f(r) * 2.0 * PI * r * dr
            })
            .sum()
    }

    #[test]
    fn gradient_table_matches_the_kernel() {
        let kernel = CubicSpline::new(0.00364);
        let table = GradientTable::new(&kernel);
        let h = kernel.smoothing_length();
        for k in 0..2000 {
            let r = h * (0.25 + 2.0 * k as Real / 2000.0);
            let exact = kernel.derivative_over_distance(r);
            let tabulated = table.at(r * r);
            // Linear interpolation on 4096 intervals of r² errs by about (step/r²)²/8 relative
            // (step = 4h²/4096): 1e-5 of the largest |(dW/dr)/r| from r = h/4, 1e-6 from h/2.
            let scale = kernel.derivative_over_distance(0.0).abs();
            let bound = if r < 0.5 * h { 1e-5 } else { 1e-6 };
            assert!(
                (tabulated - exact).abs() < bound * scale,
                "r = {r}: table {tabulated} vs kernel {exact}"
            );
        }
        assert_eq!(table.at(4.0001 * h * h), 0.0);
        assert_eq!(table.at(100.0 * h * h), 0.0);
    }

    #[test]
    fn kernel_integrates_to_one() {
        for h in [0.001, 0.0035, 0.1] {
            let kernel = CubicSpline::new(h);
            let integral = radial_integral(&kernel, |r| kernel.value(r));
            // Midpoint rule with 2e5 intervals: error ~1e-10, far below the 1e-6 asked.
            assert!((integral - 1.0).abs() < 1e-6, "h = {h}: ∫W = {integral}");
        }
    }

    #[test]
    fn kernel_has_compact_support_and_is_positive() {
        let kernel = CubicSpline::new(0.01);
        assert_eq!(kernel.value(0.02), 0.0);
        assert_eq!(kernel.derivative(0.0200001), 0.0);
        for k in 0..200 {
            let r = k as Real * 1e-4;
            assert!(kernel.value(r) > 0.0);
            assert!(kernel.derivative(r) <= 0.0);
        }
    }

    #[test]
    fn gradient_matches_finite_difference() {
        let kernel = CubicSpline::new(0.0035);
        let step = 1e-8;
        for k in 1..140 {
            let r = k as Real * 5e-5;
            let fd = (kernel.value(r + step) - kernel.value(r - step)) / (2.0 * step);
            let exact = kernel.derivative(r);
            // Central difference error ~ step² W''' ≈ 1e-16·1e9: relative 1e-5 is ample.
            assert!(
                (fd - exact).abs() <= 1e-5 * exact.abs().max(1e3),
                "r = {r}: fd {fd} vs {exact}"
            );
            let over = kernel.derivative_over_distance(r) * r;
            assert!((over - exact).abs() <= 1e-9 * exact.abs().max(1.0));
        }
    }
}
