"""boxfish from Python: the generated models of swimming robots, their gaits
simulated and swept exactly as the ``boxfish`` command line runs them, and
the raw equations of motion ``M(q, u) qdd = rhs(q, qd, u, ud, udd)`` as
numpy arrays.

    >>> import boxfish
    >>> samples, summary = boxfish.simulate("forward")          # boxfish simulate forward
    >>> summary["metrics"]["mean_forward_speed"]                # m/s, last 5 s
    >>> rows = boxfish.sweep("forward", grid={"f": "0.5:3:0.5"})  # boxfish sweep ...
    >>> M = boxfish.mass_matrix([0.0] * 6, u=[0.1, -0.1, 0.2])  # 6 x 6 numpy array
    >>> boxfish.view(samples, summary).save("run.html")         # simulate --html run.html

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
    view_html,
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
    "view",
    "Page",
]


class Page(str):
    """A run's browser page (HTML text), as ``boxfish simulate --html`` writes
    it. A notebook shows it inline (in an iframe); ``save(path)`` writes it."""

    def _repr_html_(self):
        import html

        return (
            '<iframe style="width: 100%; height: 1000px; border: 0" srcdoc="'
            + html.escape(self, quote=True)
            + '"></iframe>'
        )

    def save(self, path):
        """Write the page to ``path`` (open it in any browser, offline)."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self)


def view(samples, summary):
    """The browser page of a run: ``samples, summary = boxfish.simulate(...)``,
    then ``boxfish.view(samples, summary)`` (the summary says which robot and
    parameters ran). Returns a ``Page``: HTML text that a notebook displays."""
    return Page(view_html(samples, summary))
