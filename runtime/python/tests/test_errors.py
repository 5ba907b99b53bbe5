"""Errors are Python exceptions with the CLI's messages, never a crash."""

import re

import pytest

import boxfish

PARTIAL_HINT = "\n  (with --out FILE.csv the samples up to the failure are kept in FILE.partial.csv)"


def cli_message(p):
    err = p.stderr.strip()
    assert err.startswith("error: "), err
    return err[len("error: "):]


# (Python keyword arguments, the same request at the CLI)
INPUT_ERRORS = [
    ({"set": {"K_TT": 30}}, ["--set", "K_TT=30"]),
    ({"set": {"K_T": "thirty"}}, ["--set", "K_T=thirty"]),
    ({"set": {"f_T": float("nan")}}, ["--set", "f_T=NaN"]),
    ({"set": {"f": 0}}, ["--set", "f=0"]),
    ({"set": {"force_law": "papr"}}, ["--set", "force_law=papr"]),
    ({"set": {"m_b": -1.0}}, ["--set", "m_b=-1.0"]),
    ({"duration": -1}, ["--duration", "-1"]),
    ({"rtol": 0}, ["--rtol", "0"]),
    ({"set": {"output_interval": 1e-9}, "duration": 100}, ["--set", "output_interval=1e-9", "--duration", "100"]),
    ({"scenario": "no_such_gait"}, ["no_such_gait"]),
    ({"model": "boxfsh"}, ["--model", "boxfsh"]),
]


@pytest.mark.parametrize("kwargs,args", INPUT_ERRORS)
def test_input_errors_raise_scenario_error_with_the_clis_message(cli, kwargs, args):
    kwargs = dict(kwargs)
    scenario = kwargs.pop("scenario", "forward")
    positional = [] if args and not args[0].startswith("--") else ["forward"]
    p = cli("simulate", *positional, *args)
    assert p.returncode == 2, p.stderr
    with pytest.raises(boxfish.ScenarioError) as e:
        boxfish.simulate(scenario, **kwargs)
    assert str(e.value) == cli_message(p)
    assert isinstance(e.value, ValueError)


def test_a_bad_name_gets_the_nearest_name_hint():
    with pytest.raises(boxfish.ScenarioError, match="did you mean `K_T`"):
        boxfish.simulate(set={"K_TT": 30})
    with pytest.raises(boxfish.ScenarioError, match="did you mean `boxfish`"):
        boxfish.simulate(model="boxfsh")


def test_a_failed_run_raises_simulation_error_with_its_partial_samples(cli, tmp_path):
    p = cli("simulate", "--set", "force_law=paper")
    assert p.returncode == 1
    with pytest.raises(boxfish.SimulationError) as e:
        boxfish.simulate(set={"force_law": "paper"})
    message = cli_message(p)
    assert message.endswith(PARTIAL_HINT)
    assert str(e.value) == message[: -len(PARTIAL_HINT)]
    # The paper law's divergence (docs/model.md 9) at 0.714 s; the last
    # digits move with the solver's tolerance (0.714010 s at the default).
    assert re.search(r"t = 0\.7140\d\d s", str(e.value)), str(e.value)
    # The CLI's partial CSV holds the same samples.
    out = tmp_path / "run.csv"
    p = cli("simulate", "--set", "force_law=paper", "--out", out)
    n = int(re.search(r"the (\d+) samples up to", p.stderr).group(1))
    assert e.value.samples == n == len(e.value.partial["t"]) > 0
    assert e.value.t == pytest.approx(0.714, abs=1e-4)
    partial = (tmp_path / "run.partial.csv").read_text().splitlines()
    assert len(partial) == n + 1
    assert float(partial[-1].split(",")[0]) == e.value.partial["t"][-1]
    assert isinstance(e.value, RuntimeError)


def test_an_unknown_preset_gets_the_nearest_name():
    with pytest.raises(boxfish.ScenarioError, match="did you mean `reactive`"):
        boxfish.simulate(preset="reactiv")
    with pytest.raises(boxfish.ScenarioError, match="unknown preset `fast`"):
        boxfish.sweep(grid={"f": [1]}, preset="fast")


@pytest.mark.parametrize("value", [True, [1.0], None, {"a": 1}])
def test_values_of_the_wrong_type_raise_type_error(value):
    with pytest.raises(TypeError):
        boxfish.simulate(set={"K_T": value})


def test_a_scenario_file_mistake_names_file_and_line(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "forward"\n\n[gait]\nK_T = "x"\n')
    p = cli("simulate", bad)
    with pytest.raises(boxfish.ScenarioError) as e:
        boxfish.simulate(str(bad))
    assert str(e.value) == cli_message(p)
    assert "bad.toml:4" in str(e.value)


def test_model_errors():
    with pytest.raises(boxfish.ScenarioError, match="did you mean `boxfish`"):
        boxfish.Model("boxfsh")
    with pytest.raises(boxfish.ScenarioError, match="did you mean `l_T`"):
        boxfish.Model(set={"l_TT": 0.1})
    with pytest.raises(boxfish.ScenarioError, match="not a parameter or force-law selector"):
        boxfish.Model(set={"K_T": 20})
    with pytest.raises(boxfish.ScenarioError, match="must be positive"):
        boxfish.Model(set={"m_b": 0})
    m = boxfish.Model()
    with pytest.raises(ValueError, match="`q` has 2 values; the model `boxfish` needs 6"):
        m.mass_matrix([0.0, 1.0])
    with pytest.raises(ValueError, match="`u` has 1 values"):
        m.rhs([0.0] * 6, u=[1.0])
    with pytest.raises((TypeError, ValueError)):
        m.mass_matrix("not numbers")
    with pytest.raises((TypeError, ValueError)):
        m.mass_matrix([[0.0] * 6])
