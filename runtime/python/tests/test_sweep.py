"""`boxfish.sweep` against `boxfish sweep`, errors, the GIL and Ctrl-C."""

import csv
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import boxfish

# Decimals of each metric column in the CLI's CSV.
DECIMALS = {
    "mean_speed_m_s": 6, "mean_speed_bl_s": 6, "yaw_p2p_deg": 4, "sway_m": 6,
    "turning_radius_m": 5, "aoa_min_deg": 3, "aoa_max_deg": 3, "mean_thrust_n": 6,
    "steady_from_s": 2,
}
# The columns the CLI writes with 6 significant digits.
SIGNIFICANT = ["mean_power_w", "peak_torque_nm", "cost_of_transport"]


def read_sweep(path, axes):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {tuple(r[a] for a in axes): r for r in rows}


def test_rows_equal_the_clis_csv(cli, tmp_path):
    out = tmp_path / "s.csv"
    p = cli("sweep", "forward", "--grid", "f=1:2:0.5", "--grid", "K_T=10,20",
            "--set", "K_L=5", "--duration", "30", "--jobs", "2", "--out", out)
    assert p.returncode == 0, p.stderr
    expected = read_sweep(out, ["f", "K_T"])
    rows = boxfish.sweep("forward", grid={"f": "1:2:0.5", "K_T": [10, 20]},
                         set={"K_L": 5}, duration=30, jobs=2)
    assert [(r["f"], r["K_T"]) for r in rows] == [
        (1.0, 10.0), (1.0, 20.0), (1.5, 10.0), (1.5, 20.0), (2.0, 10.0), (2.0, 20.0)]
    assert len(expected) == len(rows)
    texts = {1.0: "1.0", 1.5: "1.5", 2.0: "2.0", 10.0: "10", 20.0: "20"}
    for r in rows:
        e = expected[(texts[r["f"]], texts[r["K_T"]])]
        assert r["status"] == e["status"] == "ok"
        for col, d in DECIMALS.items():
            v = r[col]
            assert ("" if v is None else f"{v:.{d}f}") == e[col], col
        for col in SIGNIFICANT:
            assert r[col] is not None and r[col] > 0, col
            assert float(f"{r[col]:.6e}") == float(e[col]), col
        assert r["error"] is None and r["wall_s"] > 0


def test_a_bad_value_is_a_failed_row_with_the_clis_message(cli, tmp_path):
    out = tmp_path / "s.csv"
    p = cli("sweep", "--grid", "f=0,1", "--duration", "3", "--out", out)
    assert p.returncode == 0, p.stderr
    expected = read_sweep(out, ["f"])
    rows = boxfish.sweep(grid={"f": "0,1"}, duration=3)
    assert rows[0]["status"] == "failed" and rows[1]["status"] == "ok"
    assert rows[0]["error"] == expected[("0",)]["error"]
    assert rows[0]["mean_speed_m_s"] is None


@pytest.mark.parametrize("grid,args", [
    ({"K_TT": [10]}, ["--grid", "K_TT=10"]),
    ({"f": "3:1:1"}, ["--grid", "f=3:1:1"]),
    ({"f": "1,1"}, ["--grid", "f=1,1"]),
])
def test_grid_errors_raise_scenario_error_with_the_clis_message(cli, tmp_path, grid, args):
    p = cli("sweep", *args, "--out", tmp_path / "s.csv")
    assert p.returncode == 2
    with pytest.raises(boxfish.ScenarioError) as e:
        boxfish.sweep(grid=grid)
    assert str(e.value) == p.stderr.strip()[len("error: "):]


def test_set_errors_and_shards(cli, tmp_path):
    p = cli("sweep", "--set", "K_TT=1", "--grid", "f=1", "--out", tmp_path / "s.csv")
    with pytest.raises(boxfish.ScenarioError) as e:
        boxfish.sweep(grid={"f": [1]}, set={"K_TT": 1})
    assert str(e.value) == p.stderr.strip()[len("error: "):]
    both = boxfish.sweep(grid={"f": [1, 2, 3]}, duration=3, shard=(2, 2))
    assert [r["f"] for r in both] == [2.0]
    with pytest.raises(boxfish.ScenarioError, match="shard"):
        boxfish.sweep(grid={"f": [1]}, shard=(3, 2))


def test_progress_is_called_after_each_run():
    calls = []
    rows = boxfish.sweep(grid={"f": [1, 2, 3]}, duration=3, jobs=1,
                         progress=lambda done, total: calls.append((done, total)))
    assert len(rows) == 3
    assert calls == [(1, 3), (2, 3), (3, 3)]


def test_an_exception_in_progress_stops_the_sweep():
    def stop(done, total):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        boxfish.sweep(grid={"f": "0.5:3:0.5"}, duration=30, jobs=1, progress=stop)


def test_the_gil_is_released_during_a_sweep():
    ticks = []
    running = threading.Event()

    def count():
        running.set()
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.001)

    done = threading.Event()
    t = threading.Thread(target=count)
    t.start()
    running.wait()
    before = len(ticks)
    start = time.perf_counter()
    boxfish.sweep(grid={"f": [1, 2, 3]}, duration=60, jobs=1)
    elapsed_ms = 1e3 * (time.perf_counter() - start)
    during = len(ticks) - before
    done.set()
    t.join()
    # A tick takes at least a millisecond of sleep; a sweep that held the
    # GIL would let through one or two, however long it ran. Measured
    # against the sweep's own time, not a fixed count, which a faster
    # sweep would miss.
    assert elapsed_ms > 20, f"the sweep took only {elapsed_ms:.1f} ms: the test would be vacuous"
    assert during >= 0.25 * elapsed_ms, (
        f"the other thread ran only {during} times in the sweep's {elapsed_ms:.0f} ms"
    )


def test_simulate_releases_the_gil():
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(1)
            time.sleep(0.0005)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    before = len(ticks)
    boxfish.simulate(duration=200)
    during = len(ticks) - before
    done.set()
    t.join()
    assert during > 20, during


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process")
def test_ctrl_c_interrupts_a_long_sweep(tmp_path):
    script = tmp_path / "long_sweep.py"
    script.write_text(textwrap.dedent("""
        import sys, boxfish
        def progress(done, total):
            print(f"{done}/{total}", flush=True)
        try:
            boxfish.sweep(grid={"f": "0.5:3:0.01"}, duration=300, jobs=1, progress=progress)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(130)
        print("finished", flush=True)
    """))
    child = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    first = child.stdout.readline()
    assert first.endswith("/251\n"), (first, child.stderr.read() if child.poll() is not None else "")
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    elapsed = time.monotonic() - sent
    assert child.returncode == 130, (out, err)
    assert "interrupted" in out and "finished" not in out
    assert elapsed < 10, f"the sweep took {elapsed:.1f} s to stop"
    assert "panicked" not in err


def test_verify_equals_the_clis_table(cli):
    p = cli("verify", "--samples", "5", "--seed", "3")
    assert p.returncode == 0
    report = boxfish.verify(samples=5, seed=3)
    assert report["passed"] and report["samples"] == 5 and report["seed"] == 3
    assert report["table"] == p.stdout
    assert all(t["passed"] and t["max_relative_error"] <= report["tolerance"] for t in report["terms"])
    with pytest.raises(boxfish.ScenarioError, match="--samples must be at least 1"):
        boxfish.verify(samples=0)


def test_the_docs_example_runs(tmp_path):
    pytest.importorskip("matplotlib")
    example = os.path.join(os.path.dirname(__file__), "..", "..", "..", "docs", "python_example.py")
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, example, "--out", str(tmp_path)], capture_output=True, text=True,
                       env=env, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "speed line at K_T = 20 deg: v = 0.0691 f m/s per Hz" in p.stdout, p.stdout
    assert "r^2 = 1.00000" in p.stdout.split("speed line")[1], p.stdout
    assert (tmp_path / "forward_speed_yaw.png").is_file()
    assert (tmp_path / "speed_line.png").is_file()
