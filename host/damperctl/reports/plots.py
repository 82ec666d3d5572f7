"""Plots of a scenario's runs: time histories per road (cases overlaid) and the frequency
response passive vs closed loop: the host model's and the one estimated from the SIL logs."""
from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy.signal  # noqa: E402

from ..config.root import root  # noqa: E402
from ..sil import lcmio  # noqa: E402
from ..sil.metrics import log_arrays  # noqa: E402
from ..sil.scenario import load_scenario  # noqa: E402

# signal groups plotted per axis: every truth output whose name starts with the prefix
GROUPS = [("body_acc", "body acc [m/s^2]"), ("pitch_acc", "pitch acc [rad/s^2]"),
          ("passenger_acc", "passenger acc [m/s^2]"), ("susp_travel", "susp. travel [m]"),
          ("tyre_load", "dyn. tyre load [N]"), ("disp", "floor disp. [m]"), ("abs_acc", "floor abs. acc [m/s^2]")]


def time_histories(outdir, road_id, arrays, title):
    first = next(iter(arrays.values()))
    groups = [(p, l, [n for n in first["z"] if n == p or n.startswith(p)]) for p, l in GROUPS]
    groups = [g for g in groups if g[2]]
    fig, axes = plt.subplots(len(groups) + 1, 1, figsize=(9, 2.2 * (len(groups) + 1)), sharex=True)
    for case, arr in arrays.items():
        t = arr["t"]
        for ax, (_, label, names) in zip(axes, groups):
            for n in names:
                ax.plot(t, arr["z"][n], lw=0.7, label=f"{case} {n}" if len(names) > 1 else case)
            ax.set_ylabel(label)
        for j in range(arr["force"].shape[1]):
            axes[-1].plot(t, arr["force"][:, j], lw=0.7, label=f"{case} {j}")
    axes[-1].set_ylabel("device force [N]")
    axes[-1].set_xlabel("time [s]")
    for ax in axes:
        ax.legend(loc="upper right", fontsize=7)
    axes[0].set_title(title)
    fig.tight_layout()
    p = outdir / f"time_{road_id}.png"
    fig.savefig(p, dpi=100)
    plt.close(fig)
    return p


def estimate_frf(arr, output, rate_hz, nperseg=8192):
    """H1 estimate |S_ry / S_rr| of output vs the front road displacement from a log."""
    r = arr["road"][:, 0]
    y = arr["z"][output]
    f, Prr = scipy.signal.welch(r, fs=rate_hz, nperseg=nperseg)
    _, Pry = scipy.signal.csd(r, y, fs=rate_hz, nperseg=nperseg)
    return f, Pry / np.where(Prr > 0, Prr, np.inf)


def frequency_response(outdir, title, model_curves, sil_curves, output, f_lo=0.3, f_hi=30.0):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, (f, H) in model_curves.items():
        ax.loglog(f, np.abs(H), lw=1.5, label=f"{label} (host model)")
    for label, (f, H) in sil_curves.items():
        k = (f >= f_lo) & (f <= f_hi)
        ax.loglog(f[k], np.abs(H[k]), ".", ms=2.5, label=f"{label} (SIL log)")
    ax.set_xlim(f_lo, f_hi)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"|{output} / road| ")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title(title)
    fig.tight_layout()
    p = outdir / f"frf_{output}.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    return p


def result_plots(scenario_path, out_root: Path, result):
    """The plots of a sil.runner.run_scenario result, in out_root/<result scenario>/."""
    scn = load_scenario(scenario_path)
    plant_files = {c["id"]: json.loads(scn.case_plant_file(c).read_text()) for c in scn.cases}
    scenario_plots(scn, out_root / result["scenario"], plant_files, result["runs"])


def scenario_plots(scn, outdir, plant_files, runs):
    arrays = {}
    for r in runs:
        arrays.setdefault(r["road"], {})[r["case"]] = log_arrays(lcmio.read_log(outdir / r["log"]), plant_files[r["case"]])
    for road_id, by_case in arrays.items():
        time_histories(outdir, road_id, by_case, f"{scn.name}: {road_id}")
    fr = scn.frequency_response
    if not fr:
        return
    from ..synthesis.analysis import closed_loop
    from ..synthesis.design import run_design
    from ..models.statespace import road_frequency_response
    f = np.geomspace(fr["f_lo"], fr["f_hi"], 400)
    speed = next(r for r in scn.roads if r["id"] == fr["road"])["speed_kmh"] / 3.6
    model_curves, sil_curves = {}, {}
    for case in scn.cases:
        if case["controller"] == "passive":
            plant, K, sensors = None, None, []
        else:
            d = run_design(root() / "designs" / f"{case['controller']}.yaml")
            plant, K, sensors = d.plant, d.K, d.measurements
        if plant is None:
            from ..models import build_model
            from ..config.params import load_params
            plant = build_model(load_params(root() / "params" / f"{scn.plant}.yaml"))
        cl = closed_loop(plant, K, sensors, [fr["output"]])
        nr = len(plant.model.roads)
        gains = np.array([np.exp(-2j * np.pi * f * r.offset_m / speed) for r in plant.model.roads])
        model_curves[case["id"]] = (f, road_frequency_response(cl, f, nr, gains)[0])
        if fr["road"] in arrays and case["id"] in arrays[fr["road"]]:
            sil_curves[case["id"]] = estimate_frf(arrays[fr["road"]][case["id"]], fr["output"], scn.rate_hz)
    frequency_response(outdir, f"{scn.name}: passive vs closed loop", model_curves, sil_curves, fr["output"],
                       fr["f_lo"], fr["f_hi"])
