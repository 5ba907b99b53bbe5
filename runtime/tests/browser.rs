//! The pages in a real browser (Chromium, headless, driven over its
//! DevTools protocol by `support/browser.rs`): each loads with no console
//! error and no network request, the animation plays, the slider puts the
//! root body where the CSV says, each plot has a point per sample, and a
//! click on a sweep's grid point shows that point.
//!
//! Needs Chromium (`apt-get install chromium`; `.ci/run` installs it). With
//! `BOXFISH_SCREENSHOTS=1` the screenshots go to `docs/figures/` (for the
//! docs), else to the test's temporary folder.

mod support;

use std::path::{Path, PathBuf};
use support::browser::Page;
use support::cli::succeeds as boxfish;

/// Where a screenshot of `name` goes.
fn screenshot_path(dir: &Path, name: &str) -> PathBuf {
    if std::env::var_os("BOXFISH_SCREENSHOTS").is_some() {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../docs/figures")
            .join(format!("{name}.png"))
    } else {
        dir.join(format!("{name}.png"))
    }
}

/// A page open and ready, with no console error and no request.
fn open(path: &Path) -> Page {
    let page = Page::open(
        path,
        "window.boxfishView && window.boxfishView.ready === true",
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        page.console_errors(),
        Vec::<String>::new(),
        "console errors"
    );
    assert_eq!(
        page.network_requests(),
        Vec::<String>::new(),
        "network requests"
    );
    page
}

fn eval_f64(page: &Page, js: &str) -> f64 {
    page.eval(js)
        .unwrap()
        .as_f64()
        .unwrap_or_else(|| panic!("{js}: not a number"))
}

/// Rows of a run's CSV: its header and numbers.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// The checks every run page passes; `name` names its screenshot.
fn check_run_page(dir: &Path, model: &str, name: &str) {
    let (csv_path, html) = (
        dir.join(format!("{name}.csv")),
        dir.join(format!("{name}.html")),
    );
    boxfish(
        &[
            "simulate",
            "--model",
            model,
            "--duration",
            "20",
            "--out",
            csv_path.to_str().unwrap(),
            "--html",
            html.to_str().unwrap(),
        ],
        dir,
    );
    let (header, rows) = csv(&csv_path);
    let page = open(&html);
    let bytes = std::fs::metadata(&html).unwrap().len();
    eprintln!(
        "{name}: page {bytes} bytes, ready {:.0} ms after navigation ({})",
        page.load_time_ms(),
        page.eval("boxfishView.timings").unwrap()
    );
    assert!(bytes < 2_000_000, "{name}: {bytes} bytes");
    assert_eq!(eval_f64(&page, "boxfishView.samples") as usize, rows.len());

    // Play advances time.
    let before = eval_f64(&page, "boxfishView.time()");
    page.eval("boxfishView.play()").unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    let after = eval_f64(&page, "boxfishView.time()");
    page.eval("boxfishView.pause()").unwrap();
    assert!(
        after > before + 0.1,
        "{name}: time {before} -> {after} while playing"
    );

    // The slider at sample k: the root body where the CSV says, to its last digit.
    // The coordinate the root frame's origin is along each earth axis (the
    // CSV's coordinates follow `t`, in order).
    let info = boxfish::robot::Robot::new(model).unwrap().info();
    let root_columns = info.root_position.map(|c| {
        c.map(|i| {
            let j = 1 + i;
            assert_eq!(header[j], info.coordinates[i]);
            j
        })
    });
    for k in [0, rows.len() / 3, rows.len() - 1] {
        page.eval(&format!(
            "(() => {{ const s = document.getElementById('slider'); s.value = {k}; s.dispatchEvent(new Event('input')); return true; }})()"
        ))
        .unwrap();
        // As JavaScript writes the numbers (shortest round trip), parsed here:
        // JSON numbers through serde_json may come back an ulp off.
        let at = page.eval("boxfishView.rootPosition().map(String)").unwrap();
        for (axis, column) in root_columns.iter().enumerate() {
            // A model whose root does not move along an axis sits at 0 there.
            let want = column.map_or(0.0, |j| rows[k][j]);
            let got: f64 = at[axis].as_str().unwrap().parse().unwrap();
            assert!(
                got == want,
                "{name}: sample {k}, axis {axis}: page {got}, CSV {want}"
            );
        }
        assert_eq!(eval_f64(&page, "boxfishView.index()") as usize, k);
    }

    // One point per sample in every plot.
    let plots = page.eval("boxfishView.plots()").unwrap();
    let plots = plots.as_array().unwrap();
    assert!(plots.len() >= 3, "{name}: {} plots", plots.len());
    for p in plots {
        assert_eq!(p["points"].as_u64().unwrap() as usize, rows.len(), "{p}");
        for s in p["series"].as_array().unwrap() {
            assert_eq!(s.as_u64().unwrap() as usize, rows.len(), "{p}");
        }
    }
    // Each camera is one click away.
    for mode in ["orbit", "top", "side", "fixed", "follow"] {
        let at = page
            .eval(&format!(
                "(() => {{ const r = document.querySelector('[data-camera={mode}]').getBoundingClientRect(); return [r.left + r.width / 2, r.top + r.height / 2]; }})()"
            ))
            .unwrap();
        page.click_at(at[0].as_f64().unwrap(), at[1].as_f64().unwrap())
            .unwrap();
        assert_eq!(page.eval("boxfishView.camera()").unwrap(), mode);
    }
    // A click on a plot, 70 % across: the animation moves to that time.
    let area = page.eval("boxfishView.plotArea(0)").unwrap();
    let f = |k: &str| area[k].as_f64().unwrap();
    page.click_at(f("left") + 0.7 * f("width"), f("top") + 0.5 * f("height"))
        .unwrap();
    let clicked = f("t0") + 0.7 * (f("t1") - f("t0"));
    let shown = eval_f64(&page, "boxfishView.time()");
    // To within a pixel's time (the click lands on a whole pixel) and a sample.
    let interval = rows[1][0] - rows[0][0];
    let pixel = (f("t1") - f("t0")) / f("width");
    assert!(
        (shown - clicked).abs() <= pixel + interval,
        "{name}: clicked at t = {clicked}, the animation is at {shown}"
    );
    // The force arrows on, for the screenshot.
    page.eval("document.getElementById('arrows').click()")
        .unwrap();
    page.eval("boxfishView.seek(Math.floor(boxfishView.samples / 2))")
        .unwrap();
    page.screenshot(&screenshot_path(dir, &format!("view_{name}")))
        .unwrap();
    assert_eq!(
        page.console_errors(),
        Vec::<String>::new(),
        "console errors"
    );
    assert_eq!(page.network_requests(), Vec::<String>::new());
}

#[test]
fn run_pages_load_play_and_show_what_the_csv_says() {
    let d = tempfile::tempdir().unwrap();
    check_run_page(d.path(), "boxfish", "run_boxfish");
    check_run_page(d.path(), "carangiform", "run_carangiform");
    check_run_page(d.path(), "cart_arm", "run_cart_arm");
}

#[test]
fn a_click_on_a_sweep_page_shows_that_grid_point() {
    let d = tempfile::tempdir().unwrap();
    boxfish(
        &[
            "sweep",
            "forward",
            "--duration",
            "3",
            "--grid",
            "f=0.5,1,1.5",
            "--grid",
            "K_T=10,20",
            "--out",
            "s.csv",
            "--html",
            "s.html",
            "--jobs",
            "2",
        ],
        d.path(),
    );
    let text = std::fs::read_to_string(d.path().join("s.csv")).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let page = open(&d.path().join("s.html"));
    assert_eq!(eval_f64(&page, "boxfishView.points") as usize, rows.len());
    for (p, row) in rows.iter().enumerate() {
        let at = page.eval(&format!("boxfishView.cellCentre({p})")).unwrap();
        let (x, y) = (at[0].as_f64().unwrap(), at[1].as_f64().unwrap());
        page.click_at(x, y).unwrap();
        let chosen = page.eval("boxfishView.selected()").unwrap();
        assert_eq!(chosen["index"].as_u64().unwrap() as usize, p, "{chosen}");
        for (axis, want) in [("f", &row[0]), ("K_T", &row[1])] {
            let got: f64 = chosen["values"][axis].as_str().unwrap().parse().unwrap();
            assert_eq!(got, want.parse::<f64>().unwrap(), "point {p}, {axis}");
        }
        assert!(
            chosen["command"].as_str().unwrap().contains(&format!(
                "--set f={}",
                chosen["values"]["f"].as_str().unwrap()
            )),
            "{chosen}"
        );
    }
    page.screenshot(&screenshot_path(d.path(), "view_sweep"))
        .unwrap();
    assert_eq!(page.console_errors(), Vec::<String>::new());
}

#[test]
fn an_optimisation_page_shows_every_evaluation_and_the_best_run() {
    let d = tempfile::tempdir().unwrap();
    boxfish(
        &[
            // Long enough for the speed to settle at these frequencies (a
            // search of unsettled runs has no best gait).
            "optimize",
            "forward",
            "--duration",
            "60",
            "--vary",
            "f=1.5:2.5",
            "--vary",
            "K_T=10:30",
            "--objective",
            "speed",
            "--budget",
            "10",
            "--out",
            "opt",
            "--html",
            "opt.html",
            "--jobs",
            "2",
        ],
        d.path(),
    );
    let evaluations = std::fs::read_to_string(d.path().join("opt/evaluations.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    let page = open(&d.path().join("opt.html"));
    assert_eq!(
        eval_f64(&page, "boxfishView.evaluations") as usize,
        evaluations
    );
    assert_eq!(
        eval_f64(&page, "boxfishView.convergencePoints()") as usize,
        evaluations
    );
    assert!(
        eval_f64(&page, "boxfishView.run.samples") > 100.0,
        "the best gait's run is on the page"
    );
    page.screenshot(&screenshot_path(d.path(), "view_optimize"))
        .unwrap();
    assert_eq!(page.console_errors(), Vec::<String>::new());
}
