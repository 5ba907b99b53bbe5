"""Timings of the Python package against the CLI (docs/performance.md,
"From Python"): the overhead of a Python `simulate` of the 20 s forward gait
over the CLI's wall time, the cold start, and a 100-run sweep.

    python runtime/python/bench/timings.py [--cli target/release/boxfish] [--repeat 30] [--no-sweep]

The CLI and Python calls alternate, so that a busy machine slows both alike.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import boxfish

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", ".."))
target = os.environ.get("CARGO_TARGET_DIR") or os.path.join(ROOT, "target")
parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("--cli", default=os.path.join(target, "release", "boxfish"))
parser.add_argument("--repeat", type=int, default=30)
parser.add_argument("--no-sweep", action="store_true")
args = parser.parse_args()

ms = lambda s: f"{1e3 * s:.2f} ms"  # noqa: E731
med = statistics.median

# The cold start: a fresh interpreter's import and first call.
cold = subprocess.run([sys.executable, "-c", (
    "import time; t0 = time.perf_counter(); import boxfish; t1 = time.perf_counter(); "
    "boxfish.simulate('forward'); t2 = time.perf_counter(); print(t1 - t0, t2 - t1)")],
    capture_output=True, text=True, check=True).stdout.split()

boxfish.simulate("forward")  # warm
cli_wall, cli_int, py_wall, py_int = [], [], [], []
for _ in range(args.repeat):
    t = time.perf_counter()
    p = subprocess.run([args.cli, "simulate", "forward", "--summary", "-"], capture_output=True, text=True, check=True)
    cli_wall.append(time.perf_counter() - t)
    cli_int.append(json.loads(p.stdout)["wall_time_s"])
    t = time.perf_counter()
    _, s = boxfish.simulate("forward")
    py_wall.append(time.perf_counter() - t)
    py_int.append(s["wall_time_s"])

print(f"20 s forward gait, median of {args.repeat} (integration = the summary's wall_time_s):")
print(f"  CLI process `boxfish simulate forward --summary -`: {ms(med(cli_wall))} (integration {ms(med(cli_int))})")
print(f"  Python boxfish.simulate('forward'):               {ms(med(py_wall))} (integration {ms(med(py_int))})")
print(f"  Python call less its integration:                 {ms(med(w - i for w, i in zip(py_wall, py_int)))}")
print(f"  CLI process less its integration:                 {ms(med(w - i for w, i in zip(cli_wall, cli_int)))}")
print(f"  Python call / CLI process wall time:              {med(py_wall) / med(cli_wall):.2f}")
print(f"  cold start: import boxfish {ms(float(cold[0]))}, first simulate {ms(float(cold[1]))}")

if not args.no_sweep:
    grid = {"f": "0.5:2.75:0.25", "K_T": "10:28:2"}  # 10 x 10 = 100 runs of 300 s
    t = time.perf_counter()
    rows = boxfish.sweep("forward", grid=grid)
    py_sweep = time.perf_counter() - t
    assert len(rows) == 100 and all(r["status"] == "ok" for r in rows)
    with tempfile.TemporaryDirectory() as d:
        t = time.perf_counter()
        subprocess.run([args.cli, "sweep", "forward", "--grid", "f=0.5:2.75:0.25", "--grid", "K_T=10:28:2",
                        "--out", os.path.join(d, "s.csv")], capture_output=True, check=True)
        cli_sweep = time.perf_counter() - t
    cpu = sum(r["wall_s"] for r in rows)
    print(f"100-run sweep (f 0.5..2.75 Hz x K_T 10..28 deg, 300 s each, one job per core = {os.cpu_count()}):")
    print(f"  Python boxfish.sweep: {py_sweep:.2f} s (runs' own wall times add up to {cpu:.2f} s)")
    print(f"  CLI boxfish sweep:    {cli_sweep:.2f} s")
