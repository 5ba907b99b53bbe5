//! A small driver for headless Chromium, for tests that open local HTML pages.
//!
//! A [`Page`] is one headless browser process with one tab. It records console
//! errors and network requests from the very start of loading, evaluates
//! JavaScript, takes screenshots and sends real mouse clicks. Dropping it ends
//! the browser process and removes its temporary profile directory
//! (`$TMPDIR/boxfish-chromium-*`).
//!
//! Built on the `headless_chrome` crate (no browser download: it uses the
//! system Chromium found by [`find_browser`]).
//!
//! Environment variables:
//! - `BOXFISH_CHROMIUM`: path (or name on `PATH`) of the browser to use.
//! - `BOXFISH_BROWSER_TIMEOUT_MS`: how long [`Page::open`] waits for the page
//!   to become ready (default 20000).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, mpsc};
use std::time::{Duration, Instant};

use headless_chrome::browser::tab::point::Point;
use headless_chrome::protocol::cdp::Log::LogEntryLevel;
use headless_chrome::protocol::cdp::Page::CaptureScreenshotFormatOption;
use headless_chrome::protocol::cdp::Runtime::{
    self, ConsoleAPICalledEventTypeOption, RemoteObject,
};
use headless_chrome::protocol::cdp::types::Event;
use headless_chrome::protocol::cdp::{Browser as CdpBrowser, Emulation, Log, Network};
use headless_chrome::{Browser, LaunchOptions, Tab};
use serde_json::Value;

/// Browser window and viewport size in CSS pixels.
pub const WINDOW_SIZE: (u32, u32) = (1280, 800);

/// Default time [`Page::open`] waits for the ready expression.
pub const DEFAULT_READY_TIMEOUT: Duration = Duration::from_secs(20);

/// Extra Chromium flags. WebGL runs on SwiftShader (software Vulkan) through
/// ANGLE; `--enable-unsafe-swiftshader` opts in to it explicitly so Chromium
/// neither refuses the software fallback nor warns about it.
pub const BROWSER_FLAGS: &[&str] = &[
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--mute-audio",
    // Containers often have a small /dev/shm; Chromium then crashes without this.
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
];

/// How long one DevTools call (say an `eval` awaiting a Promise) may take.
/// `headless_chrome` also drops a connection that has had no traffic for
/// this long, so [`Page`] pings the browser every [`KEEPALIVE`].
const TRANSPORT_TIMEOUT: Duration = Duration::from_secs(60);
const KEEPALIVE: Duration = Duration::from_secs(15);

/// Find the system browser: `$BOXFISH_CHROMIUM` if set, else the first of
/// `chromium`, `chromium-browser`, `google-chrome` found on `PATH`.
pub fn find_browser() -> Result<PathBuf, String> {
    if let Some(value) = std::env::var_os("BOXFISH_CHROMIUM").filter(|v| !v.is_empty()) {
        let candidate = PathBuf::from(&value);
        if candidate.components().count() > 1 {
            if is_executable(&candidate) {
                return Ok(candidate);
            }
            return Err(format!(
                "BOXFISH_CHROMIUM={} is not an executable file",
                candidate.display()
            ));
        }
        return search_path(&value.to_string_lossy()).ok_or_else(|| {
            format!(
                "BOXFISH_CHROMIUM={} was not found on PATH",
                value.to_string_lossy()
            )
        });
    }
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        if let Some(found) = search_path(name) {
            return Ok(found);
        }
    }
    Err(
        "no Chromium found: set BOXFISH_CHROMIUM, or install it with \
         `apt-get install chromium` (looked for chromium, chromium-browser \
         and google-chrome on PATH)"
            .to_string(),
    )
}

fn search_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(name))
        .find(|candidate| is_executable(candidate))
}

fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path)
        .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        .unwrap_or(false)
}

/// What the event listener has collected since the tab was created.
#[derive(Default)]
struct Captured {
    errors: Vec<String>,
    requests: Vec<String>,
}

/// One headless browser with one tab showing a local page.
pub struct Page {
    // Field order matters: the tab goes before the browser that owns the process.
    tab: Arc<Tab>,
    browser: Option<Browser>,
    profile: PathBuf,
    keepalive: Option<(mpsc::Sender<()>, std::thread::JoinHandle<()>)>,
    captured: Arc<Mutex<Captured>>,
    page_url: String,
    load_time_ms: f64,
}

impl Page {
    /// Launch the browser, open `path` as a `file://` URL, wait for its load
    /// event and then until the JavaScript expression `ready_expression` is
    /// truthy. Waits `$BOXFISH_BROWSER_TIMEOUT_MS` ms, default 20 s.
    pub fn open(path: &Path, ready_expression: &str) -> Result<Page, String> {
        let timeout = std::env::var("BOXFISH_BROWSER_TIMEOUT_MS")
            .ok()
            .and_then(|v| v.trim().parse::<u64>().ok())
            .map(Duration::from_millis)
            .unwrap_or(DEFAULT_READY_TIMEOUT);
        Self::open_with_timeout(path, ready_expression, timeout)
    }

    /// Like [`Page::open`] with an explicit wait for load and readiness.
    /// `ready_expression` is evaluated synchronously (a Promise counts as true).
    pub fn open_with_timeout(
        path: &Path,
        ready_expression: &str,
        timeout: Duration,
    ) -> Result<Page, String> {
        let url = file_url(path)?;
        let browser_path = find_browser()?;
        let args: Vec<&std::ffi::OsStr> = BROWSER_FLAGS.iter().map(|f| f.as_ref()).collect();
        let profile = new_profile_dir()?;
        let options = LaunchOptions::default_builder()
            .path(Some(browser_path))
            .user_data_dir(Some(profile.clone()))
            .headless(true)
            .sandbox(false)
            .window_size(Some(WINDOW_SIZE))
            // Port 0: Chromium picks a free port itself, so parallel launches
            // cannot race for the same one.
            .port(Some(0))
            .idle_browser_timeout(TRANSPORT_TIMEOUT)
            .args(args)
            .build()
            .map_err(|e| format!("browser launch options: {e}"))?;
        let browser = match Browser::new(options) {
            Ok(browser) => browser,
            Err(e) => {
                remove_profile(&profile);
                return Err(format!("launching the browser: {e}"));
            }
        };
        let tab = browser
            .new_tab()
            .map_err(|e| format!("opening a tab: {e}"))?;

        // Listen and enable the domains while the tab still shows about:blank,
        // so nothing from the real page's load is missed.
        let captured = Arc::new(Mutex::new(Captured::default()));
        let sink = Arc::clone(&captured);
        tab.add_event_listener(Arc::new(move |event: &Event| record_event(&sink, event)))
            .map_err(|e| format!("adding the event listener: {e}"))?;
        tab.call_method(Runtime::Enable(None))
            .map_err(|e| format!("Runtime.enable: {e}"))?;
        tab.call_method(Log::Enable(None))
            .map_err(|e| format!("Log.enable: {e}"))?;
        tab.call_method(Network::Enable {
            max_total_buffer_size: None,
            max_resource_buffer_size: None,
            max_post_data_size: None,
            report_direct_socket_traffic: None,
            enable_durable_messages: None,
        })
        .map_err(|e| format!("Network.enable: {e}"))?;

        // A tab opened over DevTools gets a viewport smaller than the window
        // (room for toolbars that headless does not draw); pin it instead.
        tab.call_method(Emulation::SetDeviceMetricsOverride {
            width: WINDOW_SIZE.0,
            height: WINDOW_SIZE.1,
            device_scale_factor: 1.0,
            mobile: false,
            scale: None,
            screen_width: None,
            screen_height: None,
            position_x: None,
            position_y: None,
            dont_set_visible_size: None,
            screen_orientation: None,
            viewport: None,
            display_feature: None,
            device_posture: None,
        })
        .map_err(|e| format!("Emulation.setDeviceMetricsOverride: {e}"))?;

        tab.navigate_to(&url)
            .map_err(|e| format!("navigating to {url}: {e}"))?;

        let mut page = Page {
            tab,
            browser: Some(browser),
            profile,
            keepalive: None,
            captured,
            page_url: url.clone(),
            load_time_ms: 0.0,
        };
        page.load_time_ms = page.wait_ready(ready_expression, timeout)?;
        // Use the browser's own spelling of the URL to recognise the page's request.
        if let Ok(Value::String(href)) = page.eval("location.href.split('#')[0]") {
            page.page_url = href;
        }
        page.keepalive = Some(start_keepalive(Arc::clone(&page.tab)));
        Ok(page)
    }

    /// Poll inside the page until it has loaded and `expr` is truthy; returns
    /// the page's `performance.now()` at that moment.
    fn wait_ready(&self, expr: &str, timeout: Duration) -> Result<f64, String> {
        // Each call polls in the page for at most 250 ms, every 10 ms, so the
        // readiness time is measured by the page's own clock.
        let probe = format!(
            r#"(async () => {{
  const until = performance.now() + 250;
  let error = null;
  for (;;) {{
    const nav = performance.getEntriesByType('navigation')[0];
    const loaded = location.protocol === 'file:' && !!nav && nav.loadEventEnd > 0;
    if (loaded) {{
      try {{
        if ({expr}
        ) return {{ ready: true, t: performance.now() }};
        error = null;
      }} catch (e) {{ error = String(e); }}
    }}
    if (performance.now() >= until) return {{ ready: false, loaded, error }};
    await new Promise(r => setTimeout(r, 10));
  }}
}})()"#
        );
        let started = Instant::now();
        let mut last: String;
        loop {
            match self.eval_raw(&probe) {
                Ok(Value::Object(answer)) => {
                    if answer.get("ready") == Some(&Value::Bool(true)) {
                        return Ok(answer.get("t").and_then(Value::as_f64).unwrap_or(0.0));
                    }
                    last = match (answer.get("loaded"), answer.get("error")) {
                        (_, Some(Value::String(e))) => format!("ready expression threw: {e}"),
                        (Some(Value::Bool(false)), _) => "load event not fired yet".into(),
                        _ => "ready expression still false".into(),
                    };
                }
                Ok(other) => last = format!("unexpected probe result {other}"),
                // Usually the old document's context going away mid-navigation.
                Err(e) => {
                    if e.contains("SyntaxError") {
                        return Err(format!("ready expression `{expr}` does not parse: {e}"));
                    }
                    last = e;
                }
            }
            if started.elapsed() >= timeout {
                let errors = self.console_errors();
                return Err(format!(
                    "{} did not become ready (`{expr}`) within {:.1} s: {last}; console errors: {}",
                    self.page_url,
                    timeout.as_secs_f64(),
                    if errors.is_empty() {
                        "none".to_string()
                    } else {
                        errors.join(" | ")
                    }
                ));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Evaluate a JavaScript expression in the page. A Promise is awaited.
    /// The result comes back as JSON (`undefined` as null; NaN, Infinity and
    /// BigInt values as their string form). A thrown exception is an `Err`.
    pub fn eval(&self, expression: &str) -> Result<Value, String> {
        self.eval_raw(expression)
    }

    fn eval_raw(&self, expression: &str) -> Result<Value, String> {
        let reply = self
            .tab
            .call_method(Runtime::Evaluate {
                expression: expression.to_string(),
                object_group: None,
                include_command_line_api: None,
                silent: Some(true),
                context_id: None,
                return_by_value: Some(true),
                generate_preview: None,
                user_gesture: None,
                await_promise: Some(true),
                throw_on_side_effect: None,
                timeout: None,
                disable_breaks: None,
                repl_mode: None,
                allow_unsafe_eval_blocked_by_csp: None,
                unique_context_id: None,
                serialization_options: None,
            })
            .map_err(|e| format!("evaluating `{}`: {e}", short(expression)))?;
        if let Some(details) = reply.exception_details {
            let text = details
                .exception
                .as_ref()
                .and_then(|ex| ex.description.clone())
                .unwrap_or(details.text);
            return Err(format!("`{}` threw: {text}", short(expression)));
        }
        let result = reply.result;
        if let Some(value) = result.value {
            return Ok(value);
        }
        if let Some(special) = result.unserializable_value {
            return Ok(Value::String(special));
        }
        Ok(Value::Null)
    }

    /// Console messages of level error, uncaught exceptions (including
    /// unhandled promise rejections) and browser-logged errors such as failed
    /// resource loads, in arrival order, since the tab was created.
    pub fn console_errors(&self) -> Vec<String> {
        self.captured.lock().unwrap().errors.clone()
    }

    /// URLs of every request the page made since it started loading (in
    /// order, duplicates kept), except the page's own URL and `data:`/`blob:`
    /// URLs. Other `file://` URLs (local scripts, images) are included.
    pub fn network_requests(&self) -> Vec<String> {
        let own = self.page_url.as_str();
        self.captured
            .lock()
            .unwrap()
            .requests
            .iter()
            .filter(|u| {
                let no_fragment = u.split('#').next().unwrap_or(u);
                no_fragment != own && !u.starts_with("data:") && !u.starts_with("blob:")
            })
            .cloned()
            .collect()
    }

    /// [`Page::network_requests`] without any `file:` URL: what would leave
    /// the machine.
    pub fn remote_requests(&self) -> Vec<String> {
        self.network_requests()
            .into_iter()
            .filter(|u| !u.starts_with("file:"))
            .collect()
    }

    /// The page's `performance.now()` (ms since its navigation started) at
    /// the first poll, 10 ms apart, at which the ready expression was true.
    pub fn load_time_ms(&self) -> f64 {
        self.load_time_ms
    }

    /// The `file://` URL the page was opened at, as the browser spells it.
    pub fn url(&self) -> &str {
        &self.page_url
    }

    /// Write a PNG screenshot of the viewport to `out`.
    pub fn screenshot(&self, out: &Path) -> Result<(), String> {
        let png = self
            .tab
            .capture_screenshot(CaptureScreenshotFormatOption::Png, None, None, true)
            .map_err(|e| format!("taking a screenshot: {e}"))?;
        std::fs::write(out, png).map_err(|e| format!("writing {}: {e}", out.display()))
    }

    /// Click the left mouse button at viewport coordinates (CSS pixels),
    /// sent as real input events (move, press, release).
    pub fn click_at(&self, x: f64, y: f64) -> Result<(), String> {
        self.tab
            .click_point(Point { x, y })
            .map(|_| ())
            .map_err(|e| format!("clicking at ({x}, {y}): {e}"))
    }

    /// Process id of the browser (the main Chromium process).
    pub fn browser_pid(&self) -> Option<u32> {
        self.browser.as_ref().and_then(Browser::get_process_id)
    }

    /// The browser's temporary profile directory (removed on drop).
    pub fn profile_dir(&self) -> &Path {
        &self.profile
    }

    /// The underlying `headless_chrome` tab, for anything not covered here.
    pub fn tab(&self) -> &Tab {
        &self.tab
    }
}

impl Drop for Page {
    fn drop(&mut self) {
        if let Some((stop, thread)) = self.keepalive.take() {
            drop(stop);
            let _ = thread.join();
        }
        // Ask Chromium to shut down by itself first, so it ends and reaps its
        // own helper processes. Dropping the `headless_chrome` browser then
        // kills (SIGKILL) and reaps the main process if it is still there.
        if let Some(pid) = self.browser_pid()
            && self.tab.call_method(CdpBrowser::Close(None)).is_ok()
        {
            let deadline = Instant::now() + Duration::from_secs(3);
            while running(pid) && Instant::now() < deadline {
                std::thread::sleep(Duration::from_millis(10));
            }
        }
        drop(self.browser.take());
        remove_profile(&self.profile);
    }
}

/// A fresh, empty profile directory for one browser, so that browsers run in
/// parallel never share state.
fn new_profile_dir() -> Result<PathBuf, String> {
    use std::sync::atomic::{AtomicU32, Ordering};
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let base = std::env::temp_dir();
    for _ in 0..100 {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.subsec_nanos())
            .unwrap_or(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = base.join(format!(
            "boxfish-chromium-{}-{n}-{nanos:x}",
            std::process::id()
        ));
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => {
                return Err(format!(
                    "creating a profile directory in {}: {e}",
                    base.display()
                ));
            }
        }
    }
    Err(format!(
        "could not create a profile directory in {}",
        base.display()
    ))
}

/// Remove a profile directory; helper processes that are still exiting may
/// write into it for a moment, so retry briefly.
fn remove_profile(dir: &Path) {
    let deadline = Instant::now() + Duration::from_secs(2);
    while std::fs::remove_dir_all(dir).is_err() && dir.exists() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A thread that makes a trivial call whenever the connection has been quiet
/// for [`KEEPALIVE`]; it ends when the sender is dropped.
fn start_keepalive(tab: Arc<Tab>) -> (mpsc::Sender<()>, std::thread::JoinHandle<()>) {
    let (stop, stopped) = mpsc::channel::<()>();
    let thread = std::thread::spawn(move || {
        while let Err(mpsc::RecvTimeoutError::Timeout) = stopped.recv_timeout(KEEPALIVE) {
            if tab.call_method(CdpBrowser::GetVersion(None)).is_err() {
                break;
            }
        }
    });
    (stop, thread)
}

/// Whether `pid` exists and has not yet exited (a zombie counts as exited).
fn running(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => stat
            .rfind(')')
            .and_then(|i| stat.get(i + 2..i + 3))
            .is_some_and(|state| state != "Z" && state != "X"),
        Err(_) => false,
    }
}

/// Turn a path into an absolute, percent-encoded `file://` URL.
fn file_url(path: &Path) -> Result<String, String> {
    let absolute =
        std::fs::canonicalize(path).map_err(|e| format!("page {}: {e}", path.display()))?;
    let text = absolute
        .to_str()
        .ok_or_else(|| format!("page path {} is not UTF-8", absolute.display()))?;
    let mut url = String::from("file://");
    for byte in text.bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                url.push(byte as char)
            }
            _ => url.push_str(&format!("%{byte:02X}")),
        }
    }
    Ok(url)
}

fn record_event(sink: &Mutex<Captured>, event: &Event) {
    let mut captured = sink.lock().unwrap();
    match event {
        Event::RuntimeConsoleAPICalled(e) => {
            let level = &e.params.Type;
            if matches!(
                level,
                ConsoleAPICalledEventTypeOption::Error | ConsoleAPICalledEventTypeOption::Assert
            ) {
                let text: Vec<String> = e.params.args.iter().map(describe).collect();
                captured
                    .errors
                    .push(format!("console.error: {}", text.join(" ")));
            }
        }
        Event::RuntimeExceptionThrown(e) => {
            let d = &e.params.exception_details;
            // The description of an Error already holds its stack with places.
            let text = match d.exception.as_ref().and_then(|ex| ex.description.clone()) {
                Some(description) => format!("{} {description}", d.text),
                None => format!(
                    "{} ({}:{}:{})",
                    d.text,
                    d.url.as_deref().unwrap_or("?"),
                    d.line_number + 1,
                    d.column_number + 1
                ),
            };
            captured.errors.push(format!("exception: {text}"));
        }
        Event::LogEntryAdded(e) => {
            let entry = &e.params.entry;
            if matches!(entry.level, LogEntryLevel::Error) {
                let url = entry
                    .url
                    .as_deref()
                    .map(|u| format!(" ({u})"))
                    .unwrap_or_default();
                let source = format!("{:?}", entry.source).to_lowercase();
                captured
                    .errors
                    .push(format!("{source}: {}{url}", entry.text));
            }
        }
        Event::NetworkRequestWillBeSent(e) => {
            captured.requests.push(e.params.request.url.clone());
        }
        _ => {}
    }
}

/// Text of one console argument.
fn describe(arg: &RemoteObject) -> String {
    match (&arg.value, &arg.unserializable_value, &arg.description) {
        (Some(Value::String(s)), _, _) => s.clone(),
        (Some(v), _, _) => v.to_string(),
        (None, Some(u), _) => u.clone(),
        (None, None, Some(d)) => d.clone(),
        _ => format!("{:?}", arg.Type).to_lowercase(),
    }
}

fn short(expression: &str) -> String {
    let one_line = expression.split_whitespace().collect::<Vec<_>>().join(" ");
    if one_line.chars().count() > 80 {
        one_line.chars().take(77).collect::<String>() + "..."
    } else {
        one_line
    }
}
