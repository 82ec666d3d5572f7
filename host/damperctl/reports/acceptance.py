"""The acceptance figures of a run: the headline metrics the summary shows for each kind of road,
and the limits they are judged against. The limits live in the files, not here: a scenario file's
``limits:`` list (the shipped scenarios carry the project's acceptance limits) and, for
``damperctl try``, a design file's ``limits:`` beside them.

Every limit is a ratio to a reference case of the same scenario and road (``ref``, normally
``passive``) unless ``ref`` is None (an absolute value in SI units). For per-wheel, per-seat or
per-floor metrics (lists) ``index`` picks one entry; without it the worst entry counts (the largest
ratio, or the largest absolute value). ``value`` is a number, or ``"case:<id>"``: the ratio that
case reaches on the same metric (an ordering such as active <= clipped <= passive).

A ``limits:`` entry: ``{road, metric, op: "<=" | "<", value, cases: [...], index, ref, source}``;
``cases`` empty judges every case but the reference, ``["*"]`` every case; ``ref: null`` makes the
value absolute. The summary (reports.summary), out/summary.json, the top of report.html, the table
at the end of `make run` and the verdict of `damperctl try` all read them.
"""

from __future__ import annotations

from dataclasses import dataclass
from ..models import metric_table as T

# the limits' format and loader live with the scenario files (sil/limits.py: the scenario loader
# checks them at load); re-exported here for the readers of limits
from ..sil.limits import Limit, _comma_cuts, _limit_entry, load_limits  # noqa: F401


@dataclass(frozen=True)
class Figure:
    """A headline metric of a road: ``metric`` of metrics.json, shown as ``label``."""

    metric: str
    label: str
    unit: str  # unit of the absolute value (the ratio has none)
    index: int | None = None  # entry of a list metric (None: the worst)
    ref: str | None = "passive"
    absolute: bool = False  # |value| (final offsets, whose sign does not matter)


_cache: dict = {}


def scenario_limits(scenario: str, scenario_file=None) -> list[Limit]:
    """The limits of a scenario: its file's ``limits:`` (``scenario_file``, else
    scenarios/<scenario>.yaml of the project); none when there is no such file."""
    from pathlib import Path
    from ..config.root import root

    p = Path(scenario_file) if scenario_file else root() / "scenarios" / f"{scenario}.yaml"
    try:
        key = (str(p.resolve()), p.stat().st_mtime_ns)
    except OSError:
        return []
    if key not in _cache:
        _cache[key] = load_limits(p, scenario)
    return _cache[key]


class _ShippedLimits:
    """Every limit of the shipped scenarios/*.yaml, read on first use (a sequence of Limit)."""

    def _all(self) -> list[Limit]:
        from ..config.root import root

        out: list[Limit] = []
        for p in sorted((root() / "scenarios").glob("*.yaml")):
            out += scenario_limits(p.stem, p)
        return out

    def __iter__(self):
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())

    def __getitem__(self, i):
        return self._all()[i]


# the shipped limits live in the scenario files (`limits:`); this is all of them, for reading
LIMITS = _ShippedLimits()


# Headline figures per road: by road id first, then by road type. Seats replace the body where the
# plant has passengers (the comfort output is the seat).
ROAD_FIGURES = {
    "payload_step": [Figure("susp_travel_final", "sag", "m", absolute=True)],
    "accel_bias": [
        Figure("force_final", "bias force", "N", ref=None, absolute=True),
        Figure("susp_travel_final", "bias stroke", "m", ref=None, absolute=True),
    ],
    "iso": [
        Figure("passenger_acc_wk_rms", "seat W_k", "m/s^2"),
        Figure("body_acc_wk_rms", "body W_k", "m/s^2"),
        Figure("susp_travel_rms", "travel", "m"),
        Figure("tyre_load_rms_ratio", "tyre load", "-"),
    ],
    "hump": [
        Figure("passenger_acc_vdv", "seat VDV", "m/s^1.75"),
        Figure("passenger_acc_mtvv", "seat MTVV", "m/s^2"),
        Figure("body_acc_vdv", "body VDV", "m/s^1.75"),
        Figure("body_acc_mtvv", "body MTVV", "m/s^2"),
        Figure("susp_travel_peak", "peak travel", "m"),
    ],
    "sine": [Figure("body_acc_wk_rms", "body W_k", "m/s^2"), Figure("susp_travel_rms", "travel", "m")],
    "earthquake": [
        Figure("peak_disp_m", "peak x3", "m", index=2, ref="passive_off"),
        Figure("peak_abs_acc_mps2", "peak a3", "m/s^2", index=2, ref="passive_on"),
        Figure("peak_drift_m", "peak drift", "m", ref="uncontrolled"),
    ],
}
# figures added to a road's row when the run has them (not metrics of metrics.json)
EXTRA_FIGURES = [
    Figure("frf_check_db", "FRF vs model", "dB", ref=None),
    Figure("log_mb", "log", "MB", ref=None),
    # a semi-active law's share of the bound's W_k improvement (metrics.json "semiactive_bound")
    Figure("sa_bound_pct", "of SA bound", "%", ref=None),
]
MAX_FIGURES = 4  # per row: the table fits 1280 px


def figures_for(road: dict, metrics: dict) -> list[Figure]:
    """The headline figures of a road that a run has (at most MAX_FIGURES, seats before body)."""
    spec = ROAD_FIGURES.get(road.get("id"), ROAD_FIGURES.get(road.get("type"), []))
    out = [f for f in spec if f.metric in metrics]

    def seat_twin(key):
        """The seat metric of the same statistic and weighting as a body metric (metric table)."""
        m = T.BY_KEY.get(key)
        if m is None or m.role != "body_acc":
            return None
        return next(
            (x.key for x in T.TABLE if x.role == "seat_acc" and x.stat == m.stat and x.weighting == m.weighting), None
        )

    if any(T.BY_KEY.get(f.metric) is not None and T.BY_KEY[f.metric].role == "seat_acc" for f in out):
        # with seats, the body figures that have a seat counterpart go
        out = [f for f in out if seat_twin(f.metric) not in metrics]
    return out[:MAX_FIGURES]


def limits_for(scenario: str, road_id: str, metric: str, case: str, scenario_file=None) -> list[Limit]:
    """The limits of a scenario (its file's ``limits:``) that judge ``metric`` of ``case`` on a road."""
    out = []
    for lim in scenario_limits(scenario, scenario_file):
        if lim.road != road_id or lim.metric != metric:
            continue
        if lim.cases and "*" not in lim.cases and case not in lim.cases:
            continue
        if not lim.cases and case == lim.ref:
            continue
        out.append(lim)
    return out


def holds(value: float, op: str, limit: float) -> bool:
    return value <= limit if op == "<=" else value < limit
