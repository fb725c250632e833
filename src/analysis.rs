//! First-harmonic (Fourier) analysis of a sampled signal, as the paper does with the measured and
//! simulated moments (section 3.4), with the conventions' phase definition.

use crate::Real;
use std::f64::consts::PI;

/// Errors of the harmonic analysis.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum AnalysisError {
    /// The signal does not cover one whole period after the transient.
    #[error(
        "the signal ({start:.4} s to {end:.4} s) does not hold one whole period of {period:.4} s after a transient of {transient:.4} s"
    )]
    WindowTooShort {
        /// First sample time (s).
        start: Real,
        /// Last sample time (s).
        end: Real,
        /// Period 2π/ω (s).
        period: Real,
        /// Transient left out (s).
        transient: Real,
    },
    /// Times and values differ in length, are not increasing or not finite.
    #[error("invalid signal: {0}")]
    InvalidSignal(String),
    /// ω is not a positive finite number.
    #[error("omega must be a positive finite number of rad/s, got {0}")]
    InvalidOmega(Real),
    /// Two samples inside the window are further apart than `MAX_GAP_IN_PERIODS` of a period.
    #[error(
        "the signal has a gap of {gap:.4e} s after t = {at:.6} s, more than 1/{} of the period {period:.4e} s: fewer than {} samples per period (or a hole in the data) give no reliable first harmonic",
        SAMPLES_PER_PERIOD, SAMPLES_PER_PERIOD
    )]
    Undersampled {
        /// The largest gap between samples (s).
        gap: Real,
        /// Time of the sample before it (s).
        at: Real,
        /// Period 2π/ω (s).
        period: Real,
    },
    /// The phase reference has no first harmonic at ω: a lag behind it means nothing.
    #[error(
        "the reference has no first harmonic at ω = {omega} rad/s (amplitude {amplitude:.3e}, largest value {largest:.3e}): there is no motion at ω to measure a phase lag against"
    )]
    NoReference {
        /// ω (rad/s).
        omega: Real,
        /// First-harmonic amplitude of the reference.
        amplitude: Real,
        /// Largest |value| of the reference in the window.
        largest: Real,
    },
}

/// Fewest samples per period accepted: with the trapezoidal rule a sinusoid sampled 20 times
/// per period has its first-harmonic amplitude biased by at most (2π/20)²/12 ≈ 0.8%.
pub const SAMPLES_PER_PERIOD: usize = 20;

/// A reference whose first-harmonic amplitude is below this fraction of its largest value is
/// taken as no motion at ω (rounding noise of a still or differently moving axis).
pub const FLAT_REFERENCE_FRACTION: Real = 1e-9;

/// Component of a signal at one frequency: value ≈ amplitude·sin(ωt − phase).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonic {
    /// Amplitude √(a² + b²), in the signal's units.
    pub amplitude: Real,
    /// Phase lag φ = atan2(−b, a) (rad), in (−π/2, 3π/2].
    pub phase: Real,
    /// a = (2/T)∫ x sin(ωt) dt.
    pub sine: Real,
    /// b = (2/T)∫ x cos(ωt) dt.
    pub cosine: Real,
}

/// Whole number of periods analysed, between `start` and `end` (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    /// Window start (s).
    pub start: Real,
    /// Window end (s).
    pub end: Real,
    /// Number of whole periods in it.
    pub periods: usize,
}

/// The window of whole periods of 2π/ω that starts `transient_periods` periods after `t_first`
/// and ends before `t_last`, taking as many periods as fit.
pub fn whole_period_window(
    t_first: Real,
    t_last: Real,
    omega: Real,
    transient_periods: Real,
) -> Result<Window, AnalysisError> {
    if !(omega.is_finite() && omega > 0.0) {
        return Err(AnalysisError::InvalidOmega(omega));
    }
    let period = 2.0 * PI / omega;
    let start = t_first + transient_periods * period;
    // A relative slack of 1e-9 so that a signal of exactly N periods counts N.
    let periods = ((t_last - start) / period * (1.0 + 1e-9)).floor();
    if periods.is_nan() || periods < 1.0 {
        return Err(AnalysisError::WindowTooShort {
            start: t_first,
            end: t_last,
            period,
            transient: transient_periods * period,
        });
    }
    let periods = periods as usize;
    Ok(Window {
        start,
        end: (start + periods as Real * period).min(t_last),
        periods,
    })
}

/// Wraps a phase into (−π/2, 3π/2] (conventions: [0°, 360°) shifted to (−90°, 270°]).
pub fn wrap_phase(phase: Real) -> Real {
    let mut p = phase.rem_euclid(2.0 * PI);
    if p > 1.5 * PI {
        p -= 2.0 * PI;
    }
    p
}

fn check_signal(times: &[Real], values: &[Real]) -> Result<(), AnalysisError> {
    if times.len() != values.len() {
        return Err(AnalysisError::InvalidSignal(format!(
            "{} times but {} values",
            times.len(),
            values.len()
        )));
    }
    if times.len() < 2 {
        return Err(AnalysisError::InvalidSignal(
            "fewer than two samples".into(),
        ));
    }
    for (k, (t, x)) in times.iter().zip(values).enumerate() {
        if !t.is_finite() || !x.is_finite() {
            return Err(AnalysisError::InvalidSignal(format!(
                "sample {k} is not finite (t = {t}, value = {x})"
            )));
        }
        if k > 0 && *t < times[k - 1] {
            return Err(AnalysisError::InvalidSignal(format!(
                "time decreases at sample {k} ({} then {t})",
                times[k - 1]
            )));
        }
    }
    Ok(())
}

/// Refuses a window in which two consecutive samples (the window's ends included) are more
/// than 1/`SAMPLES_PER_PERIOD` of a period apart.
fn check_sampling(times: &[Real], omega: Real, window: Window) -> Result<(), AnalysisError> {
    let period = 2.0 * PI / omega;
    let limit = period / SAMPLES_PER_PERIOD as Real;
    let mut previous = window.start;
    let inside = times
        .iter()
        .copied()
        .filter(|t| *t > window.start && *t < window.end);
    for t in inside.chain(std::iter::once(window.end)) {
        if t - previous > limit {
            return Err(AnalysisError::Undersampled {
                gap: t - previous,
                at: previous,
                period,
            });
        }
        previous = t;
    }
    Ok(())
}

/// Linear interpolation of the signal at time `t` inside its range.
fn interpolate(times: &[Real], values: &[Real], t: Real) -> Real {
    let k = times.partition_point(|&s| s <= t).clamp(1, times.len() - 1);
    let (t0, t1) = (times[k - 1], times[k]);
    if t1 == t0 {
        return values[k];
    }
    let w = (t - t0) / (t1 - t0);
    values[k - 1] * (1.0 - w) + values[k] * w
}

/// First harmonic of `values(times)` at ω over `window`: the trapezoidal rule on the actual,
/// uneven samples (conventions), with the signal interpolated linearly at the window's ends.
pub fn first_harmonic(
    times: &[Real],
    values: &[Real],
    omega: Real,
    window: Window,
) -> Result<Harmonic, AnalysisError> {
    check_signal(times, values)?;
    if !(omega.is_finite() && omega > 0.0) {
        return Err(AnalysisError::InvalidOmega(omega));
    }
    let first = times[0];
    let last = times[times.len() - 1];
    if window.start < first || window.end > last || window.end <= window.start {
        return Err(AnalysisError::WindowTooShort {
            start: first,
            end: last,
            period: 2.0 * PI / omega,
            transient: window.start - first,
        });
    }
    check_sampling(times, omega, window)?;
    let inside = times
        .iter()
        .zip(values)
        .filter(|(t, _)| **t > window.start && **t < window.end)
        .map(|(t, x)| (*t, *x));
    let mut points = std::iter::once((window.start, interpolate(times, values, window.start)))
        .chain(inside)
        .chain(std::iter::once((
            window.end,
            interpolate(times, values, window.end),
        )));
    let (mut sine, mut cosine) = (0.0, 0.0);
    let (mut t_prev, mut x_prev) = points.next().expect("window start");
    let (mut s_prev, mut c_prev) = (omega * t_prev).sin_cos();
    for (t, x) in points {
        let (s, c) = (omega * t).sin_cos();
        let dt = t - t_prev;
        sine += 0.5 * dt * (x_prev * s_prev + x * s);
        cosine += 0.5 * dt * (x_prev * c_prev + x * c);
        (t_prev, x_prev, s_prev, c_prev) = (t, x, s, c);
    }
    let duration = window.end - window.start;
    let (a, b) = (2.0 * sine / duration, 2.0 * cosine / duration);
    Ok(Harmonic {
        amplitude: a.hypot(b),
        phase: wrap_phase((-b).atan2(a)),
        sine: a,
        cosine: b,
    })
}

/// First harmonics of a moment and of the roll angle, and the lag of the moment behind the angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Response {
    /// First harmonic of the moment.
    pub moment: Harmonic,
    /// First harmonic of the roll angle (its phase is the reference).
    pub angle: Harmonic,
    /// Phase lag of the moment behind the angle (rad), in (−π/2, 3π/2].
    pub phase_lag: Real,
    /// The window analysed.
    pub window: Window,
}

impl Response {
    /// In-phase part M·cos φ (follows the motion; fig. 8 horizontal axis).
    pub fn in_phase(&self) -> Real {
        self.moment.amplitude * self.phase_lag.cos()
    }

    /// Counteracting part M·sin φ (opposes the roll velocity; fig. 8 vertical axis).
    pub fn counteracting(&self) -> Real {
        self.moment.amplitude * self.phase_lag.sin()
    }
}

/// Amplitude and phase lag of `moments` against `angles` at ω, as done with the measured signals:
/// both first harmonics over the same window, the angle's phase as the reference. A reference
/// with no first harmonic at ω is refused (`AnalysisError::NoReference`).
pub fn response(
    times: &[Real],
    angles: &[Real],
    moments: &[Real],
    omega: Real,
    window: Window,
) -> Result<Response, AnalysisError> {
    let moment = first_harmonic(times, moments, omega, window)?;
    let angle = first_harmonic(times, angles, omega, window)?;
    let largest = times
        .iter()
        .zip(angles)
        .filter(|(t, _)| **t >= window.start && **t <= window.end)
        .fold(0.0, |m: Real, (_, a)| m.max(a.abs()));
    if angle.amplitude == 0.0 || angle.amplitude <= FLAT_REFERENCE_FRACTION * largest {
        return Err(AnalysisError::NoReference {
            omega,
            amplitude: angle.amplitude,
            largest,
        });
    }
    Ok(Response {
        moment,
        angle,
        phase_lag: wrap_phase(moment.phase - angle.phase),
        window,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uneven sample times: steps varying by ±40% around `mean_step`, deterministic.
    fn uneven_times(end: Real, mean_step: Real) -> Vec<Real> {
        let mut t = 0.0;
        let mut times = vec![t];
        let mut k: u64 = 1;
        while t < end {
            k = k
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let jitter = (k >> 11) as Real / (1u64 << 53) as Real;
            t = (t + mean_step * (0.6 + 0.8 * jitter)).min(end);
            times.push(t);
        }
        times
    }

    #[test]
    fn recovers_amplitude_and_phase_from_uneven_samples() {
        let omega = 2.65;
        let (amplitude, lag) = (1.7, 0.6);
        let times = uneven_times(12.0, 2e-4);
        // Offset and a 2ω component must not leak into the first harmonic over whole periods.
        let values: Vec<Real> = times
            .iter()
            .map(|t| 0.8 + amplitude * (omega * t - lag).sin() + 0.5 * (2.0 * omega * t).cos())
            .collect();
        let window = whole_period_window(0.0, 12.0, omega, 1.0).unwrap();
        let h = first_harmonic(&times, &values, omega, window).unwrap();
        // Trapezoid error ~ (ω dt)²/12 ≈ 3e-8 relative: 1e-6 holds with margin.
        assert!((h.amplitude - amplitude).abs() < 1e-6, "{h:?}");
        assert!((h.phase - lag).abs() < 1e-6, "{h:?}");
        assert_eq!(window.periods, 4);
    }

    #[test]
    fn lag_is_positive_when_the_moment_follows_the_angle() {
        let omega = 4.0;
        let times = uneven_times(10.0, 1e-4);
        let lag = 100.0_f64.to_radians();
        let angles: Vec<Real> = times
            .iter()
            .map(|t| 0.1 * (omega * t + 0.3).sin())
            .collect();
        let moments: Vec<Real> = times
            .iter()
            .map(|t| 2.0 * (omega * t + 0.3 - lag).sin())
            .collect();
        let window = whole_period_window(0.0, 10.0, omega, 0.0).unwrap();
        let r = response(&times, &angles, &moments, omega, window).unwrap();
        assert!((r.phase_lag - lag).abs() < 1e-6, "{r:?}");
        // 100° lag: counteracting part M sin φ positive, in-phase part negative.
        assert!(r.counteracting() > 0.0 && r.in_phase() < 0.0);
    }

    #[test]
    fn phase_wraps_into_the_conventional_range() {
        assert!((wrap_phase(-0.2) + 0.2).abs() < 1e-15);
        assert!((wrap_phase(-2.0) - (2.0 * PI - 2.0)).abs() < 1e-15);
        assert!((wrap_phase(1.6 * PI) + 0.4 * PI).abs() < 1e-12);
    }

    #[test]
    fn short_or_bad_signals_are_errors() {
        assert!(matches!(
            whole_period_window(0.0, 1.0, 2.0, 0.0),
            Err(AnalysisError::WindowTooShort { .. })
        ));
        assert!(matches!(
            whole_period_window(0.0, 1.0, Real::NAN, 0.0),
            Err(AnalysisError::InvalidOmega(_))
        ));
        let window = Window {
            start: 0.0,
            end: 1.0,
            periods: 1,
        };
        let err = first_harmonic(&[0.0, 0.5, 1.0], &[0.0, Real::NAN, 0.0], 2.0 * PI, window);
        assert!(matches!(err, Err(AnalysisError::InvalidSignal(_))));
    }
}
