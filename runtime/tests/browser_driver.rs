//! Tests of the headless Chromium driver (`support/browser.rs`) against the
//! pages in tests/fixtures/browser: it sees console errors, exceptions and
//! requests, so the pages' "no error, no request" checks can fail.

use std::path::PathBuf;
use std::time::{Duration, Instant};

mod support;

use serde_json::json;
use support::browser::{Page, find_browser};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/browser")
        .join(name)
}

fn open(name: &str) -> Page {
    let started = Instant::now();
    let page = Page::open(&fixture(name), "window.ready === true")
        .unwrap_or_else(|e| panic!("opening {name}: {e}"));
    eprintln!(
        "{name}: opened in {:?}, ready at {:.0} ms",
        started.elapsed(),
        page.load_time_ms()
    );
    page
}

#[test]
fn finds_a_browser() {
    let path = find_browser().expect("a browser");
    assert!(path.is_file(), "{}", path.display());
}

#[test]
fn clean_page_has_webgl_and_no_errors_or_requests() {
    let page = open("clean.html");
    assert_eq!(
        page.eval("window.glOk").unwrap(),
        json!(true),
        "no WebGL context headless"
    );
    eprintln!("GL: {}", page.eval("window.glVersion").unwrap());
    assert!(
        page.console_errors().is_empty(),
        "{:?}",
        page.console_errors()
    );
    assert!(
        page.network_requests().is_empty(),
        "{:?}",
        page.network_requests()
    );
    assert_eq!(
        page.eval("[innerWidth, innerHeight]").unwrap(),
        json!([1280, 800])
    );
    let t = page.load_time_ms();
    assert!(t > 0.0 && t < 20_000.0, "load time {t}");
    assert!(page.url().starts_with("file:///") && page.url().ends_with("/clean.html"));
}

#[test]
fn eval_returns_json_awaits_promises_and_reports_exceptions() {
    let page = open("clean.html");
    assert_eq!(
        page.eval("({a: [1, 'x', null], b: 2.5})").unwrap(),
        json!({"a": [1, "x", null], "b": 2.5})
    );
    assert_eq!(
        page.eval("new Promise(r => setTimeout(() => r(42), 20))")
            .unwrap(),
        json!(42)
    );
    assert_eq!(page.eval("undefined").unwrap(), json!(null));
    let err = page
        .eval("(() => { throw new Error('nope') })()")
        .unwrap_err();
    assert!(err.contains("nope"), "{err}");
    let err = page
        .eval("Promise.reject(new Error('rejected'))")
        .unwrap_err();
    assert!(err.contains("rejected"), "{err}");
    // Errors from eval itself are not page console errors.
    assert!(
        page.console_errors().is_empty(),
        "{:?}",
        page.console_errors()
    );
}

#[test]
fn console_error_and_uncaught_exception_are_captured() {
    let page = open("errors.html");
    let errors = page.console_errors();
    assert!(
        errors.iter().any(|e| e == "console.error: boom"),
        "{errors:?}"
    );
    assert!(errors.iter().any(|e| e.contains("kaboom")), "{errors:?}");
    assert!(!errors.iter().any(|e| e.contains("just a")), "{errors:?}");
}

#[test]
fn requests_are_captured_even_when_they_fail() {
    let page = open("network.html");
    let requests = page.network_requests();
    for url in ["http://127.0.0.1:9/x.png", "http://127.0.0.1:9/y"] {
        assert!(
            requests.iter().any(|r| r == url),
            "{url} missing from {requests:?}"
        );
    }
    assert!(
        !requests
            .iter()
            .any(|r| r.starts_with("data:") || r.starts_with("file:")),
        "{requests:?}"
    );
    assert_eq!(page.remote_requests(), requests);
    eprintln!("errors on network page: {:?}", page.console_errors());
}

#[test]
fn click_at_is_a_real_click() {
    let page = open("click.html");
    let rect = page
        .eval("(() => { const r = document.getElementById('b').getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; })()")
        .unwrap();
    let (x, y) = (rect[0].as_f64().unwrap(), rect[1].as_f64().unwrap());
    assert_eq!(page.eval("window.clicks").unwrap(), json!(0));
    page.click_at(x, y).unwrap();
    assert_eq!(page.eval("window.clicks").unwrap(), json!(1));
    assert_eq!(page.eval("window.trusted").unwrap(), json!(true));
    // A click beside the button does nothing.
    page.click_at(10.0, 10.0).unwrap();
    assert_eq!(page.eval("window.clicks").unwrap(), json!(1));
}

#[test]
fn screenshot_writes_a_png() {
    let page = open("clean.html");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shot.png");
    page.screenshot(&out).unwrap();
    let bytes = std::fs::read(&out).unwrap();
    assert!(bytes.len() > 100, "only {} bytes", bytes.len());
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR width and height: the viewport.
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((width, height), (1280, 800));
    if let Ok(keep) = std::env::var("KEEP_SCREENSHOT") {
        std::fs::copy(&out, keep).unwrap();
    }
}

#[test]
fn page_that_never_gets_ready_is_an_error() {
    let started = Instant::now();
    let result = Page::open_with_timeout(
        &fixture("never.html"),
        "window.ready === true",
        Duration::from_millis(1500),
    );
    let err = match result {
        Ok(_) => panic!("never.html became ready"),
        Err(e) => e,
    };
    assert!(err.contains("did not become ready"), "{err}");
    assert!(
        started.elapsed() < Duration::from_secs(10),
        "took {:?}",
        started.elapsed()
    );
}

#[test]
fn ready_expression_that_throws_is_reported_on_timeout() {
    let err = match Page::open_with_timeout(
        &fixture("never.html"),
        "window.app.started",
        Duration::from_millis(800),
    ) {
        Ok(_) => panic!("became ready"),
        Err(e) => e,
    };
    assert!(err.contains("threw") && err.contains("TypeError"), "{err}");
}

#[test]
fn missing_page_is_an_error() {
    assert!(Page::open(&fixture("no-such-page.html"), "true").is_err());
}

fn children_of(pid: u32) -> Vec<u32> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(child) = entry.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{child}/stat")) else {
            continue;
        };
        // Field 4 (after the parenthesised command name) is the parent pid.
        let after = &stat[stat.rfind(')').unwrap() + 2..];
        let ppid: u32 = after.split(' ').nth(1).unwrap().parse().unwrap();
        if ppid == pid {
            out.push(child);
        }
    }
    out
}

fn alive(pid: u32) -> bool {
    // A zombie still has a /proc entry; count it as gone.
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .map(|s| !s[s.rfind(')').unwrap() + 2..].starts_with('Z'))
        .unwrap_or(false)
}

#[test]
fn dropping_the_page_ends_the_browser_and_its_children() {
    let page = open("clean.html");
    let pid = page.browser_pid().expect("a browser pid");
    let children = children_of(pid);
    let profile = page.profile_dir().to_path_buf();
    assert!(profile.is_dir());
    assert!(alive(pid));
    assert!(
        !children.is_empty(),
        "chromium should have helper processes"
    );
    let started = Instant::now();
    drop(page);
    eprintln!("drop took {:?}", started.elapsed());
    assert!(!alive(pid), "browser {pid} still running");
    let deadline = Instant::now() + Duration::from_secs(5);
    while children.iter().any(|&c| alive(c)) && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(50));
    }
    let left: Vec<u32> = children.iter().copied().filter(|&c| alive(c)).collect();
    assert!(left.is_empty(), "helper processes left: {left:?}");
    assert!(
        !profile.exists(),
        "profile {} left behind",
        profile.display()
    );
}
