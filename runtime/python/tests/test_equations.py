"""The raw equations from Python equal the Rust ones bit for bit: the
`equations_at` example evaluates them through the Rust API alone."""

import json
import subprocess

import numpy as np
import pytest

import boxfish


def rust(equations_at, model, q, qd, u, ud, udd, sets=()):
    text = lambda v: ",".join(repr(float(x)) for x in v)  # noqa: E731
    p = subprocess.run(
        [str(equations_at), model, text(q), text(qd), text(u), text(ud), text(udd),
         *[f"{k}={v}" for k, v in sets]],
        capture_output=True, text=True, check=True,
    )
    return json.loads(p.stdout)


def random_state(rng, m):
    n, k = m.n, m.m
    q = rng.uniform(-1, 1, n)
    return q, rng.uniform(-1, 1, n), rng.uniform(-1, 1, k), rng.uniform(-1, 1, k), rng.uniform(-1, 1, k)


@pytest.mark.parametrize("model", boxfish.models())
def test_mass_matrix_and_rhs_equal_the_rust_ones(equations_at, model):
    rng = np.random.default_rng(7)
    m = boxfish.Model(model)
    for _ in range(5):
        q, qd, u, ud, udd = random_state(rng, m)
        r = rust(equations_at, model, q, qd, u, ud, udd)
        M, f = m.equations_of_motion(q, qd, u, ud, udd)
        assert M.shape == (m.n, m.n) and M.dtype == np.float64
        assert np.array_equal(M, np.array(r["mass"]))
        assert np.array_equal(f, np.array(r["rhs"]))
        assert np.array_equal(m.mass_matrix(q, u), M)
        assert np.array_equal(m.rhs(q, qd, u, ud, udd), f)
        assert np.array_equal(boxfish.mass_matrix(q, u, model=model), M)
        assert np.array_equal(boxfish.rhs(q, qd, u, ud, udd, model=model), f)
        M2, f2 = boxfish.equations_of_motion(list(q), list(qd), list(u), list(ud), list(udd), model=model)
        assert np.array_equal(M2, M) and np.array_equal(f2, f)
        assert np.array_equal(M, M.T)
        if r["qdd"] is not None:
            assert np.array_equal(m.accelerations(q, qd, u, ud, udd), np.array(r["qdd"]))


def test_parameters_and_selectors_reach_the_equations(equations_at):
    rng = np.random.default_rng(3)
    sets = [("l_T", 0.09), ("m_b", 3.5), ("fin_law", "paper")]
    m = boxfish.Model("boxfish", set={"l_T": 0.09, "m_b": 3.5, "force_law": "paper"})
    assert m.parameters["l_T"] == 0.09 and m.selectors["fin_law"] == "paper"
    q, qd, u, ud, udd = random_state(rng, m)
    r = rust(equations_at, "boxfish", q, qd, u, ud, udd, sets)
    M, f = m.equations_of_motion(q, qd, u, ud, udd)
    assert np.array_equal(M, np.array(r["mass"])) and np.array_equal(f, np.array(r["rhs"]))
    default = boxfish.Model("boxfish")
    assert not np.array_equal(default.rhs(q, qd, u, ud, udd), f)


def test_accelerations_at_the_samples_equal_the_simulators():
    """qdd from Python at every sample of a run equals the run's own qdd."""
    samples, _ = boxfish.simulate("turning", duration=2)
    m = boxfish.Model("boxfish")
    info = m.info
    col = lambda names: np.column_stack([samples[n] for n in names])  # noqa: E731
    q = col(c["name"] for c in info["coordinates"])
    qd = col(c["rate"] for c in info["coordinates"])
    qdd = col(c["acceleration"] for c in info["coordinates"])
    u = col(i["name"] for i in info["inputs"])
    ud = col(i["rate"] for i in info["inputs"])
    udd = col(i["acceleration"] for i in info["inputs"])
    for k in range(0, len(samples["t"]), 10):
        assert np.array_equal(m.accelerations(q[k], qd[k], u[k], ud[k], udd[k]), qdd[k]), k
        M, f = m.equations_of_motion(q[k], qd[k], u[k], ud[k], udd[k])
        assert np.allclose(M @ qdd[k], f, rtol=1e-9, atol=1e-12)
        obs = m.observe(q[k], qd[k], u[k], ud[k], udd[k])
        assert obs["alpha_T"] == samples["alpha_T"][k]


def test_omitted_vectors_are_zeros_and_a_singular_state_raises():
    m = boxfish.Model()
    q = np.zeros(6)
    assert np.array_equal(m.rhs(q), m.rhs(q, np.zeros(6), [0, 0, 0], [0, 0, 0], [0, 0, 0]))
    pitched = q.copy()
    pitched[4] = np.pi / 2
    with pytest.raises(boxfish.SimulationError, match="Euler angles are singular") as e:
        m.accelerations(pitched)
    assert e.value.samples == 0 and len(e.value.partial["t"]) == 0
    assert "boxfish" in repr(m)
