//! Vector algebra over Symbolica atoms: 3-vectors and 3x3 matrices, as
//! both routes build their kinematics from them.

use boxfish_model_spec::Term;
use symbolica::atom::{Atom, AtomCore};
use symbolica::symbol;

pub type Vec3 = [Atom; 3];
pub type Mat3 = [[Atom; 3]; 3];

pub fn zero() -> Atom {
    Atom::num(0)
}

fn term_atom(t: &Term) -> Atom {
    let coeff = decimal(t.coefficient);
    match &t.symbol {
        Some(s) => coeff * Atom::var(symbol!(s.as_str())),
        None => coeff,
    }
}

/// A spec's number as the exact rational of its shortest decimal form
/// (`0.333` is 333/1000), so that it reaches the emitted code as written:
/// the optimizer and the printer take rationals exactly, where a float atom
/// would print with its precision rather than its value.
pub fn decimal(x: f64) -> Atom {
    let (digits, power) = decimal_parts(x);
    Atom::num(digits) * Atom::num(10).pow(Atom::num(power))
}

/// `x = digits * 10^power` from its shortest decimal form (`{:e}` is the
/// shortest text that reads back as `x`: `-3.33e-1` is `(-333, -3)`).
fn decimal_parts(x: f64) -> (i64, i64) {
    let text = format!("{x:e}");
    let (mantissa, exponent) = text.split_once('e').expect("`{:e}` has an exponent");
    let exponent: i64 = exponent.parse().expect("an integer exponent");
    let (whole, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits: i64 = format!("{whole}{fraction}")
        .parse()
        .expect("at most 17 significant digits");
    (digits, exponent - fraction.len() as i64)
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

#[cfg(test)]
mod tests {
    use super::*;

    // Only the text: the tests never call Symbolica (one use at a time).
    #[test]
    fn a_spec_number_is_the_decimal_it_reads_as() {
        for (x, parts) in [
            (0.333, (333, -3)),
            (-0.0825, (-825, -4)),
            (1.5e-7, (15, -8)),
            (2.0, (2, 0)),
            (0.0, (0, 0)),
            (-1.23456789012, (-123456789012, -11)),
            (6.02e23, (602, 21)),
        ] {
            assert_eq!(decimal_parts(x), parts, "{x}");
        }
    }
}
