"""damperctl: H-infinity / LQG / clipped-optimal control of active and MR dampers.

The public API is what ``__all__`` lists (imported lazily: ``import damperctl`` loads nothing
heavy; the first use of a name imports its module). Everything else, ``damperctl.<subpackage>``,
is internal and may change.

Example::

    import damperctl as dc
    d = dc.design("designs/quarter_hinf.yaml")            # synthesize (H-infinity)
    print(d.summary())
    m = dc.linear_metrics(d)                               # ISO class C, 72 km/h, linear model
    print(m["ratio"]["body_acc_wk_rms"])
    s = dc.sigma(d, plot=True)                             # controller singular values, a figure

Cars and designs: :func:`load_car`, :func:`design`. Linear analysis: :func:`bode`,
:func:`sigma`, :func:`road_response`, :func:`margins`, :func:`robustness`,
:func:`linear_metrics`, :func:`comfort_bound`. Simulation: :func:`simulate` (in-process), :func:`run_scenario` and
:func:`try_design` (firmware over LCM). Your own C controller: :func:`build_controller`,
:func:`try_controller`; ours as an FMU: :func:`export_fmu`. Logs and metrics: :func:`read_log`, :func:`read_metrics`.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._version import __version__

# public name -> module that defines it
_PUBLIC = {
    "project_root": "damperctl.api",
    "load_car": "damperctl.api",
    "design": "damperctl.api",
    "bode": "damperctl.api",
    "sigma": "damperctl.api",
    "road_response": "damperctl.api",
    "margins": "damperctl.api",
    "robustness": "damperctl.api",
    "linear_metrics": "damperctl.api",
    "comfort_bound": "damperctl.api",
    "simulate": "damperctl.api",
    "sweep": "damperctl.api",
    "run_scenario": "damperctl.api",
    "try_design": "damperctl.api",
    "build_controller": "damperctl.api",
    "try_controller": "damperctl.api",
    "export_fmu": "damperctl.api",
    "read_log": "damperctl.api",
    "read_metrics": "damperctl.api",
    "FrequencyResponse": "damperctl.api",
    "Sigma": "damperctl.api",
    "RoadResponse": "damperctl.api",
    "SimResult": "damperctl.api",
    "LogRun": "damperctl.api",
    "Verdict": "damperctl.workflow",
    "DamperctlError": "damperctl.config.errors",
    "ConfigError": "damperctl.config.errors",
}
__all__ = [
    "ConfigError",
    "DamperctlError",
    "FrequencyResponse",
    "LogRun",
    "RoadResponse",
    "Sigma",
    "SimResult",
    "Verdict",
    "__version__",
    "bode",
    "build_controller",
    "comfort_bound",
    "design",
    "export_fmu",
    "linear_metrics",
    "load_car",
    "margins",
    "project_root",
    "read_log",
    "read_metrics",
    "road_response",
    "robustness",
    "run_scenario",
    "sigma",
    "simulate",
    "sweep",
    "try_controller",
    "try_design",
]
assert sorted(__all__) == sorted(["__version__", *_PUBLIC])


def __getattr__(name: str) -> Any:
    mod = _PUBLIC.get(name)
    if mod is None:
        raise AttributeError(f"module 'damperctl' has no attribute {name!r}")
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
