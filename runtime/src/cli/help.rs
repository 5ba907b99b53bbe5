//! The long help texts: the command's `--help` and `simulate --help`'s
//! names, units and columns (taken from the default robot's vocabulary).

use boxfish::catalog;
use boxfish::record;
use boxfish::robot::Robot;
use boxfish::scenario;

pub(super) const ABOUT: &str = "Simulate the CPG-driven boxfish robot with equations of motion generated from its spec, and check them.";

pub(super) const LONG_ABOUT: &str = "\
Simulate the CPG-driven ostraciiform robot fish of \"Dynamic Modeling of an Ostraciiform Robotic Fish \
Based on Angle of Attack Theory\": a rigid body with two pectoral fins and a tail, whose joint angles \
follow a central pattern generator (eq. 1). The equations of motion M(q, u) qdd = f + Q are derived \
symbolically at build time from model-spec/specs/boxfish.toml; `boxfish verify` checks them, and those \
of every other spec, against an independent numeric Euler-Lagrange reference.

Without a subcommand, `boxfish` runs `boxfish simulate forward` and prints a summary.

Frames and units: earth frame X forward (at the start), Y to starboard, Z down; body frame x_b forward, \
y_b starboard, z_b down; orientation R = Rz(psi) Ry(theta) Rx(phi) (yaw, pitch, roll). At the interface \
(flags, scenario files) angles are in degrees and initial angular rates in deg/s, frequencies in Hz, \
everything else SI. Output files are SI with angles in radians.

Fin force laws (`--set force_law=...`, docs/model.md 3):
  quasi-steady  (default) flat plate in the flow each fin actually sees, four-quadrant angle of attack;
                agrees with the paper's eqs. 6-9 where the paper's assumptions hold, well-posed everywhere.
  paper         eqs. 6-10 as printed. The robot cannot start from rest under it, and the turning gait
                diverges within about a second (docs/model.md 9): the run then fails cleanly with status 1.
  none          no circulatory fin force (docs/model.md 3d), for the `reactive` preset.

The water's inertia and the wake force (docs/model.md 3d) are off by default; `--preset NAME`
switches them on: added-mass, reactive, added-mass-wake (and default, the paper's model).

Exit status: 0 success; 1 a run failed (numerically or writing a file) or verify found a mismatch; \
2 bad input (flag, name, value, scenario file, output folder).";

pub(super) fn simulate_help() -> String {
    let mut s = String::new();
    s.push_str(
        "Examples:\n  boxfish simulate                                  # forward gait, 20 s, summary on screen\n  \
         boxfish simulate turning --duration 10 --out turn.csv --summary turn.json\n  \
         boxfish simulate forward --set f=2 --set K_T=30 --set force_law=paper --out fast.csv\n  \
         boxfish simulate my_gait.toml --summary -          # JSON summary on standard output\n\n",
    );
    s.push_str(
        "Scenario files: TOML, every key one of the names below (at the top level or in any table such as \
         [gait], [initial], [parameters]), `base = \"forward\"` to start from a built-in, and [[gait_change]] \
         tables with their time `t` (s) and gait names. `--out run.csv` also writes run.scenario.toml beside it: \
         `boxfish simulate run.scenario.toml` reproduces the run exactly.\n\n",
    );
    s.push_str(
        "Units at the interface: angles in degrees, initial angular rates in deg/s, frequencies in Hz, \
         everything else SI. Names (for --set and scenario files):\n",
    );
    let model = Robot::new(catalog::DEFAULT_ROBOT).expect("the default robot is shipped");
    let names = scenario::vocabulary::names(&model);
    let spelled: Vec<String> = names.iter().map(|n| n.spelling(&model)).collect();
    let w = spelled.iter().map(|n| n.len()).max().unwrap_or(8);
    for (n, name) in spelled.iter().zip(&names) {
        s.push_str(&format!("  {n:<w$}  {}\n", name.help(&model)));
    }
    s.push_str(
        "\nOutputs: one CSV row per output sample (every `output_interval` s, from t = 0), SI units and radians. \
         Upper-case X, Y, Z are earth axes, lower-case x, y, z body axes. Columns:\n",
    );
    for c in record::columns(&model) {
        s.push_str(&format!("  {:<12} [{}] {}\n", c.name, c.unit, c.doc));
    }
    s.push_str(&format!(
        "\nOther models (--model NAME; names and columns follow each spec): {}.\n",
        boxfish_generated::MODEL_NAMES.join(", ")
    ));
    s.push_str(
        "\nThe summary (--summary) holds t_final, final_state (q, qd and the CPG states), final_qdd, the solver's \
         steps, rejected_steps and evaluations, wall_time_s, metrics over the last 5 s (mean forward speed, yaw \
         peak-to-peak, tail angle of attack range), `steady` (the sweep's measures: settled cycle-mean speed along the path, \
         yaw, sway, turning radius, thrust) and the scenario file text.\n\n\
         Files are written to a temporary file and renamed into place when complete. A run that fails \
         numerically writes the samples up to the failure to STEM.partial.csv, no summary, and exits with status 1.\n",
    );
    s
}
