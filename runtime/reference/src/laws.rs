//! The spec's force laws, fluid-energy laws and applied forces resolved for
//! evaluation: every name of a law's syntax tree bound to a slot of its
//! value table.

use boxfish_model_spec::Spec;

use crate::eval::{self, Slotted};

/// Where a fluid-energy law reads its frame's motion: the origin velocity
/// and the angular velocity, both in the frame's axes.
pub(crate) const ENERGY_SLOTS: [&str; 6] = ["v_x", "v_y", "v_z", "w_x", "w_y", "w_z"];

/// A resolved [`boxfish_model_spec::FluidEnergy`] with its law parsed for
/// evaluation. Its value table holds, in this order: the frame's motion
/// ([`ENERGY_SLOTS`]), the arguments, the model parameters, and one slot per
/// definition.
#[derive(Debug, Clone)]
pub(crate) struct EnergyDef {
    pub(crate) frame: usize,
    pub(crate) arguments: Vec<Argument>,
    pub(crate) definitions: Vec<Slotted>,
    /// Slot of the energy `T`.
    pub(crate) energy: usize,
}

/// Where a law reads a kinematic built-in: `v`, `vj`, `vp` (three
/// components each, the application frame's axes), the joint angle, the
/// joint rate. Slot `i` of a law's value table holds built-in `BUILTINS[i]`:
/// the spec's own list, whose order the value table follows
/// (`applied.rs`; the test below holds the two together).
pub(crate) const BUILTINS: &[&str] = boxfish_model_spec::KINEMATIC_BUILTINS;

/// Slots of `joint_angle` and `joint_rate`.
pub(crate) const JOINT_SLOTS: [usize; 2] = [9, 10];

/// A force law parsed for evaluation. Its value table holds, in this order:
/// the built-ins ([`BUILTINS`]), the arguments, the model parameters, and
/// one slot per definition, filled in the order of the definitions.
#[derive(Debug, Clone)]
pub(crate) struct LawProgram {
    pub(crate) name: String,
    pub(crate) n_arguments: usize,
    pub(crate) definitions: Vec<Slotted>,
    /// Slot of each observed name.
    pub(crate) observed: Vec<(String, usize)>,
    /// Slots of `F_x`, `F_y`, `F_z`.
    pub(crate) force: [usize; 3],
    /// Whether the law reads `joint_angle` or `joint_rate`.
    pub(crate) uses_joint: bool,
}

/// The value an applied force gives a law argument.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Argument {
    Number(f64),
    Parameter(usize),
}

/// Parse a law's definitions, each name resolved to its slot in a value
/// table laid out as `builtins`, the arguments, the model parameters, then
/// one slot per definition: a definition sees all of those above it.
pub(crate) fn compile_definitions(
    spec: &Spec,
    law: &str,
    builtins: &[&str],
    arguments: &[String],
    lines: &[boxfish_model_spec::Definition],
) -> Result<Vec<Slotted>, String> {
    let first_parameter = builtins.len() + arguments.len();
    let first_definition = first_parameter + spec.parameters.len();
    let mut definitions = Vec::new();
    for (k, d) in lines.iter().enumerate() {
        let resolve = |name: &str| -> Option<usize> {
            if let Some(i) = builtins.iter().position(|b| *b == name) {
                Some(i)
            } else if let Some(i) = arguments.iter().position(|a| a == name) {
                Some(builtins.len() + i)
            } else if let Some(i) = spec.parameters.iter().position(|p| p.name == name) {
                Some(first_parameter + i)
            } else {
                lines[..k]
                    .iter()
                    .rposition(|e| e.name == name)
                    .map(|i| first_definition + i)
            }
        };
        let e = eval::compile(&d.tree, &resolve)
            .map_err(|e| format!("law `{law}`, `{} = {}`: {e}", d.name, d.expression))?;
        definitions.push(e);
    }
    Ok(definitions)
}

/// Parse a force law's definitions (see [`LawProgram`] and
/// [`compile_definitions`]).
pub(crate) fn compile_law(
    spec: &Spec,
    law: &boxfish_model_spec::ForceLaw,
) -> Result<LawProgram, String> {
    let n_arguments = law.arguments.len();
    let first_definition = BUILTINS.len() + n_arguments + spec.parameters.len();
    let definitions =
        compile_definitions(spec, &law.name, BUILTINS, &law.arguments, &law.definitions)?;
    let slot = |name: &str| -> Result<usize, String> {
        if let Some(i) = law.definitions.iter().rposition(|d| d.name == name) {
            Ok(first_definition + i)
        } else if let Some(i) = law.arguments.iter().position(|a| a == name) {
            Ok(BUILTINS.len() + i)
        } else {
            Err(format!("law `{}` does not define `{name}`", law.name))
        }
    };
    let observed = law
        .observed
        .iter()
        .map(|o| Ok((o.clone(), slot(o)?)))
        .collect::<Result<Vec<_>, String>>()?;
    let force = [slot("F_x")?, slot("F_y")?, slot("F_z")?];
    let mut read = Vec::new();
    for d in &definitions {
        read.extend(d.names());
    }
    Ok(LawProgram {
        name: law.name.clone(),
        n_arguments,
        definitions,
        observed,
        force,
        uses_joint: read.iter().any(|s| JOINT_SLOTS.contains(s)),
    })
}

/// Parse a fluid-energy law's definitions for one term, each name resolved
/// to its slot (see [`EnergyDef`]).
pub(crate) fn compile_energy(
    spec: &Spec,
    term: &boxfish_model_spec::FluidEnergy,
    arguments: Vec<Argument>,
) -> Result<EnergyDef, String> {
    let law = &spec.energy_laws[term.law];
    let first_definition = ENERGY_SLOTS.len() + law.arguments.len() + spec.parameters.len();
    let definitions = compile_definitions(
        spec,
        &law.name,
        &ENERGY_SLOTS,
        &law.arguments,
        &law.definitions,
    )?;
    let energy = law
        .definitions
        .iter()
        .rposition(|d| d.name == "T")
        .map(|i| first_definition + i)
        .ok_or_else(|| format!("fluid-energy law `{}` does not define `T`", law.name))?;
    Ok(EnergyDef {
        frame: term.frame,
        arguments,
        definitions,
        energy,
    })
}

#[cfg(test)]
mod order {
    use super::{BUILTINS, JOINT_SLOTS};

    #[test]
    fn the_value_table_follows_the_spec_s_built_ins() {
        let ours = [
            "v_x",
            "v_y",
            "v_z",
            "vj_x",
            "vj_y",
            "vj_z",
            "vp_x",
            "vp_y",
            "vp_z",
            "joint_angle",
            "joint_rate",
        ];
        assert_eq!(BUILTINS, ours, "applied.rs fills the slots in this order");
        assert_eq!(
            JOINT_SLOTS.map(|i| BUILTINS[i]),
            ["joint_angle", "joint_rate"]
        );
    }
}
