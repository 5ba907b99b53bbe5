"""`boxfish.simulate` against `boxfish simulate`: the same summary (every
field but the wall time, bit for bit) and the same samples as the CSV."""

import csv
import json

import numpy as np
import pytest

import boxfish


def read_csv(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = next(r)
        rows = [[float(x) for x in row] for row in r]
    return header, np.array(rows)


def without_wall_time(summary):
    s = dict(summary)
    assert isinstance(s.pop("wall_time_s"), float)
    return s


def test_names():
    assert "boxfish" in boxfish.models()
    assert boxfish.scenarios() == ["forward", "turning"]
    for name in boxfish.models():
        info = boxfish.model_info(name)
        assert info["name"] == name
        presets = {p["name"]: p["values"] for p in info["presets"]}
        if name == "boxfish":
            assert presets["reactive"] == {
                "added_mass": 1.0,
                "fin_law": "none",
                "wake_law": "lighthill",
            }
            assert sorted(presets) == ["added-mass", "added-mass-wake", "default", "reactive"]
        else:
            assert presets == {}
        assert len(info["coordinates"]) >= 1
        names = [p["name"] for p in info["parameters"]]
        for p in info["parameters"]:
            assert isinstance(p["default"], float) and p["unit"] is not None
        for s in info["selectors"]:
            assert s["default"] == s["options"][0]
        for n in names:
            assert n in info["settable"]
    info = boxfish.model_info("boxfish")
    assert [c["name"] for c in info["coordinates"]] == ["X", "Y", "Z", "phi", "theta", "psi"]
    assert [i["short"] for i in info["inputs"]] == ["L", "R", "T"]
    assert info["body_length"] == 0.41
    lT = next(p for p in info["parameters"] if p["name"] == "l_T")
    assert lT["unit"] == "m" and lT["doc"]


def test_settable_names_and_columns_are_the_clis(cli, tmp_path):
    help_text = cli("simulate", "--help").stdout
    info = boxfish.model_info("boxfish")
    for name in info["settable"]:
        assert f"  {name} " in help_text, name
    for m in boxfish.models():
        assert m in help_text
    out = tmp_path / "run.csv"
    assert cli("simulate", "--duration", "0.1", "--out", out).returncode == 0
    header, _ = read_csv(out)
    assert header == [c["name"] for c in info["columns"]]


def test_forward_gait_summary_equals_the_clis(cli):
    """The issue's criterion: `boxfish simulate forward --summary -`."""
    p = cli("simulate", "forward", "--summary", "-")
    assert p.returncode == 0, p.stderr
    expected = json.loads(p.stdout)
    samples, summary = boxfish.simulate("forward")
    assert without_wall_time(summary) == without_wall_time(expected)
    assert list(summary) == list(expected), "the same keys in the same order"
    assert summary["t_final"] == 20.0 and summary["samples"] == len(samples["t"]) == 2001


def test_default_call_is_the_forward_gait():
    _, a = boxfish.simulate()
    _, b = boxfish.simulate("forward", model="boxfish", preset=None)
    assert without_wall_time(a) == without_wall_time(b)


def test_samples_equal_the_csv_and_overrides_apply_in_order(cli, tmp_path):
    out = tmp_path / "run.csv"
    p = cli("simulate", "turning", "--set", "K_T=25", "--set", "f=1.5", "--set", "force_law=quasi-steady",
            "--set", "l_T=0.09", "--duration", "3", "--rtol", "1e-7", "--out", out, "--summary", tmp_path / "s.json")
    assert p.returncode == 0, p.stderr
    header, rows = read_csv(out)
    samples, summary = boxfish.simulate(
        "turning", set={"K_T": 25, "f": 1.5, "force_law": "quasi-steady", "l_T": "0.09"},
        duration=3, rtol=1e-7)
    assert list(samples) == header
    for j, name in enumerate(header):
        assert samples[name].dtype == np.float64
        assert np.array_equal(samples[name], rows[:, j]), name
    expected = json.loads((tmp_path / "s.json").read_text())
    assert without_wall_time(summary) == without_wall_time(expected)
    # The scenario text reproduces the run, as the CLI's does.
    scenario_file = tmp_path / "again.toml"
    scenario_file.write_text(summary["scenario_toml"])
    _, again = boxfish.simulate(scenario_file)  # a path or its text
    assert again["final_state"] == summary["final_state"]


@pytest.mark.parametrize("model", boxfish.models())
@pytest.mark.parametrize("scenario", ["forward", "turning"])
def test_every_model_and_builtin_equals_the_cli(cli, model, scenario):
    p = cli("simulate", scenario, "--model", model, "--duration", "2", "--summary", "-")
    if p.returncode == 0:
        _, summary = boxfish.simulate(scenario, model=model, duration=2)
        assert without_wall_time(summary) == without_wall_time(json.loads(p.stdout))
    else:
        kind = boxfish.SimulationError if p.returncode == 1 else boxfish.ScenarioError
        with pytest.raises(kind):
            boxfish.simulate(scenario, model=model, duration=2)


def test_numbers_round_trip_as_at_the_cli(cli):
    # A float is passed as its shortest round-trip text, so 0.1 + 0.2 is
    # the very number, not 0.3.
    x = 0.1 + 0.2
    p = cli("simulate", "--set", f"K_T={x!r}", "--duration", "1", "--summary", "-")
    _, summary = boxfish.simulate(set={"K_T": x}, duration=1)
    assert without_wall_time(summary) == without_wall_time(json.loads(p.stdout))
    _, other = boxfish.simulate(set={"K_T": 0.3}, duration=1)
    assert other["final_state"] != summary["final_state"]
    _, np_value = boxfish.simulate(set={"K_T": np.float64(x)}, duration=1)
    assert np_value["final_state"] == summary["final_state"]
