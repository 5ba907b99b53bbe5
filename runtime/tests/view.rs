//! The pages of `--html` and `boxfish view` without a browser: the same run
//! gives the same page by either road, what a page holds, and bad input.
//! (`browser.rs` opens them in Chromium.)

mod support;

use support::cli::{boxfish, stderr, succeeds};

/// The JSON data a page carries.
fn page_data(page: &str) -> serde_json::Value {
    let start = page
        .find(r#"<script type="application/json" id="boxfish-data">"#)
        .unwrap();
    let rest = &page[start..];
    let body = &rest[rest.find('>').unwrap() + 1..rest.find("</script>").unwrap()];
    serde_json::from_str(&body.replace("<\\/", "</")).unwrap()
}

#[test]
fn a_run_page_from_the_run_and_from_its_csv_are_the_same_page() {
    let d = tempfile::tempdir().unwrap();
    succeeds(
        &[
            "simulate",
            "forward",
            "--duration",
            "2",
            "--out",
            "r.csv",
            "--summary",
            "s.json",
            "--html",
            "a.html",
        ],
        d.path(),
    );
    succeeds(
        &["view", "r.csv", "--summary", "s.json", "--out", "b.html"],
        d.path(),
    );
    let a = std::fs::read_to_string(d.path().join("a.html")).unwrap();
    let b = std::fs::read_to_string(d.path().join("b.html")).unwrap();
    assert!(a == b, "the two roads give different pages");
    let data = page_data(&a);
    assert_eq!(data["kind"], "run");
    assert_eq!(data["samples"], 201);
    let bodies: Vec<&str> = data["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["name"].as_str().unwrap())
        .collect();
    assert_eq!(bodies, ["body", "fin_L", "fin_R", "tail"]);
    assert_eq!(
        data["bodies"][data["root"].as_u64().unwrap() as usize]["name"],
        "body"
    );
    let plots: Vec<&str> = data["plots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["title"].as_str().unwrap())
        .collect();
    for want in [
        "Inputs (joint angles)",
        "Angles of attack",
        "Joint torques",
        "Power",
    ] {
        assert!(plots.contains(&want), "{plots:?}");
    }
    assert!(data["summary"]["metrics"].is_object());
    assert!(a.len() < 2_000_000, "a 2 s page of {} bytes", a.len());
}

#[test]
fn every_model_gets_a_page_with_its_own_bodies_and_forces() {
    let d = tempfile::tempdir().unwrap();
    for (model, bodies) in [("carangiform", 4), ("cart_arm", 2), ("anguilliform", 10)] {
        let page = format!("{model}.html");
        succeeds(
            &[
                "simulate",
                "--model",
                model,
                "--duration",
                "1",
                "--html",
                &page,
            ],
            d.path(),
        );
        let data = page_data(&std::fs::read_to_string(d.path().join(&page)).unwrap());
        assert_eq!(data["model"], model);
        assert_eq!(data["bodies"].as_array().unwrap().len(), bodies, "{model}");
        assert_eq!(
            data["frames"].as_array().unwrap().len(),
            bodies,
            "{model}: a frame per body"
        );
    }
}

#[test]
fn bad_view_input_is_an_input_error_naming_the_file() {
    let d = tempfile::tempdir().unwrap();
    // No scenario beside the CSV.
    std::fs::write(d.path().join("x.csv"), "t,X\n0,1\n").unwrap();
    let o = boxfish(&["view", "x.csv", "--out", "x.html"], d.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("x.scenario.toml"), "{}", stderr(&o));
    assert!(!d.path().join("x.html").exists());
    // A CSV whose row is not numbers.
    succeeds(
        &["simulate", "forward", "--duration", "0.5", "--out", "r.csv"],
        d.path(),
    );
    let text = std::fs::read_to_string(d.path().join("r.csv")).unwrap();
    let broken = text.replacen("\n0.01,", "\n0.01,oops", 1);
    std::fs::write(d.path().join("r.csv"), broken).unwrap();
    let o = boxfish(&["view", "r.csv", "--out", "r.html"], d.path());
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("r.csv:3: column `X`"), "{}", stderr(&o));
    assert!(!d.path().join("r.html").exists());
    // --html into a folder that does not exist: refused before the run.
    let o = boxfish(
        &["simulate", "forward", "--html", "no/such/folder/p.html"],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--html"), "{}", stderr(&o));
}

#[test]
fn a_sweep_page_has_every_grid_point_with_its_rerun_command() {
    let d = tempfile::tempdir().unwrap();
    succeeds(
        &[
            "sweep",
            "forward",
            "--duration",
            "3",
            "--grid",
            "f=1,2",
            "--grid",
            "K_T=10,20",
            "--out",
            "s.csv",
            "--html",
            "s.html",
            "--jobs",
            "1",
        ],
        d.path(),
    );
    let data = page_data(&std::fs::read_to_string(d.path().join("s.html")).unwrap());
    assert_eq!(data["kind"], "sweep");
    assert_eq!(data["points"].as_array().unwrap().len(), 4);
    let commands: Vec<&str> = data["commands"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert!(
        commands.contains(
            &"boxfish simulate forward --duration 3 --set f=2 --set K_T=10 --out run.csv --html run.html"
        ),
        "{commands:?}"
    );
}
