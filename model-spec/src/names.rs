//! The names the law language reserves: built-ins, constants, functions
//! and outputs.

use crate::expr::Function;

/// Names that force laws get from the kinematics of their point.
pub const KINEMATIC_BUILTINS: &[&str] = &[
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

/// Names that fluid-energy laws get from the motion of their frame: the
/// velocity of its origin and its angular velocity, both in its own axes.
pub const ENERGY_BUILTINS: &[&str] = &["v_x", "v_y", "v_z", "w_x", "w_y", "w_z"];

/// Named numbers every expression may use.
pub const CONSTANTS: &[(&str, f64)] = &[("pi", std::f64::consts::PI)];

/// What a fluid-energy law must define: the kinetic energy of its water.
pub const ENERGY_OUTPUT: &str = "T";

/// Functions a force-law expression may call, with their argument counts
/// (the names of [`crate::expr::Function`], in its order).
pub const FUNCTIONS: &[(&str, usize)] = &{
    let mut table = [("", 0); Function::ALL.len()];
    let mut i = 0;
    while i < table.len() {
        table[i] = (Function::ALL[i].name(), Function::ALL[i].arity());
        i += 1;
    }
    table
};

/// The components a force law must define, in its frame's coordinates.
pub const FORCE_OUTPUTS: [&str; 3] = ["F_x", "F_y", "F_z"];

/// Name of the root frame every frame tree hangs from.
pub const EARTH: &str = "earth";
