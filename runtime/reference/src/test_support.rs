//! What the reference's tests share: the shipped robots, a random boxfish
//! state and a relative comparison.

use boxfish_model_spec::Spec;

use crate::reference::Reference;
pub(crate) use crate::rng::Rng;

/// `|a - b| <= tol * (|b| + scale)`, entry by entry: relative, with the
/// size of the whole quantity as the floor for entries that vanish.
pub(crate) fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    let scale = b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            x.is_finite() && (x - y).abs() <= tol * (y.abs() + scale),
            "{what}[{i}]: {x} vs {y} (diff {:e})\n  got      {a:?}\n  expected {b:?}",
            (x - y).abs()
        );
    }
}

pub(crate) fn cart_arm() -> Reference {
    Reference::new(&Spec::cart_arm()).expect("cart-arm reference")
}

pub(crate) fn boxfish() -> Reference {
    Reference::new(&Spec::boxfish()).expect("boxfish reference")
}

/// A boxfish state with `|pitch| < 80 deg`.
pub(crate) fn boxfish_state(rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q = rng.vec(6, -2.0, 2.0);
    q[3] = rng.uniform(-3.0, 3.0);
    q[4] = rng.uniform(-80f64.to_radians(), 80f64.to_radians());
    q[5] = rng.uniform(-3.0, 3.0);
    let qd = rng.vec(6, -1.0, 1.0);
    let u = rng.vec(3, -0.8, 0.8);
    let ud = rng.vec(3, -4.0, 4.0);
    (q, qd, u, ud)
}
