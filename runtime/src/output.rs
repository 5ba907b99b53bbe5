//! What a run leaves behind: the sample table (CSV), the summary (JSON) and
//! the metrics both share, and [`write_atomically`], which makes sure that a
//! file is either complete or absent.
//!
//! Units: SI and radians everywhere in these files. Column names use upper
//! case `X, Y, Z` for earth axes and lower case `x, y, z` for body axes.

use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use boxfish_generated::boxfish as generated;

use crate::analysis;
use crate::cpg::{CPG_STATES, FIN_NAMES, STATES_PER_OSCILLATOR, state_index};
use crate::model::{Model, N, split};
use crate::scenario::Scenario;
use crate::simulate::{Counts, Sample};

/// The columns every CSV starts with, in this order.
pub const REQUIRED_COLUMNS: [&str; 28] = [
    "t", "X", "Y", "Z", "phi", "theta", "psi", "Xd", "Yd", "Zd", "phid", "thetad", "psid",
    "theta_L", "theta_R", "theta_T", "alpha_L", "alpha_R", "alpha_T", "F_X", "F_Y", "F_Z", "v_x",
    "v_y", "v_z", "a_x", "a_y", "a_z",
];

/// Names of the CPG states, in state order: `k_L, kd_L, x_L, xd_L, zeta_L`, then `_R`, `_T`.
pub fn cpg_state_names() -> Vec<String> {
    const FIELDS: [&str; STATES_PER_OSCILLATOR] = ["k", "kd", "x", "xd", "zeta"];
    let mut names = vec![String::new(); CPG_STATES];
    for (osc, fin) in FIN_NAMES.iter().enumerate() {
        for (field, f) in FIELDS.iter().enumerate() {
            names[state_index(osc, field)] = format!("{f}_{fin}");
        }
    }
    names
}

/// Every CSV column with its unit and meaning, in file order.
pub fn columns() -> Vec<(String, &'static str, String)> {
    let mut c: Vec<(String, &'static str, String)> = Vec::new();
    let mut push = |name: String, unit: &'static str, doc: String| c.push((name, unit, doc));
    push("t".into(), "s", "time".into());
    let coord_units = ["m", "m", "m", "rad", "rad", "rad"];
    let coord_docs = [
        "body C.M. along earth X (forward at start)",
        "body C.M. along earth Y",
        "body C.M. along earth Z (down)",
        "roll",
        "pitch",
        "yaw",
    ];
    for i in 0..N {
        push(
            generated::COORDINATES[i].into(),
            coord_units[i],
            coord_docs[i].into(),
        );
    }
    let rate_units = ["m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"];
    for ((rate, unit), coord) in generated::RATES
        .iter()
        .zip(rate_units)
        .zip(generated::COORDINATES)
    {
        push(rate.to_string(), unit, format!("rate of {coord}"));
    }
    for (i, fin) in FIN_NAMES.iter().enumerate() {
        push(
            generated::INPUTS[i].into(),
            "rad",
            format!("joint angle of fin {fin} (CPG output)"),
        );
    }
    for fin in FIN_NAMES {
        push(
            format!("alpha_{fin}"),
            "rad",
            format!("angle of attack of fin {fin}, as its fin law defines it"),
        );
    }
    for axis in ["X", "Y", "Z"] {
        push(
            format!("F_{axis}"),
            "N",
            format!("total hydrodynamic force (fins + body drag) along earth {axis}"),
        );
    }
    for axis in ["x", "y", "z"] {
        push(
            format!("v_{axis}"),
            "m/s",
            format!("velocity of the body C.M. along body {axis}"),
        );
    }
    for axis in ["x", "y", "z"] {
        push(
            format!("a_{axis}"),
            "m/s^2",
            format!("acceleration of the body C.M. along body {axis}: R^T [Xdd, Ydd, Zdd]"),
        );
    }
    // Extras.
    let acc_units = ["m/s^2", "m/s^2", "m/s^2", "rad/s^2", "rad/s^2", "rad/s^2"];
    for ((acc, unit), coord) in generated::ACCELERATIONS
        .iter()
        .zip(acc_units)
        .zip(generated::COORDINATES)
    {
        push(
            acc.to_string(),
            unit,
            format!("second derivative of {coord}"),
        );
    }
    for axis in ["x", "y", "z"] {
        push(
            format!("omega_{axis}"),
            "rad/s",
            format!("angular velocity of the body about body {axis}"),
        );
    }
    for fin in FIN_NAMES {
        push(
            format!("thetad_{fin}"),
            "rad/s",
            format!("joint rate of fin {fin}"),
        );
    }
    for fin in FIN_NAMES {
        push(
            format!("thetadd_{fin}"),
            "rad/s^2",
            format!("joint acceleration of fin {fin}"),
        );
    }
    for fin in FIN_NAMES {
        push(
            format!("speed_{fin}"),
            "m/s",
            format!("flow speed the law of fin {fin} uses"),
        );
    }
    for part in ["L", "R", "T", "body"] {
        for axis in ["X", "Y", "Z"] {
            let what = if part == "body" {
                "body drag".to_string()
            } else {
                format!("force on fin {part}")
            };
            push(
                format!("F_{part}_{axis}"),
                "N",
                format!("{what} along earth {axis}"),
            );
        }
    }
    for (i, q) in generated::COORDINATES.iter().enumerate() {
        push(
            format!("Q_{q}"),
            if i < 3 { "N" } else { "N m" },
            format!("generalized force on {q}"),
        );
    }
    push(
        "E_kin".into(),
        "J",
        "kinetic energy of body and fins".into(),
    );
    for name in cpg_state_names() {
        let unit = if name.starts_with("zeta") {
            "rad"
        } else if name.starts_with("kd") || name.starts_with("xd") {
            "rad/s"
        } else {
            "rad"
        };
        push(name.clone(), unit, "CPG state (MODEL.md 5)".into());
    }
    c
}

/// The header line's names.
pub fn column_names() -> Vec<String> {
    columns().into_iter().map(|(n, _, _)| n).collect()
}

/// `R = Rz(psi) Ry(theta) Rx(phi)` (body to earth, MODEL.md 1).
pub fn rotation(phi: f64, theta: f64, psi: f64) -> [[f64; 3]; 3] {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}

fn transpose_times(r: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|j| r[0][j] * v[0] + r[1][j] * v[1] + r[2][j] * v[2])
}

/// One CSV row, in the order of [`columns`].
pub fn row(sample: &Sample, model: &Model) -> Vec<f64> {
    let (q, qd, c) = split(&sample.y);
    let o = &sample.observed;
    let s = &sample.signals;
    let mut r = Vec::with_capacity(112);
    r.push(sample.t);
    r.extend_from_slice(&q);
    r.extend_from_slice(&qd);
    r.extend_from_slice(&s.theta);
    r.extend_from_slice(&[o.alpha_L, o.alpha_R, o.alpha_T]);
    let total: [f64; 3] = std::array::from_fn(|k| o.F_L[k] + o.F_R[k] + o.F_T[k] + o.F_body[k]);
    r.extend_from_slice(&total);
    r.extend_from_slice(&o.velocity_body);
    let rot = rotation(q[3], q[4], q[5]);
    r.extend_from_slice(&transpose_times(
        &rot,
        [sample.qdd[0], sample.qdd[1], sample.qdd[2]],
    ));
    r.extend_from_slice(&sample.qdd);
    r.extend_from_slice(&o.omega_body);
    r.extend_from_slice(&s.thetad);
    r.extend_from_slice(&s.thetadd);
    r.extend_from_slice(&[o.speed_L, o.speed_R, o.speed_T]);
    for f in [o.F_L, o.F_R, o.F_T, o.F_body] {
        r.extend_from_slice(&f);
    }
    r.extend_from_slice(&o.Q);
    r.push(model.energy(&q, &qd, s));
    r.extend_from_slice(&c);
    r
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
    model: &Model,
    interval: f64,
) -> (Vec<Vec<f64>>, Option<NonFinite>) {
    let mut out = Vec::with_capacity(samples.len());
    for s in samples {
        let mut r = row(s, model);
        r[0] = snap_time(r[0], interval);
        if let Some(i) = r.iter().position(|v| !v.is_finite()) {
            let column = column_names().swap_remove(i);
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
pub fn write_csv(w: &mut impl Write, rows: &[Vec<f64>]) -> io::Result<()> {
    writeln!(w, "{}", column_names().join(","))?;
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

/// Write a file through a temporary file in the same folder, renamed into
/// place only when `write` succeeded: `path` is never left half-written,
/// and an existing file there survives a failed write.
pub fn write_atomically<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("`{}` is not a file path", path.display()),
            )
        })?
        .to_string_lossy()
        .into_owned();
    let (tmp, file) = create_temporary(&dir, &name)?;
    let result = (|| {
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn create_temporary(dir: &Path, name: &str) -> io::Result<(PathBuf, File)> {
    let pid = std::process::id();
    for k in 0..1000u32 {
        let tmp = dir.join(format!(".{name}.{pid}.{k}.tmp"));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!(
            "cannot create a temporary file beside {name} in {}",
            dir.display()
        ),
    ))
}

/// `DIR/STEM.SUFFIX` beside `path` (`run.csv` -> `run.partial.csv` for suffix `partial.csv`).
pub fn beside(path: &Path, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    path.with_file_name(format!("{stem}.{suffix}"))
}

/// Numbers in a fixed order in JSON (serde_json's own map sorts its keys).
#[derive(Debug, Clone, PartialEq)]
pub struct Ordered(pub Vec<(String, f64)>);

impl Serialize for Ordered {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

/// Length of the window the metrics average over, s (the last 5 s, or the
/// whole run when it is shorter).
pub const METRICS_WINDOW: f64 = 5.0;

/// What a run measured, over the last [`METRICS_WINDOW`] seconds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// The window actually used, s.
    pub window_s: f64,
    /// Time mean of `v_x` (body-frame surge velocity of the body C.M.), m/s.
    pub mean_forward_speed: f64,
    /// `max - min` of the yaw psi, rad.
    pub yaw_peak_to_peak: f64,
    /// Mean yaw rate `(psi_end - psi_start) / window`, rad/s.
    pub mean_yaw_rate: f64,
    /// Smallest and largest tail angle of attack, rad.
    pub tail_aoa_min: f64,
    pub tail_aoa_max: f64,
    /// Straight-line distance of the body C.M. from its start, over the whole run, m.
    pub displacement: f64,
    /// Length of the sampled path of the body C.M., over the whole run, m.
    pub path_length: f64,
}

/// Metrics of a run's samples; `None` with fewer than two samples.
pub fn metrics(samples: &[Sample]) -> Option<Metrics> {
    if samples.len() < 2 {
        return None;
    }
    let first = samples.first()?;
    let last = samples.last()?;
    let window = METRICS_WINDOW.min(last.t - first.t);
    if window.is_nan() || window <= 0.0 {
        return None;
    }
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let vx: Vec<f64> = samples
        .iter()
        .map(|s| s.observed.velocity_body[0])
        .collect();
    let psi: Vec<f64> = samples.iter().map(|s| s.y[5]).collect();
    let start = t.partition_point(|&ti| ti < last.t - window * (1.0 + 1e-12));
    let alpha: Vec<f64> = samples[start..]
        .iter()
        .map(|s| s.observed.alpha_T)
        .collect();
    let (tail_aoa_min, tail_aoa_max) = analysis::range(&alpha)?;
    let dist =
        |a: &Sample, b: &Sample| ((0..3).map(|k| (a.y[k] - b.y[k]).powi(2)).sum::<f64>()).sqrt();
    Some(Metrics {
        window_s: window,
        mean_forward_speed: analysis::cycle_mean(&t, &vx, window, 1)?,
        yaw_peak_to_peak: analysis::peak_to_peak(&t, &psi, window, 1)?,
        mean_yaw_rate: (last.y[5] - samples[start].y[5]) / (last.t - samples[start].t),
        tail_aoa_min,
        tail_aoa_max,
        displacement: dist(last, first),
        path_length: samples.windows(2).map(|w| dist(&w[1], &w[0])).sum(),
    })
}

/// The summary file of a finished run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub description: String,
    pub force_law: String,
    pub units: &'static str,
    pub t_final: f64,
    pub duration: f64,
    pub output_interval: f64,
    pub rtol: f64,
    pub atol: f64,
    pub samples: usize,
    pub final_state: Ordered,
    pub final_qdd: Ordered,
    pub steps: u64,
    pub rejected_steps: u64,
    pub evaluations: u64,
    pub wall_time_s: f64,
    pub metrics: Option<Metrics>,
    /// The scenario file that reproduces this run (`boxfish simulate FILE`).
    pub scenario_toml: String,
}

impl Summary {
    /// The summary of a run of `scenario` that produced `samples` (at least one).
    pub fn new(
        scenario: &Scenario,
        samples: &[Sample],
        counts: &Counts,
        wall_time_s: f64,
    ) -> Option<Summary> {
        let last = samples.last()?;
        let (q, qd, c) = split(&last.y);
        let mut state: Vec<(String, f64)> = Vec::new();
        state.extend(
            generated::COORDINATES
                .iter()
                .zip(q)
                .map(|(n, v)| (n.to_string(), v)),
        );
        state.extend(
            generated::RATES
                .iter()
                .zip(qd)
                .map(|(n, v)| (n.to_string(), v)),
        );
        state.extend(cpg_state_names().into_iter().zip(c));
        let qdd = generated::ACCELERATIONS
            .iter()
            .zip(last.qdd)
            .map(|(n, v)| (n.to_string(), v))
            .collect();
        let st = &scenario.settings;
        Some(Summary {
            scenario: scenario.name.clone(),
            description: scenario.description.clone(),
            force_law: scenario.model.laws.fin_law.name().to_string(),
            units: "SI, angles in rad",
            t_final: last.t,
            duration: st.duration,
            output_interval: st.output_interval,
            rtol: st.rtol,
            atol: st.atol,
            samples: samples.len(),
            final_state: Ordered(state),
            final_qdd: Ordered(qdd),
            steps: counts.accepted_steps,
            rejected_steps: counts.rejected_steps,
            evaluations: counts.evaluations,
            wall_time_s,
            metrics: metrics(samples),
            scenario_toml: scenario.to_toml(),
        })
    }

    /// The first non-finite number of the summary, by name.
    pub fn non_finite(&self) -> Option<String> {
        let mut values: Vec<(String, f64)> = vec![
            ("t_final".into(), self.t_final),
            ("wall_time_s".into(), self.wall_time_s),
        ];
        values.extend(self.final_state.0.iter().cloned());
        values.extend(self.final_qdd.0.iter().cloned());
        if let Some(m) = &self.metrics {
            values.extend([
                ("mean_forward_speed".into(), m.mean_forward_speed),
                ("yaw_peak_to_peak".into(), m.yaw_peak_to_peak),
                ("mean_yaw_rate".into(), m.mean_yaw_rate),
                ("path_length".into(), m.path_length),
            ]);
        }
        values
            .into_iter()
            .find(|(_, v)| !v.is_finite())
            .map(|(n, v)| format!("`{n}` = {v}"))
    }

    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary always serializes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_the_z_y_x_product() {
        // Rz(psi) Ry(theta) Rx(phi) applied to unit vectors, by hand.
        let (phi, theta, psi) = (0.3f64, -0.7f64, 2.1f64);
        let rx = [
            [1.0, 0.0, 0.0],
            [0.0, phi.cos(), -phi.sin()],
            [0.0, phi.sin(), phi.cos()],
        ];
        let ry = [
            [theta.cos(), 0.0, theta.sin()],
            [0.0, 1.0, 0.0],
            [-theta.sin(), 0.0, theta.cos()],
        ];
        let rz = [
            [psi.cos(), -psi.sin(), 0.0],
            [psi.sin(), psi.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ];
        let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
            std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum())
            })
        };
        let expected = mul(mul(rz, ry), rx);
        let r = rotation(phi, theta, psi);
        for i in 0..3 {
            for j in 0..3 {
                assert!((r[i][j] - expected[i][j]).abs() < 1e-15, "{i},{j}");
            }
        }
        let v = [0.2, -1.0, 3.0];
        let back = transpose_times(
            &r,
            std::array::from_fn(|i| (0..3).map(|k| r[i][k] * v[k]).sum()),
        );
        for k in 0..3 {
            assert!((back[k] - v[k]).abs() < 1e-14);
        }
    }

    #[test]
    fn columns_start_with_the_required_ones_and_are_unique() {
        let names = column_names();
        assert_eq!(
            &names[..REQUIRED_COLUMNS.len()],
            REQUIRED_COLUMNS.map(String::from).as_slice()
        );
        let mut sorted = names.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len(), "duplicate column names");
        assert_eq!(cpg_state_names()[state_index(2, 4)], "zeta_T");
    }

    #[test]
    fn atomic_write_replaces_only_on_success() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let path = dir.join("a.txt");
        write_atomically(&path, |w| w.write_all(b"first")).unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "first");
        let err = write_atomically(&path, |w| {
            w.write_all(b"half")?;
            Err(io::Error::other("boom"))
        });
        assert!(err.is_err());
        assert_eq!(
            fs::read_to_string(&path).unwrap(),
            "first",
            "a failed write must not touch the file"
        );
        let leftovers: Vec<_> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(
            leftovers.len(),
            1,
            "temporary file left behind: {leftovers:?}"
        );
        assert!(write_atomically(&dir.join("missing").join("b.txt"), |_| Ok(())).is_err());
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

    #[test]
    fn beside_names() {
        assert_eq!(
            beside(Path::new("out/run.csv"), "partial.csv"),
            PathBuf::from("out/run.partial.csv")
        );
        assert_eq!(
            beside(Path::new("run"), "scenario.toml"),
            PathBuf::from("run.scenario.toml")
        );
    }
}
