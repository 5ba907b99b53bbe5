//! The numeric evaluator of the spec's law expressions.
//!
//! The spec's loader parses each expression into a syntax tree
//! ([`boxfish_model_spec::expr`], the language's one parser); this module
//! resolves every name of the tree once to a slot of a value table and walks
//! the tree with any [`DualNum`] (plain `f64` for values, dual numbers for
//! derivatives). It does no algebra and reads no text.
//!
//! Derivatives where the functions are not smooth: `abs(x)` is `x sgn(x)`,
//! so its derivative is `sgn(x)`, 0 at 0; `sign` is piecewise constant
//! (derivative 0); `atan_folded(num, den)` has the derivative of
//! `atan(num / den)`, 0 where `den = 0`.

use std::ops::Range;

use boxfish_model_spec::expr::{Expr, Function, Node, Op, sgn};
use num_dual::DualNum;

/// A tree whose names are slots of the caller's value table.
pub type Slotted = Expr<usize>;

/// Resolve every name of `tree` to a slot with `resolve`; a name it does not
/// know is an error naming its column in the expression.
pub fn compile(tree: &Expr, resolve: &dyn Fn(&str) -> Option<usize>) -> Result<Slotted, String> {
    tree.try_map_names(&mut |name: &String, span: &Range<usize>| {
        resolve(name).ok_or_else(|| format!("unknown name `{name}` at column {}", span.start + 1))
    })
}

/// The value of `e` when it reads no slot.
fn constant(e: &Slotted) -> Option<f64> {
    e.names().is_empty().then(|| eval::<f64>(e, &[]))
}

/// Evaluate with `values[slot]` for each name.
pub fn eval<T: DualNum<f64>>(e: &Slotted, values: &[T]) -> T {
    match &e.node {
        Node::Number(x) => T::from(*x),
        Node::Name(s) => values[*s].clone(),
        Node::Neg(a) => -eval(a, values),
        Node::Binary(op, a, b) => {
            let x = eval(a, values);
            match op {
                Op::Add => x + eval(b, values),
                Op::Sub => x - eval(b, values),
                Op::Mul => x * eval(b, values),
                Op::Div => x / eval(b, values),
                Op::Pow => match constant(b) {
                    Some(p) if p == p.trunc() && p.abs() <= i32::MAX as f64 => x.powi(p as i32),
                    Some(p) => x.powf(p),
                    None => x.powd(eval(b, values)),
                },
            }
        }
        Node::Call(f, args) => {
            let a = eval(&args[0], values);
            match f {
                Function::Sin => a.sin(),
                Function::Cos => a.cos(),
                Function::Sqrt => a.sqrt(),
                Function::Abs => {
                    let s = sgn(a.re());
                    a * s
                }
                Function::Sign => T::from(sgn(a.re())),
                Function::Atan2 => a.atan2(eval(&args[1], values)),
                Function::AtanFolded => {
                    let den = eval(&args[1], values);
                    if den.re() != 0.0 {
                        (a / den).atan()
                    } else {
                        T::from(sgn(a.re()) * std::f64::consts::FRAC_PI_2)
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use boxfish_model_spec::FUNCTIONS;
    use boxfish_model_spec::expr::{Context, parse};
    use num_dual::Dual64;

    const NAMES: [&str; 3] = ["x", "y", "v_x"];

    fn resolve(name: &str) -> Option<usize> {
        NAMES.iter().position(|n| *n == name)
    }

    /// The spec's parser with the names `NAMES` and `pi`, then [`compile`].
    fn parsed(text: &str) -> Slotted {
        let known = |n: &str| resolve(n).is_some() || n == "pi";
        let ctx = Context {
            is_variable: &known,
            functions: FUNCTIONS,
        };
        compile(&parse(text, &ctx).expect(text), &resolve).expect(text)
    }

    fn value(text: &str, values: [f64; 3]) -> f64 {
        eval(&parsed(text), &values)
    }

    #[test]
    fn precedence_and_associativity() {
        let v = [2.0, 3.0, -0.5];
        for (text, expected) in [
            ("1/2*x", 1.0),
            ("x - y - 1", -2.0),
            ("x/y/2", 2.0 / 3.0 / 2.0),
            ("-x^2", -4.0),
            ("x^-1", 0.5),
            ("2^3^2", 512.0),
            ("(x + y)^(1/2)", 5f64.sqrt()),
            ("2.5e-3*v_x", -1.25e-3),
            ("x*-y", -6.0),
            ("+x - -y", 5.0),
            ("x^y", 8.0),
            ("2*pi", std::f64::consts::TAU),
            ("1 - cos(2*x)", 1.0 - 4f64.cos()),
            ("sqrt(x^2 + y^2)", 13f64.sqrt()),
            ("atan2(-y, x)", (-3f64).atan2(2.0)),
            ("v_x*abs(v_x)", -0.25),
            ("sign(v_x) + sign(0) + sign(x)", 0.0),
            ("atan_folded(y, x)", 1.5f64.atan()),
            ("atan_folded(y, x - 2)", std::f64::consts::FRAC_PI_2),
            ("atan_folded(-y, 0)", -std::f64::consts::FRAC_PI_2),
            ("atan_folded(0, 0)", 0.0),
        ] {
            let got = value(text, v);
            assert!(
                (got - expected).abs() <= 1e-15 * expected.abs().max(1.0),
                "{text}: {got} vs {expected}"
            );
        }
    }

    #[test]
    fn an_unresolved_name_is_an_error() {
        let known = |_: &str| true;
        let ctx = Context {
            is_variable: &known,
            functions: FUNCTIONS,
        };
        let tree = parse("x + zeta", &ctx).unwrap();
        let e = compile(&tree, &resolve).unwrap_err();
        assert_eq!(e, "unknown name `zeta` at column 5");
    }

    /// The dual evaluation gives the derivative of every function, checked
    /// against central differences of the `f64` evaluation.
    #[test]
    fn dual_derivatives_match_differences() {
        for text in [
            "sin(x)*cos(y) + sqrt(x^2 + v_x^2)",
            "atan2(-y, x) + atan2(x, -y)",
            "atan_folded(x*y, v_x + x)",
            "x*abs(y - 2*x) + sign(y)*v_x",
            "(x^2 + y^2)^(1/3) + (x^2 + 1)^y + y^-2",
            "1/2*x*(1 - cos(2*atan2(y, v_x)))",
        ] {
            let e = parsed(text);
            for point in [[0.7, -0.4, 1.3], [-1.1, 0.9, 0.35]] {
                for k in 0..3 {
                    let duals: Vec<Dual64> = (0..3)
                        .map(|i| {
                            let d = Dual64::from(point[i]);
                            if i == k { d.derivative() } else { d }
                        })
                        .collect();
                    let d = eval(&e, &duals);
                    let h = 1e-6;
                    let (mut a, mut b) = (point, point);
                    a[k] += h;
                    b[k] -= h;
                    let fd = (eval(&e, &a) - eval(&e, &b)) / (2.0 * h);
                    assert!(
                        (d.re - eval(&e, &point)).abs() <= 1e-15 * d.re.abs().max(1.0),
                        "{text}: value"
                    );
                    assert!(
                        (d.eps - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                        "{text}: d/d{} = {} by duals, {fd} by differences",
                        NAMES[k],
                        d.eps
                    );
                }
            }
        }
    }

    #[test]
    fn sign_and_abs_at_zero() {
        let e = parsed("abs(x) + sign(x)");
        let d = eval(
            &e,
            &[
                Dual64::from(0.0).derivative(),
                Dual64::from(0.0),
                Dual64::from(0.0),
            ],
        );
        assert_eq!((d.re, d.eps), (0.0, 0.0));
    }
}
