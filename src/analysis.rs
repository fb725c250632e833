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
    /// A free decay has too few extrema to fit.
    #[error(
        "the free decay has {found} extrema, {skip} of them left out: at least two are needed to fit its frequency and decrement (a longer free part, or fewer left out)"
    )]
    TooFewPeaks {
        /// Extrema found.
        found: usize,
        /// Extrema left out at the start.
        skip: usize,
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

/// How much the response changes from one period of a window to the next: the sample standard
/// deviations (n − 1) of the first-harmonic amplitude and lag of each single period. A steady
/// periodic response gives zero; the window's own amplitude and lag are means over its periods,
/// so this says how far one more or one fewer period could move them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodSpread {
    /// Periods of the window analysed one by one.
    pub periods: usize,
    /// Standard deviation of the single periods' moment amplitudes (the moment's units).
    pub amplitude: Real,
    /// Standard deviation of the single periods' phase lags (rad), each taken within ±π of
    /// the first period's, so that lags either side of the wrap at 270° stay close.
    pub phase_lag: Real,
    /// The mean single-period amplitude of the window's later half minus its earlier half's
    /// (the middle period of an odd count left out): a response still settling drifts, a
    /// steady one only scatters.
    pub amplitude_drift: Real,
    /// The same for the phase lag (rad).
    pub phase_lag_drift: Real,
}

impl PeriodSpread {
    /// `unsteady_warning` for this spread of a response whose window amplitude is `amplitude`
    /// (the moment's units).
    pub fn unsteady_warning(&self, amplitude: Real) -> Option<String> {
        unsteady_warning(
            amplitude,
            self.amplitude,
            self.amplitude_drift,
            self.phase_lag_drift.to_degrees(),
        )
    }
}

/// A response whose window's halves differ by more than this fraction of its amplitude is
/// reported as unsteady: the convergence tolerance (3%), which a window drifting by
/// more cannot resolve.
pub const UNSTEADY_AMPLITUDE_DRIFT: Real = 0.03;

/// The same for the lag (degrees): the convergence tolerance's 3°.
pub const UNSTEADY_LAG_DRIFT_DEG: Real = 3.0;

/// A warning when a window's later half differs from its earlier half by more than
/// `UNSTEADY_AMPLITUDE_DRIFT` of `amplitude` or `UNSTEADY_LAG_DRIFT_DEG` (the drifts and the
/// single periods' standard deviation `amplitude_sd` in `amplitude`'s units, the lag's drift
/// in degrees); None for a steady one.
pub fn unsteady_warning(
    amplitude: Real,
    amplitude_sd: Real,
    amplitude_drift: Real,
    lag_drift_deg: Real,
) -> Option<String> {
    let relative = if amplitude > 0.0 {
        amplitude_drift / amplitude
    } else {
        0.0
    };
    let drifting = !(relative.abs() <= UNSTEADY_AMPLITUDE_DRIFT
        && lag_drift_deg.abs() <= UNSTEADY_LAG_DRIFT_DEG);
    drifting.then(|| {
        format!(
            "the response is not steady over the analysed window: its later half's mean amplitude \
             differs from the earlier half's by {:+.1}% and its lag by {lag_drift_deg:+.1}° \
             (single periods scatter by ± {:.1}%; flagged beyond {:.0}% or {UNSTEADY_LAG_DRIFT_DEG:.0}°): \
             it is still settling, or it changes from period to period more than the window \
             averages (--until-steady of slosh run and slosh sweep runs such a frequency on)",
            100.0 * relative,
            100.0 * amplitude_sd / amplitude,
            100.0 * UNSTEADY_AMPLITUDE_DRIFT,
        )
    })
}

/// The period-to-period spread (`PeriodSpread`) of the response of `moments` to `angles` at ω
/// over `window`: each of its whole periods analysed alone as `response` analyses the window.
/// None for a window of one period (no spread to measure).
pub fn period_spread(
    times: &[Real],
    angles: &[Real],
    moments: &[Real],
    omega: Real,
    window: Window,
) -> Result<Option<PeriodSpread>, AnalysisError> {
    if window.periods < 2 {
        return Ok(None);
    }
    let period = (window.end - window.start) / window.periods as Real;
    let mut amplitudes = Vec::with_capacity(window.periods);
    let mut lags = Vec::with_capacity(window.periods);
    for k in 0..window.periods {
        let start = window.start + k as Real * period;
        let single = Window {
            start,
            end: if k + 1 == window.periods {
                window.end
            } else {
                start + period
            },
            periods: 1,
        };
        let r = response(times, angles, moments, omega, single)?;
        amplitudes.push(r.moment.amplitude);
        lags.push(r.phase_lag);
    }
    let first = lags[0];
    for lag in &mut lags {
        *lag = first + (*lag - first + PI).rem_euclid(2.0 * PI) - PI;
    }
    Ok(Some(PeriodSpread {
        periods: window.periods,
        amplitude: sample_standard_deviation(&amplitudes),
        phase_lag: sample_standard_deviation(&lags),
        amplitude_drift: halves_drift(&amplitudes),
        phase_lag_drift: halves_drift(&lags),
    }))
}

/// Mean of the later half of at least two values minus the mean of the earlier half (the
/// middle value of an odd count in neither).
fn halves_drift(values: &[Real]) -> Real {
    let half = values.len() / 2;
    let mean = |part: &[Real]| part.iter().sum::<Real>() / part.len() as Real;
    mean(&values[values.len() - half..]) - mean(&values[..half])
}

/// √(Σ(x − x̄)²/(n − 1)) of at least two values.
fn sample_standard_deviation(values: &[Real]) -> Real {
    let n = values.len() as Real;
    let mean = values.iter().sum::<Real>() / n;
    (values.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / (n - 1.0)).sqrt()
}

/// Which extrema of a free decay are fitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extrema {
    /// The positive maxima only: one per cycle.
    Maxima,
    /// The maxima and the minima: one per half cycle, alternating in sign.
    Both,
}

impl Extrema {
    /// Cycles between successive extrema of this kind.
    fn cycles_per_extremum(self) -> Real {
        match self {
            Extrema::Maxima => 1.0,
            Extrema::Both => 0.5,
        }
    }
}

/// A free decay's extrema and the damping they give: the signal taken as
/// A e^{−ζω_n t} cos(ω_d t + φ) about zero.
#[derive(Debug, Clone, PartialEq)]
pub struct FreeDecay {
    /// Times of the extrema (s), each the vertex of the parabola through the three samples
    /// around the largest |value| of its half cycle.
    pub peak_times: Vec<Real>,
    /// Their values (signed).
    pub peak_values: Vec<Real>,
    /// Leading extrema left out of the fits (higher modes and the start still in them).
    pub skipped: usize,
    /// Damped frequency ω_d = 2π/T_d (rad/s), T_d from the least-squares line of the fitted
    /// extrema's times against their index.
    pub damped_frequency: Real,
    /// Logarithmic decrement δ per cycle: minus the least-squares slope of ln|extremum|
    /// against the index, per cycle.
    pub log_decrement: Real,
    /// ζ = δ/√(4π² + δ²), from δ = 2πζ/√(1 − ζ²) of a linear oscillator.
    pub damping_ratio: Real,
    /// Decay rate of the envelope ζω_n = δ/T_d (1/s).
    pub decay_rate: Real,
    /// The fitted envelope's value at t = 0: |signal| ≈ `envelope_at_zero`·e^{−ζω_n t}.
    pub envelope_at_zero: Real,
}

impl FreeDecay {
    /// The fitted envelope A0 e^{−ζω_n t} at time t.
    pub fn envelope(&self, t: Real) -> Real {
        self.envelope_at_zero * (-self.decay_rate * t).exp()
    }
}

/// The extrema of a free decay, one per half cycle: the signal is cut at its sign changes and
/// each half cycle bounded by two of them gives its largest |value|, refined by the vertex of
/// the parabola through it and its two neighbours. A sign change counts only once the signal
/// has gone past ±`hysteresis` (0 for a smooth signal; above the noise for a noisy one), so
/// noise near a zero crossing does not split a half cycle, and only `min_half_cycle` seconds or
/// more after the last one that counted (0 for any; a fraction of the expected half period for
/// a noisy signal). The half cycles before the first and after the last sign change are
/// incomplete and left out.
pub fn decay_extrema(
    times: &[Real],
    values: &[Real],
    which: Extrema,
    hysteresis: Real,
    min_half_cycle: Real,
) -> (Vec<Real>, Vec<Real>) {
    let (mut peak_times, mut peaks) = (Vec::new(), Vec::new());
    let n = values.len().min(times.len());
    let side = |y: Real| {
        if y > hysteresis {
            1
        } else if y < -hysteresis {
            -1
        } else {
            0
        }
    };
    // The current half cycle's sign, whether it began at a sign change, and its largest |y|.
    let mut sign = 0;
    let mut complete = false;
    let mut largest: Option<usize> = None;
    let mut changed_at = Real::NEG_INFINITY;
    for k in 0..n {
        let s = side(values[k]);
        if s != 0 && s != sign && times[k] - changed_at >= min_half_cycle {
            changed_at = times[k];
            if let (true, Some(at)) = (complete, largest) {
                if sign > 0 || which == Extrema::Both {
                    let (t, y) = extremum(times, values, at, sign as Real);
                    peak_times.push(t);
                    peaks.push(y);
                }
            }
            complete = sign != 0;
            sign = s;
            largest = None;
        }
        if sign != 0 && values[k] * sign as Real > 0.0 {
            match largest {
                Some(at) if values[at].abs() >= values[k].abs() => {}
                _ => largest = Some(k),
            }
        }
    }
    (peak_times, peaks)
}

/// The vertex of the parabola through the samples around `at` (of `sign`·values a maximum),
/// or the sample itself at the series' ends or where the three do not curve that way.
fn extremum(times: &[Real], values: &[Real], at: usize, sign: Real) -> (Real, Real) {
    if at == 0 || at + 1 >= values.len() {
        return (times[at], values[at]);
    }
    let t = [times[at - 1], times[at], times[at + 1]];
    let y = [values[at - 1], values[at], values[at + 1]].map(|v| sign * v);
    let (tv, yv) = parabola_vertex(t, y);
    (tv, sign * yv)
}

/// The vertex (t, value) of the parabola through three samples (uneven times allowed); the
/// middle sample where they do not curve down.
pub fn parabola_vertex(t: [Real; 3], y: [Real; 3]) -> (Real, Real) {
    let (d1, d2) = (t[1] - t[0], t[2] - t[1]);
    if d1 <= 0.0 || d2 <= 0.0 {
        return (t[1], y[1]);
    }
    let (s1, s2) = ((y[1] - y[0]) / d1, (y[2] - y[1]) / d2);
    let curvature = (s2 - s1) / (t[2] - t[0]); // the parabola's a in y = a (t − t_v)² + y_v
    if curvature >= 0.0 {
        return (t[1], y[1]);
    }
    // Slope at the middle of each interval: s1 at (t0+t1)/2, s2 at (t1+t2)/2; zero between.
    let mid1 = 0.5 * (t[0] + t[1]);
    let vertex = mid1 - s1 / (2.0 * curvature);
    let value = y[1] + s1 * (vertex - t[1]) + curvature * (vertex - t[1]) * (vertex - t[0]);
    (vertex, value)
}

/// Slope and intercept of the least-squares line through (x, y).
fn least_squares_line(x: &[Real], y: &[Real]) -> (Real, Real) {
    let n = x.len() as Real;
    let (mx, my) = (x.iter().sum::<Real>() / n, y.iter().sum::<Real>() / n);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
    }
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}

/// Fits a free decay: its extrema (`decay_extrema`, every sign change past ±`hysteresis`
/// counted) and their fit (`fit_extrema`).
pub fn fit_free_decay(
    times: &[Real],
    values: &[Real],
    which: Extrema,
    hysteresis: Real,
    skip: usize,
) -> Result<FreeDecay, AnalysisError> {
    check_signal(times, values)?;
    let (peak_times, peak_values) = decay_extrema(times, values, which, hysteresis, 0.0);
    fit_extrema(peak_times, peak_values, which, skip)
}

/// Fits a free decay's extrema (times and signed values, of the kind `which`): the first
/// `skip` left out, then the least-squares lines of their times and of ln|value| against their
/// index, which give the damped period and the logarithmic decrement, and
/// ζ = δ/√(4π² + δ²) (a linear oscillator's δ = 2πζ/√(1 − ζ²); e.g. Thomson & Dahleh, *Theory
/// of Vibration with Applications*, §2.6). Fewer than two extrema left to fit is an error.
pub fn fit_extrema(
    peak_times: Vec<Real>,
    peak_values: Vec<Real>,
    which: Extrema,
    skip: usize,
) -> Result<FreeDecay, AnalysisError> {
    let fitted = peak_times.len().min(peak_values.len()).saturating_sub(skip);
    if fitted < 2 {
        return Err(AnalysisError::TooFewPeaks {
            found: peak_times.len(),
            skip,
        });
    }
    let index: Vec<Real> = (0..fitted).map(|k| k as Real).collect();
    let logs: Vec<Real> = peak_values[skip..].iter().map(|y| y.abs().ln()).collect();
    let (spacing, first_time) = least_squares_line(&index, &peak_times[skip..]);
    let (log_slope, first_log) = least_squares_line(&index, &logs);
    let per_cycle = 1.0 / which.cycles_per_extremum();
    let period = spacing * per_cycle;
    let log_decrement = -log_slope * per_cycle;
    let decay_rate = log_decrement / period;
    Ok(FreeDecay {
        damped_frequency: 2.0 * PI / period,
        log_decrement,
        damping_ratio: log_decrement / (4.0 * PI * PI + log_decrement * log_decrement).sqrt(),
        decay_rate,
        // ln|y| = first_log + log_slope·k with t = first_time + spacing·k.
        envelope_at_zero: (first_log + decay_rate * first_time).exp(),
        skipped: skip,
        peak_times,
        peak_values,
    })
}

/// The centred moving average of `values(times)` over a window of `width` seconds, at the
/// samples whose whole window lies inside the signal: (times, averages). The signal is taken
/// as linear between samples (uneven times allowed) and integrated exactly. A linear,
/// time-invariant filter: a damped sinusoid e^{(−σ + iω)t} comes out multiplied by a constant,
/// so its frequency and decay rate are kept (its amplitude scaled by about
/// sin(ωw/2)/(ωw/2)), while components near and above 2π/w are cut.
pub fn moving_average(times: &[Real], values: &[Real], width: Real) -> (Vec<Real>, Vec<Real>) {
    let n = times.len().min(values.len());
    if n < 2 || width.is_nan() || width <= 0.0 {
        return (times[..n].to_vec(), values[..n].to_vec());
    }
    // Prefix integrals at the samples (trapezoids: exact for the piecewise-linear signal).
    let mut prefix = Vec::with_capacity(n);
    prefix.push(0.0);
    for k in 1..n {
        let last = prefix[k - 1];
        prefix.push(last + 0.5 * (times[k] - times[k - 1]) * (values[k] + values[k - 1]));
    }
    // The integral from times[0] to t, t inside segment j (times[j] ≤ t ≤ times[j + 1]).
    let integral = |j: usize, t: Real| {
        let span = times[j + 1] - times[j];
        let s = t - times[j];
        let slope = if span > 0.0 {
            (values[j + 1] - values[j]) / span
        } else {
            0.0
        };
        prefix[j] + values[j] * s + 0.5 * slope * s * s
    };
    let half = 0.5 * width;
    let (mut out_times, mut out_values) = (Vec::new(), Vec::new());
    let (mut low, mut high) = (0, 0);
    for k in 0..n {
        let (a, b) = (times[k] - half, times[k] + half);
        if a < times[0] || b > times[n - 1] {
            continue;
        }
        while low + 2 < n && times[low + 1] <= a {
            low += 1;
        }
        while high + 2 < n && times[high + 1] <= b {
            high += 1;
        }
        out_times.push(times[k]);
        out_values.push((integral(high, b) - integral(low, a)) / width);
    }
    (out_times, out_values)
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

    /// Uneven samples of 0.3 + A_k sin(ωt − φ_k) in period k of 2π/ω, one period per entry of
    /// `amplitudes` and `lags`, and of the roll sin ωt.
    fn piecewise_response(
        omega: Real,
        amplitudes: &[Real],
        lags: &[Real],
    ) -> (Vec<Real>, Vec<Real>, Vec<Real>) {
        let period = 2.0 * PI / omega;
        let times = uneven_times(amplitudes.len() as Real * period, 2e-4);
        let piece = |t: Real| ((t / period) as usize).min(amplitudes.len() - 1);
        let moments = times
            .iter()
            .map(|&t| 0.3 + amplitudes[piece(t)] * (omega * t - lags[piece(t)]).sin())
            .collect();
        let angles = times.iter().map(|&t| (omega * t).sin()).collect();
        (times, angles, moments)
    }

    /// The period spread of `piecewise_response` over all its periods, the lags in degrees.
    fn spread_of(omega: Real, amplitudes: &[Real], lags_deg: &[Real]) -> PeriodSpread {
        let lags: Vec<Real> = lags_deg.iter().map(|l| l.to_radians()).collect();
        let (times, angles, moments) = piecewise_response(omega, amplitudes, &lags);
        let window = whole_period_window(0.0, *times.last().unwrap(), omega, 0.0).unwrap();
        period_spread(&times, &angles, &moments, omega, window)
            .unwrap()
            .unwrap()
    }

    #[test]
    fn a_steady_response_has_no_period_spread() {
        let omega = 2.65;
        let (times, angles, moments) = piecewise_response(omega, &[1.7; 6], &[0.6; 6]);
        let window = whole_period_window(0.0, *times.last().unwrap(), omega, 0.0).unwrap();
        let spread = period_spread(&times, &angles, &moments, omega, window)
            .unwrap()
            .unwrap();
        assert_eq!(spread.periods, 6);
        // The trapezoidal rule's error, (ωΔt)²/12 ≈ 2e-8 of the amplitude at Δt = 2e-4 s, is
        // nearly the same in every period: 1e-6 bounds what is left of it.
        assert!(spread.amplitude < 1e-6 * 1.7, "{spread:?}");
        assert!(spread.phase_lag < 1e-6, "{spread:?}");
        assert!(spread.amplitude_drift.abs() < 1e-6 * 1.7, "{spread:?}");
        assert!(spread.phase_lag_drift.abs() < 1e-6, "{spread:?}");
        let warning = spread.unsteady_warning(1.7);
        assert_eq!(warning, None);
        // One period: nothing to compare.
        let one = whole_period_window(0.0, 2.0 * PI / omega, omega, 0.0).unwrap();
        assert_eq!(
            period_spread(&times, &angles, &moments, omega, one).unwrap(),
            None
        );
    }

    #[test]
    fn the_period_spread_is_the_standard_deviation_of_the_single_periods() {
        let omega = 2.65;
        let amplitudes = [1.0, 1.2, 0.9, 1.1];
        // Lags either side of the wrap at 270°: 272° is read as −88°.
        let lags_deg: [Real; 4] = [268.0, 272.0, 266.0, 270.0];
        let spread = spread_of(omega, &amplitudes, &lags_deg);
        let sd = |x: &[Real]| {
            let mean = x.iter().sum::<Real>() / x.len() as Real;
            (x.iter().map(|v| (v - mean) * (v - mean)).sum::<Real>() / (x.len() - 1) as Real).sqrt()
        };
        // By hand: sd(1.0, 1.2, 0.9, 1.1) = 0.1291, sd(268°, 272°, 266°, 270°) = 2.582°.
        // The jumps between periods are smeared over one sample step at the period ends: an
        // error of about Δt/T ≈ 1e-4 of a jump, so 1e-3 of the spread bounds it.
        let (amplitude, lag) = (sd(&amplitudes), sd(&lags_deg));
        assert!((amplitude - 0.129_099).abs() < 1e-6 && (lag - 2.581_989).abs() < 1e-6);
        assert!(
            (spread.amplitude / amplitude - 1.0).abs() < 1e-3,
            "{spread:?} against {amplitude}"
        );
        assert!(
            (spread.phase_lag.to_degrees() / lag - 1.0).abs() < 1e-3,
            "{spread:?} against {lag}°"
        );
    }

    #[test]
    fn a_settling_response_drifts_between_the_window_halves() {
        let omega = 4.87;
        // Five periods: the middle one is in neither half. By hand: (1.10 + 1.12)/2 −
        // (1.00 + 1.02)/2 = 0.10, a drift of 9.5% of an amplitude of 1.05;
        // lags (52° + 53°)/2 − (50° + 50°)/2 = 2.5°, under the 3°.
        let amplitudes = [1.00, 1.02, 9.0, 1.10, 1.12];
        let lags_deg: [Real; 5] = [50.0, 50.0, 80.0, 52.0, 53.0];
        let spread = spread_of(omega, &amplitudes, &lags_deg);
        // As in the spread's test: the jumps' smearing is about 1e-4 of a jump of 8.
        assert!((spread.amplitude_drift - 0.10).abs() < 2e-3, "{spread:?}");
        assert!(
            (spread.phase_lag_drift.to_degrees() - 2.5).abs() < 0.05,
            "{spread:?}"
        );
        let warning = spread
            .unsteady_warning(1.05)
            .expect("a 9.5% drift is flagged");
        assert!(warning.contains("+9.5%"), "{warning}");
        // The lag alone past 3° is flagged too; 3% and 3° themselves are not.
        assert!(unsteady_warning(1.0, 0.0, 0.0, -3.5).is_some());
        assert_eq!(unsteady_warning(1.0, 0.0, 0.03, 3.0), None);
        assert!(unsteady_warning(1.0, 0.0, -0.031, 0.0).is_some());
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

    #[test]
    fn the_parabola_vertex_of_samples_of_a_parabola_is_exact() {
        let f = |t: Real| 3.0 - 2.0 * (t - 0.37).powi(2);
        let t = [0.2, 0.33, 0.5];
        let (tv, yv) = parabola_vertex(t, t.map(f));
        // A parabola through three of its points is itself: rounding only.
        assert!(
            (tv - 0.37).abs() < 1e-12 && (yv - 3.0).abs() < 1e-12,
            "{tv} {yv}"
        );
    }

    /// A e^{−ζω_n t} cos(ω_d t + φ) on uneven samples, with ω_d = ω_n √(1 − ζ²).
    fn damped_sinusoid(zeta: Real, omega_n: Real, end: Real, step: Real) -> (Vec<Real>, Vec<Real>) {
        let times = uneven_times(end, step);
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        let values = times
            .iter()
            .map(|t| 2.5 * (-zeta * omega_n * t).exp() * (omega_d * t + 0.4).cos())
            .collect();
        (times, values)
    }

    #[test]
    fn a_free_decay_fit_recovers_the_damping_ratio_and_frequency_of_a_damped_sinusoid() {
        let (zeta, omega_n): (Real, Real) = (0.035, 2.65);
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        let (times, values) = damped_sinusoid(zeta, omega_n, 15.0 * 2.0 * PI / omega_n, 2e-4);
        for which in [Extrema::Both, Extrema::Maxima] {
            let fit = fit_free_decay(&times, &values, which, 0.0, 2).unwrap();
            // The extrema of e^{−σt} cos(ω_d t + φ) are at ω_d t + φ = nπ − atan(σ/ω_d): evenly
            // spaced by T_d/2 and exactly e^{−σ T_d/2} apart, so both fits are exact but for the
            // parabola's error at samples ~2e-4 s apart, (ω dt)⁴ ~ 1e-10 relative; 1e-6.
            assert!(
                (fit.damped_frequency / omega_d - 1.0).abs() < 1e-6,
                "{which:?} {fit:?}"
            );
            assert!(
                (fit.damping_ratio / zeta - 1.0).abs() < 1e-6,
                "{which:?} {fit:?}"
            );
            assert!((fit.decay_rate / (zeta * omega_n) - 1.0).abs() < 1e-6);
            let expected = match which {
                Extrema::Both => 28,
                Extrema::Maxima => 14,
            };
            // 15 periods from a phase of 0.4 rad: 30 sign changes, 29 whole half cycles less the
            // last's, or 14 whole positive ones.
            assert!(
                (fit.peak_times.len() as i64 - expected).abs() <= 1,
                "{which:?}: {} extrema",
                fit.peak_times.len()
            );
            // The envelope through the extrema, whose |value| is A e^{−σt}·|cos(atan(σ/ω_d))|.
            let tilt = (zeta * omega_n / omega_d).atan().cos();
            let t = fit.peak_times[5];
            let exact = 2.5 * tilt * (-zeta * omega_n * t).exp();
            assert!((fit.envelope(t) / exact - 1.0).abs() < 1e-6, "{fit:?}");
        }
    }

    #[test]
    fn noise_near_the_zero_crossings_does_not_split_half_cycles_past_the_hysteresis() {
        let (zeta, omega_n) = (0.02, 2.65);
        let (times, mut values) = damped_sinusoid(zeta, omega_n, 10.0 * 2.0 * PI / omega_n, 2e-3);
        // Alternating ±0.01: sign changes on every sample near each zero without hysteresis.
        for (k, v) in values.iter_mut().enumerate() {
            *v += if k % 2 == 0 { 0.01 } else { -0.01 };
        }
        let (noisy, _) = decay_extrema(&times, &values, Extrema::Both, 0.0, 0.0);
        let (clean, _) = decay_extrema(&times, &values, Extrema::Both, 0.05, 0.0);
        // A quarter period between counted sign changes: the noise's are samples apart.
        let quarter = 0.25 * 2.0 * PI / omega_n;
        let (spaced, _) = decay_extrema(&times, &values, Extrema::Both, 0.0, quarter);
        assert!(noisy.len() > 40, "{} extrema", noisy.len());
        // 10 periods: 19 whole half cycles (±1 for the phase).
        for found in [clean.len(), spaced.len()] {
            assert!((found as i64 - 19).abs() <= 1, "{found} extrema");
        }
    }

    #[test]
    fn a_decay_with_too_few_extrema_is_an_error() {
        let (times, values) = damped_sinusoid(0.05, 2.0, 2.0, 1e-3);
        assert!(matches!(
            fit_free_decay(&times, &values, Extrema::Both, 0.0, 2),
            Err(AnalysisError::TooFewPeaks { .. })
        ));
    }

    #[test]
    fn a_moving_average_scales_a_damped_sinusoid_by_a_constant() {
        let (zeta, omega_n): (Real, Real) = (0.05, 2.65);
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        let (times, values) = damped_sinusoid(zeta, omega_n, 12.0, 1e-3);
        let width = 0.25 * 2.0 * PI / omega_n;
        let (t, y) = moving_average(&times, &values, width);
        assert!(t[0] >= 0.5 * width && *t.last().unwrap() <= 12.0 - 0.5 * width);
        // The filter's gain on e^{(−σ + iω)t}: (e^{s w/2} − e^{−s w/2})/(s w), s = −σ + iω_d; the
        // output is the input's analytic form times it. Check the real part at the samples.
        let sigma = zeta * omega_n;
        let (sr, si) = (-sigma * width / 2.0, omega_d * width / 2.0);
        // sinh(s w/2)/(s w/2) in complex arithmetic.
        let (sh_r, sh_i) = (sr.sinh() * si.cos(), sr.cosh() * si.sin());
        let den = sr * sr + si * si;
        let (g_r, g_i) = ((sh_r * sr + sh_i * si) / den, (sh_i * sr - sh_r * si) / den);
        for (tk, yk) in t.iter().zip(&y).step_by(97) {
            // 2.5 e^{−σt} e^{i(ω_d t + 0.4)} times the gain, real part.
            let (c, s) = ((omega_d * tk + 0.4).cos(), (omega_d * tk + 0.4).sin());
            let expected = 2.5 * (-sigma * tk).exp() * (g_r * c - g_i * s);
            // Exact integration of the linear interpolant: its error against the true signal
            // is (ω dt)²/12 ~ 6e-7 relative; 1e-5 of the amplitude.
            assert!(
                (yk - expected).abs() < 1e-5 * 2.5,
                "t = {tk}: {yk} vs {expected}"
            );
        }
    }
}
