//! A link's mass properties and how they move between frames: expressed in
//! other axes, and two bodies fixed together merged about their common
//! centre of mass.

use crate::rotation::{self, Matrix};

/// One link's mass properties in some frame: mass, centre of mass and the
/// inertia tensor about it, in that frame's axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Mass {
    pub mass: f64,
    pub com: [f64; 3],
    pub tensor: Matrix,
}

impl Mass {
    /// The same body in a frame where this one's axes are `r` and its origin
    /// is `p`: `com' = p + r com`, `I' = r I r^T`.
    pub fn moved(&self, r: &Matrix, p: [f64; 3]) -> Mass {
        let c = rotation::apply(r, self.com);
        Mass {
            mass: self.mass,
            com: [0, 1, 2].map(|k| p[k] + c[k]),
            tensor: rotation::similar(r, &self.tensor),
        }
    }

    /// Two bodies given in the same frame: one body about their common
    /// centre of mass (the parallel-axis theorem for each part).
    pub fn merged(&self, other: &Mass) -> Mass {
        let m = self.mass + other.mass;
        let com = [0, 1, 2].map(|k| (self.mass * self.com[k] + other.mass * other.com[k]) / m);
        let mut tensor = [[0.0; 3]; 3];
        for part in [self, other] {
            let d = [0, 1, 2].map(|k| part.com[k] - com[k]);
            let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            for i in 0..3 {
                for j in 0..3 {
                    let delta = if i == j { 1.0 } else { 0.0 };
                    tensor[i][j] += part.tensor[i][j] + part.mass * (dd * delta - d[i] * d[j]);
                }
            }
        }
        Mass {
            mass: m,
            com,
            tensor,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotation::{IDENTITY, elementary};

    #[test]
    fn two_point_masses_merge_about_their_common_centre() {
        // Two 1 kg points 2 m apart along x: I about the middle is 2 kg m^2 about y and z.
        let point = Mass {
            mass: 1.0,
            com: [0.0; 3],
            tensor: [[0.0; 3]; 3],
        };
        let both = point.merged(&point.moved(&IDENTITY, [2.0, 0.0, 0.0]));
        assert_eq!(both.mass, 2.0);
        assert_eq!(both.com, [1.0, 0.0, 0.0]);
        assert_eq!(
            both.tensor,
            [[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]
        );
        // Apart along x and y: a product of inertia appears.
        let skew = point.merged(&point.moved(&IDENTITY, [2.0, 2.0, 0.0]));
        assert_eq!(skew.tensor[0][1], -2.0);
    }

    #[test]
    fn a_turned_rod_keeps_its_moments_on_the_turned_axes() {
        // A rod along x (I = diag(0, 1, 1)) turned a quarter about z lies along y.
        let rod = Mass {
            mass: 1.0,
            com: [1.0, 0.0, 0.0],
            tensor: [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        };
        let turned = rod.moved(&elementary(2, std::f64::consts::FRAC_PI_2), [0.0, 0.0, 3.0]);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
        assert!(
            close(turned.com[0], 0.0) && close(turned.com[1], 1.0) && close(turned.com[2], 3.0)
        );
        assert!(close(turned.tensor[0][0], 1.0) && close(turned.tensor[1][1], 0.0));
        assert!(close(turned.tensor[2][2], 1.0) && close(turned.tensor[0][1], 0.0));
    }
}
