//! The sample table of a run: one CSV row per output sample, its columns
//! (named, with units and meanings, from the robot's `ModelInfo`), and the
//! times the samples fall on.
//!
//! Units: SI and radians. Column names use upper case `X, Y, Z` for earth
//! axes and lower case `x, y, z` for body axes.

use std::fmt;
use std::io::{self, Write};

use boxfish_model::ModelInfo;

use crate::measure;
use crate::scenario::input_short_names;
use boxfish_sim::cpg::{FIELD_NAMES, state_index};
use boxfish_sim::robot::Robot;
use boxfish_sim::simulate::Sample;

/// Names of the CPG states, in state order: `k_I, kd_I, x_I, xd_I, zeta_I`
/// per input short name `I` (`k_L, ..., zeta_T` for the boxfish).
pub fn cpg_state_names(model: &Robot) -> Vec<String> {
    let short = input_short_names(model);
    let mut names = vec![String::new(); boxfish_sim::cpg::states(short.len())];
    for (osc, input) in short.iter().enumerate() {
        for (field, f) in FIELD_NAMES.iter().enumerate() {
            names[state_index(osc, field)] = format!("{f}_{input}");
        }
    }
    names
}

/// Where a column's value comes from.
#[derive(Debug, Clone, PartialEq)]
enum Source {
    Time,
    /// An entry of the state vector.
    State(usize),
    Input(usize),
    InputRate(usize),
    InputAcceleration(usize),
    Acceleration(usize),
    /// A scalar of the observed outputs.
    Observed(usize),
    TotalForce(usize),
    BodyVelocity(usize),
    BodyAcceleration(usize),
    BodyOmega(usize),
    Torque(usize),
    Power(usize),
    Energy,
}

/// What a column measures: the one grouping of the columns that front ends
/// read (the browser view puts each kind in its own plot).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    Time,
    Coordinate,
    Rate,
    Input,
    AngleOfAttack,
    TotalForce,
    BodyVelocity,
    BodyAcceleration,
    Acceleration,
    BodyOmega,
    InputRate,
    InputAcceleration,
    /// A force law's other scalars (the flow speed it uses).
    LawScalar,
    /// One applied force's component along an earth axis.
    Force,
    GeneralizedForce,
    Torque,
    Power,
    Energy,
    CpgState,
}

/// One CSV column: name, unit, meaning, what it measures, and where its
/// value comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub name: String,
    pub unit: String,
    pub doc: String,
    pub kind: ColumnKind,
    source: Source,
}

fn rate_unit(u: &str) -> String {
    format!("{u}/s")
}

fn acceleration_unit(u: &str) -> String {
    format!("{u}/s^2")
}

/// Every CSV column of `model`, in file order: time, coordinates, rates,
/// inputs, the fins' angles of attack, total force, body velocity and
/// acceleration (the required block); then accelerations, body angular
/// velocity, input rates and accelerations, the laws' other scalars, each
/// force, Q, the joint torques and powers, the kinetic energy and the CPG
/// states.
pub fn columns(model: &Robot) -> Vec<Column> {
    let info: &ModelInfo = model.info();
    let layout = model.layout();
    let mut c = Vec::new();
    let mut push = |name: String, unit: &str, doc: String, kind: ColumnKind, source: Source| {
        c.push(Column {
            name,
            unit: unit.to_string(),
            doc,
            kind,
            source,
        })
    };
    push(
        "t".into(),
        "s",
        "time".into(),
        ColumnKind::Time,
        Source::Time,
    );
    for (i, (q, u)) in info
        .coordinates
        .iter()
        .zip(info.coordinate_units)
        .enumerate()
    {
        push(
            q.to_string(),
            u,
            format!("coordinate {q}"),
            ColumnKind::Coordinate,
            Source::State(layout.q().start + i),
        );
    }
    for (i, (r, u)) in info.rates.iter().zip(info.coordinate_units).enumerate() {
        let q = info.coordinates[i];
        push(
            r.to_string(),
            &rate_unit(u),
            format!("rate of {q}"),
            ColumnKind::Rate,
            Source::State(layout.qd().start + i),
        );
    }
    for (i, (name, u)) in info.inputs.iter().zip(info.input_units).enumerate() {
        push(
            name.to_string(),
            u,
            format!("input {name} (CPG output)"),
            ColumnKind::Input,
            Source::Input(i),
        );
    }
    let fins = measure::fin_names(info);
    for f in &fins {
        let at = info
            .observed_offset(&format!("alpha_{f}"))
            .expect("a fin has alpha");
        push(
            format!("alpha_{f}"),
            "rad",
            format!("angle of attack of fin {f}, as its law defines it"),
            ColumnKind::AngleOfAttack,
            Source::Observed(at),
        );
    }
    for (k, axis) in ["X", "Y", "Z"].iter().enumerate() {
        push(
            format!("F_{axis}"),
            "N",
            format!("total hydrodynamic force (fins + body drag) along earth {axis}"),
            ColumnKind::TotalForce,
            Source::TotalForce(k),
        );
    }
    let root = info.frames[0];
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        push(
            format!("v_{axis}"),
            "m/s",
            format!("velocity of the origin of `{root}` along its {axis} axis"),
            ColumnKind::BodyVelocity,
            Source::BodyVelocity(k),
        );
    }
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        push(
            format!("a_{axis}"),
            "m/s^2",
            format!(
                "acceleration of the origin of `{root}` along its {axis} axis: R^T [Xdd, Ydd, Zdd]"
            ),
            ColumnKind::BodyAcceleration,
            Source::BodyAcceleration(k),
        );
    }
    // Extras.
    for (i, (a, u)) in info
        .accelerations
        .iter()
        .zip(info.coordinate_units)
        .enumerate()
    {
        let q = info.coordinates[i];
        push(
            a.to_string(),
            &acceleration_unit(u),
            format!("second derivative of {q}"),
            ColumnKind::Acceleration,
            Source::Acceleration(i),
        );
    }
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        push(
            format!("omega_{axis}"),
            "rad/s",
            format!("angular velocity of `{root}` about its {axis} axis"),
            ColumnKind::BodyOmega,
            Source::BodyOmega(k),
        );
    }
    for (i, (r, u)) in info.input_rates.iter().zip(info.input_units).enumerate() {
        push(
            r.to_string(),
            &rate_unit(u),
            format!("rate of input {}", info.inputs[i]),
            ColumnKind::InputRate,
            Source::InputRate(i),
        );
    }
    for (i, (r, u)) in info
        .input_accelerations
        .iter()
        .zip(info.input_units)
        .enumerate()
    {
        push(
            r.to_string(),
            &acceleration_unit(u),
            format!("acceleration of input {}", info.inputs[i]),
            ColumnKind::InputAcceleration,
            Source::InputAcceleration(i),
        );
    }
    // The laws' other scalars (the flow speed each uses), by kind then force.
    let mut at = 0;
    let mut scalars: Vec<(&str, &str, &str, usize)> = Vec::new();
    for o in info.observed {
        if o.len == 1
            && !o.name.starts_with("alpha_")
            && let Some((kind, force)) = o.name.split_once('_')
        {
            scalars.push((kind, force, o.doc, at));
        }
        at += o.len;
    }
    let mut kinds: Vec<&str> = Vec::new();
    for (k, _, _, _) in &scalars {
        if !kinds.contains(k) {
            kinds.push(k);
        }
    }
    for kind in kinds {
        for (k, force, doc, at) in &scalars {
            if *k == kind {
                let unit = if kind == "speed" { "m/s" } else { "" };
                push(
                    format!("{kind}_{force}"),
                    unit,
                    doc.to_string(),
                    ColumnKind::LawScalar,
                    Source::Observed(*at),
                );
            }
        }
    }
    for f in measure::force_names(info) {
        let at = info
            .observed_offset(&format!("F_{f}"))
            .expect("listed force");
        let what = if fins.contains(&f) {
            format!("force on fin {f}")
        } else {
            format!("force `{f}`")
        };
        for (k, axis) in ["X", "Y", "Z"].iter().enumerate() {
            push(
                format!("F_{f}_{axis}"),
                "N",
                format!("{what} along earth {axis}"),
                ColumnKind::Force,
                Source::Observed(at + k),
            );
        }
    }
    let q_at = info.observed_offset("Q").expect("every model observes Q");
    for (i, (q, u)) in info
        .coordinates
        .iter()
        .zip(info.coordinate_units)
        .enumerate()
    {
        let unit = if *u == "rad" { "N m" } else { "N" };
        push(
            format!("Q_{q}"),
            unit,
            format!("generalized force on {q}"),
            ColumnKind::GeneralizedForce,
            Source::Observed(q_at + i),
        );
    }
    let short = input_short_names(model);
    for (j, (name, u)) in info.inputs.iter().zip(info.input_units).enumerate() {
        let unit = if *u == "rad" { "N m" } else { "N" };
        push(
            format!("tau_{}", short[j]),
            unit,
            format!("torque of the motor of input {name} (the reaction of the prescribed motion)"),
            ColumnKind::Torque,
            Source::Torque(j),
        );
    }
    for (j, name) in info.inputs.iter().enumerate() {
        push(
            format!("P_{}", short[j]),
            "W",
            format!("mechanical power of the motor of input {name}: tau * rate"),
            ColumnKind::Power,
            Source::Power(j),
        );
    }
    push(
        "E_kin".into(),
        "J",
        "kinetic energy of the bodies and the water they carry (L + V)".into(),
        ColumnKind::Energy,
        Source::Energy,
    );
    for (i, name) in cpg_state_names(model).into_iter().enumerate() {
        let unit = if name.starts_with("kd") || name.starts_with("xd") {
            "rad/s"
        } else {
            "rad"
        };
        push(
            name,
            unit,
            "CPG state (docs/model.md 5)".into(),
            ColumnKind::CpgState,
            Source::State(layout.cpg().start + i),
        );
    }
    c
}

/// The header line's names.
pub fn column_names(model: &Robot) -> Vec<String> {
    columns(model).into_iter().map(|c| c.name).collect()
}

/// One CSV row, in the order of `columns`.
pub fn row(sample: &Sample, model: &Robot, columns: &[Column]) -> Vec<f64> {
    let l = model.layout();
    let s = &sample.signals;
    let total = measure::total_force(sample);
    let v = measure::body_velocity(sample);
    let a = measure::body_acceleration(sample);
    let w = measure::body_omega(sample);
    columns
        .iter()
        .map(|c| match c.source {
            Source::Time => sample.t,
            Source::State(i) => sample.y[i],
            Source::Input(i) => s.theta[i],
            Source::InputRate(i) => s.thetad[i],
            Source::InputAcceleration(i) => s.thetadd[i],
            Source::Acceleration(i) => sample.qdd[i],
            Source::Observed(i) => sample.observed[i],
            Source::TotalForce(k) => total[k],
            Source::BodyVelocity(k) => v[k],
            Source::BodyAcceleration(k) => a[k],
            Source::BodyOmega(k) => w[k],
            Source::Torque(j) => measure::torque(sample, j),
            Source::Power(j) => measure::power(sample, j),
            Source::Energy => model.kinetic_energy(&sample.y[l.q()], &sample.y[l.qd()], s),
        })
        .collect()
}

/// A value that must not reach a file.
#[derive(Debug, Clone, PartialEq)]
pub struct NonFinite {
    pub t: f64,
    pub column: String,
    pub value: f64,
}

impl fmt::Display for NonFinite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "column `{}` is {} at t = {:.6} s",
            self.column, self.value, self.t
        )
    }
}

/// `t` as the multiple of `interval` it stands for, written as its
/// shortest decimal, when it is one up to rounding: `k * 0.1` is
/// `0.30000000000000004` for k = 3 in binary floating point, and the
/// solver's output times carry such rounding. Other times are unchanged.
pub fn snap_time(t: f64, interval: f64) -> f64 {
    if !(interval.is_finite() && interval > 0.0 && t.is_finite()) {
        return t;
    }
    let k = (t / interval).round();
    let tol = 1e-9 * interval;
    if (t - k * interval).abs() > tol {
        return t;
    }
    // k * interval rounded to 12 significant digits, if that stays as close.
    let decimal: f64 = format!("{:.11e}", k * interval)
        .parse()
        .unwrap_or(k * interval);
    if (decimal - k * interval).abs() <= tol {
        decimal
    } else {
        k * interval
    }
}

/// The rows of `samples`, or the first non-finite value with the rows
/// before it. Times that are multiples of `interval` up to rounding are
/// written as those multiples ([`snap_time`]).
pub fn rows(
    samples: &[Sample],
    model: &Robot,
    interval: f64,
) -> (Vec<Vec<f64>>, Option<NonFinite>) {
    let columns = columns(model);
    let mut out = Vec::with_capacity(samples.len());
    for s in samples {
        let mut r = row(s, model, &columns);
        r[0] = snap_time(r[0], interval);
        if let Some(i) = r.iter().position(|v| !v.is_finite()) {
            let column = columns[i].name.clone();
            return (
                out,
                Some(NonFinite {
                    t: s.t,
                    column,
                    value: r[i],
                }),
            );
        }
        out.push(r);
    }
    (out, None)
}

/// Write the header and `rows` as CSV (shortest round-trip decimal numbers).
pub fn write_csv(w: &mut impl Write, model: &Robot, rows: &[Vec<f64>]) -> io::Result<()> {
    writeln!(w, "{}", column_names(model).join(","))?;
    for r in rows {
        let mut first = true;
        for v in r {
            if !first {
                w.write_all(b",")?;
            }
            first = false;
            write!(w, "{v:?}")?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The columns the boxfish's CSV starts with, as docs/model.md lists them
    /// (every model's CSV starts with the same kinds of column, named by its
    /// spec).
    pub const REQUIRED_COLUMNS: [&str; 28] = [
        "t", "X", "Y", "Z", "phi", "theta", "psi", "Xd", "Yd", "Zd", "phid", "thetad", "psid",
        "theta_L", "theta_R", "theta_T", "alpha_L", "alpha_R", "alpha_T", "F_X", "F_Y", "F_Z",
        "v_x", "v_y", "v_z", "a_x", "a_y", "a_z",
    ];

    #[test]
    fn columns_start_with_the_required_ones_and_are_unique() {
        let model = Robot::new("boxfish").unwrap();
        let names = column_names(&model);
        assert_eq!(
            &names[..REQUIRED_COLUMNS.len()],
            REQUIRED_COLUMNS.map(String::from).as_slice()
        );
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "duplicate column names");
        assert_eq!(cpg_state_names(&model)[state_index(2, 4)], "zeta_T");
    }

    #[test]
    fn snapped_times() {
        let mut t = 0.0;
        for k in 0..1000 {
            // The correctly rounded k/100, as `k/100` would be parsed.
            assert_eq!(snap_time(t, 0.01), k as f64 / 100.0, "k = {k}");
            t += 0.01;
        }
        assert_eq!(snap_time(0.30000000000000004, 0.1), 0.3);
        assert_eq!(snap_time(3.0 * (1.0 / 3.0), 1.0 / 3.0), 1.0);
        assert_eq!(snap_time(0.333, 0.1), 0.333, "not a multiple: unchanged");
        assert_eq!(snap_time(0.5, 0.0), 0.5);
    }
}
