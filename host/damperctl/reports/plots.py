"""Plots of a scenario's runs, made to be read at a glance (issue 13), all from the logs:

- random (ISO) roads: the power spectral density (Welch) of the W_k-weighted body and seat
  accelerations, cases overlaid, log-log with units, as the main figure; a few seconds of time
  history beside it;
- humps: a window around the event (from just before the front wheel meets the hump to the decay
  after the last wheel left it);
- earthquakes: small multiples, one axis per floor, at most three cases per axis;
- the frequency response of a scenario (``frequency_response`` key): host model (line) and SIL
  estimate (markers) of one case in one colour, units on both axes.

Every case has one colour across the report (``case_color``); every quantity one unit (UNITS).
Each scenario folder gets figures.json: the figures in reading order, and for a figure that could
not be made the reason (the report says it instead of leaving a hole)."""

from __future__ import annotations

import json
import zlib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

from ..config.progress import Progress  # noqa: E402
from ..config.root import root  # noqa: E402
from ..models import roles as R  # noqa: E402
from ..models.comfort import wk_filter  # noqa: E402
from ..sil import lcmio  # noqa: E402
from ..sil.metrics import log_arrays  # noqa: E402
from ..sil.scenario import EVENT_SPECS, load_scenario  # noqa: E402

# one colour per case id, across every figure of the report
CASE_COLORS = {
    "passive": "#555555",
    "hinf": "#1f77b4",
    "clipped": "#ff7f0e",
    "active": "#2ca02c",
    "uncontrolled": "#999999",
    "passive_off": "#8c564b",
    "passive_on": "#9467bd",
    "clipped_optimal": "#ff7f0e",
    "ideal_active": "#2ca02c",
    "active_bracing": "#d62728",
}
_SPARE = ["#17becf", "#bcbd22", "#e377c2", "#7f7f7f", "#aec7e8", "#98df8a", "#ff9896", "#c5b0d5"]

# one unit per quantity: (scale from SI, unit label)
UNITS = {
    "acc": (1.0, "m/s²"),
    "ang_acc": (1.0, "rad/s²"),
    "disp": (1e3, "mm"),
    "force": (1.0, "N"),
    "psd_acc": (1.0, "(m/s²)²/Hz"),
}
MAX_CASES_PER_AXIS = 3
TIME_WINDOW_S = 4.0  # [s] of time history beside a PSD


def case_color(case: str) -> str:
    return CASE_COLORS.get(case) or _SPARE[zlib.crc32(case.encode()) % len(_SPARE)]


# models.roles quantity -> UNITS key (angles are shown in rad)
_QUANTITY_UNITS = {
    "acc": UNITS["acc"],
    "ang_acc": UNITS["ang_acc"],
    "disp": UNITS["disp"],
    "angle": (1.0, "rad"),
    "force": UNITS["force"],
}


def quantity(row):
    """(scale, unit, label) of a truth output by its role tag (a plant-file row or plant.Signal)."""
    q = R.quantity_of_row(row)
    name = R.name_of(row)
    if q is None:
        return 1.0, R.unit_of_row(row), name
    return (*_QUANTITY_UNITS[q], name)


def _row(arr, name):
    return next(o for o in _outputs(arr) if R.name_of(o) == name)


def _outputs(arr):
    return arr.get("outputs") or R.tagged_outputs({"outputs": [{"name": n} for n in arr["z"]]})


def comfort_outputs(arr) -> list:
    """Names of the comfort outputs of an arrays dict (sil.metrics.log_arrays): the seats where the
    plant has passengers (then the body), else the body and its rotations (models.roles)."""
    return [R.name_of(r) for r in R.comfort_rows(_outputs(arr))]


def _save(fig, p):
    fig.savefig(p, dpi=96)
    plt.close(fig)
    return p


def _cases_legend(ax, n):
    if n:
        ax.legend(fontsize=8, loc="best", framealpha=0.8)


def psd_figure(outdir: Path, name: str, arrays: dict, rate_hz: float, title: str, nperseg=4096):
    """W_k-weighted PSD of the comfort outputs (main, left) and TIME_WINDOW_S of their time history
    (right), cases overlaid in their colours."""
    first = next(iter(arrays.values()))
    outs = comfort_outputs(first)
    fig, axes = plt.subplots(
        len(outs), 2, figsize=(12, 3.1 * len(outs) + 0.6), squeeze=False, gridspec_kw={"width_ratios": [2.2, 1]}
    )
    t_end = first["t"][-1] if len(first["t"]) else 0.0
    t0 = max(0.0, min(20.0, t_end - TIME_WINDOW_S))
    for i, o in enumerate(outs):
        ax_f, ax_t = axes[i]
        for case, arr in arrays.items():
            aw = wk_filter(arr["z"][o], rate_hz)
            n = min(nperseg, len(aw))
            f, P = scipy.signal.welch(aw, fs=rate_hz, nperseg=n)
            k = (f >= 0.3) & (f <= 80.0)
            ax_f.loglog(f[k], P[k], color=case_color(case), lw=1.2, label=case)
            sel = (arr["t"] >= t0) & (arr["t"] <= t0 + TIME_WINDOW_S)
            ax_t.plot(arr["t"][sel], aw[sel], color=case_color(case), lw=0.8, label=case)
        unit = quantity(_row(first, o))[1]
        ax_f.set_ylabel(f"PSD of W_k {o}\n[({unit})²/Hz]")
        ax_f.grid(True, which="both", alpha=0.3)
        ax_t.set_ylabel(f"W_k {o} [{unit}]")
        ax_t.grid(alpha=0.3)
        _cases_legend(ax_f, len(arrays))
    axes[-1, 0].set_xlabel("frequency [Hz]")
    axes[-1, 1].set_xlabel("time [s]")
    axes[0, 0].set_title(f"{title}: power spectral density (Welch), W_k-weighted")
    axes[0, 1].set_title(f"{TIME_WINDOW_S:g} s of the time history")
    fig.tight_layout()
    return _save(fig, outdir / f"psd_{name}.png")


def hump_window(road: dict, plant_file: dict | None):
    """(t0, t1) [s] around a hump: 0.2 s before the front wheel meets it to 1.5 s after the last
    wheel left it (the body mode has decayed)."""
    v = road.get("speed_kmh", 72.0) / 3.6
    offsets = [r.get("offset_m", 0.0) for r in (plant_file or {}).get("road_inputs", [])] or [0.0]
    start = road.get("start_s", 0.0)
    t_last = start + (max(offsets) + road.get("length_m", 0.0)) / v
    return max(0.0, start - 0.2), min(road.get("duration_s", t_last + 1.5), t_last + 1.5)


EVENT_BEFORE_S = 0.5  # [s] shown before a scenario event (payload step, accelerometer bias step)
EVENT_AFTER_S = 6.0  # [s] shown after it: over 3 x quarter_hinf's slowest closed-loop time constant (1.78 s)


def event_time(road: dict | None) -> float | None:
    """The time [s] of the road's first scenario event (sil.scenario.EVENT_SPECS: payload,
    accel_bias, each with its ``t0_s``), None when the road has none."""
    times = [
        float(road[k]["t0_s"])
        for k in EVENT_SPECS
        if isinstance((road or {}).get(k), dict) and isinstance(road[k].get("t0_s"), (int, float))
    ]
    return min(times) if times else None


def event_window(road: dict | None, t_end: float | None = None):
    """(t0, t1) [s] around the road's scenario event: EVENT_BEFORE_S before it to EVENT_AFTER_S
    after it, inside the run (``duration_s``, else ``t_end``); None when the road has no event."""
    te = event_time(road)
    if te is None:
        return None
    end = (road or {}).get("duration_s", t_end)
    t1 = te + EVENT_AFTER_S if end is None else min(float(end), te + EVENT_AFTER_S)
    return max(0.0, te - EVENT_BEFORE_S), t1


def event_figure(outdir: Path, name: str, arrays: dict, title: str, window=None):
    """Time histories in a window (the whole run without one): comfort outputs, suspension
    travel, tyre load, device force; cases overlaid in their colours (one axis per signal; the
    x-axis is the window)."""
    first = next(iter(arrays.values()))
    outs = _outputs(first)
    sigs = comfort_outputs(first) + R.names_with_role(outs, "susp_travel") + R.names_with_role(outs, "tyre_load")
    has_force = first["force"].size and np.any([np.any(a["force"]) for a in arrays.values()])
    n_ax = len(sigs) + (1 if has_force else 0)
    fig, axes = plt.subplots(n_ax, 1, figsize=(10, 1.9 * n_ax + 0.7), sharex=True, squeeze=False)
    axes = axes[:, 0]
    for case, arr in arrays.items():
        t = arr["t"]
        sel = (t >= window[0]) & (t <= window[1]) if window else slice(None)
        for ax, s in zip(axes, sigs):
            sc, unit, _ = quantity(_row(arr, s))
            ax.plot(t[sel], sc * arr["z"][s][sel], color=case_color(case), lw=0.9, label=case)
            ax.set_ylabel(f"{s}\n[{unit}]", fontsize=8)
        if has_force:
            for j in range(arr["force"].shape[1]):
                axes[-1].plot(
                    t[sel],
                    arr["force"][sel, j],
                    color=case_color(case),
                    lw=0.9,
                    ls=["-", "--", ":", "-."][j % 4],
                    label=case if j == 0 else None,
                )
            axes[-1].set_ylabel("device force\n[N]", fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3)
    if window:
        axes[-1].set_xlim(window)  # shared x: every axis shows the window
    _cases_legend(axes[0], len(arrays))
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(title)
    fig.tight_layout()
    return _save(fig, outdir / f"time_{name}.png")


FLOOR_ROLES = {"disp": "floor_disp", "abs_acc": "floor_abs_acc"}


def floors_figure(outdir: Path, name: str, arrays: dict, kind: str, title: str):
    """Small multiples: one row per floor, one column per group of at most three cases (shared y
    per floor), for kind 'disp' (floor displacement, role floor_disp) or 'abs_acc' (absolute
    acceleration, role floor_abs_acc); floors in the plant's output order, top floor first."""
    cases = list(arrays)
    groups = [cases[i : i + MAX_CASES_PER_AXIS] for i in range(0, len(cases), MAX_CASES_PER_AXIS)]
    rows = R.with_role(_outputs(next(iter(arrays.values()))), FLOOR_ROLES[kind])
    floors = [(R.location_of(r) or R.name_of(r), R.name_of(r)) for r in rows]
    fig, axes = plt.subplots(
        len(floors),
        len(groups),
        figsize=(5.6 * len(groups), 2.1 * len(floors) + 0.8),
        sharex=True,
        sharey="row",
        squeeze=False,
    )
    sc, unit = UNITS["disp" if kind == "disp" else "acc"]
    what = "displacement" if kind == "disp" else "absolute acceleration"
    for j, g in enumerate(groups):
        for i, (fl, out) in enumerate(reversed(floors)):  # top floor first, as in the building
            ax = axes[i, j]
            for case in g:
                arr = arrays[case]
                ax.plot(arr["t"], sc * arr["z"][out], color=case_color(case), lw=0.7, label=case)
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_ylabel(f"floor {fl} {what.split()[0]}\n[{unit}]", fontsize=8)
        axes[0, j].legend(fontsize=8, loc="upper right")
        axes[-1, j].set_xlabel("time [s]")
    fig.suptitle(f"{title}: floor {what}")
    fig.tight_layout()
    return _save(fig, outdir / f"floors_{kind}_{name}.png")


def time_histories(outdir, road_id, arrays, title, road=None, plant_file=None, rate_hz=None):
    """The figure of one road (cases overlaid), chosen by the road's type; ``damperctl report``
    and the scenario plots use it. Returns the PNG path."""
    first = next(iter(arrays.values()))
    kind = (road or {}).get("type")
    if kind is None:
        kind = "earthquake" if first.get("kind") == "building" else "other"
    if kind == "earthquake":
        return floors_figure(outdir, road_id, arrays, "disp", title)
    if kind == "iso" and rate_hz and len(first["t"]) >= 2048:
        return psd_figure(outdir, road_id, arrays, rate_hz, title)
    t_end = float(first["t"][-1]) if len(first["t"]) else None
    window = hump_window(road, plant_file) if kind == "hump" else event_window(road, t_end)
    if window is None and len(first["t"]):
        t_end = first["t"][-1]
        window = (max(0.0, t_end - 5.0), t_end) if t_end > 5.0 else None
    return event_figure(outdir, road_id, arrays, title, window)


TRACK_STYLES = (("-", "o"), ("--", "s"), (":", "^"))  # (model line, SIL marker) per road track


def frequency_response(
    outdir, title, model_curves, sil_curves, output, f_lo=0.3, f_hi=30.0, unit="SI", tracks=("road",)
):
    """Host model (line) and SIL estimate (markers) per case, one colour per case; per road track
    (reports.frf: the response to each track's lead road, ``tracks`` their names) one line style
    and marker. ``model_curves`` / ``sil_curves``: {case: (f [Hz], H (n_tracks, n_f))}."""
    fig, ax = plt.subplots(figsize=(9, 4.8))
    multi = len(tracks) > 1

    def lab(case, t, what):
        return f"{case}{f' ({tracks[t]} track)' if multi else ''}: {what}"

    for label, (f, H) in model_curves.items():
        for t, h in enumerate(np.atleast_2d(H)):
            ls = TRACK_STYLES[t % len(TRACK_STYLES)][0]
            ax.loglog(f, np.abs(h), ls, lw=1.6, color=case_color(label), label=lab(label, t, "host model (line)"))
    for label, (f, H) in sil_curves.items():
        k = (f >= f_lo) & (f <= f_hi)
        for t, h in enumerate(np.atleast_2d(H)):
            mk = TRACK_STYLES[t % len(TRACK_STYLES)][1]
            ax.loglog(
                f[k],
                np.abs(h[k]),
                mk,
                ms=2.5,
                color=case_color(label),
                alpha=0.7,
                label=lab(label, t, "SIL log (markers)"),
            )
    ax.set_xlim(f_lo, f_hi)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"|{output} / road displacement| [({unit})/m]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7 if multi else 8)
    ax.set_title(title)
    fig.tight_layout()
    return _save(fig, outdir / f"frf_{output}.png")


# ---- figures.json: what a scenario folder shows, in order ---------------------------------------


def write_figures(outdir: Path, entries: list):
    """entries: {"png": name, "caption": text} or {"missing": what, "why": reason}."""
    (Path(outdir) / "figures.json").write_text(json.dumps(entries, indent=1) + "\n")


def read_figures(outdir: Path) -> list:
    p = Path(outdir) / "figures.json"
    if not p.exists():
        return [{"missing": "the plots of this scenario", "why": "not made (damperctl run --no-plots?)"}]
    return [e for e in json.loads(p.read_text()) if "missing" in e or (Path(outdir) / e["png"]).exists()]


def result_plots(scenario_path, out_root: Path, result):
    """The plots of a sil.runner.run_scenario result, in out_root/<result scenario>/."""
    scn = load_scenario(scenario_path)
    plant_files = {c["id"]: json.loads(scn.case_plant_file(c).read_text()) for c in scn.cases}
    return scenario_plots(scn, out_root / result["scenario"], plant_files, result["runs"])


CAPTIONS = {
    "iso": "W_k-weighted acceleration: PSD (main) and a few seconds of the time history, cases overlaid",
    "hump": "Around the hump: from just before the front wheel meets it to the decay after the last wheel",
    "earthquake": "Floor displacements, one axis per floor, at most three cases per axis",
}


def scenario_plots(scn, outdir, plant_files, runs):
    # progress steps: read each log, one figure set per road, the frequency response (re-runs the synthesis)
    steps = len(runs) + len({r["road"] for r in runs}) + (1 if scn.frequency_response else 0)
    with Progress(steps, f"plots {scn.name}", unit="steps") as bar:
        return _scenario_plots(scn, outdir, plant_files, runs, bar)


def _scenario_plots(scn, outdir, plant_files, runs, bar):
    arrays, entries = {}, []
    for r in runs:
        arrays.setdefault(r["road"], {})[r["case"]] = log_arrays(
            lcmio.read_log(outdir / r["log"]), plant_files[r["case"]]
        )
        bar.update()
    roads = {r["id"]: r for r in scn.roads}
    for road_id, by_case in arrays.items():
        road = roads[road_id]
        title = f"{scn.name}: {road_id}"
        pf = next(iter(plant_files.values()))
        p = time_histories(outdir, road_id, by_case, title, road=road, plant_file=pf, rate_hz=scn.rate_hz)
        te = event_time(road)
        caption = (
            f"Around the event at t = {te:g} s ({EVENT_BEFORE_S:g} s before to {EVENT_AFTER_S:g} s after), cases overlaid"
            if te is not None and road["type"] != "hump"
            else CAPTIONS.get(road["type"], "time history, cases overlaid")
        )
        entries.append({"png": p.name, "caption": caption})
        if road["type"] == "earthquake":
            p = floors_figure(outdir, road_id, by_case, "abs_acc", title)
            entries.append({"png": p.name, "caption": "Floor absolute accelerations, one axis per floor"})
        bar.update()
    fr = scn.frequency_response
    if fr:
        if fr["road"] not in arrays:
            entries.append({"missing": "frequency response", "why": f"no run on road {fr['road']}"})
        else:
            entries.append(frf_entry(scn, outdir, arrays, fr))
        bar.update()
    write_figures(outdir, entries)
    return entries


def frf_entry(scn, outdir, arrays, fr):
    """The scenario's frequency-response figure: per case the host model's response of
    ``fr["output"]`` to each road track's lead road (reports.frf; a controlled case: the sampled
    loop the firmware runs, with the case's actuator variant) and the multi-input H1 estimate
    from the SIL log on that road."""
    from ..config.params import load_params
    from ..models import build_model
    from ..models.actuators import IDEAL, variants_of
    from ..synthesis.analysis import closed_loop, road_tracks
    from ..synthesis.design import run_design
    from ..synthesis.discrete import discrete_closed_loop
    from .frf import estimate_track_frf, road_track_groups, track_frequency_response

    f = np.geomspace(fr["f_lo"], fr["f_hi"], 400)
    road = next(r for r in scn.roads if r["id"] == fr["road"])
    speed = road["speed_kmh"] / 3.6
    model_curves, sil_curves, unit, names = {}, {}, "SI", ("road",)
    for case in scn.cases:
        if case["controller"] == "passive":
            plant = build_model(load_params(root() / "params" / f"{scn.plant}.yaml"))
            cl = closed_loop(plant, None, [], [fr["output"]])
        else:
            d = run_design(root() / "designs" / f"{case['controller']}.yaml")
            plant, name = d.plant, case.get("actuator") or IDEAL
            act = None if name == IDEAL else variants_of(plant.params)[name]
            cl = discrete_closed_loop(plant, d.Kd, d.measurements, [fr["output"]], d.dt, actuator=act)
        unit = R.unit_of_row(plant.signal(fr["output"]))
        groups = road_track_groups(plant, road_tracks(plant, road.get("track_m")))
        names = tuple(plant.model.roads[g[0]].name for g in groups)
        model_curves[case["id"]] = (f, track_frequency_response(cl, f, plant, groups, speed)[0])
        if case["id"] in arrays[fr["road"]]:
            sil_curves[case["id"]] = estimate_track_frf(
                arrays[fr["road"]][case["id"]], fr["output"], scn.rate_hz, [g[0] for g in groups]
            )
    p = frequency_response(
        outdir,
        f"{scn.name}: passive vs closed loop, road {fr['road']}",
        model_curves,
        sil_curves,
        fr["output"],
        fr["f_lo"],
        fr["f_hi"],
        unit=unit,
        tracks=names,
    )
    return {
        "png": p.name,
        "caption": "Frequency response to each road track's front road: host model (lines) and "
        "estimated from the SIL logs (markers, multi-input H1), one colour per case",
    }
