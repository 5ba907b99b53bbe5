"""boxfish from Python: the generated models of swimming robots, their gaits
simulated and swept exactly as the ``boxfish`` command line runs them, and
the raw equations of motion ``M(q, u) qdd = rhs(q, qd, u, ud, udd)`` as
numpy arrays.

    >>> import boxfish
    >>> samples, summary = boxfish.simulate("forward")          # boxfish simulate forward
    >>> summary["metrics"]["mean_forward_speed"]                # m/s, last 5 s
    >>> rows = boxfish.sweep("forward", grid={"f": "0.5:3:0.5"})  # boxfish sweep ...
    >>> M = boxfish.mass_matrix([0.0] * 6, u=[0.1, -0.1, 0.2])  # 6 x 6 numpy array

Errors raise ``ScenarioError`` (a ``ValueError``: bad input, the CLI's exit
status 2) or ``SimulationError`` (a ``RuntimeError``: the run failed
numerically, exit status 1) with the CLI's messages. Presets do not exist
yet: every ``preset=`` argument must be ``None``.
"""

from ._boxfish import (
    Model,
    ScenarioError,
    SimulationError,
    __version__,
    equations_of_motion,
    mass_matrix,
    model_info,
    models,
    rhs,
    scenarios,
    simulate,
    sweep,
    verify,
)

__all__ = [
    "Model",
    "ScenarioError",
    "SimulationError",
    "__version__",
    "equations_of_motion",
    "mass_matrix",
    "model_info",
    "models",
    "rhs",
    "scenarios",
    "simulate",
    "sweep",
    "verify",
]
