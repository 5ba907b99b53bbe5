//! A body's kinetic energy of rotation, the one definition both routes
//! use (docs/model.md 4): the inertia tensor's diagonal and its products.

use boxfish_model_spec::Body;
use symbolica::atom::{Atom, AtomCore};
use symbolica::symbol;

use crate::derive::algebra::{Vec3, zero};

/// A body's kinetic energy of rotation about its centre of mass, `1/2
/// omega . (I omega)` with `omega` in its frame's axes: the diagonal's
/// squares and, when the body has products of inertia, their cross terms.
pub fn rotational_energy(b: &Body, omega: &Vec3) -> Atom {
    let half = Atom::num((1, 2));
    let var = |name: &str| Atom::var(symbol!(name));
    let mut t = zero();
    for (k, name) in b.inertia.iter().enumerate() {
        t += &half * var(name) * omega[k].pow(Atom::num(2));
    }
    if let Some([xy, xz, yz]) = &b.products {
        t += var(xy) * &omega[0] * &omega[1]
            + var(xz) * &omega[0] * &omega[2]
            + var(yz) * &omega[1] * &omega[2];
    }
    t
}
