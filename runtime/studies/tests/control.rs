//! Closed-loop scenarios: the heading controller in the simulator, the
//! built-in `heading` step, waypoints, and the `[controller]` table's errors.

use boxfish_studies::control::Target;
use boxfish_studies::run;
use boxfish_studies::{catalog, load};

fn heading_run(duration: f64) -> run::RunOutput {
    let mut sc = catalog::default_builtin("heading").expect("built-in");
    sc.settings.duration = duration;
    run::simulate_scenario(&sc).expect("the heading run succeeds")
}

#[test]
fn the_built_in_heading_step_settles_and_holds() {
    let out = heading_run(120.0);
    let c = out.summary.control.clone().expect("a control report");
    eprintln!("{c:?}");
    let settle = c.settling_time_s.expect("settled within the band");
    assert!(settle > 5.0 && settle < 80.0, "{c:?}");
    assert!(c.final_error_deg.abs() < c.band_deg, "{c:?}");
    assert!(c.overshoot_deg < 30.0, "{c:?}");
    assert!(c.peak_output_deg <= 30.0 + 1e-12, "{c:?}");
    // Ticks every 0.1 s from t = 0 to the end.
    let ctl = out.controller.as_ref().unwrap();
    assert_eq!(ctl.log.len(), c.ticks);
    for (k, tick) in ctl.log.iter().enumerate() {
        assert!((tick.t - k as f64 * 0.1).abs() < 1e-9, "{tick:?}");
    }
    // No output before the controller starts.
    assert!(
        ctl.log
            .iter()
            .filter(|k| k.t < 30.0 - 1e-9)
            .all(|k| k.output == 0.0)
    );
}

#[test]
fn a_scenario_file_round_trips_its_controller() {
    let sc = catalog::default_builtin("heading").unwrap();
    let text = sc.to_toml();
    assert!(text.contains("[controller]"), "{text}");
    let back = load::from_toml("h.toml", &text, "boxfish").unwrap();
    assert_eq!(back.controller, sc.controller);
    assert_eq!(back.settings, sc.settings);
}

#[test]
fn waypoints_are_reached_in_turn() {
    let text = r#"
base = "forward"
duration = 120

[controller]
kind = "waypoints"
waypoints = [[2.0, 0.0], [5.0, 3.0]]
radius = 0.5
start = 0
"#;
    let sc = load::from_toml("wp.toml", text, "boxfish").unwrap();
    assert!(matches!(
        sc.controller.as_ref().unwrap().target,
        Target::Waypoints { .. }
    ));
    let out = run::simulate_scenario(&sc).unwrap();
    let c = out.summary.control.unwrap();
    let reached = c.waypoints_reached_s.clone().unwrap();
    assert_eq!(reached.len(), 2, "{c:?}");
    assert!(reached[0] < reached[1]);
}

fn error_of(text: &str) -> String {
    load::from_toml("bad.toml", text, "boxfish")
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_controller_tables_are_errors_with_their_line() {
    let e = error_of("[controller]\nheading = 90\nkpp = 1\n");
    assert!(e.starts_with("bad.toml:3:"), "{e}");
    assert!(e.contains("did you mean `kp`"), "{e}");
    let e = error_of("duration = 10\n[controller]\nheading = 90\nperiod = 0\n");
    assert!(
        e.starts_with("bad.toml:4:") && e.contains("`period`"),
        "{e}"
    );
    let e = error_of("[controller]\nheading = \"north\"\n");
    assert!(
        e.starts_with("bad.toml:2:") && e.contains("finite number"),
        "{e}"
    );
    let e = error_of("[controller]\nkind = \"pid\"\nheading = 1\n");
    assert!(
        e.starts_with("bad.toml:2:") && e.contains("unknown kind"),
        "{e}"
    );
    let e = error_of("[controller]\nkp = 1\n");
    assert!(e.contains("needs `heading`"), "{e}");
    let e = error_of("[controller]\nheading = 1\ninput = \"TT\"\n");
    assert!(
        e.starts_with("bad.toml:3:") && e.contains("did you mean `T`"),
        "{e}"
    );
    let e = error_of("[controller]\nkind = \"waypoints\"\nwaypoints = [[1, 2], [3]]\n");
    assert!(
        e.starts_with("bad.toml:3:") && e.contains("waypoint 2"),
        "{e}"
    );
    let e = error_of("[controller]\nheading = 1\nlimit = -3\n");
    assert!(e.starts_with("bad.toml:3:") && e.contains("`limit`"), "{e}");
    let e = error_of("controller = 3\n");
    assert!(
        e.starts_with("bad.toml:1:") && e.contains("must be a table"),
        "{e}"
    );
    let e = error_of("duration = 2000\n[controller]\nheading = 1\nperiod = 0.001\n");
    assert!(e.contains("control ticks"), "{e}");
}

#[test]
fn heading_is_the_boxfish_own_built_in() {
    for name in boxfish_studies::catalog::names("boxfish") {
        assert!(catalog::default_builtin(name).is_some(), "{name}");
    }
    assert!(
        catalog::builtin("carangiform", "heading")
            .unwrap()
            .is_none()
    );
    let e = boxfish_studies::load::scenario(Some("headin"), None).unwrap_err();
    assert!(e.message.contains("forward, turning, heading"), "{e}");
}
