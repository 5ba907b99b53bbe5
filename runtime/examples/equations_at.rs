//! Print a model's equations of motion at one state as JSON, through the
//! Rust API alone (`Robot::new`, `set_parameter`, `equations_of_motion`,
//! `accelerations`): the reference the Python package's tests compare its
//! `mass_matrix`, `rhs` and `accelerations` with, bit for bit.
//!
//! ```text
//! cargo run --release -p boxfish --example equations_at -- \
//!     MODEL Q QD U UD UDD [NAME=VALUE]...
//! ```
//!
//! Q ... UDD are comma-separated numbers (SI, angles in rad); NAME=VALUE
//! sets a model parameter (SI) or, for a non-number, a selector's option.
//! Prints `{"mass": [[...]], "rhs": [...], "qdd": [...] | null}` with
//! every number in its shortest round-trip form.

use boxfish::robot::Robot;
use boxfish_model::Point;

fn numbers(text: &str) -> Result<Vec<f64>, String> {
    if text.trim().is_empty() {
        return Ok(Vec::new());
    }
    text.split(',')
        .map(|x| {
            x.trim()
                .parse()
                .map_err(|_| format!("`{x}` is not a number"))
        })
        .collect()
}

fn main() {
    if let Err(e) = real_main() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn real_main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 6 {
        return Err("usage: equations_at MODEL Q QD U UD UDD [NAME=VALUE]...".into());
    }
    let mut model = Robot::new(&args[0])?;
    let v: Vec<Vec<f64>> = args[1..6]
        .iter()
        .map(|a| numbers(a))
        .collect::<Result<_, _>>()?;
    for item in &args[6..] {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| format!("`{item}`: expected NAME=VALUE"))?;
        match value.parse::<f64>() {
            Ok(x) => model.set_parameter(name, x)?,
            Err(_) => model.set_selector(name, value)?,
        }
    }
    let info = model.info();
    let n = info.n();
    for (what, x, len) in [
        ("Q", &v[0], n),
        ("QD", &v[1], n),
        ("U", &v[2], info.m()),
        ("UD", &v[3], info.m()),
        ("UDD", &v[4], info.m()),
    ] {
        if x.len() != len {
            return Err(format!("{what} has {} values, not {len}", x.len()));
        }
    }
    let x = Point {
        q: &v[0],
        qd: &v[1],
        u: &v[2],
        ud: &v[3],
        udd: &v[4],
    };
    let mut mass = vec![0.0; n * n];
    let mut rhs = vec![0.0; n];
    model.equations.equations_of_motion(&x, &mut mass, &mut rhs);
    let rows: Vec<&[f64]> = mass.chunks(n).collect();
    let qdd = model.accelerations(&x).ok();
    let json = serde_json::json!({ "mass": rows, "rhs": rhs, "qdd": qdd });
    println!("{json}");
    Ok(())
}
