"""Type stubs of the native module ``boxfish._boxfish`` (re-exported by ``boxfish``)."""

import os
from typing import Any, Callable, Mapping, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

Value = Union[float, int, str]
"""A ``set`` value: a number, or a string (a law name, or a number as text)."""

ArrayLike = Union[npt.ArrayLike, Sequence[float]]
FloatArray = npt.NDArray[np.float64]

class ScenarioError(ValueError):
    """Bad input, found before anything ran (the CLI's exit status 2): an
    unknown name (with the nearest one as a hint), a value that is not a
    number or out of range, a scenario file's mistake, a preset. The message
    is the one the CLI prints after ``error: ``."""

class SimulationError(RuntimeError):
    """A run failed numerically (the CLI's exit status 1), with the CLI's
    message."""

    t: float
    """Time of the failure, s (NaN for ``Model.accelerations``)."""
    samples: int
    """Number of samples computed up to the failure (0 for ``Model.accelerations``)."""
    partial: dict[str, FloatArray]
    """Those samples, by CSV column (as ``simulate`` returns them)."""

class CoordinateInfo(TypedDict):
    name: str
    unit: str
    rate: str
    acceleration: str

class InputInfo(TypedDict):
    name: str
    unit: str
    rate: str
    acceleration: str
    short: str
    """The name in the gait vocabulary (``T`` for ``theta_T``: ``K_T``, ``f_T``, ...)."""

class ParameterInfo(TypedDict):
    name: str
    unit: str
    doc: str
    """The spec's note, with its ``[choice]`` mark where it has one."""
    default: float

class SelectorInfo(TypedDict):
    name: str
    doc: str
    options: list[str]
    default: str

class ObservedInfo(TypedDict):
    name: str
    doc: str
    len: int

class ColumnInfo(TypedDict):
    name: str
    unit: str
    doc: str

class PresetInfo(TypedDict):
    name: str
    doc: str
    values: dict[str, Union[float, str]]
    """Parameter values (SI) and selector options the preset sets."""

class SettableInfo(TypedDict):
    name: str
    unit: str
    """The unit at the interface (degrees for angles); empty for a word."""
    doc: str
    domain: str
    """The values it accepts, in words (``positive``, ``one of paper, ...``)."""

class ModelInfo(TypedDict):
    name: str
    doc: str
    coordinates: list[CoordinateInfo]
    inputs: list[InputInfo]
    parameters: list[ParameterInfo]
    selectors: list[SelectorInfo]
    observed: list[ObservedInfo]
    columns: list[ColumnInfo]
    """The columns of ``simulate``'s samples, in CSV order."""
    settable: list[str]
    """Every name ``set`` accepts."""
    vocabulary: list[SettableInfo]
    """The same names with their units, meanings and domains."""
    scenarios: list[str]
    presets: list[PresetInfo]
    """Named sets of parameter values and law choices (``--preset``)."""
    body_length: Optional[float]
    """m, for speeds in body lengths per second, where known."""

def models() -> list[str]:
    """The names of every generated model (``boxfish``, ...)."""

def scenarios() -> list[str]:
    """The built-in scenarios every model has (``forward``, ``turning``)."""

def model_info(model: str = "boxfish") -> ModelInfo:
    """Everything about a model that is names, units and notes."""

def simulate(
    scenario: Union[str, os.PathLike[str]] = "forward",
    *,
    model: Optional[str] = None,
    duration: Optional[Value] = None,
    set: Optional[Mapping[str, Value]] = None,
    preset: Optional[str] = None,
    rtol: Optional[Value] = None,
    atol: Optional[Value] = None,
) -> Tuple[dict[str, FloatArray], dict[str, Any]]:
    """Simulate a gait, as ``boxfish simulate SCENARIO [--model M] [--set
    NAME=VALUE]... [--duration S] [--rtol X] [--atol X]`` does.

    ``scenario`` is a built-in (``forward``, ``turning``) or a scenario
    file's path; ``set`` maps names to values, applied in order, in the
    CLI's units (degrees, Hz, SI); ``preset`` names a model preset,
    applied before ``set`` (as ``--preset``).

    Returns ``(samples, summary)``: the CSV's columns as numpy arrays (SI,
    radians), and the ``--summary`` JSON as a dict (``wall_time_s`` is this
    run's integration time). Raises ScenarioError or SimulationError with
    the CLI's messages. The GIL is released during the run (a Ctrl-C takes
    effect when it returns).
    """

class SweepRow(TypedDict, total=False):
    """One run of a sweep: the grid's values by axis name (floats, or
    strings for a law name), then these (None where the CSV is empty)."""

    mean_speed_m_s: Optional[float]
    mean_speed_bl_s: Optional[float]
    yaw_p2p_deg: Optional[float]
    sway_m: Optional[float]
    turning_radius_m: Optional[float]
    aoa_min_deg: Optional[float]
    aoa_max_deg: Optional[float]
    mean_thrust_n: Optional[float]
    steady_from_s: Optional[float]
    mean_power_w: Optional[float]
    """Cycle mean of the power the motors draw (each motor's positive
    ``tau * ud``), W."""
    peak_torque_nm: Optional[float]
    cost_of_transport: Optional[float]
    """Motor energy per metre over the robot's own weight (its bodies'
    mass times g)."""
    status: str
    """``ok`` or ``failed``."""
    error: Optional[str]
    wall_s: float

def sweep(
    scenario: Union[str, os.PathLike[str]] = "forward",
    *,
    grid: Mapping[str, Union[str, Sequence[Value]]],
    model: Optional[str] = None,
    duration: Optional[float] = None,
    set: Optional[Mapping[str, Value]] = None,
    preset: Optional[str] = None,
    jobs: int = 0,
    shard: Optional[Tuple[int, int]] = None,
    progress: Optional[Callable[[int, int], object]] = None,
) -> list[dict[str, Any]]:
    """Run a scenario over a grid, as ``boxfish sweep SCENARIO --grid
    NAME=VALUES... [--set ...] [--duration S] [--jobs N] [--shard I/N]``
    does, without a file; one dict per grid point (see ``SweepRow``), in
    grid order (first axis slowest).

    ``grid`` values: ``"start:stop:step"`` (inclusive), ``"a,b,c"`` or a
    list. ``duration`` defaults to 300 s for a built-in scenario. ``jobs``:
    runs at a time (0: one per core). ``progress(done, total)`` is called
    after each run. The GIL is released; Ctrl-C raises KeyboardInterrupt
    once the runs under way finish.
    """

class VerifyTerm(TypedDict):
    model: str
    term: str
    entries: int
    scale: float
    max_relative_error: float
    worst_sample: int
    worst_entry: str
    passed: bool

class VerifyReport(TypedDict):
    passed: bool
    samples: int
    seed: int
    tolerance: float
    terms: list[VerifyTerm]
    table: str
    """The text ``boxfish verify`` prints."""

def verify(samples: int = 100, seed: int = 1, model: str | None = None) -> VerifyReport:
    """The generated equations against the numeric Euler-Lagrange reference
    at random states, as ``boxfish verify`` does: every model, or only
    ``model``."""

def view_html(samples: dict[str, FloatArray], summary: dict[str, Any]) -> str:
    """The browser page of a run (HTML), as ``boxfish simulate --html``
    writes it, from what ``simulate`` returned; ``boxfish.view`` wraps it."""

class Model:
    """One generated model with its parameter values and force-law choices:
    ``M(q, u) qdd = rhs(q, qd, u, ud, udd)`` at any state.

    ``set`` takes model parameters (SI, by spec name) and selectors
    (``force_law="paper"``) only. q, qd have ``n`` values (the order of
    ``coordinates``), u, ud, udd ``m`` (the order of ``inputs``; zeros when
    omitted); SI units, angles in rad.
    """

    def __init__(self, name: str = "boxfish", set: Optional[Mapping[str, Value]] = None) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def n(self) -> int:
        """Number of generalized coordinates."""
    @property
    def m(self) -> int:
        """Number of prescribed inputs."""
    @property
    def coordinates(self) -> list[str]: ...
    @property
    def inputs(self) -> list[str]: ...
    @property
    def parameters(self) -> dict[str, float]:
        """Current parameter values (SI)."""
    @property
    def selectors(self) -> dict[str, str]:
        """Current option of each selector."""
    @property
    def info(self) -> ModelInfo: ...
    def equations_of_motion(
        self,
        q: ArrayLike,
        qd: Optional[ArrayLike] = None,
        u: Optional[ArrayLike] = None,
        ud: Optional[ArrayLike] = None,
        udd: Optional[ArrayLike] = None,
    ) -> Tuple[FloatArray, FloatArray]:
        """``(M, rhs)`` from one evaluation of the generated code."""
    def kinetic_energy(
        self,
        q: ArrayLike,
        qd: Optional[ArrayLike] = None,
        u: Optional[ArrayLike] = None,
        ud: Optional[ArrayLike] = None,
    ) -> float:
        """The kinetic energy T(q, qd, u, ud) of the bodies and the water they
        carry, J (zeros where omitted)."""
    def mass_matrix(self, q: ArrayLike, u: Optional[ArrayLike] = None) -> FloatArray:
        """M(q, u), n x n, symmetric."""
    def rhs(
        self,
        q: ArrayLike,
        qd: Optional[ArrayLike] = None,
        u: Optional[ArrayLike] = None,
        ud: Optional[ArrayLike] = None,
        udd: Optional[ArrayLike] = None,
    ) -> FloatArray:
        """The right-hand side of ``M qdd = rhs``: forcing terms plus generalized forces."""
    def accelerations(
        self,
        q: ArrayLike,
        qd: Optional[ArrayLike] = None,
        u: Optional[ArrayLike] = None,
        ud: Optional[ArrayLike] = None,
        udd: Optional[ArrayLike] = None,
    ) -> FloatArray:
        """qdd solving ``M qdd = rhs`` as the simulator does (Cholesky);
        raises SimulationError where M is singular."""
    def observe(
        self,
        q: ArrayLike,
        qd: Optional[ArrayLike] = None,
        u: Optional[ArrayLike] = None,
        ud: Optional[ArrayLike] = None,
        udd: Optional[ArrayLike] = None,
    ) -> dict[str, Union[float, FloatArray]]:
        """The observed outputs (forces, angles of attack, Q, ...) by name."""

def equations_of_motion(
    q: ArrayLike,
    qd: Optional[ArrayLike] = None,
    u: Optional[ArrayLike] = None,
    ud: Optional[ArrayLike] = None,
    udd: Optional[ArrayLike] = None,
    *,
    model: str = "boxfish",
    set: Optional[Mapping[str, Value]] = None,
) -> Tuple[FloatArray, FloatArray]:
    """``Model(model, set).equations_of_motion(q, qd, u, ud, udd)``."""

def mass_matrix(
    q: ArrayLike,
    u: Optional[ArrayLike] = None,
    *,
    model: str = "boxfish",
    set: Optional[Mapping[str, Value]] = None,
) -> FloatArray:
    """``Model(model, set).mass_matrix(q, u)``."""

def rhs(
    q: ArrayLike,
    qd: Optional[ArrayLike] = None,
    u: Optional[ArrayLike] = None,
    ud: Optional[ArrayLike] = None,
    udd: Optional[ArrayLike] = None,
    *,
    model: str = "boxfish",
    set: Optional[Mapping[str, Value]] = None,
) -> FloatArray:
    """``Model(model, set).rhs(q, qd, u, ud, udd)``."""
