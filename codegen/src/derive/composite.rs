//! Six-by-six inertias: a frame's spatial inertia in its twist (the
//! Hessian of its Lagrangian terms), and the composite inertia of a
//! subtree, held as its rigid part (mass, first moment, rotational inertia
//! about the origin) and the water's general part, with the moves that
//! carry a composite to its parent's axes and origin (docs/model.md 12).

// 3x3 and 6x6 matrix algebra reads best with index loops.
#![allow(clippy::needless_range_loop)]

use symbolica::atom::{Atom, AtomCore};

use crate::derive::algebra::{Mat3, Vec3, add, mat_mul, mat_vec, zero, zeros};
use crate::derive::program::Program;

/// A body's 6x6 inertia in its frame's twist `(w_x, w_y, w_z, v_x, v_y,
/// v_z)` about the frame's origin, as the Hessian of its Lagrangian terms.
pub type Inertia6 = [[Atom; 6]; 6];

pub fn zero6() -> Inertia6 {
    std::array::from_fn(|_| std::array::from_fn(|_| zero()))
}

/// Add `b` to the inertia `a` (which may be none yet).
pub fn add6(a: &mut Option<Inertia6>, b: Inertia6) {
    match a {
        None => *a = Some(b),
        Some(a) => {
            for i in 0..6 {
                for j in 0..6 {
                    a[i][j] = (&a[i][j] + &b[i][j]).expand();
                }
            }
        }
    }
}

/// A composite inertia about a frame's origin, in its axes: the rigid part
/// by mass, first moment and rotational inertia (10 numbers), and the water's
/// general symmetric 6x6 part.
pub struct Composite {
    pub mass: Atom,
    pub moment: Vec3,
    pub rotational: Mat3,
    pub water: Option<Inertia6>,
}

/// A child's composite in its parent's axes about the parent's origin.
pub fn to_parent(prog: &mut Program, e: &Mat3, d: &Vec3, c: Composite, name: &str) -> Composite {
    let c = rotate_composite(prog, e, c, &format!("cr_{name}"));
    // Shift by d: h' = h + m d; I' = I - m [d]^2 - [d][h] - [h][d].
    let moment = add(&c.moment, &d.clone().map(|x| &c.mass * x));
    let dd = skew(d);
    let hh = skew(&c.moment);
    let rotational = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let mut x = c.rotational[i][j].clone();
            for k in 0..3 {
                x = x
                    - &c.mass * &dd[i][k] * &dd[k][j]
                    - &dd[i][k] * &hh[k][j]
                    - &hh[i][k] * &dd[k][j];
            }
            x.expand()
        })
    });
    let water = c.water.map(|w| shift6(&w, d));
    Composite {
        mass: c.mass,
        moment,
        rotational,
        water,
    }
}

/// `(omega, v)` as one 6-vector.
pub fn twist_of(w: &Vec3, v: &Vec3) -> [Atom; 6] {
    [
        w[0].clone(),
        w[1].clone(),
        w[2].clone(),
        v[0].clone(),
        v[1].clone(),
        v[2].clone(),
    ]
}

pub fn mul6(m: &Inertia6, x: &[Atom; 6]) -> [Atom; 6] {
    std::array::from_fn(|i| {
        let mut s = zero();
        for j in 0..6 {
            if !m[i][j].is_zero() && !x[j].is_zero() {
                s += &m[i][j] * &x[j];
            }
        }
        s.expand()
    })
}

pub fn skew(v: &Vec3) -> Mat3 {
    [
        [zero(), -&v[2], v[1].clone()],
        [v[2].clone(), zero(), -&v[0]],
        [-&v[1], v[0].clone(), zero()],
    ]
}

/// The rigid part of a bodies' inertia: mass, first moment and rotational
/// inertia about the frame's origin, read off the Hessian
/// `[[I, [h]x], [[h]x^T, m 1]]`.
pub fn rigid_part(i6: &Inertia6) -> Composite {
    let mass = i6[3][3].clone();
    let moment = [i6[2][4].clone(), i6[0][5].clone(), i6[1][3].clone()];
    let rotational = std::array::from_fn(|i| std::array::from_fn(|j| i6[i][j].clone()));
    let c = Composite {
        mass,
        moment,
        rotational,
        water: None,
    };
    // Whatever the rigid form does not hold is kept as a general part.
    let rest: Inertia6 = std::array::from_fn(|i| {
        std::array::from_fn(|j| (&i6[i][j] - &assemble(&c)[i][j]).expand())
    });
    if rest.iter().flatten().any(|x| !x.is_zero()) {
        Composite {
            water: Some(rest),
            ..c
        }
    } else {
        c
    }
}

/// The 6x6 inertia of a composite.
pub fn assemble(c: &Composite) -> Inertia6 {
    let h = skew(&c.moment);
    let mut out = zero6();
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = c.rotational[i][j].clone();
            out[i][j + 3] = h[i][j].clone();
            out[i + 3][j] = h[j][i].clone();
        }
        out[i + 3][i + 3] = c.mass.clone();
    }
    if let Some(w) = &c.water {
        for i in 0..6 {
            for j in 0..6 {
                out[i][j] = (&out[i][j] + &w[i][j]).expand();
            }
        }
    }
    out
}

pub fn sum_composites(a: Composite, b: Composite) -> Composite {
    let water = match (a.water, b.water) {
        (None, x) | (x, None) => x,
        (Some(x), Some(y)) => Some(std::array::from_fn(|i| {
            std::array::from_fn(|j| (&x[i][j] + &y[i][j]).expand())
        })),
    };
    Composite {
        mass: (a.mass + b.mass).expand(),
        moment: add(&a.moment, &b.moment),
        rotational: std::array::from_fn(|i| {
            std::array::from_fn(|j| (&a.rotational[i][j] + &b.rotational[i][j]).expand())
        }),
        water,
    }
}

/// Bind every compound entry of a composite (the rotational inertia and the
/// water's part are symmetric: the upper triangle is bound and mirrored).
pub fn bind_composite(prog: &mut Program, c: Composite, name: &str) -> Composite {
    let mass = prog.define(&format!("{name}_m"), c.mass);
    let moment = prog.vector(&format!("{name}_h"), c.moment);
    let mut rotational = [zeros(), zeros(), zeros()];
    for i in 0..3 {
        for j in i..3 {
            let x = prog.define(&format!("{name}_I{i}{j}"), c.rotational[i][j].clone());
            rotational[i][j] = x.clone();
            rotational[j][i] = x;
        }
    }
    let water = c.water.map(|w| {
        let mut out = zero6();
        for i in 0..6 {
            for j in i..6 {
                let x = prog.define(&format!("{name}_K{i}{j}"), w[i][j].clone());
                out[i][j] = x.clone();
                out[j][i] = x;
            }
        }
        out
    });
    Composite {
        mass,
        moment,
        rotational,
        water,
    }
}

/// A composite in the parent's axes (same origin): `h' = E h`,
/// `I' = E I E^T`, `K' = diag(E, E) K diag(E, E)^T`; the mass is unchanged.
pub fn rotate_composite(prog: &mut Program, e: &Mat3, c: Composite, name: &str) -> Composite {
    let moment = prog.vector(&format!("{name}_h"), mat_vec(e, &c.moment));
    let ei = mat_mul(e, &c.rotational);
    let mut rotational = [zeros(), zeros(), zeros()];
    for i in 0..3 {
        for j in i..3 {
            let mut x = zero();
            for k in 0..3 {
                if !ei[i][k].is_zero() && !e[j][k].is_zero() {
                    x += &ei[i][k] * &e[j][k];
                }
            }
            let x = prog.define(&format!("{name}_I{i}{j}"), x);
            rotational[i][j] = x.clone();
            rotational[j][i] = x;
        }
    }
    let water = c.water.map(|w| {
        let mut big = zero6();
        for i in 0..3 {
            for j in 0..3 {
                big[i][j] = e[i][j].clone();
                big[i + 3][j + 3] = e[i][j].clone();
            }
        }
        let mut out = zero6();
        for i in 0..6 {
            for j in i..6 {
                let mut x = zero();
                for k in 0..6 {
                    if big[i][k].is_zero() {
                        continue;
                    }
                    for l in 0..6 {
                        if !big[j][l].is_zero() && !w[k][l].is_zero() {
                            x += &big[i][k] * &w[k][l] * &big[j][l];
                        }
                    }
                }
                let x = prog.define(&format!("{name}_K{i}{j}"), x);
                out[i][j] = x.clone();
                out[j][i] = x;
            }
        }
        out
    });
    Composite {
        mass: c.mass,
        moment,
        rotational,
        water,
    }
}

/// `T^T K T` with `T = [[1, 0], [-[d]x, 1]]`: a general inertia moved from a
/// point to one `-d` from it (the child's origin is `d` in the parent's).
fn shift6(w: &Inertia6, d: &Vec3) -> Inertia6 {
    let dd = skew(d);
    let mut t = zero6();
    for i in 0..6 {
        t[i][i] = Atom::num(1);
    }
    for i in 0..3 {
        for j in 0..3 {
            t[i + 3][j] = -&dd[i][j];
        }
    }
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let mut x = zero();
            for k in 0..6 {
                if t[k][i].is_zero() {
                    continue;
                }
                for l in 0..6 {
                    if !t[l][j].is_zero() && !w[k][l].is_zero() {
                        x += &t[k][i] * &w[k][l] * &t[l][j];
                    }
                }
            }
            x.expand()
        })
    })
}
