# Types of the public API for type checkers (damperctl/__init__.py resolves these names lazily;
# nothing here runs, and the package's import graph, which stamps the generated gains, never sees it).
from typing import Any

from .api import (
    FrequencyResponse as FrequencyResponse,
    LogRun as LogRun,
    RoadResponse as RoadResponse,
    Sigma as Sigma,
    SimResult as SimResult,
    bode as bode,
    build_controller as build_controller,
    comfort_bound as comfort_bound,
    design as design,
    export_fmu as export_fmu,
    linear_metrics as linear_metrics,
    load_car as load_car,
    margins as margins,
    project_root as project_root,
    read_log as read_log,
    read_metrics as read_metrics,
    road_response as road_response,
    robustness as robustness,
    run_scenario as run_scenario,
    sigma as sigma,
    simulate as simulate,
    sweep as sweep,
    try_controller as try_controller,
    try_design as try_design,
)
from .config.errors import ConfigError as ConfigError, DamperctlError as DamperctlError
from .workflow import Verdict as Verdict

__version__: str
__all__: list[str]

def __getattr__(name: str) -> Any: ...
