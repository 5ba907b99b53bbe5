//! Vector algebra over Symbolica atoms: 3-vectors and 3x3 matrices, as
//! both routes build their kinematics from them.

use boxfish_model_spec::Term;
use symbolica::atom::Atom;
use symbolica::symbol;

pub type Vec3 = [Atom; 3];
pub type Mat3 = [[Atom; 3]; 3];

pub fn zero() -> Atom {
    Atom::num(0)
}

fn term_atom(t: &Term) -> Atom {
    let k = t.coefficient;
    let coeff = if k.fract() == 0.0 && k.abs() < 1e15 {
        Atom::num(k as i64)
    } else {
        Atom::num(k)
    };
    match &t.symbol {
        Some(s) => coeff * Atom::var(symbol!(s.as_str())),
        None => coeff,
    }
}

pub fn vector(terms: &[Term; 3]) -> Vec3 {
    [
        term_atom(&terms[0]),
        term_atom(&terms[1]),
        term_atom(&terms[2]),
    ]
}

pub fn identity() -> Mat3 {
    let one = || Atom::num(1);
    [
        [one(), zero(), zero()],
        [zero(), one(), zero()],
        [zero(), zero(), one()],
    ]
}

pub fn zeros() -> Vec3 {
    [zero(), zero(), zero()]
}

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let mut s = zero();
            for (k, bk) in b.iter().enumerate() {
                if !a[i][k].is_zero() && !bk[j].is_zero() {
                    s += &a[i][k] * &bk[j];
                }
            }
            s
        })
    })
}

pub fn mat_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    std::array::from_fn(|i| {
        let mut s = zero();
        for (k, vk) in v.iter().enumerate() {
            if !a[i][k].is_zero() && !vk.is_zero() {
                s += &a[i][k] * vk;
            }
        }
        s
    })
}

pub fn transpose(a: &Mat3) -> Mat3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i].clone()))
}

pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        &a[1] * &b[2] - &a[2] * &b[1],
        &a[2] * &b[0] - &a[0] * &b[2],
        &a[0] * &b[1] - &a[1] * &b[0],
    ]
}

pub fn dot(a: &Vec3, b: &Vec3) -> Atom {
    &a[0] * &b[0] + &a[1] * &b[1] + &a[2] * &b[2]
}

pub fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    std::array::from_fn(|i| &a[i] + &b[i])
}

pub fn sub(a: &Vec3, b: &Vec3) -> Vec3 {
    std::array::from_fn(|i| &a[i] - &b[i])
}

/// The upper triangle of a symmetric matrix, row by row.
pub fn upper_triangle(m: &[Vec<Atom>]) -> Vec<Atom> {
    let n = m.len();
    (0..n)
        .flat_map(|i| (i..n).map(move |j| m[i][j].clone()))
        .collect()
}
