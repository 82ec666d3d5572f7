"""The thesis's vehicle-family results (issue 3): frequency responses passive vs active (figs.
4.2-4.5, 4.7-4.12), passenger positions over the hump (figs. 4.6, 4.13), the ISO 2631 comfort
table, the check that the firmware runs the design (SIL-estimated vs host frequency response)
and one report page (reports.html, the package's page builder). Everything is written under
out/family/ as PNG + CSV + report.html.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..config.progress import Progress  # noqa: E402
from ..config.root import root  # noqa: E402
from ..config.tables import cell  # noqa: E402
from ..models import roles as R  # noqa: E402
from ..models.statespace import road_frequency_response  # noqa: E402
from ..sil import lcmio  # noqa: E402
from ..sil.metrics import log_arrays  # noqa: E402
from ..synthesis.analysis import closed_loop, linear_metrics, ratios  # noqa: E402
from ..synthesis.design import run_design  # noqa: E402
from ..synthesis.discrete import discrete_closed_loop  # noqa: E402
from .acceptance import LIMITS  # noqa: E402
from .frf import estimate_track_frf, road_track_groups, track_frequency_response  # noqa: E402
from .plots import case_color, hump_window, quantity  # noqa: E402

# scenario -> (design, comfort signals for the plots)
FAMILY = {
    "quarter_hinf": "quarter_hinf",
    "quarter_passenger_hinf": "quarter_passenger_hinf",
    "half_hinf": "half_hinf",
    "half_passenger_hinf": "half_passenger_hinf",
    "full_car_hinf": "full_car_hinf",
}
FRF_ROLES = ("body_pos", "body_acc", "pitch_acc", "roll_acc", "seat_acc")  # models.roles, in this order
CLASSES, SPEEDS_KMH = "ABCD", (36.0, 72.0, 108.0)
FRF_BAND = (0.5, 15.0)  # [Hz] where the SIL estimate must match the host model within 1 dB
FRF_TOL_DB = next(lim.value for lim in LIMITS if lim.metric == "frf_check_db")  # [dB] (reports.acceptance)


def _csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def road_gains(plant, f, speed_mps):
    return np.array([np.exp(-2j * np.pi * f * r.offset_m / speed_mps) for r in plant.model.roads])


def frf_figure(outdir: Path, design, speed_kmh=72.0):
    """|signal / front road| passive and H-infinity (continuous host model), one PNG + CSV."""
    plant = design.plant
    rows = [plant.signal(s) for s in plant.default_outputs]
    sigs = [R.name_of(r) for role in FRF_ROLES for r in R.with_role(rows, role)]
    f = np.geomspace(0.1, 30.0, 500)
    g = road_gains(plant, f, speed_kmh / 3.6)
    nr = len(plant.model.roads)
    Hp = road_frequency_response(closed_loop(plant, None, [], sigs), f, nr, g)
    Ha = road_frequency_response(closed_loop(plant, design.K, design.measurements, sigs), f, nr, g)
    fig, axes = plt.subplots(len(sigs), 1, figsize=(8, 2.6 * len(sigs)), sharex=True)
    axes = np.atleast_1d(axes)
    for i, (ax, s) in enumerate(zip(axes, sigs)):
        ax.loglog(f, np.abs(Hp[i]), color=case_color("passive"), label="passive")
        ax.loglog(f, np.abs(Ha[i]), color=case_color("hinf"), label="H-infinity (hinf)")
        ax.set_ylabel(f"|{s} / road|\n[{R.unit_of_row(plant.signal(s))}/m]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    axes[0].set_title(
        f"{design.name}: road to chassis / passenger" + (f" (rear road delayed, {speed_kmh:g} km/h)" if nr > 1 else "")
    )
    axes[-1].set_xlabel("frequency [Hz]")
    fig.tight_layout()
    png = outdir / f"frf_{design.name}.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    _csv(
        outdir / f"frf_{design.name}.csv",
        ["f_hz"] + [f"{c}_{s}" for s in sigs for c in ("passive", "hinf")],
        [[fi] + [v for i in range(len(sigs)) for v in (abs(Hp[i, k]), abs(Ha[i, k]))] for k, fi in enumerate(f)],
    )
    return png


def hump_positions_figure(outdir: Path, scenario: str, plant_file: dict):
    """Passenger (or chassis) positions over the hump from the SIL logs (figs. 4.6, 4.13)."""
    runs = {}
    for case in ("passive", "hinf"):
        log = outdir.parent / scenario / f"hump_70kmh__{case}.lcmlog"
        if log.exists():
            runs[case] = log_arrays(lcmio.read_log(log), plant_file)
    if not runs:
        return None
    outs = next(iter(runs.values()))["outputs"]
    names = R.names_with_role(outs, "seat_pos") or R.names_with_role(outs, "body_pos")
    fig, axes = plt.subplots(len(names), 1, figsize=(8, 2.8 * len(names)), sharex=True)
    axes = np.atleast_1d(axes)
    rows = []
    t0, t1 = hump_window({"speed_kmh": 70.0, "start_s": 1.0, "length_m": 0.10, "duration_s": 5.0}, plant_file)
    for case, arr in runs.items():
        for ax, n in zip(axes, names):
            sc, unit, _ = quantity(next(o for o in outs if o["name"] == n))
            w = (arr["t"] >= t0) & (arr["t"] <= t1)
            ax.plot(arr["t"][w], sc * arr["z"][n][w], color=case_color(case), label=case)
            ax.set_ylabel(f"{n} [{unit}]")
    t = next(iter(runs.values()))["t"]
    for k in range(0, len(t), 10):
        rows.append([t[k]] + [runs[c]["z"][n][k] for c in runs for n in names])
    axes[0].legend()
    axes[0].set_title(f"{scenario}: 1 cm x 10 cm hump at 70 km/h (SIL, through the firmware)")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    png = outdir / f"hump_positions_{scenario}.png"
    fig.savefig(png, dpi=100)
    plt.close(fig)
    _csv(outdir / f"hump_positions_{scenario}.csv", ["t_s"] + [f"{c}_{n}_m" for c in runs for n in names], rows)
    return png


FRF_NPERSEG = 16384  # [samples] 16.4 s Welch segments: the rear-wheel delay (0.15 s) biases
# shorter segments (bias ~ delay / segment length)
FRF_NOTCH = 0.1  # bins where |H_model| < 0.1 x its band median (wheelbase-filter notches of
# the half car, where front and rear paths cancel) are excluded and counted


def frf_check(arr, cl, plant, outputs, rate_hz, speed_mps, tracks=None, nperseg=FRF_NPERSEG):
    """Worst |dB| difference over FRF_BAND between the multi-input H1 frequency response of each
    output to each road track (``estimate_track_frf``, from the log arrays ``arr``) and the
    model's (``track_frequency_response`` of ``cl``, the loop the firmware runs, outputs in the
    order of ``outputs``). ``tracks``: the track of each road input (None: one track). Bins where
    the model's |H| < FRF_NOTCH x its band median (the wheelbase filter's notches) are excluded
    and counted; the result is the worst (output, track) pair, a dict with ``max_abs_db``,
    ``at_hz``, ``output``, ``track_input`` (the lead road input) and ``pass``."""
    groups = road_track_groups(plant, tracks)
    leads = [g[0] for g in groups]
    worst = None
    for i, output in enumerate(outputs):
        f, H = estimate_track_frf(arr, output, rate_hz, leads, nperseg=nperseg)
        k = (f >= FRF_BAND[0]) & (f <= FRF_BAND[1])
        Hm = track_frequency_response(cl, f[k], plant, groups, speed_mps)[i]
        scale = np.max(np.abs(Hm))
        for t in range(len(groups)):
            if np.max(np.abs(Hm[t])) <= 1e-9 * scale:
                continue  # the output does not respond to this track (roll on a one-track road)
            keep = np.abs(Hm[t]) >= FRF_NOTCH * np.median(np.abs(Hm[t]))
            err = np.abs(20 * np.log10(np.abs(H[t][k][keep]) / np.abs(Hm[t][keep])))
            j = int(np.argmax(err))
            res = {
                "output": output,
                "track_input": plant.model.roads[leads[t]].name,
                "band_hz": list(FRF_BAND),
                "max_abs_db": float(err[j]),
                "at_hz": float(f[k][keep][j]),
                "bins": int(k.sum()),
                "notch_bins_excluded": int((~keep).sum()),
                "tolerance_db": FRF_TOL_DB,
            }
            if worst is None or res["max_abs_db"] > worst["max_abs_db"]:
                worst = res
    worst["pass"] = bool(worst["max_abs_db"] <= FRF_TOL_DB)
    return worst


def sil_frf_check(scenario: str, design, plant_file: dict, outputs, out_root=None):
    """Worst |dB| difference over 0.5-15 Hz between the frequency response estimated from the
    ISO-road SIL log of the H-infinity run (per road track, ``frf_check``) and the host model's
    sampled closed loop. The road's speed and tracks (``track_m``) are the scenario's."""
    from ..sil.scenario import load_scenario
    from ..synthesis.analysis import road_tracks

    log = (out_root or root() / "out") / scenario / "iso_C_72kmh__hinf.lcmlog"
    if not log.exists():
        return None
    road = next(r for r in load_scenario(root() / "scenarios" / f"{scenario}.yaml").roads if r["id"] == "iso_C_72kmh")
    arr = log_arrays(lcmio.read_log(log), plant_file)
    plant = design.plant
    cl = discrete_closed_loop(
        plant, design.Kd, design.measurements, list(outputs), design.dt, actuator=getattr(design, "actuator", None)
    )
    tracks = road_tracks(plant, road.get("track_m"))
    return frf_check(arr, cl, plant, list(outputs), 1.0 / design.dt, road["speed_kmh"] / 3.6, tracks)


def comfort_table(designs):
    """Rows: model, class, speed, case, metrics (sampled-loop linear model)."""
    rows = []
    for d in designs:
        for cls in CLASSES:
            for v in SPEEDS_KMH:
                p = linear_metrics(d.plant, None, [], cls, v / 3.6, nf=800)
                a = linear_metrics(
                    d.plant, d.Kd, d.measurements, cls, v / 3.6, nf=800, dt=d.dt, actuator=getattr(d, "actuator", None)
                )
                rows.append(
                    {"design": d.name, "class": cls, "speed_kmh": v, "passive": p, "hinf": a, "ratio": ratios(a, p)}
                )
    return rows


def _fmt(v):
    return " / ".join(cell(x, 3) for x in v) if isinstance(v, list) else cell(v, 3)


def write_report(outdir: Path, designs, frf_pngs, hump_pngs, table, checks, sil_metrics, extra=()):
    """out/family/report.html through the package's page builder (reports.html)."""
    from .html import write_page

    b = [
        {
            "p": "Frequency responses are the host model's; time histories, SIL metrics and the frequency-response "
            "check come from the logs of runs through the firmware. The comfort table is the linear model of the "
            "sampled loop (firmware rate, ZOH plant), ISO 8608 roads."
        },
        {"h2": "Designs"},
        {"ul": [f"{d.summary()}; measurements: {', '.join(d.measurements)}" for d in designs]},
        {"h2": "SIL through the firmware, ISO class C at 72 km/h (ratio H-infinity / passive)"},
    ]
    rows = []
    for sc, m in sil_metrics.items():
        c = checks.get(sc)
        chk = (
            f"{c['max_abs_db']:.2f} dB at {c['at_hz']:.2f} Hz ({'PASS' if c['pass'] else 'FAIL'} <= {FRF_TOL_DB:g} dB)"
            if c
            else "no ISO-road log of the hinf case"
        )
        r = m["ratio"]
        rows.append(
            [
                sc,
                _fmt(r["passenger_acc_wk_rms"]) if "passenger_acc_wk_rms" in r else "no seat",
                _fmt(r["body_acc_wk_rms"]),
                _fmt(r["susp_travel_rms"]),
                _fmt(r["tyre_load_rms_ratio"]),
                chk,
            ]
        )
    if rows:
        b.append(
            {
                "table": (
                    [
                        "scenario",
                        "seat W_k RMS",
                        "body W_k RMS",
                        "travel RMS",
                        "tyre load RMS",
                        f"FRF check ({FRF_BAND[0]:g}-{FRF_BAND[1]:g} Hz)",
                    ],
                    rows,
                )
            }
        )
    else:
        b.append({"p": "No SIL metrics: no out/<scenario>/metrics.json with iso_C_72kmh passive and hinf runs."})
    b.append({"h2": "Frequency responses (figs. 4.2-4.5, 4.7-4.12)"})
    b += [{"img": p.name, "alt": p.stem} for p in frf_pngs]
    b.append({"h2": "Over the hump (figs. 4.6, 4.13)"})
    for sc, p in zip(FAMILY, hump_pngs):
        b.append(
            {"img": p.name, "alt": p.stem}
            if p
            else {"missing": f"{sc} over the hump", "why": f"no out/{sc}/hump_70kmh__*.lcmlog"}
        )
    b += [
        {"h2": "Comfort table (ISO 2631-1 W_k RMS [m/s²]; ratios active / passive)"},
        {"p": "'no seat': the model has no passenger seat."},
    ]
    rows = []
    for r in table:
        p, a, q = r["passive"], r["hinf"], r["ratio"]
        seat = "passenger_acc_wk_rms" in p
        rows.append(
            [
                r["design"],
                r["class"],
                f"{r['speed_kmh']:g}",
                _fmt(p["passenger_acc_wk_rms"]) if seat else "no seat",
                _fmt(a["passenger_acc_wk_rms"]) if seat else "no seat",
                _fmt(p["body_acc_wk_rms"]),
                _fmt(a["body_acc_wk_rms"]),
                _fmt(q["susp_travel_rms"]),
                _fmt(q["tyre_load_rms_ratio"]),
            ]
        )
    b.append(
        {
            "table": (
                [
                    "design",
                    "class",
                    "km/h",
                    "seat W_k passive",
                    "seat W_k active",
                    "body W_k passive",
                    "body W_k active",
                    "travel ratio",
                    "tyre load ratio",
                ],
                rows,
            )
        }
    )
    b += list(extra)
    write_page(outdir / "report.html", "damperctl vehicle family: passive vs H-infinity", b)


def family_report(outdir: Path | None = None):
    outdir = outdir or root() / "out" / "family"
    outdir.mkdir(parents=True, exist_ok=True)
    designs, frf_pngs, hump_pngs, checks, sil = [], [], [], {}, {}
    # steps: per scenario (synthesis + figures + SIL check), then the comfort table, then the page
    with Progress(len(FAMILY) + 2, "family report", unit="steps") as bar:
        for sc, dname in FAMILY.items():
            d = run_design(root() / "designs" / f"{dname}.yaml")
            designs.append(d)
            frf_pngs.append(frf_figure(outdir, d))
            plant_path = root() / "sim" / "plants" / f"{d.plant.model.name}.json"
            plant_file = json.loads(plant_path.read_text())
            hump_pngs.append(hump_positions_figure(outdir, sc, plant_file))
            outs = [d.plant.signal(s) for s in d.plant.default_outputs]
            comfort = R.names_with_role(outs, "seat_acc") or [R.name_of(r) for r in R.comfort_rows(outs)]
            checks[sc] = sil_frf_check(sc, d, plant_file, comfort, outdir.parent)
            mpath = outdir.parent / sc / "metrics.json"
            if mpath.exists():
                runs = {(r["road"], r["case"]): r["metrics"] for r in json.loads(mpath.read_text())["runs"]}
                p, a = runs.get(("iso_C_72kmh", "passive")), runs.get(("iso_C_72kmh", "hinf"))
                if p and a:
                    sil[sc] = {"ratio": ratios(a, p)}
            bar.update()
        table = comfort_table(designs)
        bar.update()
        (outdir / "comfort_table.json").write_text(json.dumps(table, indent=1) + "\n")
        (outdir / "frf_check.json").write_text(json.dumps(checks, indent=1) + "\n")
        from .robustness import robustness_section

        extra = robustness_section(outdir, designs, root() / "out" / "robustness", root() / "out")
        write_report(outdir, designs, frf_pngs, hump_pngs, table, checks, sil, extra)
        bar.update()
    return checks
