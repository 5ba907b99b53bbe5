//! The least-squares circle through points (e.g. a turning radius from a
//! trajectory): an algebraic (Kasa) start refined by Gauss-Newton.

use crate::analysis::series::check_finite;

/// Result of [`fit_circle`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Centre `(x, y)`.
    pub center: (f64, f64),
    /// Radius, > 0.
    pub radius: f64,
    /// RMS of the geometric residuals `|p_i - c| - r`; ~0 for points on a
    /// circle, clearly > 0 for a spiral or drifting circle.
    pub rms_residual: f64,
}

/// Maximum Gauss-Newton refinements after the algebraic fit.
const GN_ITERATIONS: usize = 50;

/// Least-squares circle through the points `(x_i, y_i)`, e.g. to measure
/// a turning radius from a trajectory.
///
/// An algebraic (Kasa) fit in coordinates centred on the data mean and
/// scaled to unit RMS spread gives the start, then Gauss-Newton steps on
/// the geometric distance remove the Kasa bias on short noisy arcs (a
/// step is only taken if it lowers the cost). `None` for mismatched
/// lengths, fewer than 3 points, non-finite values, coincident or
/// collinear points.
pub fn fit_circle(x: &[f64], y: &[f64]) -> Option<Circle> {
    let frame = Frame::new(x, y)?;
    let kasa = kasa_fit(&frame)?;
    let p = gauss_newton(&frame, kasa);
    frame.circle(p)
}

/// Points translated to their mean and scaled to unit RMS distance, so the
/// normal equations are well conditioned whatever the units and offset.
struct Frame {
    cx: f64,
    cy: f64,
    scale: f64,
    u: Vec<f64>,
    v: Vec<f64>,
}

impl Frame {
    fn new(x: &[f64], y: &[f64]) -> Option<Self> {
        if x.len() != y.len() || x.len() < 3 {
            return None;
        }
        check_finite(x).ok()?;
        check_finite(y).ok()?;
        let n = x.len() as f64;
        let cx = x.iter().sum::<f64>() / n;
        let cy = y.iter().sum::<f64>() / n;
        let ms = x
            .iter()
            .zip(y)
            .map(|(a, b)| (a - cx).powi(2) + (b - cy).powi(2))
            .sum::<f64>()
            / n;
        let scale = ms.sqrt();
        if !(scale.is_finite() && scale > 0.0) {
            return None;
        }
        Some(Self {
            cx,
            cy,
            scale,
            u: x.iter().map(|a| (a - cx) / scale).collect(),
            v: y.iter().map(|b| (b - cy) / scale).collect(),
        })
    }

    /// Back to original units, with the geometric RMS residual.
    fn circle(&self, [a, b, r]: [f64; 3]) -> Option<Circle> {
        let n = self.u.len() as f64;
        let ss: f64 = self
            .u
            .iter()
            .zip(&self.v)
            .map(|(u, v)| ((u - a).hypot(v - b) - r).powi(2))
            .sum();
        let c = Circle {
            center: (self.cx + self.scale * a, self.cy + self.scale * b),
            radius: self.scale * r,
            rms_residual: self.scale * (ss / n).sqrt(),
        };
        let ok = c.center.0.is_finite()
            && c.center.1.is_finite()
            && c.radius.is_finite()
            && c.radius > 0.0
            && c.rms_residual.is_finite();
        ok.then_some(c)
    }
}

/// Algebraic fit: minimise sum (u^2 + v^2 + D u + E v + F)^2, giving centre
/// `(-D/2, -E/2)` and radius `sqrt(a^2 + b^2 - F)` in frame units.
fn kasa_fit(fr: &Frame) -> Option<[f64; 3]> {
    let n = fr.u.len() as f64;
    let mut m = [[0.0; 3]; 3];
    let mut rhs = [0.0; 3];
    for (&u, &v) in fr.u.iter().zip(&fr.v) {
        let row = [u, v, 1.0];
        let z = u * u + v * v;
        for r in 0..3 {
            for c in 0..3 {
                m[r][c] += row[r] * row[c] / n;
            }
            rhs[r] -= z * row[r] / n;
        }
    }
    let [d, e, f] = solve3(m, rhs)?;
    let (a, b) = (-0.5 * d, -0.5 * e);
    let r2 = a * a + b * b - f;
    (r2.is_finite() && r2 > 0.0).then(|| [a, b, r2.sqrt()])
}

/// Sum of squared geometric residuals, and the Gauss-Newton normal
/// equations `(J^T J, -J^T r)` at `p = [a, b, r]`. `None` if a point sits
/// on the centre (direction undefined).
fn gn_system(fr: &Frame, [a, b, r]: [f64; 3]) -> Option<(f64, [[f64; 3]; 3], [f64; 3])> {
    let mut cost = 0.0;
    let mut jtj = [[0.0; 3]; 3];
    let mut g = [0.0; 3];
    for (&u, &v) in fr.u.iter().zip(&fr.v) {
        let d = (u - a).hypot(v - b);
        if d <= f64::EPSILON {
            return None;
        }
        let res = d - r;
        let jac = [-(u - a) / d, -(v - b) / d, -1.0];
        cost += res * res;
        for i in 0..3 {
            for k in 0..3 {
                jtj[i][k] += jac[i] * jac[k];
            }
            g[i] -= jac[i] * res;
        }
    }
    Some((cost, jtj, g))
}

fn geometric_cost(fr: &Frame, p: [f64; 3]) -> Option<f64> {
    gn_system(fr, p).map(|(c, _, _)| c)
}

/// Gauss-Newton on the geometric distance from `p0`; returns the best
/// point reached (at worst `p0`).
fn gauss_newton(fr: &Frame, p0: [f64; 3]) -> [f64; 3] {
    let mut p = p0;
    for _ in 0..GN_ITERATIONS {
        let Some((cost, jtj, g)) = gn_system(fr, p) else {
            break;
        };
        let Some(step) = solve3(jtj, g) else {
            break;
        };
        let cand = [p[0] + step[0], p[1] + step[1], p[2] + step[2]];
        if !(cand.iter().all(|v| v.is_finite()) && cand[2] > 0.0) {
            break;
        }
        match geometric_cost(fr, cand) {
            Some(c) if c <= cost => p = cand,
            _ => break,
        }
        let size = step.iter().map(|s| s.abs()).fold(0.0, f64::max);
        if size <= 1e-15 * (1.0 + p[2]) {
            break;
        }
    }
    p
}

/// Relative pivot threshold below which a 3x3 system counts as singular.
const PIVOT_TOL: f64 = 1e-12;

/// Gaussian elimination with partial pivoting. `None` if a pivot is below
/// `PIVOT_TOL` times the largest entry (singular, e.g. collinear points).
fn solve3(mut m: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    if !m.iter().flatten().chain(&b).all(|v| v.is_finite()) {
        return None;
    }
    let scale = m.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
    if scale == 0.0 {
        return None;
    }
    for col in 0..3 {
        let piv = (col..3).max_by(|&i, &k| m[i][col].abs().total_cmp(&m[k][col].abs()))?;
        let p = m[piv][col].abs();
        if p.is_nan() || p <= PIVOT_TOL * scale {
            return None;
        }
        m.swap(col, piv);
        b.swap(col, piv);
        let pivot_row = m[col];
        for row in col + 1..3 {
            let factor = m[row][col] / pivot_row[col];
            for (dst, src) in m[row].iter_mut().zip(&pivot_row).skip(col) {
                *dst -= factor * src;
            }
            b[row] -= factor * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let tail: f64 = (row + 1..3).map(|k| m[row][k] * x[k]).sum();
        x[row] = (b[row] - tail) / m[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI, TAU};

    /// Deterministic pseudo-noise in [-1, 1] (64-bit LCG).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
            })
            .collect()
    }

    fn arc(cx: f64, cy: f64, r: f64, a0: f64, a1: f64, n: usize) -> (Vec<f64>, Vec<f64>) {
        (0..n)
            .map(|k| {
                let a = a0 + (a1 - a0) * k as f64 / (n - 1) as f64;
                (cx + r * a.cos(), cy + r * a.sin())
            })
            .unzip()
    }

    #[test]
    fn fit_circle_recovers_noiseless_arc_and_full_circle() {
        for (cx, cy, r, a0, a1, n) in [
            (3.0, -2.0, 5.0, 0.3, 0.3 + FRAC_PI_2, 50),
            (1e3, 2e3, 0.5, -1.0, -1.0 + FRAC_PI_2, 30),
            (-0.2, 0.1, 1.7, 0.0, TAU, 200),
            (0.0, 0.0, 1.0, 0.0, PI, 3),
        ] {
            let (x, y) = arc(cx, cy, r, a0, a1, n);
            let c = fit_circle(&x, &y).unwrap();
            assert!((c.center.0 - cx).abs() < 1e-9, "{c:?}");
            assert!((c.center.1 - cy).abs() < 1e-9, "{c:?}");
            assert!((c.radius - r).abs() < 1e-9, "{c:?}");
            assert!(c.rms_residual < 1e-9, "{c:?}");
        }
    }

    #[test]
    fn fit_circle_with_pseudo_noise_on_short_arc() {
        let (cx, cy, r, sigma) = (3.0, -2.0, 5.0, 1e-3);
        let n = 200;
        let (mut x, mut y) = arc(cx, cy, r, 0.3, 0.3 + FRAC_PI_2, n);
        for (v, e) in x.iter_mut().zip(noise(n, 1)) {
            *v += sigma * e;
        }
        for (v, e) in y.iter_mut().zip(noise(n, 2)) {
            *v += sigma * e;
        }
        let c = fit_circle(&x, &y).unwrap();
        assert!((c.center.0 - cx).abs() < 2e-3, "{c:?}");
        assert!((c.center.1 - cy).abs() < 2e-3, "{c:?}");
        assert!((c.radius - r).abs() < 2e-3, "{c:?}");
        // Uniform noise in [-s, s] per axis: radial RMS about s/sqrt(3).
        assert!(
            c.rms_residual > 0.3 * sigma && c.rms_residual < sigma,
            "{c:?}"
        );

        // Gauss-Newton never ends worse than the Kasa start.
        let fr = Frame::new(&x, &y).unwrap();
        let k = kasa_fit(&fr).unwrap();
        let kasa = fr.circle(k).unwrap();
        assert!(c.rms_residual <= kasa.rms_residual);
    }

    #[test]
    fn fit_circle_of_spiral_has_residual() {
        let n = 300;
        let (x, y): (Vec<f64>, Vec<f64>) = (0..n)
            .map(|k| {
                let a = 2.0 * TAU * k as f64 / n as f64;
                let r = 2.0 + 0.1 * a;
                (r * a.cos() + 0.05 * a, r * a.sin())
            })
            .unzip();
        let c = fit_circle(&x, &y).unwrap();
        assert!(c.rms_residual > 0.05, "{c:?}");
    }

    #[test]
    fn fit_circle_rejects_degenerate_input() {
        assert!(fit_circle(&[0.0, 1.0], &[0.0, 1.0]).is_none());
        assert!(fit_circle(&[0.0, 1.0, 2.0], &[0.0, 1.0]).is_none());
        assert!(fit_circle(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 5.0, 7.0]).is_none());
        assert!(fit_circle(&[0.0, 1.0, 2.0], &[0.0, 0.0, 0.0]).is_none());
        assert!(fit_circle(&[5.0, 5.0, 5.0], &[0.0, 2.0, -1.0]).is_none());
        assert!(fit_circle(&[1.0; 4], &[2.0; 4]).is_none());
        assert!(fit_circle(&[0.0, 1.0, f64::NAN], &[0.0, 1.0, 0.0]).is_none());
        assert!(fit_circle(&[0.0, 1.0, 0.0], &[0.0, f64::INFINITY, 1.0]).is_none());
        assert!(fit_circle(&[0.0, 1e308, -1e308], &[0.0, 1e308, 1e308]).is_none());
    }

    #[test]
    fn solve3_solves_and_detects_singularity() {
        let m = [[0.0, 2.0, 1.0], [1.0, -1.0, 0.0], [3.0, 0.0, -2.0]];
        let x_true = [1.5, -0.5, 2.0];
        let b: [f64; 3] = std::array::from_fn(|r| (0..3).map(|c| m[r][c] * x_true[c]).sum());
        let x = solve3(m, b).unwrap();
        for i in 0..3 {
            assert!((x[i] - x_true[i]).abs() < 1e-14);
        }
        assert!(
            solve3(
                [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]],
                [1.0; 3]
            )
            .is_none()
        );
        assert!(solve3([[0.0; 3]; 3], [1.0; 3]).is_none());
        assert!(solve3([[f64::NAN; 3]; 3], [1.0; 3]).is_none());
    }
}
