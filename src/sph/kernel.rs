//! The SPH kernels in 2D, eqs. (1)-(3): the cubic spline (Monaghan 1992, 2005), the paper's,
//! and the Wendland C2 function (Wendland 1995), and the gradient tabulated for the pair loop.
//! (The boundary profile of eqs. 9-11 lives with the walls that use it, `walls::repulsive`.)

use crate::Real;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// 2D normalisation of the cubic spline, σ = 10/(7π) (Monaghan 2005, eq. 2.6 in 2D).
const SIGMA_2D: Real = 10.0 / (7.0 * PI);

/// 2D normalisation of the Wendland C2 kernel with support 2h, α = 7/(4π) (Wendland 1995, with
/// q = r/h ∈ [0, 2]: ∫ α (1 − q/2)⁴ (1 + 2q) dA = 1, checked in the tests).
const WENDLAND_ALPHA_2D: Real = 7.0 / (4.0 * PI);

/// Which kernel function W is; both have support 2h.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelShape {
    /// The cubic spline of Monaghan (1992, 2005), the paper's (section 3.1).
    #[default]
    CubicSpline,
    /// The Wendland C2 function (Wendland 1995, Adv. Comput. Math. 4, 389-396), free of the
    /// pairing instability (Dehnen & Aly 2012, MNRAS 425, 1068-1082).
    WendlandC2,
}

impl KernelShape {
    /// The default h/dp: 1.3 for the cubic spline (conventions); 2 for Wendland C2, whose
    /// smoother function needs more neighbours (Dehnen & Aly 2012). Measured in the coarse still
    /// tank of `tests/physics.rs` (dp = 5 mm, repulsive walls): at h/dp = 1.3 and √2 the lattice
    /// does not stay at rest (0.11 and 0.08 m/s against the 2%·√(gh) = 0.011 m/s bound), at
    /// 1.6 and 2 it does; 2 keeps a margin, at about 2.4 times the cubic spline's neighbours.
    pub fn default_smoothing_ratio(self) -> Real {
        match self {
            KernelShape::CubicSpline => 1.3,
            KernelShape::WendlandC2 => 2.0,
        }
    }

    /// The case-file spelling.
    pub fn name(self) -> &'static str {
        match self {
            KernelShape::CubicSpline => "cubic-spline",
            KernelShape::WendlandC2 => "wendland-c2",
        }
    }

    /// How figure legends name the kernel.
    pub fn description(self) -> &'static str {
        match self {
            KernelShape::CubicSpline => "cubic spline",
            KernelShape::WendlandC2 => "Wendland C2",
        }
    }
}

impl std::str::FromStr for KernelShape {
    type Err = String;

    /// The case-file spellings, for the command line.
    fn from_str(text: &str) -> Result<Self, String> {
        [KernelShape::CubicSpline, KernelShape::WendlandC2]
            .into_iter()
            .find(|k| k.name() == text)
            .ok_or_else(|| format!("unknown kernel `{text}`: cubic-spline or wendland-c2"))
    }
}

/// The SPH kernel W(r, h) with compact support 2h, used in eqs. (2)-(5).
#[derive(Debug, Clone, Copy)]
pub struct Kernel {
    shape: KernelShape,
    smoothing_length: Real,
    /// σ/h², the factor in front of W.
    value_factor: Real,
    /// σ/h³, the factor in front of dW/dr.
    gradient_factor: Real,
    /// 1/h, so that q = r/h is a multiplication in the pair loop.
    inverse_smoothing_length: Real,
}

impl Kernel {
    /// The cubic spline with smoothing length `smoothing_length` (m).
    pub fn cubic_spline(smoothing_length: Real) -> Self {
        Self::new(KernelShape::CubicSpline, smoothing_length)
    }

    /// The kernel `shape` with smoothing length `smoothing_length` (m).
    pub fn new(shape: KernelShape, smoothing_length: Real) -> Self {
        let h = smoothing_length;
        let norm = match shape {
            KernelShape::CubicSpline => SIGMA_2D,
            KernelShape::WendlandC2 => WENDLAND_ALPHA_2D,
        };
        Self {
            shape,
            smoothing_length: h,
            value_factor: norm / (h * h),
            gradient_factor: norm / (h * h * h),
            inverse_smoothing_length: 1.0 / h,
        }
    }

    /// Which kernel function this is.
    pub fn shape(&self) -> KernelShape {
        self.shape
    }

    /// Smoothing length h (m).
    pub fn smoothing_length(&self) -> Real {
        self.smoothing_length
    }

    /// Support radius 2h (m): W and its gradient vanish beyond it.
    pub fn support_radius(&self) -> Real {
        2.0 * self.smoothing_length
    }

    /// W(r) (1/m²). Cubic spline: σ/h² [1 − 3/2 q² + 3/4 q³] for q < 1, σ/h² (2 − q)³/4 for
    /// 1 ≤ q < 2; Wendland C2: α/h² (1 − q/2)⁴ (1 + 2q) for q < 2; q = r/h.
    pub fn value(&self, distance: Real) -> Real {
        let q = distance / self.smoothing_length;
        if self.shape == KernelShape::WendlandC2 {
            let s = (1.0 - 0.5 * q).max(0.0);
            return self.value_factor * s * s * s * s * (1.0 + 2.0 * q);
        }
        if q < 1.0 {
            self.value_factor * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
        } else if q < 2.0 {
            let s = 2.0 - q;
            self.value_factor * 0.25 * s * s * s
        } else {
            0.0
        }
    }

    /// dW/dr (1/m³), the radial derivative; ∇_i W_ij = (r_ij/|r_ij|) dW/dr. Wendland C2:
    /// −5 α/h³ q (1 − q/2)³.
    pub fn derivative(&self, distance: Real) -> Real {
        let q = distance / self.smoothing_length;
        if self.shape == KernelShape::WendlandC2 {
            let s = (1.0 - 0.5 * q).max(0.0);
            return -5.0 * self.gradient_factor * q * s * s * s;
        }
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
        if self.shape == KernelShape::WendlandC2 {
            // −5 α/h⁴ (1 − q/2)³: finite at r = 0 without a division.
            let s = (1.0 - 0.5 * q).max(0.0);
            return -5.0 * self.gradient_factor * self.inverse_smoothing_length * s * s * s;
        }
        let outer_distance = (2.0 - q).max(0.0);
        let inner = -3.0 + 2.25 * q;
        let outer = -0.75 * outer_distance * outer_distance / q;
        self.gradient_factor * self.inverse_smoothing_length * if q < 1.0 { inner } else { outer }
    }
}

/// (dW/dr)/r of the kernel tabulated against r² and interpolated linearly, for the pair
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
    pub fn new(kernel: &Kernel) -> Self {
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

    /// Every kernel goes through the same checks.
    const SHAPES: [KernelShape; 2] = [KernelShape::CubicSpline, KernelShape::WendlandC2];

    /// ∫W dA over the support by the midpoint rule in polar coordinates.
    fn radial_integral(kernel: &Kernel, f: impl Fn(Real) -> Real) -> Real {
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
        for shape in SHAPES {
            gradient_table_matches(Kernel::new(shape, 0.00364));
        }
    }

    fn gradient_table_matches(kernel: Kernel) {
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
        for (h, shape) in [0.001, 0.0035, 0.1]
            .into_iter()
            .flat_map(|h| SHAPES.map(|s| (h, s)))
        {
            let kernel = Kernel::new(shape, h);
            let integral = radial_integral(&kernel, |r| kernel.value(r));
            // Midpoint rule with 2e5 intervals: error ~1e-10, far below the 1e-6 asked.
            assert!(
                (integral - 1.0).abs() < 1e-6,
                "{shape:?}, h = {h}: ∫W = {integral}"
            );
        }
    }

    #[test]
    fn kernel_has_compact_support_and_is_positive() {
        for shape in SHAPES {
            compact_and_positive(Kernel::new(shape, 0.01));
        }
    }

    fn compact_and_positive(kernel: Kernel) {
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
        for shape in SHAPES {
            gradient_matches(Kernel::new(shape, 0.0035));
        }
    }

    fn gradient_matches(kernel: Kernel) {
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
