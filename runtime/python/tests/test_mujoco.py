"""`boxfish export --format mjcf` against MuJoCo itself: the exported model's
mass matrix (the block of boxfish's coordinates) and kinetic energy equal
boxfish's at random states, joint angles and joint rates.

boxfish's state maps to MuJoCo's as the file's header says; the map is
written again here by hand (Euler angles to a quaternion, Euler rates to the
body-axes angular velocity of the free joint), not taken from boxfish. The
water is not exported, so boxfish runs with its added mass off."""

import math

import numpy as np
import pytest

import boxfish

mujoco = pytest.importorskip("mujoco")

TOLERANCE = 1e-10


def quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ])


def about(axis, angle):
    q = np.zeros(4)
    q[0] = math.cos(angle / 2)
    q[1 + axis] = math.sin(angle / 2)
    return q


def rot(axis, angle):
    c, s = math.cos(angle), math.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def dry_model(name, extra):
    """boxfish's model without the water (and with `extra` set)."""
    params = boxfish.Model(name).parameters
    values = dict(extra)
    if "added_mass" in params:
        values["added_mass"] = 0.0
    return boxfish.Model(name, set=values), values


def export(cli, tmp_path, name, values):
    out = tmp_path / f"{name}.xml"
    sets = [a for k, v in values.items() for a in ("--set", f"{k}={v!r}")]
    p = cli("export", "--model", name, "--format", "mjcf", *sets, "--out", out)
    assert p.returncode == 0, p.stderr
    return mujoco.MjModel.from_xml_path(str(out))


# The free root of the fish: its coordinates X, Y, Z, phi, theta, psi with
# R = Rz(psi) Ry(theta) Rx(phi) (docs/model.md 1).
FREE = ["X", "Y", "Z", "phi", "theta", "psi"]


def mujoco_state(m, model, q, qd, u, ud):
    """qpos, qvel and, for boxfish's coordinates, J with (MuJoCo's velocities of
    those dofs) = J qd, and their dof indices."""
    qpos, qvel = np.zeros(m.nq), np.zeros(m.nv)
    names = model.coordinates
    value = dict(zip(names, q))
    rate = dict(zip(names, qd))
    dofs, jac_rows = [], []
    free = [j for j in range(m.njnt) if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE]
    n = len(names)
    if free:
        j = free[0]
        a, d = m.jnt_qposadr[j], m.jnt_dofadr[j]
        phi, theta, psi = value["phi"], value["theta"], value["psi"]
        qpos[a:a + 3] = [value["X"], value["Y"], value["Z"]]
        qpos[a + 3:a + 7] = quat_mul(quat_mul(about(2, psi), about(1, theta)), about(0, phi))
        rx, ry = rot(0, phi), rot(1, theta)
        omega_of = {  # each Euler rate's angular velocity, body axes
            "phi": np.array([1.0, 0.0, 0.0]),
            "theta": rx.T @ np.array([0.0, 1.0, 0.0]),
            "psi": rx.T @ ry.T @ np.array([0.0, 0.0, 1.0]),
        }
        jac = np.zeros((6, n))
        for k, c in enumerate(["X", "Y", "Z"]):
            jac[k, names.index(c)] = 1.0
        for c, w in omega_of.items():
            jac[3:, names.index(c)] = w
        qvel[d:d + 6] = jac @ np.asarray(qd)
        dofs += list(range(d, d + 6))
        jac_rows.append(jac)
    for name, x, v, is_input in [(c, value[c], rate[c], False) for c in names if not (free and c in FREE)] + [
        (c, x, v, True) for c, x, v in zip(model.inputs, u, ud)
    ]:
        j = m.joint(name).id
        qpos[m.jnt_qposadr[j]] = x
        qvel[m.jnt_dofadr[j]] = v
        if not is_input:
            row = np.zeros((1, n))
            row[0, names.index(name)] = 1.0
            dofs.append(m.jnt_dofadr[j])
            jac_rows.append(row)
    return qpos, qvel, dofs, np.vstack(jac_rows)


def thin_plate_fins(name):
    """The boxfish's Table I pectoral fins break the triangle inequality,
    which MuJoCo refuses: set I_z to the thin plate's I_x + I_y."""
    if name != "boxfish":
        return {}
    p = boxfish.Model(name).parameters
    return {f"I_{s}z": p[f"I_{s}x"] + p[f"I_{s}y"] for s in ("L", "R")}


@pytest.mark.parametrize("name", ["boxfish", "carangiform", "cart_arm", "panda", "urdf_fish"])
def test_mujoco_has_boxfish_mass_matrix_and_kinetic_energy(cli, tmp_path, name):
    model, values = dry_model(name, thin_plate_fins(name))
    m = export(cli, tmp_path, name, values)
    m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    d = mujoco.MjData(m)
    rng = np.random.default_rng(7)
    n, k = model.n, model.m
    worst_m = worst_t = 0.0
    for _ in range(20):
        q = rng.uniform(-0.6, 0.6, n)
        qd = rng.uniform(-1.0, 1.0, n)
        u = rng.uniform(-0.6, 0.6, k)
        ud = rng.uniform(-2.0, 2.0, k)
        qpos, qvel, dofs, jac = mujoco_state(m, model, q, qd, u, ud)
        d.qpos[:], d.qvel[:] = qpos, qvel
        mujoco.mj_forward(m, d)
        full = np.zeros((m.nv, m.nv))
        if hasattr(d, "qM"):  # mujoco 3
            mujoco.mj_fullM(m, full, d.qM)
        else:  # mujoco 4
            mujoco.mj_fullM(m, d, full)
        theirs = jac.T @ full[np.ix_(dofs, dofs)] @ jac
        ours = model.mass_matrix(q, u)
        worst_m = max(worst_m, np.max(np.abs(theirs - ours)) / np.max(np.abs(ours)))
        t_ours = model.kinetic_energy(q, qd, u, ud)
        worst_t = max(worst_t, abs(d.energy[1] - t_ours) / abs(t_ours))
    print(f"{name}: mass matrix {worst_m:.1e}, kinetic energy {worst_t:.1e} (largest relative differences)")
    assert worst_m < TOLERANCE
    assert worst_t < TOLERANCE


def test_an_inertia_no_rigid_body_has_is_refused_with_its_fix(cli, tmp_path):
    p = cli("export", "--model", "boxfish", "--format", "mjcf", "--out", tmp_path / "b.xml")
    assert p.returncode == 2
    assert "body `fin_L`" in p.stderr and "--set I_Lz=" in p.stderr, p.stderr
    assert not (tmp_path / "b.xml").exists()
