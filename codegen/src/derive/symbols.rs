//! The Symbolica symbols of one model's state and parameters, and the
//! names of rates.

use boxfish_model_spec::Spec;
use symbolica::atom::{Atom, AtomCore, Symbol};
use symbolica::symbol;

/// The name of a time derivative as docs/model.md writes it: `psi -> psid`,
/// `theta_L -> thetad_L` (the suffix after the first `_` stays last).
pub fn rate_name(name: &str, order: usize) -> String {
    let d = "d".repeat(order);
    match name.split_once('_') {
        Some((head, tail)) => format!("{head}{d}_{tail}"),
        None => format!("{name}{d}"),
    }
}

/// Symbolica symbols of one model: coordinates, inputs, their rates, and
/// the parameters, each in spec order.
pub struct Symbols {
    pub q: Vec<Symbol>,
    pub qd: Vec<Symbol>,
    /// The coordinates' accelerations (only the joint torques read them).
    pub qdd: Vec<Symbol>,
    pub u: Vec<Symbol>,
    pub ud: Vec<Symbol>,
    pub udd: Vec<Symbol>,
    pub params: Vec<Symbol>,
}

impl Symbols {
    pub fn new(spec: &Spec) -> Symbols {
        let mk = |names: Vec<String>| {
            names
                .iter()
                .map(|n| symbol!(n.as_str()))
                .collect::<Vec<_>>()
        };
        let coords: Vec<String> = spec.coordinates.iter().map(|c| c.name.clone()).collect();
        let inputs: Vec<String> = spec.inputs.iter().map(|c| c.name.clone()).collect();
        Symbols {
            q: mk(coords.clone()),
            qd: mk(coords.iter().map(|n| rate_name(n, 1)).collect()),
            qdd: mk(coords.iter().map(|n| rate_name(n, 2)).collect()),
            u: mk(inputs.clone()),
            ud: mk(inputs.iter().map(|n| rate_name(n, 1)).collect()),
            udd: mk(inputs.iter().map(|n| rate_name(n, 2)).collect()),
            params: mk(spec.parameters.iter().map(|p| p.name.clone()).collect()),
        }
    }

    /// The rate of a rotation's angle: its rate symbol for a coordinate or
    /// an input, 0 for a parameter (a fixed rotation).
    pub fn rate_of(&self, spec: &Spec, angle: &str) -> Atom {
        if spec.parameters.iter().any(|p| p.name == angle) {
            return Atom::num(0);
        }
        Atom::var(self.rate_symbol(spec, angle))
    }

    /// The rate symbol of a moving angle (a coordinate or an input).
    pub fn rate_symbol(&self, spec: &Spec, angle: &str) -> Symbol {
        match spec.coordinates.iter().position(|c| c.name == angle) {
            Some(i) => self.qd[i],
            None => {
                let j = spec
                    .inputs
                    .iter()
                    .position(|c| c.name == angle)
                    .expect("validated angle");
                self.ud[j]
            }
        }
    }

    /// The total time derivative of an expression of (q, u), through the
    /// chain rule with the rates qd and ud.
    pub fn time_derivative(&self, expr: &Atom) -> Atom {
        let mut out = Atom::num(0);
        for (x, xd) in self
            .q
            .iter()
            .zip(&self.qd)
            .chain(self.u.iter().zip(&self.ud))
        {
            let d = expr.derivative(*x);
            if !d.is_zero() {
                out += d * Atom::var(*xd);
            }
        }
        out
    }
}
