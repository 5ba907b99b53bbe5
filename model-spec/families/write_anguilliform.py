#!/usr/bin/env python3
"""Write the anguilliform (eel) robot spec, model-spec/specs/anguilliform.toml.

    python3 model-spec/families/write_anguilliform.py [OUT.toml]

Every number of the spec is computed here from the few dimensions below,
so that a change of geometry (or of the number of links) keeps the masses,
inertias and areas consistent. Standard library only. The header of the
written spec says where each number comes from.
"""

import math
import os
import sys

RHO = 1000.0  # kg/m^3, fresh water [choice]

# Cross-section of the head and of every body element: an ellipse of full
# width W (y) and full height H (z), AmphiBot II-like (see the header).
W = 0.055  # m
H = 0.033  # m
HEAD_LENGTH = 0.100  # m [choice]
ELEMENT_LENGTH = 0.070  # m, AmphiBot II-like
ELEMENTS = 8  # body elements behind the head, AmphiBot II-like
# Caudal link: a thin rectangular plate [choice].
FIN_CHORD = 0.080  # m
FIN_HEIGHT = 0.050  # m
FIN_THICK = 0.004  # m

N = ELEMENTS + 1  # yaw joints: one before each element and one before the fin


def num(x):
    """A TOML number with 5 significant digits."""
    return repr(float(f"{x:.5g}"))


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


def cylinder(e):
    """Mass and central principal inertias (x, y, z) of a solid elliptic
    cylinder of length e along x and the section W x H, neutrally buoyant."""
    m = RHO * math.pi / 4 * W * H * e
    return m, (
        m * (W**2 + H**2) / 16,
        m * (e**2 / 12 + H**2 / 16),
        m * (e**2 / 12 + W**2 / 16),
    )


def plate():
    """Mass and central principal inertias of the rectangular fin plate:
    chord along x, height along z, thickness along y."""
    L, h, t = FIN_CHORD, FIN_HEIGHT, FIN_THICK
    m = RHO * L * h * t
    return m, (m * (h**2 + t**2) / 12, m * (L**2 + h**2) / 12, m * (L**2 + t**2) / 12)


def check_triangle(name, I):
    for a, b, c in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        assert I[a] <= I[b] + I[c], f"{name}: inertia {I[a]} > {I[b]} + {I[c]}"


def main(argv):
    out_path = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "specs", "anguilliform.toml")
    m_h, I_h = cylinder(HEAD_LENGTH)
    m_e, I_e = cylinder(ELEMENT_LENGTH)
    m_f, I_f = plate()
    check_triangle("head", I_h)
    check_triangle("element", I_e)
    check_triangle("fin", I_f)
    length = HEAD_LENGTH + ELEMENTS * ELEMENT_LENGTH + FIN_CHORD
    total = m_h + ELEMENTS * m_e + m_f
    section = math.pi / 4 * W * H  # m^2
    w_mm, h_mm = W * 1000, H * 1000
    e_mm, hl_mm = ELEMENT_LENGTH * 1000, HEAD_LENGTH * 1000
    L_mm, fh_mm, t_mm = FIN_CHORD * 1000, FIN_HEIGHT * 1000, FIN_THICK * 1000

    o = []
    o.append(HEADER.format(
        n=N, bodies=N + 1, elements=ELEMENTS, length_mm=length * 1000, total=total,
        hl=hl_mm, e=e_mm, w=w_mm, h=h_mm, L=L_mm, fh=fh_mm, t=t_mm,
        m_h=m_h, m_e=m_e, m_f=m_f,
    ))
    for i in range(1, N + 1):
        parent = "the head" if i == 1 else f"link {i - 1}"
        what = "caudal fin" if i == N else f"body element {i}"
        o.append(
            "\n[[input]]\n"
            f'name = "theta_{i}"\n'
            'unit = "rad"\n'
            f'doc = "joint {i} angle: link {i} ({what}) relative to {parent}"\n'
        )
    o.append("\n# ---------------------------------------------------------------- parameters\n\n")
    P = []
    el = f"[choice: water displaced by a {e_mm:.0f} mm elliptic cylinder of the {w_mm:.0f} x {h_mm:.0f} mm AmphiBot II-like section, neutral buoyancy]"
    P.append(parameter("m_h", m_h, "kg",
        f"head mass [choice: water displaced by the {hl_mm:.0f} mm head, an elliptic cylinder of the {w_mm:.0f} x {h_mm:.0f} mm section, neutral buoyancy]"))
    P.append(parameter("I_hx", I_h[0] / 1e-5, "1e-5 kg m^2", "head roll inertia [choice: elliptic cylinder, m_h (w^2 + h^2)/16]"))
    P.append(parameter("I_hy", I_h[1] / 1e-5, "1e-5 kg m^2", f"head pitch inertia [choice: elliptic cylinder, m_h (e_h^2/12 + h^2/16), e_h = {hl_mm:.0f} mm]"))
    P.append(parameter("I_hz", I_h[2] / 1e-5, "1e-5 kg m^2", "head yaw inertia [choice: elliptic cylinder, m_h (e_h^2/12 + w^2/16)]"))
    for i in range(1, ELEMENTS + 1):
        P.append(parameter(f"m_{i}", m_e, "kg", f"body element {i} mass {el}"))
        P.append(parameter(f"I_{i}x", I_e[0] / 1e-5, "1e-5 kg m^2", f"element {i} inertia about its x axis [choice: elliptic cylinder, m (w^2 + h^2)/16]"))
        P.append(parameter(f"I_{i}y", I_e[1] / 1e-5, "1e-5 kg m^2", f"element {i} inertia about its y axis [choice: elliptic cylinder, m (e^2/12 + h^2/16)]"))
        P.append(parameter(f"I_{i}z", I_e[2] / 1e-5, "1e-5 kg m^2", f"element {i} inertia about its z axis [choice: elliptic cylinder, m (e^2/12 + w^2/16)]"))
    P.append(parameter(f"m_{N}", m_f, "kg",
        f"caudal fin mass [choice: water displaced by the {L_mm:.0f} x {fh_mm:.0f} mm plate, {t_mm:.0f} mm thick, neutral buoyancy]"))
    P.append(parameter(f"I_{N}x", I_f[0] / 1e-5, "1e-5 kg m^2", "caudal fin inertia about its x axis (chord) [choice: rectangular plate, m (H^2 + t^2)/12]"))
    P.append(parameter(f"I_{N}y", I_f[1] / 1e-5, "1e-5 kg m^2", "caudal fin inertia about its y axis (plate normal) [choice: rectangular plate, m (L^2 + H^2)/12]"))
    P.append(parameter(f"I_{N}z", I_f[2] / 1e-5, "1e-5 kg m^2", "caudal fin inertia about its z axis (joint axis) [choice: rectangular plate, m (L^2 + t^2)/12]"))
    for i in range(1, ELEMENTS + 1):
        P.append(parameter(f"S_{i}", ELEMENT_LENGTH * H * 1e6, "mm^2",
            f"element {i} plate area [choice: side silhouette, {e_mm:.0f} mm x {h_mm:.0f} mm]"))
    P.append(parameter(f"S_{N}", FIN_CHORD * FIN_HEIGHT * 1e6, "mm^2",
        f"caudal fin plate area [choice: the {L_mm:.0f} x {fh_mm:.0f} mm rectangle]"))
    P.append(parameter("S_xy", section * 1e6, "mm^2", f"head frontal area, y-z plane [choice: the section's ellipse, pi w h/4]"))
    P.append(parameter("S_xz", HEAD_LENGTH * H * 1e6, "mm^2", f"head side area, x-z plane [choice: rectangle e_h h, {hl_mm:.0f} mm x {h_mm:.0f} mm]"))
    P.append(parameter("S_z", HEAD_LENGTH * W * 1e6, "mm^2", f"head area seen by heave motion, x-y plane [choice: rectangle e_h w, {hl_mm:.0f} mm x {w_mm:.0f} mm]"))
    P.append(parameter("rho", RHO, "kg/m^3", "water density [choice: fresh water]; 0 switches every fluid force off"))
    P.append(parameter("C_Lmax", 1.2, "1",
        "maximum lift coefficient of a link plate, reached at 45 deg [choice: low-aspect-ratio flat plate near stall, as carangiform.toml]"))
    P.append(parameter("C_Dmax", 0.6, "1",
        "half the drag coefficient of a link plate broadside [choice: normal plate drag about 1.2, Hoerner, as carangiform.toml]"))
    for i in range(1, ELEMENTS + 1):
        P.append(parameter(f"beta_{i}", 1.0, "1",
            f"flexibility regulator of element {i} [choice: 1, a rigid hull segment whose beating is not slowed]"))
    P.append(parameter(f"beta_{N}", 0.6, "1",
        "flexibility regulator of the caudal fin [choice: a flexible (on AmphiBot II, passive) fin, the boxfish tail's value]"))
    # Whole-body axial drag on the head: see the C_Dxy doc.
    wet = ramanujan(W / 2, H / 2) * (HEAD_LENGTH + ELEMENTS * ELEMENT_LENGTH)
    P.append(parameter("C_Dxy", 0.5, "1",
        f"surge drag coefficient on S_xy, for the whole robot [choice: the link plate law has no drag along a plate, so this carries the skin friction of the {wet:.3f} m^2 wetted body, Cf 0.003-0.007 at Re about 1e5 (Cf S_wet/S_xy = 0.2-0.5), plus the rounded nose's pressure drag]"))
    P.append(parameter("C_Dxz", 0.7, "1",
        f"head drag coefficient for sway, on S_xz [choice: short elliptic cylinder in cross-flow meeting the section's long axis ({w_mm:.0f} mm along the flow, {h_mm:.0f} mm across), Hoerner's 2-D value about 0.6-0.8]"))
    P.append(parameter("C_Dz", 1.1, "1",
        "head drag coefficient for heave, on S_z [choice: the same short cylinder meeting its flat side; 2-D about 1.6, cut for its aspect ratio of 3]"))
    P.append(parameter("c", -HEAD_LENGTH / 2, "m", "joint 1 position along the head's x axis [choice: the rear end of the head, -e_h/2]", "[-inf, 0]"))
    for i in range(1, ELEMENTS + 1):
        P.append(parameter(f"e_{i}", ELEMENT_LENGTH, "m", f"element {i} length, joint {i} to joint {i + 1} [choice: AmphiBot II-like element length]"))
    for i in range(1, ELEMENTS + 1):
        P.append(parameter(f"l_{i}", ELEMENT_LENGTH / 2, "m",
            f"element {i} C.P. (= C.M.) behind joint {i} [choice: centre of the cylinder and of its silhouette, e_{i}/2]"))
    P.append(parameter(f"l_{N}", FIN_CHORD / 2, "m", f"caudal fin C.P. (= C.M.) behind joint {N} [choice: centroid of the rectangle, half its chord]"))
    o.append("\n".join(P))

    o.append(FRAMES_INTRO)
    o.append(
        "\n[[frame]]\n"
        'name = "head"\n'
        'parent = "earth"\n'
        'offset = ["X", "Y", "Z"]\n'
        'rotations = [["z", "psi"], ["y", "theta"], ["x", "phi"]]\n'
        'doc = "head frame at its C.M.: x forward, y starboard, z down"\n'
    )
    for i in range(1, N + 1):
        parent, offset = ("head", "c") if i == 1 else (f"link{i - 1}", f"-e_{i - 1}")
        pname = "the head's" if i == 1 else f"link {i - 1}'s"
        where = "at the head's rear end" if i == 1 else f"at link {i - 1}'s rear end"
        what = "caudal fin" if i == N else f"body element {i}"
        o.append(
            "\n[[frame]]\n"
            f'name = "link{i}"\n'
            f'parent = "{parent}"\n'
            f'offset = ["{offset}", "0", "0"]\n'
            f'rotations = [["z", "theta_{i}"]]\n'
            f'doc = "link {i} ({what}), yawing about {pname} vertical axis {where}"\n'
        )
    o.append(BODIES_INTRO)
    o.append(
        "\n[[body]]\n"
        'name = "head"\n'
        'frame = "head"\n'
        'mass = "m_h"\n'
        'inertia = ["I_hx", "I_hy", "I_hz"]\n'
        'center_of_mass = ["0", "0", "0"]\n'
        "# The head's elliptic cylinder: length -2 c (joint 1 is its rear end), width\n"
        "# and height from its top and side rectangles S_z = e_h w, S_xz = e_h h.\n"
        'shape = { kind = "cylinder", axis = "x", size = ["-2*c", "S_z/(-2*c)", "S_xz/(-2*c)"] }\n'
    )
    for i in range(1, N + 1):
        if i < N:
            # An element: its elliptic cylinder from its joint to the next.
            shape = (
                f"# Joint {i} to joint {i + 1}: length e_{i}, height from the silhouette S_{i} = e_{i} h,\n"
                f"# width from the water it displaces, m_{i} = rho pi/4 w h e_{i}.\n"
                f'shape = {{ kind = "cylinder", axis = "x", size = ["e_{i}", "4*m_{i}/(pi*rho*S_{i})", "S_{i}/e_{i}"], '
                f'center = ["-e_{i}/2", "0", "0"] }}\n'
            )
        else:
            shape = (
                f"# The fin plate back from joint {i}: chord 2 l_{i} (its C.M. is mid-chord), height\n"
                f"# S_{i}/chord, thickness from the water it displaces, m_{i}/(rho S_{i}).\n"
                f'shape = {{ kind = "plate", size = ["2*l_{i}", "m_{i}/(rho*S_{i})", "S_{i}/(2*l_{i})"], '
                f'center = ["-l_{i}", "0", "0"] }}\n'
            )
        o.append(
            "\n[[body]]\n"
            f'name = "link{i}"\n'
            f'frame = "link{i}"\n'
            f'mass = "m_{i}"\n'
            f'inertia = ["I_{i}x", "I_{i}y", "I_{i}z"]\n'
            f'center_of_mass = ["-l_{i}", "0", "0"]\n' + shape
        )
    o.append(LAWS)
    for i in range(1, N + 1):
        o.append(
            "\n[[force]]\n"
            f'name = "link{i}"\n'
            f'frame = "link{i}"\n'
            f'point = ["-l_{i}", "0", "0"]\n'
            'law = "fin_law"\n'
            f'arguments = {{ axis_x = "0", axis_y = "0", axis_z = "1", area = "S_{i}", beta = "beta_{i}", l = "l_{i}" }}\n'
        )
    o.append(
        "\n[[force]]\n"
        'name = "head"\n'
        'frame = "head"\n'
        'point = ["0", "0", "0"]\n'
        'law = "body-drag"\n'
    )
    tmp = out_path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write("".join(o))
    os.replace(tmp, out_path)
    print(f"wrote {out_path}: {N} joints, {N + 1} bodies, length {length * 1000:.0f} mm, mass {total:.4f} kg")
    print(f"  head {m_h:.5f} kg, element {m_e:.5f} kg, fin {m_f:.5f} kg; wetted area {wet:.4f} m^2")


def ramanujan(a, b):
    """Perimeter of an ellipse of semi-axes a, b (Ramanujan's first formula)."""
    return math.pi * (3 * (a + b) - math.sqrt((3 * a + b) * (a + 3 * b)))


HEADER = """\
# An anguilliform (eel / lamprey-like) swimming robot: a head and a chain of
# {n} yawing links in series, {elements} body elements and a caudal fin, every
# link carrying a quasi-steady plate force law.
#
# Written by model-spec/families/write_anguilliform.py (rerun it rather than
# edit the numbers by hand: masses, inertias and areas follow from the few
# dimensions at its top).
#
# Where the numbers come from
# ---------------------------
# The robot is modelled on AmphiBot II, the amphibious snake robot of
# Crespi and Ijspeert (EPFL): A. Crespi, A. J. Ijspeert, "AmphiBot II: an
# amphibious snake robot that crawls and swims using a central pattern
# generator", CLAWAR 2006, and "Online optimization of swimming and crawling
# in an amphibious snake robot", IEEE Trans. Robotics 24(1), 2008: a head
# element followed by {elements} identical, watertight, single-axis (yaw)
# elements and a passive caudal fin, swimming by a travelling wave from a
# CPG. The element size used here, {e:.0f} mm long with a {w:.0f} mm wide by
# {h:.0f} mm tall section, is the size we recall for those elements; it could
# not be checked against the papers while this spec was written (no copy of
# their hardware section was at hand), so every number below is marked
# [choice] with its reason, and the element size is "AmphiBot II-like":
# check it against Crespi and Ijspeert (2008), section II, before citing it
# as theirs. Nothing else (masses, the head, the fin, the coefficients) is
# taken from a paper:
#
# - Overall length {length_mm:.0f} mm = head {hl:.0f} mm + {elements} elements of {e:.0f} mm
#   + caudal fin chord {L:.0f} mm; total mass {total:.4f} kg; {bodies} bodies.
# - Shapes: the head and every element are solid elliptic cylinders of the
#   {w:.0f} x {h:.0f} mm section (length e, width w, height h); the caudal fin
#   is a rectangular plate of chord {L:.0f} mm, height {fh:.0f} mm and thickness
#   {t:.0f} mm. Each mass is the water its shape displaces (rho = 1000 kg/m^3):
#   head {m_h:.4f} kg, each element {m_e:.4f} kg, fin {m_f:.4f} kg. Every part
#   is therefore neutrally buoyant with its centre of buoyancy at its centre
#   of mass, and the potential is constant, as for the boxfish and the
#   carangiform robot. (AmphiBot II itself floats at the surface; a
#   submerged, trimmed robot is our choice.)
# - Inertias are the central principal inertias of those uniform shapes:
#     elliptic cyl.   I_x = m(w^2+h^2)/16, I_y = m(e^2/12+h^2/16), I_z = m(e^2/12+w^2/16)
#     plate (x-z)     I_x = m(H^2+t^2)/12, I_y = m(L^2+H^2)/12,    I_z = m(L^2+t^2)/12
#   (plate chord L along x, height H along z, thickness t along y), all of
#   which satisfy the triangle inequalities.
# - Areas: a link's plate area is its side silhouette (e h for an element,
#   L H for the fin) and its centre of pressure the silhouette's centroid,
#   taken equal to its centre of mass (mid-length). The head's frontal area
#   is the section's ellipse, pi w h/4; its side and top areas the
#   rectangles e_h h and e_h w.
# - Coefficients: the flat-plate values of carangiform.toml (Hoerner;
#   low-aspect-ratio plates); the head's drag coefficients, see each. As the
#   plate law has no drag along a plate, the whole robot's axial drag (skin
#   friction of the long body) is put on the head's surge coefficient C_Dxy.
# - Joints: every joint is a prescribed input, the fin's too (AmphiBot II's
#   fin is passive; its bending is stood for by the fin's flexibility
#   regulator beta_{n} = 0.6).
#
# Units: each parameter carries its unit; the generator converts to SI.
# Expressions use Symbolica's syntax (+ - * / ^, functions f(x, y)).

[model]
name = "anguilliform"
doc = "Anguilliform (eel-like) robot after AmphiBot II: head, {elements} yawing body elements and a caudal fin in series, each link a quasi-steady plate."
body_length = "{length_mm:.0f} mm"  # head, elements and the fin's chord

# Generalized coordinates q, in this order: the head is a floating base.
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

# Prescribed joint inputs u: each joint turns its link about the parent's z
# axis (the parent is the head for link 1, the previous link otherwise), so
# theta_2 .. theta_{n} are relative angles.
"""

FRAMES_INTRO = """

# -------------------------------------------------------------------- frames
# Each frame: parent, offset of its origin in the parent's coordinates, and
# elementary rotations applied left to right (R = R1 * R2 * ...), so that a
# frame's rotation maps its own coordinates to its parent's. A link frame's
# origin is its joint; at zero joint angles every frame is parallel to the
# head's, and the links trail the head along -x.
"""

BODIES_INTRO = """
# -------------------------------------------------------------------- bodies
# Diagonal central inertia in the body's own frame axes.
"""

LAWS = """
# Kinetic energy of every body, minus the potential. Every part is
# neutrally buoyant with C.M. = C.B. [choice]: the potential is constant.
[lagrangian]
rule = "kinetic-energy-of-bodies"
potential = "0"

# ---------------------------------------------------------------- force laws
# The laws of carangiform.toml, unchanged: v_* the point's velocity relative
# to still water, vj_* its part due to the frame's own joint rate, vp_* the
# parent frame origin's velocity, all in the application frame. For a link,
# vj is the part due to its own joint only: beta slows a link's own beating,
# not the motion its proximal joints give it.

[selector.fin_law]
options = ["quasi-steady"]
doc = "link plate force law, chosen at run time (one option so far)"

[[force_law]]
name = "quasi-steady"
doc = "docs/model.md 3a: quasi-steady flat plate in the flow seen by the link, four-quadrant AoA (as in carangiform.toml)"
arguments = ["axis_x", "axis_y", "axis_z", "area", "beta", "l"]
observed = ["alpha", "speed"]
definitions = [
  # the link's own beating is slowed by the flexibility regulator
  "u_x = v_x - (1 - beta)*vj_x",
  "u_y = v_y - (1 - beta)*vj_y",
  "u_z = v_z - (1 - beta)*vj_z",
  # water seen by the link, without its spanwise (joint-axis) part
  "c_a = -(u_x*axis_x + u_y*axis_y + u_z*axis_z)",
  "w_x = -u_x - c_a*axis_x",
  "w_y = -u_y - c_a*axis_y",
  "w_z = -u_z - c_a*axis_z",
  # plate direction p = [-1, 0, 0], in-plane normal n = axis x p = [0, -axis_z, axis_y]
  "flow_p = -w_x",
  "flow_n = -w_y*axis_z + w_z*axis_y",
  "alpha = atan2(-flow_n, flow_p)",
  "speed = sqrt(w_x^2 + w_y^2 + w_z^2)",
  # 0.5 rho S |c|^2 (C_D (1 - cos 2a) c/|c| + C_L sin 2a (c/|c| x axis))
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

# ------------------------------------------------------------ applied forces
# Each link plate sweeps about its z axis: joint axis z, as for the boxfish
# tail. Its name suffixes its outputs (F_link1, alpha_link1, ...).
# `l` is unused by quasi-steady; it is passed so that a law reading it (the
# boxfish's `paper` option) can join the selector without touching the forces.
"""

if __name__ == "__main__":
    main(sys.argv)
