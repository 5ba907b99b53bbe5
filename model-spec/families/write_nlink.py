#!/usr/bin/env python3
"""Write the N-link fish family, nlink_1.toml .. nlink_5.toml, into a folder.

    python3 model-spec/families/write_nlink.py OUT_DIR [--max N | --ns 1,2,10] [--route recursive|closed-form|both]

With the closed-form route the files are nlink_N_closed.toml.

Each spec is the carangiform robot's head (model-spec/specs/carangiform.toml)
followed by N yawing tail links in series, for a cost-versus-size benchmark
of the generator. The tail keeps one total length, 210 mm (that of the
carangiform robot's three links), split evenly: every link is the same
uniform elliptic cylinder of length 210/N mm, 25 mm wide and 55 mm tall,
neutrally buoyant (its mass is the water it displaces, so the tail weighs
0.227 kg whatever N), with its centre of mass and centre of pressure at
mid-length and its side silhouette as its plate area. Every link carries the
same quasi-steady plate law as the carangiform spec; the last one is the
caudal link (flexibility regulator 0.6, the others 1).

Do not write into model-spec/specs/: those are the shipped robots.
Standard library only.
"""

import math
import os
import sys

RHO = 1000.0  # kg/m^3
TAIL_LENGTH = 0.210  # m
WIDTH = 0.025  # m
HEIGHT = 0.055  # m

# The head, as in carangiform.toml: a solid ellipsoid of semi-axes a, b, c.
A, B, C = 0.125, 0.030, 0.050


def num(x):
    """A TOML number with 6 significant digits."""
    return float(f"{x:.6g}").__repr__()


def parameter(name, value, unit, doc, range=None):
    """A [[parameter]] table; `range` is the TOML text of its range, for a
    length that may be negative (lengths are positive by default)."""
    return (
        "[[parameter]]\n"
        f'name = "{name}"\n'
        f"value = {num(value)}\n"
        f'unit = "{unit}"\n'
        f'doc = "{doc}"\n'
        + (f"range = {range}\n" if range else "")
    )


HEADER = """\
# nlink_{n}: the carangiform robot's head with {n} yawing tail link(s).
#
# Written by model-spec/families/write_nlink.py (do not edit; rerun it).
# A member of the N-link family for the generator's cost-versus-size
# benchmark; see the script for where the numbers come from.

[model]
name = "nlink_{n}{suffix}"
doc = "Carangiform fish family member: ellipsoidal head and {n} equal yawing tail links of {length_mm:.4g} mm."

[[coordinate]]
name = "X"
unit = "m"
doc = "head C.M. position along the earth X axis"

[[coordinate]]
name = "Y"
unit = "m"
doc = "head C.M. position along the earth Y axis"

[[coordinate]]
name = "Z"
unit = "m"
doc = "head C.M. position along the earth Z axis (down)"

[[coordinate]]
name = "phi"
unit = "rad"
doc = "roll"

[[coordinate]]
name = "theta"
unit = "rad"
doc = "pitch"

[[coordinate]]
name = "psi"
unit = "rad"
doc = "yaw"
"""

LAWS = """
[lagrangian]
rule = "kinetic-energy-of-bodies"
potential = "0"

[selector.fin_law]
options = ["quasi-steady"]
doc = "link plate force law, chosen at run time"

[[force_law]]
name = "quasi-steady"
doc = "docs/model.md 3a: quasi-steady flat plate in the flow seen by the link (as in carangiform.toml)"
arguments = ["axis_x", "axis_y", "axis_z", "area", "beta", "l"]
observed = ["alpha", "speed"]
definitions = [
  "u_x = v_x - (1 - beta)*vj_x",
  "u_y = v_y - (1 - beta)*vj_y",
  "u_z = v_z - (1 - beta)*vj_z",
  "c_a = -(u_x*axis_x + u_y*axis_y + u_z*axis_z)",
  "w_x = -u_x - c_a*axis_x",
  "w_y = -u_y - c_a*axis_y",
  "w_z = -u_z - c_a*axis_z",
  "flow_p = -w_x",
  "flow_n = -w_y*axis_z + w_z*axis_y",
  "alpha = atan2(-flow_n, flow_p)",
  "speed = sqrt(w_x^2 + w_y^2 + w_z^2)",
  "k = 1/2*rho*area*speed",
  "drag = C_Dmax*(1 - cos(2*alpha))",
  "lift = C_Lmax*sin(2*alpha)",
  "F_x = k*(drag*w_x + lift*(w_y*axis_z - w_z*axis_y))",
  "F_y = k*(drag*w_y + lift*(w_z*axis_x - w_x*axis_z))",
  "F_z = k*(drag*w_z + lift*(w_x*axis_y - w_y*axis_x))",
]

[[force_law]]
name = "body-drag"
doc = "docs/model.md 3c: quadratic drag opposing each head-axis velocity component"
definitions = [
  "F_x = -1/2*rho*C_Dxy*S_xy*v_x*abs(v_x)",
  "F_y = -1/2*rho*C_Dxz*S_xz*v_y*abs(v_y)",
  "F_z = -1/2*rho*C_Dz*S_z*v_z*abs(v_z)",
]
"""


ROUTES = {"recursive": "", "closed-form": "_closed"}


def spec(n, route="recursive"):
    """The spec of nlink_N, derived by `route` (its file and model name end
    in `_closed` for the closed-form route), without a cross-check."""
    e = TAIL_LENGTH / n
    m = RHO * math.pi / 4 * WIDTH * HEIGHT * e
    ix = m * (WIDTH**2 + HEIGHT**2) / 16
    iy = m * (e**2 / 12 + HEIGHT**2 / 16)
    iz = m * (e**2 / 12 + WIDTH**2 / 16)
    m_h = RHO * 4 / 3 * math.pi * A * B * C
    out = [HEADER.format(n=n, length_mm=e * 1000, suffix=ROUTES[route])]
    out.append(f'\n[derivation]\nroute = "{route}"\ncross_check = false\n')
    for i in range(1, n + 1):
        parent = "the head" if i == 1 else f"link {i - 1}"
        out.append(
            "\n[[input]]\n"
            f'name = "theta_{i}"\n'
            'unit = "rad"\n'
            f'doc = "joint {i} angle: link {i} relative to {parent}"\n'
        )
    out.append("\n")
    P = []
    P.append(parameter("m_h", m_h, "kg", "head mass: water displaced by the carangiform head ellipsoid"))
    P.append(parameter("I_hx", m_h * (B**2 + C**2) / 5 / 1e-5, "1e-5 kg m^2", "head roll inertia, solid ellipsoid"))
    P.append(parameter("I_hy", m_h * (A**2 + C**2) / 5 / 1e-5, "1e-5 kg m^2", "head pitch inertia, solid ellipsoid"))
    P.append(parameter("I_hz", m_h * (A**2 + B**2) / 5 / 1e-5, "1e-5 kg m^2", "head yaw inertia, solid ellipsoid"))
    P.append(parameter("S_xy", math.pi * B * C * 1e6, "mm^2", "head frontal area, ellipse pi b c"))
    P.append(parameter("S_xz", math.pi * A * C * 1e6, "mm^2", "head side area, ellipse pi a c"))
    P.append(parameter("S_z", math.pi * A * B * 1e6, "mm^2", "head top area, ellipse pi a b"))
    P.append(parameter("C_Dxy", 0.25, "1", "head surge drag coefficient, as carangiform.toml"))
    P.append(parameter("C_Dxz", 1.0, "1", "head sway drag coefficient, as carangiform.toml"))
    P.append(parameter("C_Dz", 0.6, "1", "head heave drag coefficient, as carangiform.toml"))
    P.append(parameter("rho", RHO, "kg/m^3", "water density; 0 switches every fluid force off"))
    P.append(parameter("C_Lmax", 1.2, "1", "maximum lift coefficient of a link plate, as carangiform.toml"))
    P.append(parameter("C_Dmax", 0.6, "1", "half the broadside drag coefficient of a link plate, as carangiform.toml"))
    P.append(parameter("c", -A, "m", "joint 1 position along the head's x axis: the head's rear end", "[-inf, 0]"))
    for i in range(1, n + 1):
        caudal = i == n
        P.append(parameter(f"m_{i}", m, "kg", f"link {i} mass: water displaced by its elliptic cylinder"))
        P.append(parameter(f"I_{i}x", ix / 1e-5, "1e-5 kg m^2", f"link {i} inertia about x, m (w^2 + h^2)/16"))
        P.append(parameter(f"I_{i}y", iy / 1e-5, "1e-5 kg m^2", f"link {i} inertia about y, m (e^2/12 + h^2/16)"))
        P.append(parameter(f"I_{i}z", iz / 1e-5, "1e-5 kg m^2", f"link {i} inertia about z, m (e^2/12 + w^2/16)"))
        P.append(parameter(f"S_{i}", e * HEIGHT * 1e6, "mm^2", f"link {i} plate area, its side silhouette"))
        P.append(parameter(f"l_{i}", e / 2, "m", f"link {i} C.P. (= C.M.) behind its joint, mid-length"))
        P.append(
            parameter(
                f"beta_{i}",
                0.6 if caudal else 1.0,
                "1",
                f"flexibility regulator of link {i}" + (" (caudal, flexible)" if caudal else " (rigid)"),
            )
        )
        if not caudal:
            P.append(parameter(f"e_{i}", e, "m", f"link {i} length, joint {i} to joint {i + 1}"))
    out.append("\n".join(P))
    out.append(
        "\n[[frame]]\n"
        'name = "head"\n'
        'parent = "earth"\n'
        'offset = ["X", "Y", "Z"]\n'
        'rotations = [["z", "psi"], ["y", "theta"], ["x", "phi"]]\n'
        'doc = "head frame at its C.M.: x forward, y starboard, z down"\n'
    )
    for i in range(1, n + 1):
        parent, offset = ("head", "c") if i == 1 else (f"link{i - 1}", f"-e_{i - 1}")
        out.append(
            "\n[[frame]]\n"
            f'name = "link{i}"\n'
            f'parent = "{parent}"\n'
            f'offset = ["{offset}", "0", "0"]\n'
            f'rotations = [["z", "theta_{i}"]]\n'
        )
    out.append(
        "\n[[body]]\n"
        'name = "head"\n'
        'frame = "head"\n'
        'mass = "m_h"\n'
        'inertia = ["I_hx", "I_hy", "I_hz"]\n'
        'center_of_mass = ["0", "0", "0"]\n'
    )
    for i in range(1, n + 1):
        out.append(
            "\n[[body]]\n"
            f'name = "link{i}"\n'
            f'frame = "link{i}"\n'
            f'mass = "m_{i}"\n'
            f'inertia = ["I_{i}x", "I_{i}y", "I_{i}z"]\n'
            f'center_of_mass = ["-l_{i}", "0", "0"]\n'
        )
    out.append(LAWS)
    for i in range(1, n + 1):
        out.append(
            "\n[[force]]\n"
            f'name = "link{i}"\n'
            f'frame = "link{i}"\n'
            f'point = ["-l_{i}", "0", "0"]\n'
            'law = "fin_law"\n'
            f'arguments = {{ axis_x = "0", axis_y = "0", axis_z = "1", area = "S_{i}", beta = "beta_{i}", l = "l_{i}" }}\n'
        )
    out.append(
        "\n[[force]]\n"
        'name = "head"\n'
        'frame = "head"\n'
        'point = ["0", "0", "0"]\n'
        'law = "body-drag"\n'
    )
    return "".join(out)


def main(argv):
    args = argv[1:]
    max_n = 5
    if "--max" in args:
        k = args.index("--max")
        try:
            max_n = int(args[k + 1])
        except (IndexError, ValueError):
            sys.exit("error: --max needs a whole number")
        del args[k : k + 2]
    ns_arg = None
    if "--ns" in args:
        k = args.index("--ns")
        try:
            ns_arg = [int(x) for x in args[k + 1].split(",")]
        except (IndexError, ValueError):
            sys.exit("error: --ns needs a comma-separated list of whole numbers")
        del args[k : k + 2]
    routes = ["recursive"]
    if "--route" in args:
        k = args.index("--route")
        try:
            routes = [args[k + 1]]
        except IndexError:
            sys.exit("error: --route needs recursive, closed-form or both")
        del args[k : k + 2]
        if routes == ["both"]:
            routes = ["recursive", "closed-form"]
        if any(r not in ROUTES for r in routes):
            sys.exit("error: --route needs recursive, closed-form or both")
    if len(args) != 1 or args[0].startswith("-"):
        sys.exit("usage: write_nlink.py OUT_DIR [--max N | --ns N1,N2,...] [--route recursive|closed-form|both]")
    out_dir = args[0]
    if os.path.abspath(out_dir) == os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "specs")):
        sys.exit("error: model-spec/specs/ holds the shipped robots; write the family elsewhere")
    os.makedirs(out_dir, exist_ok=True)
    ns = list(range(1, max_n + 1))
    if ns_arg is not None:
        ns = ns_arg
    for n in ns:
        for route in routes:
            path = os.path.join(out_dir, f"nlink_{n}{ROUTES[route]}.toml")
            tmp = path + ".tmp"
            with open(tmp, "w", encoding="utf-8") as f:
                f.write(spec(n, route))
            os.replace(tmp, path)
            print(f"wrote {path}")


if __name__ == "__main__":
    main(sys.argv)
