//! The force laws as Rust functions: one per law and per set of numeric
//! arguments, called by both routes.

use std::collections::{HashMap, HashSet};

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use symbolica::atom::{Atom, AtomView, Symbol};
use symbolica::symbol;

use crate::derive::laws::{ParsedLaw, bind_arguments};
use crate::emit::cse::{Block, reads};
use crate::emit::emitter::Emitter;
use crate::emit::generic::Splats;
use crate::emit::names::{doc, snake};
use crate::emit::stats::OpCount;

/// The built-in vectors a force law may read, by prefix (`v_x`, ...).
pub(crate) const VECTOR_BUILTINS: [&str; 3] = ["v", "vj", "vp"];
/// The built-in scalars of a joint.
pub(crate) const JOINT_BUILTINS: [&str; 2] = ["joint_angle", "joint_rate"];

/// One emitted function of a force law.
pub(crate) struct LawVariant {
    /// Index into the spec's force laws.
    pub law: usize,
    /// Per argument of the law: its number as written, or `None` when the
    /// argument is a parameter, passed at the call.
    pub key: Vec<Option<String>>,
    pub name: Ident,
    /// The forces that call it.
    pub forces: Vec<String>,
    pub function: TokenStream,
    pub ops: LawOps,
}

/// Operations of one call of a law's function.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LawOps {
    /// Without the observed quantities.
    pub force: OpCount,
    /// With them.
    pub observed: OpCount,
}

/// Which arguments of `law` force `f` binds to numbers, and to which.
pub(crate) fn variant_key(law: &ParsedLaw, f: &boxfish_model_spec::Force) -> Vec<Option<String>> {
    law.arguments
        .iter()
        .map(|a| {
            let text = &f.arguments[a];
            text.parse::<f64>().ok().map(|x| format!("{x}"))
        })
        .collect()
}

impl Emitter<'_> {
    /// Every distinct function of a force law: one per law and per set of
    /// numeric arguments (numbers are substituted, so `axis_x = 0` simplifies
    /// the body; parameters are passed). Forces that bind the same numbers
    /// share one function.
    pub(crate) fn law_variants(&self) -> Result<Vec<LawVariant>, String> {
        let mut variants: Vec<LawVariant> = Vec::new();
        for f in &self.spec.forces {
            for &li in &f.laws {
                let key = variant_key(&self.laws[li], f);
                match variants.iter_mut().find(|v| v.law == li && v.key == key) {
                    Some(v) => v.forces.push(f.name.clone()),
                    None => variants.push(LawVariant {
                        law: li,
                        key,
                        name: format_ident!("law"),
                        forces: vec![f.name.clone()],
                        function: TokenStream::new(),
                        ops: LawOps::default(),
                    }),
                }
            }
        }
        for k in 0..variants.len() {
            let li = variants[k].law;
            let same: Vec<usize> = (0..variants.len())
                .filter(|&j| variants[j].law == li)
                .collect();
            let base = format!("law_{}", snake(&self.laws[li].name));
            variants[k].name = if same.len() == 1 {
                format_ident!("{base}")
            } else {
                let nth = same.iter().position(|&j| j == k).unwrap_or(0) + 1;
                format_ident!("{base}_{nth}")
            };
            let (function, ops) = self.emit_law_variant(&variants[k])?;
            variants[k].function = function;
            variants[k].ops = ops;
        }
        Ok(variants)
    }

    /// One force law as a function of its point's kinematics (in the frame's
    /// axes), its joint, its passed arguments and the parameters. It returns
    /// the force in the frame's axes and the law's observed quantities.
    pub(crate) fn emit_law_variant(&self, v: &LawVariant) -> Result<(TokenStream, LawOps), String> {
        let law = &self.laws[v.law];
        let spec_law = &self.spec.force_laws[v.law];
        let mut leaves: HashMap<Symbol, TokenStream> = HashMap::new();
        for (s, p) in self.sym.params.iter().zip(&self.spec.parameters) {
            let id = format_ident!("{}", p.name);
            leaves.insert(*s, quote! { p.#id });
        }
        for b in boxfish_model_spec::KINEMATIC_BUILTINS {
            let id = format_ident!("{b}");
            leaves.insert(symbol!(*b), quote! { #id });
        }
        leaves.extend(crate::derive::laws::constant_leaves());
        let mut numbers: Vec<(Symbol, Atom)> = Vec::new();
        let mut passed: Vec<Ident> = Vec::new();
        for (a, k) in law.arguments.iter().zip(&v.key) {
            match k {
                Some(text) => {
                    let value = match text.parse::<f64>() {
                        Ok(x) => crate::derive::algebra::decimal(x),
                        Err(_) => unreachable!("the key holds numbers only"),
                    };
                    numbers.push((symbol!(a.as_str()), value));
                }
                None => {
                    let id = format_ident!("{a}");
                    leaves.insert(symbol!(a.as_str()), quote! { #id });
                    passed.push(id);
                }
            }
        }
        for d in &law.definitions {
            let id = format_ident!("{}", d.name);
            leaves.insert(d.symbol, quote! { #id });
        }
        let bound: Vec<Atom> = law
            .definitions
            .iter()
            .map(|d| bind_arguments(&d.expression, &numbers))
            .collect();
        let mut angles = HashMap::new();
        for (d, b) in law.definitions.iter().zip(&bound) {
            if let AtomView::Fun(f) = b.as_view()
                && f.get_symbol().get_stripped_name() == "atan2"
                && f.get_nargs() == 2
            {
                let args: Vec<Atom> = f.iter().map(|a| a.to_owned()).collect();
                angles.insert(d.symbol, (args[0].clone(), args[1].clone()));
            }
        }
        // The definitions the force needs; the others are computed only
        // when the caller asks for the observed quantities.
        let mut needed: HashSet<Symbol> =
            ["F_x", "F_y", "F_z"].iter().map(|n| symbol!(*n)).collect();
        let mut for_force = vec![false; bound.len()];
        for (k, (d, b)) in law.definitions.iter().zip(&bound).enumerate().rev() {
            if needed.contains(&d.symbol) {
                for_force[k] = true;
                needed.extend(reads(b, &angles));
            }
        }
        let mut next = 0;
        let mut block = Block::new(&leaves, &mut next).with_angles(angles);
        for b in &bound {
            block.count(b);
        }
        let (mut split, mut force_ops) = (0, OpCount::default());
        for pass in [true, false] {
            for ((d, b), _) in law
                .definitions
                .iter()
                .zip(&bound)
                .zip(&for_force)
                .filter(|(_, f)| **f == pass)
            {
                let id = format_ident!("{}", d.name);
                block
                    .bind(&id, b)
                    .map_err(|e| format!("law `{}`, `{}`: {e}", law.name, d.name))?;
            }
            if pass {
                split = block.statements.len();
                force_ops = block.ops;
            }
        }
        let mut inputs = Vec::new();
        let mut unpack = Vec::new();
        // The arguments' doc: each group's names and what they are.
        let mut layout: Vec<String> = Vec::new();
        let mut group = |names: Vec<String>, what: &str| {
            if !names.is_empty() {
                layout.push(format!("{} ({what})", names.join(", ")));
            }
        };
        let mut vectors = Vec::new();
        for prefix in VECTOR_BUILTINS {
            if law.uses_vector(prefix) {
                let id = format_ident!("{prefix}");
                let parts = ["x", "y", "z"].map(|a| format_ident!("{prefix}_{a}"));
                inputs.push(quote! { #id: [S; 3] });
                unpack.push(quote! { let [#(#parts),*] = #id; });
                vectors.push(format!("`{prefix} = [{prefix}_x, {prefix}_y, {prefix}_z]`"));
            }
        }
        group(
            vectors,
            "velocities at the point, in the frame's axes [m/s]",
        );
        let mut joint = Vec::new();
        for j in JOINT_BUILTINS {
            if law.builtins.iter().any(|b| b == j) {
                let id = format_ident!("{j}");
                inputs.push(quote! { #id: S });
                joint.push(format!("`{j}`"));
            }
        }
        group(joint, "the frame's joint angle [rad] and rate [rad/s]");
        for a in &passed {
            inputs.push(quote! { #a: S });
        }
        group(
            passed.iter().map(|a| format!("`{a}`")).collect(),
            "the parameters the force passes",
        );
        layout.push("`p`: the model parameters in SI (see [`Parameters`])".to_string());
        let observed: Vec<Ident> = law.observed.iter().map(|o| format_ident!("{o}")).collect();
        let k = Literal::usize_unsuffixed(observed.len());
        let numbers_text: Vec<String> = law
            .arguments
            .iter()
            .zip(&v.key)
            .filter_map(|(a, k)| k.as_ref().map(|x| format!("{a} = {x}")))
            .collect();
        let mut docs = vec![
            doc(&format!("Force law `{}`: {}.", law.name, spec_law.doc)),
            doc(""),
        ];
        let forces = v
            .forces
            .iter()
            .map(|f| format!("`{f}`"))
            .collect::<Vec<_>>()
            .join(", ");
        docs.push(doc(&if numbers_text.is_empty() {
            format!("Applied as the force(s) {forces}.")
        } else {
            format!(
                "Applied as the force(s) {forces}, with {}.",
                numbers_text.join(", ")
            )
        }));
        docs.push(doc(&format!(
            "Returns the force in the frame's axes [N]; writes the observed {} into `observed` when given (computing what only they need).",
            if law.observed.is_empty() {
                "nothing".to_string()
            } else {
                law.observed
                    .iter()
                    .map(|o| format!("`{o}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        )));
        docs.push(doc(""));
        docs.push(doc(&format!("Arguments: {}.", layout.join("; "))));
        docs.push(doc(
            "Over any number `S`: `f64` for one run, `boxfish_model::Lanes` for `boxfish_model::LANES` runs, one a lane; `p`'s values are the same in every lane, splat once where read (`p_NAME`).",
        ));
        let name = &v.name;
        let (body, observed_body) = block.statements.split_at(split);
        let ops = LawOps {
            force: force_ops,
            observed: block.ops,
        };
        let parameters = self.parameter_names();
        let mut splats = Splats::new(&parameters);
        let body = splats
            .block(quote! { #(#body)* })
            .map_err(|e| format!("law `{}`: {e}", law.name))?;
        let observed_body = splats
            .block(quote! {
                #(#observed_body)*
                *o = [#(#observed),*];
            })
            .map_err(|e| format!("law `{}`: {e}", law.name))?;
        Ok((
            quote! {
                #(#docs)*
                #[inline]
                fn #name<S: boxfish_model::Scalar>(#(#inputs,)* p: &Parameters, observed: Option<&mut [S; #k]>) -> [S; 3] {
                    #(#unpack)*
                    #body
                    if let Some(o) = observed {
                        #observed_body
                    }
                    [F_x, F_y, F_z]
                }
            },
            ops,
        ))
    }
}
