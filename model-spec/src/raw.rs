//! The spec file exactly as written: serde targets for the TOML text, with
//! spans kept on every field an error may have to point at.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Spanned;

pub type S<T> = Spanned<T>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSpec {
    pub model: S<RawModel>,
    #[serde(default)]
    pub coordinate: Vec<S<RawNamed>>,
    #[serde(default)]
    pub input: Vec<S<RawNamed>>,
    #[serde(default)]
    pub parameter: Vec<S<RawParameter>>,
    #[serde(default)]
    pub frame: Vec<S<RawFrame>>,
    #[serde(default)]
    pub body: Vec<S<RawBody>>,
    pub lagrangian: S<RawLagrangian>,
    #[serde(default)]
    pub selector: BTreeMap<String, S<RawSelector>>,
    #[serde(default)]
    pub force_law: Vec<S<RawForceLaw>>,
    #[serde(default)]
    pub force: Vec<S<RawForce>>,
    #[serde(default)]
    pub fluid_energy_law: Vec<S<RawEnergyLaw>>,
    #[serde(default)]
    pub fluid_energy: Vec<S<RawEnergy>>,
    #[serde(default)]
    pub preset: BTreeMap<String, S<RawPreset>>,
    #[serde(default)]
    pub derivation: Option<S<RawDerivation>>,
}

/// `[derivation]`: how the generator derives the equations.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDerivation {
    #[serde(default)]
    pub route: Option<S<String>>,
    #[serde(default)]
    pub cross_check: Option<S<bool>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawModel {
    pub name: S<String>,
    #[serde(default)]
    pub doc: String,
    /// Nose to tail, as `"0.41 m"`: speeds in body lengths per second.
    #[serde(default)]
    pub body_length: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNamed {
    pub name: S<String>,
    pub unit: Option<S<String>>,
    #[serde(default)]
    pub doc: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawParameter {
    pub name: S<String>,
    pub value: S<f64>,
    pub unit: Option<S<String>>,
    #[serde(default)]
    pub doc: String,
    /// `[low, high]` in the parameter's unit, either end may be infinite.
    #[serde(default)]
    pub range: Option<S<Vec<f64>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFrame {
    pub name: S<String>,
    pub parent: S<String>,
    pub offset: S<Vec<S<String>>>,
    #[serde(default)]
    pub rotations: Vec<S<(S<String>, S<String>)>>,
    #[serde(default)]
    pub doc: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    pub name: S<String>,
    pub frame: S<String>,
    pub mass: S<String>,
    pub inertia: S<Vec<S<String>>>,
    /// `[I_xy, I_xz, I_yz]`, when the frame's axes are not principal.
    #[serde(default)]
    pub products: Option<S<Vec<S<String>>>>,
    pub center_of_mass: S<Vec<S<String>>>,
    #[serde(default)]
    pub shape: Option<S<RawShape>>,
}

/// `shape = { kind, axis, size, center }` of a body: how it is drawn.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawShape {
    pub kind: S<String>,
    /// Only for a cylinder: the axis it extends along.
    #[serde(default)]
    pub axis: Option<S<String>>,
    pub size: S<Vec<S<String>>>,
    #[serde(default)]
    pub center: Option<S<Vec<S<String>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLagrangian {
    pub rule: S<String>,
    #[serde(default)]
    pub potential: Option<S<String>>,
    #[serde(default)]
    pub fluid_energy_scale: Option<S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSelector {
    pub options: S<Vec<S<String>>>,
    #[serde(default)]
    pub laws: BTreeMap<String, S<String>>,
    #[serde(default)]
    pub doc: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawForceLaw {
    pub name: S<String>,
    #[serde(default)]
    pub doc: String,
    #[serde(default)]
    pub arguments: Vec<S<String>>,
    #[serde(default)]
    pub observed: Vec<S<String>>,
    #[serde(default)]
    pub extends: Option<S<String>>,
    pub definitions: S<Vec<S<String>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEnergyLaw {
    pub name: S<String>,
    #[serde(default)]
    pub doc: String,
    #[serde(default)]
    pub arguments: Vec<S<String>>,
    pub definitions: S<Vec<S<String>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawEnergy {
    pub name: S<String>,
    pub frame: S<String>,
    pub law: S<String>,
    #[serde(default)]
    pub arguments: BTreeMap<String, S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPreset {
    #[serde(default)]
    pub doc: String,
    #[serde(default)]
    pub parameters: BTreeMap<String, S<f64>>,
    #[serde(default)]
    pub selectors: BTreeMap<String, S<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawForce {
    pub name: S<String>,
    pub frame: S<String>,
    pub point: S<Vec<S<String>>>,
    pub law: S<String>,
    #[serde(default)]
    pub arguments: BTreeMap<String, S<String>>,
}
