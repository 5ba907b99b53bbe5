//! Numbers of a time series: cycle means, peak-to-peak, settling time,
//! ranges and a least-squares line, and the checks of their input.

use std::fmt;

/// Why a series or parameter was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnalysisError {
    /// `t` and `y` have different lengths.
    LengthMismatch {
        /// Length of `t` (or `x`).
        t: usize,
        /// Length of `y`.
        y: usize,
    },
    /// Fewer samples than the operation needs.
    TooShort {
        /// Minimum number of samples.
        needed: usize,
        /// Number of samples given.
        got: usize,
    },
    /// A sample is NaN or infinite.
    NonFinite {
        /// Index of the first offending sample.
        index: usize,
    },
    /// `t[index] <= t[index - 1]`.
    NotIncreasing {
        /// Index of the first offending time.
        index: usize,
    },
    /// A scalar parameter is out of range.
    InvalidParameter(&'static str),
    /// The requested window reaches before the start of the record.
    WindowTooLong,
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::LengthMismatch { t, y } => {
                write!(f, "length mismatch: {t} times/abscissae but {y} samples")
            }
            Self::TooShort { needed, got } => {
                write!(f, "too few samples: need {needed}, got {got}")
            }
            Self::NonFinite { index } => write!(f, "non-finite sample at index {index}"),
            Self::NotIncreasing { index } => {
                write!(f, "time not strictly increasing at index {index}")
            }
            Self::InvalidParameter(what) => write!(f, "invalid parameter: {what}"),
            Self::WindowTooLong => write!(f, "analysis window is longer than the record"),
        }
    }
}

impl std::error::Error for AnalysisError {}

/// A window may overshoot the record start by this fraction of its own
/// length and is then clamped, so a record of exactly `cycles` periods
/// sampled at `t = n*h` is not refused over rounding.
const WINDOW_SLACK: f64 = 1e-9;

/// Absolute floor on the scale used by [`steady_state_time`], so a signal
/// whose final mean is ~0 can still be judged settled.
pub const SETTLE_ABS_FLOOR: f64 = 1e-12;

/// Checks that `t`/`y` form a usable series: equal lengths, at least
/// `min_len` samples, all finite, `t` strictly increasing.
pub fn check_series(t: &[f64], y: &[f64], min_len: usize) -> Result<(), AnalysisError> {
    if t.len() != y.len() {
        return Err(AnalysisError::LengthMismatch {
            t: t.len(),
            y: y.len(),
        });
    }
    if t.len() < min_len {
        return Err(AnalysisError::TooShort {
            needed: min_len,
            got: t.len(),
        });
    }
    check_finite(t)?;
    check_finite(y)?;
    if let Some(i) = (1..t.len()).find(|&i| t[i] <= t[i - 1]) {
        return Err(AnalysisError::NotIncreasing { index: i });
    }
    Ok(())
}

pub(crate) fn check_finite(v: &[f64]) -> Result<(), AnalysisError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(AnalysisError::NonFinite { index }),
        None => Ok(()),
    }
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Start of the window `[t_end - cycles*period, t_end]`, clamped to the
/// record start within [`WINDOW_SLACK`]. Requires a checked series.
fn window_start(t: &[f64], period: f64, cycles: usize) -> Result<f64, AnalysisError> {
    if !(period.is_finite() && period > 0.0) {
        return Err(AnalysisError::InvalidParameter(
            "period must be finite and > 0",
        ));
    }
    if cycles == 0 {
        return Err(AnalysisError::InvalidParameter("cycles must be >= 1"));
    }
    let len = period * cycles as f64;
    let (t0, t_end) = (t[0], t[t.len() - 1]);
    let start = t_end - len;
    if !(start.is_finite() && start < t_end) {
        return Err(AnalysisError::InvalidParameter(
            "window too short to resolve at this time",
        ));
    }
    if start < t0 - WINDOW_SLACK * len {
        return Err(AnalysisError::WindowTooLong);
    }
    Ok(start.max(t0))
}

/// Linear interpolation at `s` on segment `(k - 1, k)`.
fn lerp_at(t: &[f64], y: &[f64], k: usize, s: f64) -> f64 {
    let w = (s - t[k - 1]) / (t[k] - t[k - 1]);
    y[k - 1] + (y[k] - y[k - 1]) * w
}

/// Trapezoidal integral of the linear interpolant over `[a, b]`, with
/// `t[0] <= a < b <= t[last]`.
fn integrate(t: &[f64], y: &[f64], a: f64, b: f64) -> f64 {
    let i = t.partition_point(|&ti| ti <= a); // t[i-1] <= a < t[i]
    let j = t.partition_point(|&tj| tj < b); // t[j-1] < b <= t[j]
    let ya = lerp_at(t, y, i, a);
    let yb = lerp_at(t, y, j, b);
    if i == j {
        return 0.5 * (ya + yb) * (b - a);
    }
    let mut acc = 0.5 * (ya + y[i]) * (t[i] - a);
    for k in i + 1..j {
        acc += 0.5 * (y[k - 1] + y[k]) * (t[k] - t[k - 1]);
    }
    acc + 0.5 * (y[j - 1] + yb) * (b - t[j - 1])
}

/// Mean of `y` over the last `cycles` whole periods, i.e. over
/// `[t_end - cycles*period, t_end]` by the trapezoidal rule with linear
/// interpolation at the window start. Whole periods cancel the ripple,
/// which is what a cycle-averaged speed needs.
///
/// `None` if the series is invalid (needs 2 samples), `period <= 0`,
/// `cycles == 0`, or the window is longer than the record.
pub fn cycle_mean(t: &[f64], y: &[f64], period: f64, cycles: usize) -> Option<f64> {
    check_series(t, y, 2).ok()?;
    let a = window_start(t, period, cycles).ok()?;
    let b = t[t.len() - 1];
    finite(integrate(t, y, a, b) / (b - a))
}

/// `max - min` of `y` over the last `cycles` periods (the same window as
/// [`cycle_mean`], including the interpolated value at its start).
pub fn peak_to_peak(t: &[f64], y: &[f64], period: f64, cycles: usize) -> Option<f64> {
    check_series(t, y, 2).ok()?;
    let a = window_start(t, period, cycles).ok()?;
    let first = t.partition_point(|&ti| ti < a); // t[first] >= a
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    if t[first] > a {
        let ya = lerp_at(t, y, first, a);
        lo = ya;
        hi = ya;
    }
    for &v in &y[first..] {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    finite(hi - lo)
}

/// Earliest period boundary after which `y` is settled in the cycle mean.
///
/// Exact rule: the record is cut into whole cycles counted back from the
/// end, cycle `j` spanning `[t_end - (j+1)*period, t_end - j*period]`
/// (only cycles that fit in the record; the earliest may overshoot the
/// start by a rounding slack). With `m_j` the cycle means and
/// `tol = rel_tol * max(|m_0|, SETTLE_ABS_FLOOR)`, let `J` be the largest
/// count such that `|m_j - m_0| < tol` for every `j < J`. The result is
/// `t_end - J*period` (clamped to `t[0]`), the start of the earliest cycle
/// of that unbroken settled run.
///
/// `None` if the series is invalid, `period` or `rel_tol` is not finite
/// and positive, fewer than 2 whole cycles fit, the period is shorter than
/// the mean sample spacing, or `J < 2` (not even the second-to-last cycle
/// agrees with the last: the signal never settles within the record).
pub fn steady_state_time(t: &[f64], y: &[f64], period: f64, rel_tol: f64) -> Option<f64> {
    check_series(t, y, 2).ok()?;
    if !(rel_tol.is_finite() && rel_tol > 0.0) {
        return None;
    }
    window_start(t, period, 2).ok()?;
    let (t0, t_end) = (t[0], t[t.len() - 1]);
    let whole = ((t_end - t0) / period * (1.0 + WINDOW_SLACK)).floor();
    if !(whole >= 2.0 && whole <= t.len() as f64) {
        return None;
    }
    let cycles = whole as usize;
    let cycle = |j: usize| -> Option<f64> {
        let b = t_end - j as f64 * period;
        let a = (t_end - (j + 1) as f64 * period).max(t0);
        (a < b).then(|| integrate(t, y, a, b) / (b - a))
    };
    let m0 = cycle(0)?;
    let tol = rel_tol * m0.abs().max(SETTLE_ABS_FLOOR);
    let mut settled = 1;
    while settled < cycles {
        match cycle(settled) {
            Some(m) if (m - m0).abs() < tol => settled += 1,
            _ => break,
        }
    }
    if settled < 2 {
        return None;
    }
    finite((t_end - settled as f64 * period).max(t0))
}

/// `(min, max)` of `y`; `None` if empty or any value is non-finite (a NaN
/// in a trajectory means the run failed and must not be hidden).
pub fn range(y: &[f64]) -> Option<(f64, f64)> {
    if y.is_empty() {
        return None;
    }
    check_finite(y).ok()?;
    let lo = y.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Some((lo, hi))
}

/// Ordinary least-squares line `y = slope*x + intercept` with the
/// coefficient of determination `r^2`, e.g. to judge whether speed is
/// nearly linear in frequency. `r^2 = 1` when `y` is constant (the line
/// fits exactly). `None` for mismatched lengths, fewer than 2 points,
/// non-finite values or all `x` equal. `x` need not be sorted.
pub fn linear_fit(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    if x.len() != y.len() || x.len() < 2 {
        return None;
    }
    check_finite(x).ok()?;
    check_finite(y).ok()?;
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (&a, &b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    if !(sxx > 0.0 && sxx.is_finite()) {
        return None;
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let r2 = if syy > 0.0 {
        (sxy * sxy / (sxx * syy)).clamp(0.0, 1.0)
    } else {
        1.0
    };
    (slope.is_finite() && intercept.is_finite() && r2.is_finite()).then_some((slope, intercept, r2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// Non-uniform but strictly increasing sample times on `[0, t_end]`.
    fn jittered_times(t_end: f64, h: f64) -> Vec<f64> {
        let mut t = vec![0.0];
        let mut k = 0.0f64;
        while *t.last().unwrap() < t_end {
            k += 1.0;
            let dt = h * (1.0 + 0.5 * (0.7 * k).sin());
            t.push((t.last().unwrap() + dt).min(t_end));
        }
        t
    }

    #[test]
    fn cycle_mean_of_offset_sinusoid_on_nonuniform_grid() {
        let (c, amp, period) = (0.37, 1.3, 0.8);
        let t = jittered_times(10.3, 1e-3);
        let y: Vec<f64> = t
            .iter()
            .map(|&s| c + amp * (TAU * s / period + 0.4).sin())
            .collect();
        for cycles in [1, 3, 12] {
            let m = cycle_mean(&t, &y, period, cycles).unwrap();
            assert!((m - c).abs() < 1e-5, "cycles {cycles}: {m}");
        }
        // A non-whole window does not cancel the ripple.
        let m = cycle_mean(&t, &y, 0.5 * period, 1).unwrap();
        assert!((m - c).abs() > 1e-2);
    }

    #[test]
    fn cycle_mean_is_exact_for_piecewise_linear_data() {
        let t: Vec<f64> = (0..60)
            .map(|k| 0.1 * k as f64 + 0.03 * (k as f64).sin())
            .collect();
        let y: Vec<f64> = t.iter().map(|&s| 2.0 * s + 1.0).collect();
        let (period, cycles) = (0.37, 3);
        let t_end = *t.last().unwrap();
        let w = period * cycles as f64;
        let expected = 2.0 * (t_end - 0.5 * w) + 1.0;
        let m = cycle_mean(&t, &y, period, cycles).unwrap();
        assert!((m - expected).abs() < 1e-12, "{m} vs {expected}");
        // Window equal to the whole record (rounding slack is absorbed).
        let whole = t_end - t[0];
        let m = cycle_mean(&t, &y, whole / 4.0, 4).unwrap();
        assert!((m - (t_end + t[0] + 1.0)).abs() < 1e-12);
        // Window inside a single sample interval.
        let m = cycle_mean(&t, &y, 1e-3, 1).unwrap();
        assert!((m - (2.0 * (t_end - 0.5e-3) + 1.0)).abs() < 1e-9);
    }

    #[test]
    fn cycle_mean_and_peak_to_peak_reject_degenerate_input() {
        let t = [0.0, 1.0, 2.0];
        let y = [1.0, 2.0, 3.0];
        assert_eq!(cycle_mean(&t, &y, 3.0, 1), None); // longer than record
        assert_eq!(cycle_mean(&t, &y, 1.0, 3), None);
        assert_eq!(cycle_mean(&t, &y, 0.0, 1), None);
        assert_eq!(cycle_mean(&t, &y, -1.0, 1), None);
        assert_eq!(cycle_mean(&t, &y, f64::NAN, 1), None);
        assert_eq!(cycle_mean(&t, &y, f64::INFINITY, 1), None);
        assert_eq!(cycle_mean(&t, &y, 1.0, 0), None);
        assert_eq!(cycle_mean(&t, &y, 1.0, usize::MAX), None);
        assert_eq!(cycle_mean(&t, &y[..2], 1.0, 1), None);
        assert_eq!(cycle_mean(&[0.0], &[1.0], 1.0, 1), None);
        assert_eq!(cycle_mean(&[], &[], 1.0, 1), None);
        assert_eq!(cycle_mean(&[0.0, 1.0, 1.0], &y, 0.5, 1), None);
        assert_eq!(cycle_mean(&[0.0, 2.0, 1.0], &y, 0.5, 1), None);
        assert_eq!(cycle_mean(&t, &[1.0, f64::NAN, 3.0], 1.0, 1), None);
        assert_eq!(cycle_mean(&[0.0, f64::NAN, 2.0], &y, 1.0, 1), None);
        assert_eq!(cycle_mean(&[0.0, 1e300, 1e308], &[0.0; 3], 1e-300, 1), None);
        assert_eq!(peak_to_peak(&t, &y, 3.0, 1), None);
        assert_eq!(peak_to_peak(&t, &y, 1.0, 0), None);
        assert_eq!(peak_to_peak(&t, &[f64::INFINITY, 2.0, 3.0], 1.0, 1), None);
        assert!((cycle_mean(&t, &y, 1.0, 2).unwrap() - 2.0).abs() < 1e-15);
    }

    #[test]
    fn check_series_reports_reasons() {
        use AnalysisError::*;
        assert_eq!(check_series(&[0.0, 1.0], &[0.0, 1.0], 2), Ok(()));
        assert_eq!(
            check_series(&[0.0], &[0.0, 1.0], 1),
            Err(LengthMismatch { t: 1, y: 2 })
        );
        assert_eq!(
            check_series(&[0.0], &[0.0], 2),
            Err(TooShort { needed: 2, got: 1 })
        );
        assert_eq!(
            check_series(&[0.0, 1.0], &[0.0, f64::NAN], 2),
            Err(NonFinite { index: 1 })
        );
        assert_eq!(
            check_series(&[0.0, 1.0, 1.0], &[0.0; 3], 2),
            Err(NotIncreasing { index: 2 })
        );
        for e in [
            LengthMismatch { t: 1, y: 2 },
            TooShort { needed: 2, got: 1 },
            NonFinite { index: 1 },
            NotIncreasing { index: 2 },
            InvalidParameter("period"),
            WindowTooLong,
        ] {
            assert!(!e.to_string().is_empty());
        }
    }

    #[test]
    fn peak_to_peak_of_sine_is_twice_amplitude_over_last_cycles_only() {
        let (amp, period) = (0.7, 0.5);
        let t = jittered_times(6.0, 1e-4);
        let y: Vec<f64> = t
            .iter()
            .map(|&s| {
                // A large transient before the analysed window must be ignored.
                let spike = if s < 2.0 { 10.0 } else { 0.0 };
                spike + amp * (TAU * s / period).sin()
            })
            .collect();
        let pp = peak_to_peak(&t, &y, period, 4).unwrap();
        assert!((pp - 2.0 * amp).abs() < 1e-6, "{pp}");
        // Interpolated window start counts: a ramp's range is the window.
        let t: Vec<f64> = (0..11).map(|k| k as f64).collect();
        let pp = peak_to_peak(&t, &t, 2.5, 1).unwrap();
        assert!((pp - 2.5).abs() < 1e-15);
    }

    /// Exact mean of (1 - e^{-t/tau}) (1 + a sin(w t)) over [t1, t2].
    fn exact_cycle_mean(tau: f64, a: f64, w: f64, t1: f64, t2: f64) -> f64 {
        let s = 1.0 / tau;
        // Antiderivatives of e^{-s t}, sin(w t), e^{-s t} sin(w t).
        let exp_int = |t: f64| -(-s * t).exp() / s;
        let sin_int = |t: f64| -(w * t).cos() / w;
        let es_int =
            |t: f64| (-s * t).exp() * (-s * (w * t).sin() - w * (w * t).cos()) / (s * s + w * w);
        let f = |t: f64| t + a * sin_int(t) - exp_int(t) - a * es_int(t);
        (f(t2) - f(t1)) / (t2 - t1)
    }

    #[test]
    fn steady_state_time_of_exponential_approach_with_ripple() {
        let (tau, a, period, rel_tol) = (0.8, 0.2, 0.25, 1e-3);
        let w = TAU / period;
        let t_end = 10.0;
        let t: Vec<f64> = (0..=100_000).map(|k| k as f64 * 1e-4).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&s| (1.0 - (-s / tau).exp()) * (1.0 + a * (w * s).sin()))
            .collect();
        let ts = steady_state_time(&t, &y, period, rel_tol).unwrap();

        // Apply the documented rule to the exact cycle means.
        let m = |j: usize| {
            let b = t_end - j as f64 * period;
            exact_cycle_mean(tau, a, w, b - period, b)
        };
        let m0 = m(0);
        let mut j = 1;
        while (m(j) - m0).abs() < rel_tol * m0.abs() {
            j += 1;
        }
        let expected = t_end - j as f64 * period;
        assert!((ts - expected).abs() < 1e-9, "{ts} vs {expected}");

        // And close to the envelope estimate: the deviation of a cycle
        // mean starting at t_c is ~ (tau/P)(1 - e^{-P/tau}) e^{-t_c/tau}.
        let c = tau / period * (1.0 - (-period / tau).exp());
        let t_star = tau * (c / rel_tol).ln();
        assert!(
            ts > t_star - period && ts < t_star + 2.0 * period,
            "{ts} vs {t_star}"
        );
    }

    #[test]
    fn steady_state_time_edge_cases() {
        let t: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.01).collect();
        // Constant signal: settled from the earliest whole-cycle boundary.
        let y = vec![2.0; t.len()];
        let ts = steady_state_time(&t, &y, 1.0, 1e-6).unwrap();
        assert!(ts.abs() < 1e-9, "{ts}");
        let ts = steady_state_time(&t, &y, 3.0, 1e-6).unwrap();
        assert!((ts - 1.0).abs() < 1e-9, "{ts}");
        // Zero-mean settled signal uses the absolute floor.
        let z = vec![0.0; t.len()];
        assert!(steady_state_time(&t, &z, 1.0, 1e-3).is_some());
        // Ramp never settles.
        assert_eq!(steady_state_time(&t, &t, 1.0, 1e-3), None);
        // Settles only at the very end: J would be 1.
        let y: Vec<f64> = t.iter().map(|&s| if s < 9.0 { 0.0 } else { 1.0 }).collect();
        assert_eq!(steady_state_time(&t, &y, 1.0, 1e-3), None);
        // Step at t = 4: settled from t = 4 (cycle [3, 4] still averages ~0).
        let y: Vec<f64> = t.iter().map(|&s| if s < 4.0 { 0.0 } else { 1.0 }).collect();
        let ts = steady_state_time(&t, &y, 1.0, 1e-3).unwrap();
        assert!((ts - 4.0).abs() < 1e-9, "{ts}");
        // Degenerate parameters and records.
        assert_eq!(steady_state_time(&t, &y, 6.0, 1e-3), None); // < 2 cycles
        assert_eq!(steady_state_time(&t, &y, 1e-4, 1e-3), None); // unresolved
        assert_eq!(steady_state_time(&t, &y, 0.0, 1e-3), None);
        assert_eq!(steady_state_time(&t, &y, 1.0, 0.0), None);
        assert_eq!(steady_state_time(&t, &y, 1.0, f64::NAN), None);
        assert_eq!(steady_state_time(&t[..1], &y[..1], 1.0, 1e-3), None);
        assert_eq!(steady_state_time(&t, &y[..5], 1.0, 1e-3), None);
    }

    #[test]
    fn range_finds_extremes_and_refuses_non_finite() {
        assert_eq!(range(&[3.0, -1.0, 2.5]), Some((-1.0, 3.0)));
        assert_eq!(range(&[4.0]), Some((4.0, 4.0)));
        assert_eq!(range(&[]), None);
        assert_eq!(range(&[1.0, f64::NAN]), None);
        assert_eq!(range(&[f64::NEG_INFINITY, 1.0]), None);
    }

    #[test]
    fn linear_fit_known_lines() {
        let x = [0.5, 1.0, 1.5, 2.0, 3.0];
        let y: Vec<f64> = x.iter().map(|v| 0.12 * v - 0.03).collect();
        let (m, b, r2) = linear_fit(&x, &y).unwrap();
        assert!((m - 0.12).abs() < 1e-14 && (b + 0.03).abs() < 1e-14);
        assert!((r2 - 1.0).abs() < 1e-12);

        // y = x + e with symmetric e: slope and intercept exact, r^2 known.
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [0.1, 0.9, 2.1, 2.9];
        let (m, b, r2) = linear_fit(&x, &y).unwrap();
        // By hand: Sxx = 5, Sxy = 4.8, Syy = 4.64, so slope 0.96,
        // intercept 1.5 - 0.96 * 1.5 = 0.06, r^2 = 4.8^2 / (5 * 4.64).
        let (sxx, sxy, syy) = (5.0, 4.8, 4.64);
        assert!((m - 0.96).abs() < 1e-14, "{m}");
        assert!((b - 0.06).abs() < 1e-14, "{b}");
        assert!((r2 - sxy * sxy / (sxx * syy)).abs() < 1e-14);
        assert!(r2 < 1.0 && r2 > 0.9);

        assert_eq!(
            linear_fit(&[1.0, 2.0, 3.0], &[4.0; 3]),
            Some((0.0, 4.0, 1.0))
        );
        assert_eq!(linear_fit(&[2.0, 2.0], &[1.0, 3.0]), None);
        assert_eq!(linear_fit(&[1.0], &[1.0]), None);
        assert_eq!(linear_fit(&[1.0, 2.0], &[1.0]), None);
        assert_eq!(linear_fit(&[1.0, f64::NAN], &[1.0, 2.0]), None);
    }
}
