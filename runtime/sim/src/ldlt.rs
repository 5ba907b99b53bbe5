//! `M qdd = rhs` for the mass matrix of a run of at most [`LARGEST`]
//! coordinates: M = L D L^T, L unit lower triangular
//! and D diagonal, then two triangular solves.
//!
//! Written here, not taken from nalgebra, for two reasons. It is generic
//! over the number type, so the lanes solve their matrices at once
//! with the operations of a run alone (each lane bit for bit its run's, as
//! the equations' lanes are). And it is short on latency: one division a
//! column, whose reciprocal the factorization and the solve both multiply
//! by, and no square root, where a Cholesky factorization's chain of
//! square roots and divisions made the solve a quarter of a run's time
//! (docs/performance.md, "Lanes by default, an L D L^T solve, ...", item
//! 2). M of a robot is
//! symmetric positive definite, where L D L^T needs no pivoting; a matrix
//! that is not shows as a pivot (an entry of D) that is not positive.

use boxfish_model::Scalar;

/// The most unknowns the solve takes (the sizes it is compiled for); the
/// evaluation solves larger models with nalgebra's Cholesky.
pub const LARGEST: usize = 12;

/// `M x = rhs` solved in place of `rhs` (`n = rhs.len()` unknowns, M
/// row-major `n x n`, of which only the lower triangle is read), and D's
/// diagonal into `pivots` (length `n`): every pivot of a lane is positive
/// exactly where that lane's M is (numerically) positive definite; where
/// one is not, that lane's `rhs` is meaningless.
///
/// # Panics
///
/// When `n` is 0 or more than [`LARGEST`], or the slices'
/// lengths disagree with it.
pub fn solve<S: Scalar>(mass: &[S], rhs: &mut [S], pivots: &mut [S]) {
    macro_rules! sizes {
        ($($k:literal)*) => {
            match rhs.len() {
                $($k => solve_n::<S, $k>(mass, rhs, pivots),)*
                n => panic!("ldlt::solve takes 1 to {LARGEST} unknowns, not {n}"),
            }
        };
    }
    sizes!(1 2 3 4 5 6 7 8 9 10 11 12);
}

/// [`solve`] for `N` unknowns, the loops' bounds known to the compiler.
#[inline]
fn solve_n<S: Scalar, const N: usize>(mass: &[S], rhs: &mut [S], pivots: &mut [S]) {
    let mass = &mass[..N * N];
    let (rhs, pivots) = (&mut rhs[..N], &mut pivots[..N]);
    let zero = S::splat(0.0);
    // Row i of L (below the diagonal), and the same row times D:
    // u[i][k] = L_ik d_k, the sums before the division by d_k.
    let mut l = [[zero; N]; N];
    let mut u = [[zero; N]; N];
    let mut recip = [zero; N];
    for i in 0..N {
        for k in 0..i {
            let mut s = mass[i * N + k];
            for j in 0..k {
                s -= u[i][j] * l[k][j];
            }
            u[i][k] = s;
            l[i][k] = s * recip[k];
        }
        let mut d = mass[i * N + i];
        for j in 0..i {
            d -= u[i][j] * l[i][j];
        }
        pivots[i] = d;
        recip[i] = S::splat(1.0) / d;
    }
    // L z = rhs, then D y = z, then L^T x = y, in place.
    for i in 0..N {
        let mut s = rhs[i];
        for k in 0..i {
            s -= l[i][k] * rhs[k];
        }
        rhs[i] = s;
    }
    for i in (0..N).rev() {
        let mut s = rhs[i] * recip[i];
        for k in i + 1..N {
            s -= l[k][i] * rhs[k];
        }
        rhs[i] = s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use boxfish_model::{LANES, Lanes};
    use nalgebra::{DMatrix, DVector};

    /// A symmetric positive definite matrix A A^T + n I from a seed, and a
    /// right-hand side.
    fn spd(n: usize, seed: u64) -> (DMatrix<f64>, DVector<f64>) {
        let mut state = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let a = DMatrix::from_fn(n, n, |_, _| next());
        let m = &a * a.transpose() + DMatrix::identity(n, n) * (0.1 * n as f64);
        let b = DVector::from_fn(n, |_, _| next());
        (m, b)
    }

    /// Row-major entries of a matrix.
    fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
        m.transpose().as_slice().to_vec()
    }

    /// The solution satisfies M x = b to rounding, and agrees with
    /// nalgebra's Cholesky solve (the check), for every size the solve
    /// takes; every pivot is positive.
    #[test]
    fn the_solve_agrees_with_nalgebra_s_cholesky() {
        for n in 1..=LARGEST {
            for seed in 0..20 {
                let (m, b) = spd(n, seed + 100 * n as u64);
                let mut x = b.as_slice().to_vec();
                let mut pivots = vec![0.0; n];
                solve(&row_major(&m), &mut x, &mut pivots);
                assert!(pivots.iter().all(|&d| d > 0.0), "{n} {seed}: {pivots:?}");
                let x = DVector::from_vec(x);
                let reference = m.clone().cholesky().unwrap().solve(&b);
                let scale = reference.amax();
                assert!(
                    (&x - &reference).amax() <= 1e-12 * scale,
                    "{n} {seed}: {x} against {reference}"
                );
                assert!((&m * &x - &b).amax() <= 1e-12 * m.amax() * scale);
            }
        }
    }

    /// A matrix that is not positive definite has a pivot that is not
    /// positive: an indefinite one, a singular one, and a negative one.
    #[test]
    fn a_matrix_that_is_not_positive_definite_has_a_pivot_that_is_not_positive() {
        let cases: [(&[f64], usize); 4] = [
            (&[1.0, 2.0, 2.0, 1.0], 2),
            (&[1.0, 1.0, 1.0, 1.0], 2),
            (&[-1.0], 1),
            (&[4.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, -3.0], 3),
        ];
        for (m, n) in cases {
            let mut x = vec![1.0; n];
            let mut pivots = vec![0.0; n];
            solve(m, &mut x, &mut pivots);
            assert!(
                pivots.iter().any(|&d| d <= 0.0 || d.is_nan()),
                "{m:?}: {pivots:?}"
            );
        }
    }

    /// Each lane of a solve on lanes is the solve of that lane's matrix
    /// alone, bit for bit, pivots included.
    #[test]
    fn each_lane_of_a_solve_is_its_matrix_s_solve() {
        for n in [1, 3, 6, 9, 12] {
            let systems: Vec<_> = (0..LANES as u64).map(|s| spd(n, s + 7)).collect();
            let mass: Vec<Lanes> = (0..n * n)
                .map(|k| Lanes::new(std::array::from_fn(|i| row_major(&systems[i].0)[k])))
                .collect();
            let mut x: Vec<Lanes> = (0..n)
                .map(|k| Lanes::new(std::array::from_fn(|i| systems[i].1[k])))
                .collect();
            let mut pivots = vec![Lanes::default(); n];
            solve(&mass, &mut x, &mut pivots);
            for (i, (m, b)) in systems.iter().enumerate() {
                let mut xi = b.as_slice().to_vec();
                let mut pi = vec![0.0; n];
                solve(&row_major(m), &mut xi, &mut pi);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                let lane = |v: &[Lanes]| v.iter().map(|x| x.lane(i)).collect::<Vec<_>>();
                assert_eq!(bits(&lane(&x)), bits(&xi), "{n}, lane {i}");
                assert_eq!(bits(&lane(&pivots)), bits(&pi), "{n}, lane {i}");
            }
        }
    }
}
