//! The one table of a run's measures: each one's key, unit, meaning, how it
//! is read from what was measured and how the sweep's CSV writes it. The
//! summary's JSON (`steady` and `metrics`), the sweep's columns, the
//! optimiser's keys and the Python package's sweep rows all come from here;
//! a new measure is one row (and its computation in [`super::settled`] or
//! [`super::window`]).
//!
//! Keys are SI with angles in radians. A CSV column carries its unit in its
//! name (the format has no other place for it) and angles in degrees.

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::settled::Settled;
use super::window::LastWindow;

/// How a CSV cell is written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Format {
    /// `{:.N}`.
    Fixed(usize),
    /// `{:.Ne}`.
    Exponent(usize),
}

/// A measure's column in the sweep's CSV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Column {
    /// Appended to the key with `_` (empty: the key alone).
    pub unit_suffix: &'static str,
    /// Radians to degrees for angles, else 1.
    pub to_degrees: bool,
    pub format: Format,
}

/// One measure of a run.
#[derive(Debug, Clone, Copy)]
pub struct Measure<R> {
    /// Its name in the summary's JSON, for the optimiser and in Python.
    pub key: &'static str,
    /// SI unit of the value (`1` for a number without one).
    pub unit: &'static str,
    pub doc: &'static str,
    /// The value; `None` where the run has none (no turning circle, ...).
    pub value: fn(&R) -> Option<f64>,
    /// Its column in the sweep's CSV, if it has one.
    pub column: Option<Column>,
}

impl<R> Measure<R> {
    /// The CSV column's name (`mean_speed_m_s`), if it has one.
    pub fn column_name(&self) -> Option<String> {
        self.column.map(|c| match c.unit_suffix {
            "" => self.key.to_string(),
            s => format!("{}_{s}", self.key),
        })
    }

    /// The value as the CSV column holds it (degrees for angles), unrounded.
    pub fn column_value(&self, r: &R) -> Option<f64> {
        let c = self.column?;
        (self.value)(r).map(|v| if c.to_degrees { v.to_degrees() } else { v })
    }

    /// The CSV cell: the column value formatted, empty where there is none.
    pub fn cell(&self, r: &R) -> String {
        match (self.column, self.column_value(r)) {
            (Some(c), Some(v)) => match c.format {
                Format::Fixed(n) => format!("{v:.n$}"),
                Format::Exponent(n) => format!("{v:.n$e}"),
            },
            _ => String::new(),
        }
    }
}

const fn column(unit_suffix: &'static str, format: Format) -> Option<Column> {
    Some(Column {
        unit_suffix,
        to_degrees: false,
        format,
    })
}

const fn degrees(format: Format) -> Option<Column> {
    Some(Column {
        unit_suffix: "deg",
        to_degrees: true,
        format,
    })
}

use Format::{Exponent, Fixed};

/// The measures of a settled run ([`super::settled`]): the summary's
/// `steady`, the sweep's columns, the optimiser's keys.
pub const SETTLED: &[Measure<Settled>] = &[
    Measure {
        key: "mean_speed",
        unit: "m/s",
        doc: "cycle-mean horizontal speed of the body C.M., once settled",
        value: |m| Some(m.mean_speed),
        column: column("m_s", Fixed(6)),
    },
    Measure {
        key: "mean_speed_bl",
        unit: "1/s",
        doc: "the same in body lengths per second (the spec's body length)",
        value: |m| m.mean_speed_bl,
        column: column("s", Fixed(6)),
    },
    Measure {
        key: "yaw_p2p",
        unit: "rad",
        doc: "peak-to-peak yaw over the window, less the steady turning trend",
        value: |m| Some(m.yaw_p2p),
        column: degrees(Fixed(4)),
    },
    Measure {
        key: "sway",
        unit: "m",
        doc: "peak-to-peak lateral displacement of the C.M. from the window's chord",
        value: |m| Some(m.sway),
        column: column("m", Fixed(6)),
    },
    Measure {
        key: "turning_radius",
        unit: "m",
        doc: "radius of the circle fitted to the settled path, when it is one",
        value: |m| m.turning_radius,
        column: column("m", Fixed(5)),
    },
    Measure {
        key: "aoa_min",
        unit: "rad",
        doc: "smallest angle of attack of the caudal fin over the window",
        value: |m| m.aoa_range.map(|r| r.0),
        column: degrees(Fixed(3)),
    },
    Measure {
        key: "aoa_max",
        unit: "rad",
        doc: "largest angle of attack of the caudal fin over the window",
        value: |m| m.aoa_range.map(|r| r.1),
        column: degrees(Fixed(3)),
    },
    Measure {
        key: "mean_thrust",
        unit: "N",
        doc: "cycle mean of the fins' summed force along the body x axis",
        value: |m| Some(m.mean_thrust),
        column: column("n", Fixed(6)),
    },
    Measure {
        key: "mean_yaw_rate",
        unit: "rad/s",
        doc: "cycle-mean yaw rate over the window (negative turns to port)",
        value: |m| Some(m.mean_yaw_rate),
        column: None,
    },
    Measure {
        key: "steady_from",
        unit: "s",
        doc: "when the speed settled; absent if it never did",
        value: |m| m.steady_from,
        column: column("s", Fixed(2)),
    },
    Measure {
        key: "mean_power",
        unit: "W",
        doc: "cycle mean of the power the motors draw (each motor's positive tau ud, summed)",
        value: |m| Some(m.mean_power),
        column: column("w", Exponent(6)),
    },
    Measure {
        key: "work_per_beat",
        unit: "J",
        doc: "the motors' positive work per beat cycle",
        value: |m| Some(m.work_per_beat),
        column: None,
    },
    Measure {
        key: "peak_torque",
        unit: "N m",
        doc: "the largest |joint torque| of any input over the window",
        value: |m| Some(m.peak_torque),
        column: column("nm", Exponent(6)),
    },
    Measure {
        key: "energy_per_metre",
        unit: "J/m",
        doc: "motor energy per metre travelled; absent when the body does not move",
        value: |m| m.energy_per_metre,
        column: None,
    },
    Measure {
        key: "cost_of_transport",
        unit: "1",
        doc: "energy per metre over the robot's own weight (mass g)",
        value: |m| m.cost_of_transport,
        column: column("", Exponent(6)),
    },
];

/// The measures of a run's last seconds ([`super::window`]): the summary's
/// `metrics`.
pub const LAST_WINDOW: &[Measure<LastWindow>] = &[
    Measure {
        key: "window_s",
        unit: "s",
        doc: "the window used: the last 5 s, or the whole run when shorter",
        value: |m| Some(m.window_s),
        column: None,
    },
    Measure {
        key: "mean_forward_speed",
        unit: "m/s",
        doc: "time mean of the body-frame surge velocity v_x over the window",
        value: |m| Some(m.mean_forward_speed),
        column: None,
    },
    Measure {
        key: "yaw_peak_to_peak",
        unit: "rad",
        doc: "max - min of the yaw over the window",
        value: |m| Some(m.yaw_peak_to_peak),
        column: None,
    },
    Measure {
        key: "mean_yaw_rate",
        unit: "rad/s",
        doc: "(psi_end - psi_start) / window",
        value: |m| Some(m.mean_yaw_rate),
        column: None,
    },
    Measure {
        key: "tail_aoa_min",
        unit: "rad",
        doc: "smallest angle of attack of the caudal fin over the window",
        value: |m| m.tail_aoa_min,
        column: None,
    },
    Measure {
        key: "tail_aoa_max",
        unit: "rad",
        doc: "largest angle of attack of the caudal fin over the window",
        value: |m| m.tail_aoa_max,
        column: None,
    },
    Measure {
        key: "displacement",
        unit: "m",
        doc: "straight-line distance of the body C.M. from its start, whole run",
        value: |m| Some(m.displacement),
        column: None,
    },
    Measure {
        key: "path_length",
        unit: "m",
        doc: "length of the sampled path of the body C.M., whole run",
        value: |m| Some(m.path_length),
        column: None,
    },
];

/// The settled measures the sweep's CSV has a column for, in column order.
pub fn with_columns() -> impl Iterator<Item = &'static Measure<Settled>> {
    SETTLED.iter().filter(|m| m.column.is_some())
}

/// The sweep's measure columns, in order.
pub fn columns() -> Vec<String> {
    with_columns().filter_map(Measure::column_name).collect()
}

/// The measures of `r` by key, in the table's order, for JSON (`None` is
/// written as null).
#[derive(Debug, Clone, PartialEq)]
pub struct Record(pub Vec<(&'static str, Option<f64>)>);

impl Record {
    pub fn of<R>(table: &[Measure<R>], r: &R) -> Record {
        Record(table.iter().map(|m| (m.key, (m.value)(r))).collect())
    }
}

impl Serialize for Record {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

/// The settled measure `name` (a key, or a CSV column name in the
/// column's units) of a run: the optimiser's objectives and constraints.
/// `None` for a name no measure has, `Some(None)` where the run has none.
pub fn settled_value(name: &str, r: &Settled) -> Option<Option<f64>> {
    SETTLED.iter().find_map(|m| {
        if m.key == name {
            Some((m.value)(r))
        } else if m.column_name().as_deref() == Some(name) {
            Some(m.column_value(r))
        } else {
            None
        }
    })
}

/// Every name [`settled_value`] knows: the keys, then the CSV columns.
pub fn settled_names() -> Vec<String> {
    SETTLED
        .iter()
        .map(|m| m.key.to_string())
        .chain(SETTLED.iter().filter_map(Measure::column_name))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_names_one_measure() {
        // A key or a column name must name one measure only (a column may
        // be spelled as its own key, as `cost_of_transport` is).
        for (i, m) in SETTLED.iter().enumerate() {
            for (j, other) in SETTLED.iter().enumerate() {
                if i == j {
                    continue;
                }
                let names = [Some(other.key.to_string()), other.column_name()];
                assert!(
                    !names.contains(&Some(m.key.to_string())),
                    "`{}` twice",
                    m.key
                );
                if let Some(c) = m.column_name() {
                    assert!(!names.contains(&Some(c.clone())), "`{c}` twice");
                }
            }
        }
        let keys: Vec<&str> = LAST_WINDOW.iter().map(|m| m.key).collect();
        for (i, k) in keys.iter().enumerate() {
            assert!(!keys[..i].contains(k), "`{k}` twice");
        }
    }

    #[test]
    fn columns_carry_units_and_degrees() {
        let yaw = SETTLED.iter().find(|m| m.key == "yaw_p2p").unwrap();
        assert_eq!(yaw.column_name().as_deref(), Some("yaw_p2p_deg"));
        let speed = SETTLED.iter().find(|m| m.key == "mean_speed").unwrap();
        assert_eq!(speed.column_name().as_deref(), Some("mean_speed_m_s"));
    }
}
