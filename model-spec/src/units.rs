//! The units a spec may write, each with its SI dimension and scale.

/// A physical dimension, named by its SI unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    Mass,
    Length,
    Area,
    Inertia,
    Density,
    Angle,
    Dimensionless,
    Frequency,
    /// Linear damping, force per velocity.
    Damping,
}

impl Dimension {
    /// The SI unit the generator stores values in.
    pub fn si_unit(self) -> &'static str {
        match self {
            Dimension::Mass => "kg",
            Dimension::Length => "m",
            Dimension::Area => "m^2",
            Dimension::Inertia => "kg m^2",
            Dimension::Density => "kg/m^3",
            Dimension::Angle => "rad",
            Dimension::Dimensionless => "1",
            Dimension::Frequency => "1/s",
            Dimension::Damping => "kg/s",
        }
    }
}

/// `(written unit, dimension, factor to SI)`.
const UNITS: &[(&str, Dimension, f64)] = &[
    ("kg", Dimension::Mass, 1.0),
    ("g", Dimension::Mass, 1e-3),
    ("m", Dimension::Length, 1.0),
    ("cm", Dimension::Length, 1e-2),
    ("mm", Dimension::Length, 1e-3),
    ("m^2", Dimension::Area, 1.0),
    ("cm^2", Dimension::Area, 1e-4),
    ("mm^2", Dimension::Area, 1e-6),
    ("kg m^2", Dimension::Inertia, 1.0),
    ("1e-5 kg m^2", Dimension::Inertia, 1e-5),
    ("kg mm^2", Dimension::Inertia, 1e-6),
    ("1e-4 kg mm^2", Dimension::Inertia, 1e-10),
    ("g cm^2", Dimension::Inertia, 1e-7),
    ("kg/m^3", Dimension::Density, 1.0),
    ("rad", Dimension::Angle, 1.0),
    ("deg", Dimension::Angle, std::f64::consts::PI / 180.0),
    ("1", Dimension::Dimensionless, 1.0),
    ("1/s", Dimension::Frequency, 1.0),
    ("Hz", Dimension::Frequency, 1.0),
    ("N s/m", Dimension::Damping, 1.0),
    ("kg/s", Dimension::Damping, 1.0),
];

/// Dimension and SI factor of a written unit, or `None` if it is unknown.
pub fn lookup(unit: &str) -> Option<(Dimension, f64)> {
    let unit = unit.trim();
    UNITS
        .iter()
        .find(|(u, _, _)| *u == unit)
        .map(|(_, d, f)| (*d, *f))
}

/// Every unit the spec accepts, for error messages.
pub fn known_units() -> String {
    UNITS
        .iter()
        .map(|(u, _, _)| format!("`{u}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The units of one dimension, for error messages.
pub fn units_of(dimension: Dimension) -> String {
    UNITS
        .iter()
        .filter(|(_, d, _)| *d == dimension)
        .map(|(u, _, _)| format!("`{u}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
