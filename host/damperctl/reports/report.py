"""Reports from logs alone (damperctl report) and the HTML page of a `make run` (damperctl run-report).

``damperctl report LOG...``: each log's RUN_INFO (lcmtypes/run_info_t.lcm) gives scenario, road,
case, controller, rate and the plant file itself, so the metrics are recomputed with the same
functions the runner uses (metrics.log_arrays, vehicle_metrics / building_metrics) and come out
identical to the run's metrics.json; plots: time histories (runs of one road overlaid), frequency
responses estimated from the logs (ISO roads), hysteresis loops of MR dampers. With two or more
logs, a side-by-side table (one column per log, ratios to the first).
"""

from __future__ import annotations

import datetime
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..config.errors import DamperctlError  # noqa: E402
from ..config.root import root
from ..sil import lcmio, runinfo  # noqa: E402
from ..models import metric_table as T  # noqa: E402
from ..models import roles as R  # noqa: E402
from ..sil.metrics import past_bump_stop, run_metrics, units_table  # noqa: E402


class Run:
    """One log: its RUN_INFO, the time series (metrics.log_arrays + the plant state) and metrics."""

    def __init__(self, path, scenario_file=None):
        from ..sil import logfile

        self.path = Path(path)
        scan = logfile.scan(self.path)
        if scan.defects:
            raise DamperctlError(
                f"{self.path}: damaged log ({'; '.join(scan.defects[:3])}): no metrics from it "
                "(damperctl check-log says more)"
            )
        from ..logs.logcheck import check_log

        checked = check_log(self.path, require_run_info=scenario_file is None, require_truth=False, scan=scan)
        if not checked["ok"]:
            # duplicated, reordered, missing periods, a RUN_INFO that is not a run's: no metrics either
            raise DamperctlError(
                f"{self.path}: the log fails its integrity check ({'; '.join(checked['problems'][:3])}): "
                "no metrics from it (damperctl check-log says more)"
            )
        info = runinfo.read(self.path, scan)
        if info is None:
            if scenario_file is None:
                raise DamperctlError(
                    f"{self.path}: no RUN_INFO (recorded before it existed?): "
                    "give --scenario scenarios/<scenario>.yaml for such logs"
                )
            info = runinfo.legacy(self.path, scenario_file)
            self.legacy = True
        else:
            self.legacy = False
        self.info = info
        decoded = lcmio.read_log(scan)
        plant = info["plant_file"]
        _check_reportable(self.path, info, decoded)
        self.arr, self.metrics = run_metrics(
            info["road"].get("type"), decoded, plant, info["rate_hz"], _speed_mps(info["road"])
        )
        bad = [
            k
            for k, v in self.metrics.items()
            if any(isinstance(x, float) and not np.isfinite(x) for x in (v if isinstance(v, list) else [v]))
        ]
        if bad:
            raise DamperctlError(
                f"{self.path}: metrics {', '.join(bad)} are not finite "
                f"({len(decoded['TRUTH'])} truth samples): no report from this log"
            )
        # the plant state where the log has it: every truth_decimation-th period of a block log
        truth = sorted(decoded["TRUTH"], key=lambda m: m.seq)
        full = [(i, m) for i, m in enumerate(truth) if m.n_x > 0]
        self.x = np.array([m.x[: m.n_x] for _, m in full]) if full else np.zeros((0, 0))
        self.x_index = np.array([i for i, _ in full], dtype=int)  # rows of self.arr with a state
        del decoded

    @property
    def label(self):
        return f"{self.info['scenario']}/{self.info['road_id']}/{self.info['case_id']}"

    def entry(self):
        """The run's entry of metrics.json, in the runner's layout."""
        i = self.info
        e = {
            "road": i["road_id"],
            "case": i["case_id"],
            "controller": i["controller"],
            "plant": i["plant"],
            "log": self.path.name,
            "metrics": self.metrics,
        }
        hits = past_bump_stop(self.metrics, i["plant_file"])
        if hits:
            e["past_bump_stop"] = hits
        return e


def _check_reportable(path, info, decoded):
    """The log holds what the metrics need, consistent with the plant file in its RUN_INFO; else a
    named DamperctlError saying why there is no report."""
    pf = info["plant_file"]
    outs = pf.get("outputs")
    if not (
        isinstance(outs, list)
        and outs
        and all(
            isinstance(o, dict) and isinstance(o.get("name"), str) and isinstance(o.get("static"), (int, float))
            for o in outs
        )
    ):
        raise DamperctlError(
            f"{path}: RUN_INFO plant_json has no valid 'outputs' list (name, static): cannot name the logged outputs"
        )
    names = [o["name"] for o in outs]
    acts = pf.get("actuators", [])
    if not (isinstance(acts, list) and all(isinstance(a, dict) for a in acts)):
        raise DamperctlError(f"{path}: RUN_INFO plant_json 'actuators' is not a list of objects")
    if any(a.get("type") == "mr_damper" for a in acts):
        try:
            bf = np.asarray(pf["Bf"], dtype=float)
            ok = bf.ndim == 2 and bf.shape == (len(pf["dof"]), len(acts))
        except (KeyError, TypeError, ValueError):
            ok = False
        if not ok:
            raise DamperctlError(
                f"{path}: RUN_INFO plant_json: an MR damper without a valid 'dof' and 'Bf' (dof x actuators)"
            )
    tagged = R.tagged_outputs(pf)
    kind = T.plant_kind(pf)
    need = ("floor_disp", "floor_drift", "floor_abs_acc") if kind == "building" else ("body_acc",)
    missing = [ro for ro in need if not R.with_role(tagged, ro)]
    if missing:
        raise DamperctlError(
            f"{path}: the plant file in RUN_INFO has no output of role {missing[0]} "
            f"(a {kind} plant needs {', '.join(need)}; models.roles)"
        )
    truth = decoded["TRUTH"]
    if not truth:
        raise DamperctlError(
            f"{path}: no TRUTH messages: the metrics are computed from the plant truth the "
            "simulator logged, and this log has none (a golden log keeps only what the replay "
            "needs: check it with `damperctl replay`)"
        )
    n_u = truth[0].n_u
    n_x = max(m.n_x for m in truth)  # 0: a period of a PERIODS block without its state
    for m in truth:
        if (
            m.n_z != len(names)
            or m.n_u != n_u
            or m.n_r != truth[0].n_r
            or m.n_x not in (0, n_x)
            or not 0 <= m.n_x <= len(m.x)
            or not 0 <= m.n_u <= len(m.force_applied)
            or not 0 <= m.n_r <= len(m.road)
        ):
            raise DamperctlError(
                f"{path}: TRUTH seq {m.seq} holds {m.n_z} outputs / {m.n_u} actuators, the "
                f"plant file {len(names)} / {n_u}: log and RUN_INFO do not belong together"
            )
    seqs = {m.seq for m in decoded["SENSORS"]}
    want = info.get("expected_samples") or 0
    if want and len(seqs) != want:
        raise DamperctlError(
            f"{path}: {len(seqs)} of the {want} samples RUN_INFO expects: a partial run "
            "(killed or truncated?), no metrics from it"
        )


def metrics_results(runs):
    """One metrics.json dict per scenario and directory (runner layout), runs in the scenario's
    road x case order."""
    by = {}
    for r in runs:
        by.setdefault((r.info["scenario"], r.path.parent.resolve()), []).append(r)
    out = []
    for (name, _), rs in by.items():
        rs = sorted(rs, key=lambda r: (r.info["road_index"], r.info["case_index"]))
        i = rs[0].info
        entries = [r.entry() for r in rs]
        out.append(
            {
                "scenario": name,
                "plant": i["scenario_plant"],
                "plant_sha256": i["scenario_plant_sha256"],
                "rate_hz": i["rate_hz"],
                "runs": entries,
                "units": units_table(entries),
            }
        )
    return out


# ---- plots -------------------------------------------------------------------------------------


def _labels(runs):
    """Shortest labels that tell the runs of a group apart."""
    for key in (
        lambda r: r.info["case_id"],
        lambda r: f"{r.info['scenario']}/{r.info['case_id']}",
        lambda r: f"{r.info['scenario']}/{r.info['case_id']} ({r.path.parent.name}/{r.path.name})",
    ):
        labels = [key(r) for r in runs]
        if len(set(labels)) == len(labels):
            return labels
    return [f"{k}: {r.label}" for k, r in enumerate(runs)]


def _groups(runs):
    """Runs that can share axes: same road entry, same plant outputs."""
    g = {}
    for r in runs:
        key = (r.info["road_id"], json.dumps(r.info["road"], sort_keys=True), tuple(r.arr["z"]))
        g.setdefault(key, []).append(r)
    return list(g.values())


def frf_figure(outdir: Path, name, runs, labels, rate_hz, f_lo=0.3, f_hi=30.0):
    """|output / road| estimated from the logs (reports.frf.estimate_track_frf: against each road
    track's front road, the tracks from the plant file and the road's ``track_m``), runs
    overlaid, one axis per comfort output (body_acc, pitch_acc, roll_acc, seat_acc); one line
    style per track."""
    from .frf import estimate_track_frf, plant_file_groups
    from .plots import TRACK_STYLES, case_color

    outs = [
        R.name_of(o)
        for o in runs[0].arr["outputs"]
        if R.role_of(o) in ("body_acc", "pitch_acc", "roll_acc", "seat_acc")
    ]
    if not outs or len(runs[0].arr["t"]) < 4 * 8192:
        return None
    groups, names = plant_file_groups(runs[0].info["plant_file"], runs[0].info["road"])
    leads = [g[0] for g in groups]
    fig, axes = plt.subplots(len(outs), 1, figsize=(8, 3.0 * len(outs)), sharex=True, squeeze=False)
    for ax, o in zip(axes[:, 0], outs):
        for r, lab in zip(runs, labels):
            f, H = estimate_track_frf(r.arr, o, rate_hz, leads)
            k = (f >= f_lo) & (f <= f_hi)
            for t, h in enumerate(H):
                tl = f" ({names[leads[t]]} track)" if len(leads) > 1 else ""
                ls = TRACK_STYLES[t % len(TRACK_STYLES)][0]
                ax.loglog(f[k], np.abs(h[k]), ls, lw=1.0, color=case_color(r.info["case_id"]), label=lab + tl)
        unit = next((R.unit_of_row(x) for x in runs[0].arr["outputs"] if x["name"] == o), "SI")
        ax.set_ylabel(f"|{o} / road| [({unit})/m]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel("frequency [Hz]")
    axes[0, 0].set_title(f"{name}: frequency response estimated from the logs (H1, Welch)")
    fig.tight_layout()
    p = outdir / f"frf_{name}.png"
    fig.savefig(p, dpi=100)
    plt.close(fig)
    return p


def hysteresis_figure(outdir: Path, name, runs, labels):
    """MR damper force (damper convention: -f_dev, resists extension) against the device stroke
    x = Bf^T q and its velocity Bf^T q_dot, from the logged truth. force_applied is the mean over
    each period, x the value at its start: the loops lag by half a period (0.5 ms)."""
    from .plots import case_color

    sel = [
        (r, lab)
        for r, lab in zip(runs, labels)
        if any(a.get("type") == "mr_damper" for a in r.info["plant_file"].get("actuators", []))
    ]
    if not sel:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for r, lab in sel:
        pf = r.info["plant_file"]
        j = next(k for k, a in enumerate(pf["actuators"]) if a.get("type") == "mr_damper")
        n = len(pf["dof"])
        bf = np.array(pf["Bf"])[:, j]
        if r.x.shape[0] == 0 or r.x.shape[1] < 2 * n or r.arr["force"].shape[1] <= j:
            continue
        x, xd = r.x[:, :n] @ bf, r.x[:, n : 2 * n] @ bf
        F = -r.arr["force"][r.x_index, j]
        col = case_color(r.info["case_id"])
        axes[0].plot(1e3 * x, F, lw=0.5, color=col, label=lab)
        axes[1].plot(1e3 * xd, F, lw=0.5, color=col, label=lab)
    for ax, xl in zip(axes, ("device displacement [mm]", "device velocity [mm/s]")):
        ax.set_xlabel(xl)
        ax.set_ylabel("damper force [N]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{name}: MR damper hysteresis in the loop (from the logs)")
    fig.tight_layout()
    p = outdir / f"hysteresis_{name}.png"
    fig.savefig(p, dpi=100)
    plt.close(fig)
    return p


def make_plots(outdir: Path, runs):
    """Time histories (plots.time_histories), log-estimated FRFs and MR hysteresis per group."""
    from .plots import time_histories

    pngs = []
    groups = _groups(runs)
    road_names = [g[0].info["road_id"] for g in groups]
    for g in groups:
        labels = _labels(g)
        road = g[0].info["road_id"]
        name = road if road_names.count(road) == 1 else f"{road}__{g[0].info['plant']}"
        title = f"{g[0].info['scenario']}: {road}" if len({r.info["scenario"] for r in g}) == 1 else road
        pngs.append(
            time_histories(
                outdir,
                name,
                {lab: r.arr for lab, r in zip(labels, g)},
                title,
                road=g[0].info["road"],
                plant_file=g[0].info["plant_file"],
                rate_hz=g[0].info["rate_hz"],
            )
        )
        if g[0].info["road"].get("type") == "iso":
            p = frf_figure(outdir, name, g, labels, g[0].info["rate_hz"])
            if p:
                pngs.append(p)
        p = hysteresis_figure(outdir, name, g, labels)
        if p:
            pngs.append(p)
    return pngs


# ---- tables ------------------------------------------------------------------------------------

from ..config.tables import cell as fmt, text_table  # noqa: E402,F401  (the package's one formatter)


def _ratio(a, b):
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [_ratio(x, y) for x, y in zip(a, b)]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return a / b if b else None
    return None


def unique_labels(runs):
    """scenario/road/case, with the log's directory and name where that is ambiguous."""
    labels = [r.label for r in runs]
    return [
        lab if labels.count(lab) == 1 else f"{lab} ({r.path.parent.name}/{r.path.name})" for lab, r in zip(labels, runs)
    ]


def comparison(runs):
    """Side by side: (header, rows); one column per run, then run k / run 1 for k >= 2."""
    keys = []
    for r in runs:
        keys += [k for k in r.metrics if k not in keys]
    head = (
        ["metric"]
        + [f"({k + 1}) {lab}" for k, lab in enumerate(unique_labels(runs))]
        + [f"({k + 1})/(1)" for k in range(1, len(runs))]
    )
    rows = []
    for k in keys:
        vals = [r.metrics.get(k) for r in runs]
        ratios = [_ratio(v, vals[0]) if vals[0] is not None and v is not None else None for v in vals[1:]]
        rows.append(
            [k]
            + ["-" if v is None else fmt(v) for v in vals]
            + [
                "-"
                if q is None
                else "/".join("-" if x is None else f"{x:.3f}" for x in (q if isinstance(q, list) else [q]))
                for q in ratios
            ]
        )
    return head, rows


def metrics_rows(result):
    """metrics.json -> (header, rows): one row per run (like runner.table)."""
    keys = []
    for r in result["runs"]:
        keys += [k for k in r["metrics"] if k not in keys]
    head = ["road", "case", "controller"] + keys
    rows = [
        [r["road"], r["case"], r.get("controller", "")] + [fmt(r["metrics"].get(k)) for k in keys]
        for r in result["runs"]
    ]
    return head, rows


# ---- damperctl report --------------------------------------------------------------------------


def report(logs, out: Path, json_path=None, scenario_file=None, plots=True):
    """Rebuild metrics (and plots) from logs. Returns (list of metrics.json dicts, runs, pngs)."""
    from ..sil.runner import write_json_atomic

    runs = [Run(p, scenario_file) for p in logs]
    results = metrics_results(runs)
    data = results[0] if len(results) == 1 else {"scenarios": results}
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / "metrics.json", data)
    if json_path:
        json_path = Path(json_path)
        json_path.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(json_path, data)
    pngs = make_plots(out, runs) if plots else []
    from .html import write_page

    blocks = [
        {
            "p": f"{len(runs)} log(s); metrics recomputed from each log's RUN_INFO and logged truth "
            f"({datetime.datetime.now().isoformat(timespec='seconds')})."
        }
    ]
    for r in runs:
        i = r.info
        blocks.append(
            {
                "p": [
                    "",
                    str(r.path),
                    f": {r.label}, controller {i['controller']}, plant {i['plant']} ({i['plant_sha256'][:12]}), "
                    f"{i['mode']} at {i['rate_hz']:g} Hz"
                    + (f", source {i['source_rev']}" if i.get("source_rev") else "")
                    + (" (no RUN_INFO: described by --scenario)" if r.legacy else ""),
                ]
            }
        )
    if len(runs) > 1:
        blocks += [{"h2": "Side by side"}, {"table": comparison(runs)}]
    for res in results:
        blocks += [{"h2": f"{res['scenario']} (metrics.json layout)"}, {"table": metrics_rows(res)}]
    if pngs:
        blocks.append({"h2": "Plots"})
        blocks += [{"img": p.name, "alt": p.stem} for p in pngs]
    write_page(out / "report.html", "damperctl report", blocks)
    return results, runs, pngs


# ---- damperctl run-report: out/report.html ------------------------------------------------------


def _read_metrics_json(path: Path) -> dict:
    from .summary import read_metrics

    return read_metrics(path)


def run_report(out: Path | None = None, check_logs=True, progress=True):
    """out/report.html of a `make run` output folder (default: out/ of the project), only the
    scenarios of the run named in out/run.json: the headline summary first (reports.summary, also
    written to out/summary.json), then per scenario its figures (reports.plots: figures.json of the
    folder, in order, missing ones with the reason), MR hysteresis loops, the metrics table and log
    integrity; the MR damper characterisation and a link to the family report.
    Returns (page, failed logs, summary)."""
    import sys

    from ..logs.logcheck import check_log
    from ..sil.runner import write_json_atomic
    from . import summary as summ
    from .html import summary_blocks, write_page
    from .plots import read_figures

    out = Path(out or root() / "out")
    dirs, run, _ = summ.current_dirs(out)
    if not dirs:
        raise DamperctlError(f"no {out}/<scenario>/metrics.json of this run: run `make run` first")
    failed, sections = [], []
    for d in dirs:
        try:
            res = _read_metrics_json(d / "metrics.json")
        except DamperctlError as e:
            sections.append([{"h2": d.name, "id": d.name}, {"p": str(e)}])
            failed.append(str(d / "metrics.json"))
            print(f"[run-report] {e}", file=sys.stderr, flush=True)
            continue
        name = res.get("scenario", d.name)
        sec = [
            {"h2": name, "id": d.name},
            {
                "p": f"plant {res.get('plant')}, {res.get('rate_hz', 0):g} Hz; numbers: metrics.json of the "
                f"folder {d.name}/, SI units"
            },
        ]
        if res.get("failed"):
            # cases the runner gave up on (sil/runner.py: retried once, then recorded with the reason)
            sec += [
                {"h3": "Failed cases (no metrics)"},
                {
                    "table": (
                        ["road", "case", "attempts", "reason"],
                        [[f.get("road"), f.get("case"), f.get("attempts"), f.get("reason")] for f in res["failed"]],
                    ),
                    "cls": ["fail"] * len(res["failed"]),
                },
            ]
            failed += [
                f"{d.name}/{f.get('road')}__{f.get('case')} (run failed: {f.get('reason')})" for f in res["failed"]
            ]
        for f in read_figures(d):
            if "missing" in f:
                sec.append({"missing": f["missing"], "why": f["why"]})
            else:
                sec.append({"img": f"{d.name}/{f['png']}", "alt": f["png"], "caption": f.get("caption", "")})
        # MR hysteresis loops in the loop, from the logs of the runs with an MR damper
        mr_runs = []
        for r in res["runs"]:
            pf = root() / "sim" / "plants" / f"{r.get('plant', res.get('plant'))}.json"
            lp = d / r["log"]
            try:
                acts = json.loads(pf.read_text()).get("actuators", []) if lp.exists() and pf.exists() else []
                mr = any(a.get("type") == "mr_damper" for a in acts)
            except (OSError, ValueError, AttributeError, TypeError):
                mr = False  # not a plant file: no hysteresis loop
            if mr:
                mr_runs.append(lp)
        if mr_runs:
            if progress:
                print(
                    f"[run-report] hysteresis loops from {len(mr_runs)} logs of {d.name}", file=sys.stderr, flush=True
                )
            scn = root() / "scenarios" / f"{d.name}.yaml"
            runs = []
            for p in mr_runs:
                try:
                    runs.append(Run(p, scn if scn.exists() else None))
                except DamperctlError as e:  # check-log above already flags the log
                    print(f"[run-report] no hysteresis loop from {p.name}: {e}", file=sys.stderr, flush=True)
            for g in _groups(runs):
                p = hysteresis_figure(d, g[0].info["road_id"], g, _labels(g))
                if p:
                    sec.append(
                        {
                            "img": f"{d.name}/{p.name}",
                            "alt": p.stem,
                            "caption": "MR damper force against device stroke and velocity, from the logs",
                        }
                    )
        sec += [{"h3": "Metrics (every run, SI units)"}, {"table": metrics_rows(res)}]
        if check_logs:
            rows, cls = [], []
            for r in res["runs"]:
                lp = d / r["log"]
                if not lp.exists():
                    rows.append([r["log"], "missing", "-", "-"])
                    cls.append("fail")
                    failed.append(str(lp))
                    continue
                try:
                    c = check_log(lp, require_run_info=False)
                except DamperctlError as e:
                    c = {"ok": False, "problems": [str(e)], "warnings": [], "channels": {}}
                rows.append(
                    [
                        r["log"],
                        "OK" if c["ok"] else "FAIL",
                        c["channels"].get("SENSORS", {}).get("count", 0),
                        "; ".join(c["problems"] + c["warnings"]) or "-",
                    ]
                )
                cls.append("ok" if c["ok"] else "fail")
                if not c["ok"]:
                    failed.append(str(lp))
                    if progress:  # integrity lines only when something is wrong
                        print(
                            f"[run-report] check-log {lp.relative_to(out)}: FAIL: {'; '.join(c['problems'])}",
                            file=sys.stderr,
                            flush=True,
                        )
            sec += [
                {"h3": "Log integrity (damperctl check-log)"},
                {"table": (["log", "integrity", "samples", "problems / warnings"], rows), "cls": cls},
            ]
        sections.append(sec)
    summary = summ.build(out, log_problems=[f"log integrity FAILED: {f}" for f in failed])
    try:
        summary["charts"] = summ.verdict_charts(out, summary)  # the verdict's chart per design
    except (OSError, ValueError) as e:
        summary["problems"].append(f"verdict charts: {e}")
    write_json_atomic(out / "summary.json", summary)
    nav = [(f"#{d.name}", d.name) for d in dirs]
    family = out / "family" / "report.html"
    if family.exists():
        nav.append(("family/report.html", "vehicle family report"))
    mrc = out / "mr_characterization"
    if (mrc / "mr_characterization.png").exists():
        nav.append(("#mr_characterization", "MR damper characterisation"))
    blocks = summary_blocks(summary) + [{"nav": nav}]
    blocks.append(
        {
            "p": [
                "Every number and plot below comes from the logs of runs through the firmware and the "
                "simulator over LCM, in ",
                str(out),
                ".",
            ]
        }
    )
    for sec in sections:
        blocks += sec
    if (mrc / "mr_characterization.png").exists():
        blocks += [
            {"h2": "MR damper characterisation (damperctl-mr-char)", "id": "mr_characterization"},
            {"img": "mr_characterization/mr_characterization.png", "alt": "mr_characterization"},
        ]
    if family.exists():
        blocks += [
            {"h2": "Vehicle family"},
            {
                "p": "out/family/report.html: frequency responses, hump positions, comfort table, SIL "
                "frequency-response check."
            },
            {"nav": [("family/report.html", "vehicle family report")]},
        ]
    page = write_page(out / "report.html", "damperctl: make run", blocks)
    return page, failed, summary


def _speed_mps(road: dict):
    """The road's speed [m/s] (None: a road without one, an earthquake record)."""
    v = road.get("speed_kmh") if isinstance(road, dict) else None
    return float(v) / 3.6 if isinstance(v, (int, float)) and v > 0 else None
