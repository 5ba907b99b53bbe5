//! The imported robot as spec text: what the import decided, written in
//! the order a spec reads (model, coordinates, inputs, parameters, frames,
//! bodies, Lagrangian).

use std::fmt::Write;

/// A coordinate or an input.
pub struct Variable {
    pub name: String,
    pub unit: &'static str,
    pub doc: String,
}

pub struct Parameter {
    pub name: String,
    pub value: f64,
    pub unit: &'static str,
    pub doc: String,
    /// `range = [...]` when the value may be of either sign.
    pub any_sign: bool,
}

pub struct Frame {
    pub name: String,
    pub parent: String,
    pub offset: [String; 3],
    /// `(axis, angle)`: `x`, `y` or `z`, and a coordinate, input or parameter.
    pub rotations: Vec<(&'static str, String)>,
    pub doc: String,
}

pub struct Body {
    pub name: String,
    pub frame: String,
    pub mass: String,
    pub inertia: [String; 3],
    pub products: Option<[String; 3]>,
    pub center_of_mass: [f64; 3],
    /// The drawing shape, from the link's visual.
    pub shape: Option<Shape>,
}

/// A body's `shape = { kind, axis, size, center }`.
pub struct Shape {
    /// `box`, `cylinder` or `ellipsoid`.
    pub kind: &'static str,
    /// A cylinder's axis.
    pub axis: Option<&'static str>,
    /// Full extents along x, y, z, m.
    pub size: [f64; 3],
    pub center: [f64; 3],
}

pub struct SpecText {
    pub name: String,
    pub doc: String,
    pub coordinates: Vec<Variable>,
    pub inputs: Vec<Variable>,
    pub parameters: Vec<Parameter>,
    pub frames: Vec<Frame>,
    pub bodies: Vec<Body>,
    /// Whether a coordinate moves a frame below the root, which only the
    /// closed-form route derives (docs/model.md 12).
    pub closed_form: bool,
}

fn list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("\"{s}\"")).collect();
    format!("[{}]", quoted.join(", "))
}

impl SpecText {
    pub fn write(&self, path: &str) -> String {
        let mut out = String::new();
        let _ = writeln!(
            out,
            "# Imported from the URDF {path} by `boxfish import`. Every number's line in it\n\
             # is in its doc. The rigid robot only: add the force laws (docs/exchange.md).\n\n\
             [model]\nname = \"{}\"\ndoc = \"{}\"",
            self.name, self.doc
        );
        for (table, vars) in [("coordinate", &self.coordinates), ("input", &self.inputs)] {
            for v in vars {
                let _ = write!(
                    out,
                    "\n[[{table}]]\nname = \"{}\"\nunit = \"{}\"\ndoc = \"{}\"\n",
                    v.name, v.unit, v.doc
                );
            }
        }
        for p in &self.parameters {
            let _ = write!(
                out,
                "\n[[parameter]]\nname = \"{}\"\nvalue = {:?}\nunit = \"{}\"\n{}doc = \"{}\"\n",
                p.name,
                p.value,
                p.unit,
                if p.any_sign {
                    "range = [-inf, inf]\n"
                } else {
                    ""
                },
                p.doc
            );
        }
        for f in &self.frames {
            let _ = write!(
                out,
                "\n[[frame]]\nname = \"{}\"\nparent = \"{}\"\noffset = {}\n",
                f.name,
                f.parent,
                list(&f.offset)
            );
            if !f.rotations.is_empty() {
                let r: Vec<String> = f
                    .rotations
                    .iter()
                    .map(|(axis, angle)| format!("[\"{axis}\", \"{angle}\"]"))
                    .collect();
                let _ = writeln!(out, "rotations = [{}]", r.join(", "));
            }
            let _ = writeln!(out, "doc = \"{}\"", f.doc);
        }
        for b in &self.bodies {
            let _ = write!(
                out,
                "\n[[body]]\nname = \"{}\"\nframe = \"{}\"\nmass = \"{}\"\ninertia = {}\n",
                b.name,
                b.frame,
                b.mass,
                list(&b.inertia)
            );
            if let Some(p) = &b.products {
                let _ = writeln!(out, "products = {}", list(p));
            }
            let c = b.center_of_mass.map(|x| format!("{x:?}"));
            let _ = writeln!(out, "center_of_mass = {}", list(&c));
            if let Some(s) = &b.shape {
                let axis = s
                    .axis
                    .map_or(String::new(), |a| format!(", axis = \"{a}\""));
                let _ = writeln!(
                    out,
                    "shape = {{ kind = \"{}\"{axis}, size = {}, center = {} }}",
                    s.kind,
                    list(&s.size.map(|x| format!("{x:?}"))),
                    list(&s.center.map(|x| format!("{x:?}")))
                );
            }
        }
        out.push_str("\n[lagrangian]\nrule = \"kinetic-energy-of-bodies\"\npotential = \"0\"\n");
        if self.closed_form {
            out.push_str(
                "\n# A free joint is a coordinate below the root frame: the recursive route\n\
                 # takes coordinates of the root only (docs/model.md 12).\n\
                 [derivation]\nroute = \"closed-form\"\n",
            );
        }
        out
    }
}
