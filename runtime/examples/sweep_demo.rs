//! Run a parameter sweep with the library's `sweep::run_sweep`, as
//! `boxfish sweep` does, and print its report and wall time.
//!
//! ```text
//! cargo run --release -p boxfish --example sweep_demo -- \
//!     [BASE] [--set NAME=VALUE]... --grid NAME=VALUES... --out FILE \
//!     [--jobs N] [--shard I/N]
//! ```
//!
//! BASE is a built-in scenario (`forward`, `turning`) or a scenario file;
//! `--set duration=300` (see `sweep::SWEEP_DURATION`) for steady speeds.
//!
//! `sweep_demo --figures DIR` instead writes the figures, as `boxfish
//! figures` does (`figures::write_figures`).

use boxfish::load;
use std::path::PathBuf;
use std::time::Instant;

use boxfish::sweep::{SweepArgs, parse_grid, run_sweep};

fn main() {
    if let Err(e) = real_main() {
        eprintln!("error: {e}");
        std::process::exit(2);
    }
}

fn real_main() -> Result<(), String> {
    let argv: Vec<String> = std::env::args().collect();
    if argv.get(1).map(String::as_str) == Some("--figures") {
        let dir = PathBuf::from(argv.get(2).ok_or("--figures needs a folder")?);
        let start = Instant::now();
        let files = boxfish::figures::write_figures(&dir, &boxfish::Silent)?;
        for f in &files {
            println!("{}", f.display());
        }
        println!(
            "{} files in {:.2} s",
            files.len(),
            start.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    let mut base_name: Option<String> = None;
    let mut sets: Vec<(String, String)> = Vec::new();
    let mut grid = Vec::new();
    let mut out: Option<PathBuf> = None;
    let mut jobs = 0usize;
    let mut shard = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |flag: &str| args.next().ok_or_else(|| format!("{flag} needs a value"));
        match a.as_str() {
            "--set" => {
                let kv = value("--set")?;
                let (k, v) = kv
                    .split_once('=')
                    .ok_or_else(|| format!("--set {kv}: expected NAME=VALUE"))?;
                sets.push((k.to_string(), v.to_string()));
            }
            "--grid" => grid.push(parse_grid(&value("--grid")?)?),
            "--out" => out = Some(PathBuf::from(value("--out")?)),
            "--jobs" => {
                jobs = value("--jobs")?
                    .parse()
                    .map_err(|_| "--jobs needs a number".to_string())?
            }
            "--shard" => {
                let s = value("--shard")?;
                let (i, n) = s
                    .split_once('/')
                    .ok_or_else(|| format!("--shard {s}: expected I/N"))?;
                let p = |x: &str| {
                    x.parse::<usize>()
                        .map_err(|_| format!("--shard {s}: expected I/N"))
                };
                shard = Some((p(i)?, p(n)?));
            }
            _ if a.starts_with("--") => return Err(format!("unknown flag {a}")),
            _ => base_name = Some(a),
        }
    }
    let mut base = load::scenario(base_name.as_deref(), None).map_err(|e| e.to_string())?;
    for (k, v) in &sets {
        base.set(k, v).map_err(|e| e.to_string())?;
    }
    let out = out.ok_or("--out FILE is required")?;
    let args = SweepArgs {
        base,
        grid,
        out,
        jobs,
        shard,
        lanes: false,
    };
    let start = Instant::now();
    let report = run_sweep(&args, &boxfish::Silent)?;
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{} runs: {} ran ({} failed, {} not settled), {} already done; {wall:.3} s with {} jobs -> {}",
        report.total,
        report.ran,
        report.failed,
        report.unsettled,
        report.skipped,
        if jobs == 0 {
            "all".to_string()
        } else {
            jobs.to_string()
        },
        args.out.display()
    );
    Ok(())
}
