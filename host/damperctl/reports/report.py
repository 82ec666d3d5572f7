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
import html
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..config.errors import DamperctlError  # noqa: E402
from ..config.root import root
from ..sil import lcmio, runinfo  # noqa: E402
from ..sil.metrics import run_metrics  # noqa: E402



class Run:
    """One log: its RUN_INFO, the time series (metrics.log_arrays + the plant state) and metrics."""

    def __init__(self, path, scenario_file=None):
        from ..sil import logfile
        self.path = Path(path)
        scan = logfile.scan(self.path)
        if scan.defects:
            raise DamperctlError(f"{self.path}: damaged log ({'; '.join(scan.defects[:3])}): no metrics from it "
                                 "(damperctl check-log says more)")
        info = runinfo.read(self.path, scan)
        if info is None:
            if scenario_file is None:
                raise DamperctlError(f"{self.path}: no RUN_INFO (recorded before it existed?): "
                                     "give --scenario scenarios/<scenario>.yaml for such logs")
            info = runinfo.legacy(self.path, scenario_file)
            self.legacy = True
        else:
            self.legacy = False
        self.info = info
        decoded = lcmio.read_log(scan)
        plant = info["plant_file"]
        _check_reportable(self.path, info, decoded)
        self.arr, self.metrics = run_metrics(info["road"].get("type"), decoded, plant, info["rate_hz"])
        bad = [k for k, v in self.metrics.items()
               if any(isinstance(x, float) and not np.isfinite(x) for x in (v if isinstance(v, list) else [v]))]
        if bad:
            raise DamperctlError(f"{self.path}: metrics {', '.join(bad)} are not finite "
                                 f"({len(decoded['TRUTH'])} truth samples): no report from this log")
        truth = sorted(decoded["TRUTH"], key=lambda m: m.seq)
        self.x = np.array([m.x[:m.n_x] for m in truth]) if truth else np.zeros((0, 0))
        del decoded

    @property
    def label(self):
        return f"{self.info['scenario']}/{self.info['road_id']}/{self.info['case_id']}"

    def entry(self):
        """The run's entry of metrics.json, in the runner's layout."""
        i = self.info
        return {"road": i["road_id"], "case": i["case_id"], "controller": i["controller"], "plant": i["plant"],
                "log": self.path.name, "metrics": self.metrics}


def _check_reportable(path, info, decoded):
    """The log holds what the metrics need, consistent with the plant file in its RUN_INFO; else a
    named DamperctlError saying why there is no report."""
    pf = info["plant_file"]
    outs = pf.get("outputs")
    if not (isinstance(outs, list) and outs and all(isinstance(o, dict) and isinstance(o.get("name"), str)
                                                    and isinstance(o.get("static"), (int, float)) for o in outs)):
        raise DamperctlError(f"{path}: RUN_INFO plant_json has no valid 'outputs' list (name, static): "
                             "cannot name the logged outputs")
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
            raise DamperctlError(f"{path}: RUN_INFO plant_json: an MR damper without a valid 'dof' and 'Bf' "
                                 "(dof x actuators)")
    if info["road"].get("type") == "earthquake":
        need = [f"{k}{i}" for k in ("disp", "drift", "abs_acc") for i in (1, 2, 3)]
    else:
        need = ["body_acc"]
    missing = [n for n in need if n not in names]
    if missing:
        raise DamperctlError(f"{path}: the plant file in RUN_INFO has no output {missing[0]} "
                             f"(road type {info['road'].get('type')!r} needs {', '.join(need)})")
    truth = decoded["TRUTH"]
    if not truth:
        raise DamperctlError(f"{path}: no TRUTH messages: the metrics are computed from the plant truth the "
                             "simulator logged, and this log has none (a golden log keeps only what the replay "
                             "needs: check it with `damperctl replay`)")
    n_u = truth[0].n_u
    for m in truth:
        if (m.n_z != len(names) or m.n_u != n_u or m.n_r != truth[0].n_r or m.n_x != truth[0].n_x or not 0 <= m.n_x <= len(m.x)
                or not 0 <= m.n_u <= len(m.force_applied) or not 0 <= m.n_r <= len(m.road)):
            raise DamperctlError(f"{path}: TRUTH seq {m.seq} holds {m.n_z} outputs / {m.n_u} actuators, the "
                                 f"plant file {len(names)} / {n_u}: log and RUN_INFO do not belong together")
    seqs = {m.seq for m in decoded["SENSORS"]}
    want = info.get("expected_samples") or 0
    if want and len(seqs) != want:
        raise DamperctlError(f"{path}: {len(seqs)} of the {want} samples RUN_INFO expects: a partial run "
                             "(killed or truncated?), no metrics from it")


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
        out.append({"scenario": name, "plant": i["scenario_plant"], "plant_sha256": i["scenario_plant_sha256"],
                    "rate_hz": i["rate_hz"], "runs": [r.entry() for r in rs]})
    return out


# ---- plots -------------------------------------------------------------------------------------

def _labels(runs):
    """Shortest labels that tell the runs of a group apart."""
    for key in (lambda r: r.info["case_id"], lambda r: f"{r.info['scenario']}/{r.info['case_id']}",
                lambda r: f"{r.info['scenario']}/{r.info['case_id']} ({r.path.parent.name}/{r.path.name})"):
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
    """|output / road| estimated from the logs (plots.estimate_frf), runs overlaid, one axis per
    comfort output (body_acc, pitch_acc, passenger_acc*)."""
    from .plots import estimate_frf
    outs = [n for n in runs[0].arr["z"] if n in ("body_acc", "pitch_acc") or n.startswith("passenger_acc")]
    if not outs or len(runs[0].arr["t"]) < 4 * 8192:
        return None
    fig, axes = plt.subplots(len(outs), 1, figsize=(8, 3.0 * len(outs)), sharex=True, squeeze=False)
    for ax, o in zip(axes[:, 0], outs):
        for r, lab in zip(runs, labels):
            f, H = estimate_frf(r.arr, o, rate_hz)
            k = (f >= f_lo) & (f <= f_hi)
            ax.loglog(f[k], np.abs(H[k]), lw=1.0, label=lab)
        ax.set_ylabel(f"|{o} / road|")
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
    sel = [(r, lab) for r, lab in zip(runs, labels)
           if any(a.get("type") == "mr_damper" for a in r.info["plant_file"].get("actuators", []))]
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
        x, xd = r.x[:, :n] @ bf, r.x[:, n:2 * n] @ bf
        F = -r.arr["force"][:, j]
        axes[0].plot(100 * x, F, lw=0.5, label=lab)
        axes[1].plot(100 * xd, F, lw=0.5, label=lab)
    for ax, xl in zip(axes, ("device displacement [cm]", "device velocity [cm/s]")):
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
        title = (f"{g[0].info['scenario']}: {road}" if len({r.info["scenario"] for r in g}) == 1 else road)
        pngs.append(time_histories(outdir, name, {lab: r.arr for lab, r in zip(labels, g)}, title))
        if g[0].info["road"].get("type") == "iso":
            p = frf_figure(outdir, name, g, labels, g[0].info["rate_hz"])
            if p:
                pngs.append(p)
        p = hysteresis_figure(outdir, name, g, labels)
        if p:
            pngs.append(p)
    return pngs


# ---- tables ------------------------------------------------------------------------------------

def fmt(v):
    if isinstance(v, list):
        return "/".join(fmt(x) for x in v)
    if isinstance(v, bool) or isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return f"{v:.5g}"
    return str(v)


def _ratio(a, b):
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        return [_ratio(x, y) for x, y in zip(a, b)]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return a / b if b else None
    return None


def unique_labels(runs):
    """scenario/road/case, with the log's directory and name where that is ambiguous."""
    labels = [r.label for r in runs]
    return [lab if labels.count(lab) == 1 else f"{lab} ({r.path.parent.name}/{r.path.name})"
            for lab, r in zip(labels, runs)]


def comparison(runs):
    """Side by side: (header, rows); one column per run, then run k / run 1 for k >= 2."""
    keys = []
    for r in runs:
        keys += [k for k in r.metrics if k not in keys]
    head = ["metric"] + [f"({k + 1}) {lab}" for k, lab in enumerate(unique_labels(runs))] + \
        [f"({k + 1})/(1)" for k in range(1, len(runs))]
    rows = []
    for k in keys:
        vals = [r.metrics.get(k) for r in runs]
        ratios = [_ratio(v, vals[0]) if vals[0] is not None and v is not None else None for v in vals[1:]]
        rows.append([k] + ["-" if v is None else fmt(v) for v in vals] +
                    ["-" if q is None else "/".join("-" if x is None else f"{x:.3f}"
                                                    for x in (q if isinstance(q, list) else [q]))
                     for q in ratios])
    return head, rows


def text_table(head, rows):
    widths = [max(len(str(c)) for c in col) for col in zip(head, *rows)]
    line = lambda row: "  ".join(str(c).ljust(w) if i == 0 else str(c).rjust(w)  # noqa: E731
                                 for i, (c, w) in enumerate(zip(row, widths)))
    return "\n".join([line(head)] + [line(r) for r in rows])


def metrics_rows(result):
    """metrics.json -> (header, rows): one row per run (like runner.table)."""
    keys = []
    for r in result["runs"]:
        keys += [k for k in r["metrics"] if k not in keys]
    head = ["road", "case", "controller"] + keys
    rows = [[r["road"], r["case"], r.get("controller", "")] + [fmt(r["metrics"][k]) if k in r["metrics"] else "-"
                                                               for k in keys] for r in result["runs"]]
    return head, rows


# ---- HTML --------------------------------------------------------------------------------------

CSS = ("body{font-family:sans-serif;max-width:1200px;margin:1.5em auto;padding:0 1em}"
       "table{border-collapse:collapse;font-size:0.8em;margin:0.5em 0}td,th{border:1px solid #bbb;padding:2px 6px;"
       "text-align:right}td:first-child,th:first-child{text-align:left}th{background:#eee}"
       "img{max-width:100%;border:1px solid #ddd;margin:0.3em 0}.ok{color:#070}.fail{color:#b00;font-weight:bold}"
       "nav a{margin-right:1em}.scroll{overflow-x:auto}")


def html_table(head, rows, cls=None):
    e = html.escape
    out = ["<div class='scroll'><table>", "<tr>" + "".join(f"<th>{e(str(h))}</th>" for h in head) + "</tr>"]
    for k, r in enumerate(rows):
        c = f" class='{cls[k]}'" if cls and cls[k] else ""
        out.append(f"<tr{c}>" + "".join(f"<td>{e(str(v))}</td>" for v in r) + "</tr>")
    return "\n".join(out + ["</table></div>"])


def html_page(title, body):
    return (f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
            f"<style>{CSS}</style></head><body>\n<h1>{html.escape(title)}</h1>\n" + "\n".join(body) +
            "\n</body></html>\n")


def img(src, alt):
    return f"<p><img src='{html.escape(str(src))}' alt='{html.escape(str(alt))}'></p>"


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
    body = [f"<p>{len(runs)} log(s); metrics recomputed from each log's RUN_INFO and logged truth "
            f"({datetime.datetime.now().isoformat(timespec='seconds')}).</p>"]
    for r in runs:
        i = r.info
        body.append(f"<p><code>{html.escape(str(r.path))}</code>: {html.escape(r.label)}, controller "
                    f"{html.escape(i['controller'])}, plant {html.escape(i['plant'])} "
                    f"({html.escape(i['plant_sha256'][:12])}), {i['mode']} at {i['rate_hz']:g} Hz"
                    f"{', source ' + html.escape(i['source_rev']) if i.get('source_rev') else ''}"
                    f"{' (no RUN_INFO: described by --scenario)' if r.legacy else ''}</p>")
    if len(runs) > 1:
        body += ["<h2>Side by side</h2>", html_table(*comparison(runs))]
    for res in results:
        body += [f"<h2>{html.escape(res['scenario'])} (metrics.json layout)</h2>", html_table(*metrics_rows(res))]
    if pngs:
        body.append("<h2>Plots</h2>")
        body += [img(p.name, p.stem) for p in pngs]
    (out / "report.html").write_text(html_page("damperctl report", body))
    return results, runs, pngs


# ---- damperctl run-report: out/report.html ------------------------------------------------------

def _read_metrics_json(path: Path) -> dict:
    """A scenario's metrics.json, checked for the layout the page needs; named DamperctlError else."""
    try:
        res = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise DamperctlError(f"{path}: not readable JSON ({e})") from None
    runs = res.get("runs") if isinstance(res, dict) else None
    if not isinstance(runs, list):
        raise DamperctlError(f"{path}: expected an object with a 'runs' list")
    for i, r in enumerate(runs):
        if not (isinstance(r, dict) and isinstance(r.get("log"), str) and isinstance(r.get("metrics"), dict)
                and "road" in r and "case" in r and "/" not in r["log"] and r["log"] not in ("", ".", "..")):
            raise DamperctlError(f"{path}: runs[{i}]: expected an object with road, case, log (a file name), metrics")
    if not isinstance(res.get("failed", []), list) or not all(isinstance(f, dict) for f in res.get("failed", [])):
        raise DamperctlError(f"{path}: 'failed' must be a list of objects")
    if not isinstance(res.get("rate_hz", 0), (int, float)):
        raise DamperctlError(f"{path}: rate_hz: expected a number (got {res.get('rate_hz')!r})")
    return res


def run_report(out: Path | None = None, check_logs=True, progress=True):
    """One HTML page over a `make run` output directory (default: out/ of the project): per scenario
    the metrics table, its plots (time histories, frequency responses, floor responses), MR
    hysteresis loops from the logs, the MR damper characterisation, log integrity per log, and a
    link to the family report."""
    out = out or root() / "out"
    import sys

    from ..logs.logcheck import check_log
    from ..sil.runner import DEFAULT_SCENARIOS
    out = Path(out)
    order = [Path(s).stem for s in DEFAULT_SCENARIOS]
    dirs = sorted((p.parent for p in out.glob("*/metrics.json")),
                  key=lambda d: (order.index(d.name) if d.name in order else len(order), d.name))
    if not dirs:
        raise DamperctlError(f"no {out}/<scenario>/metrics.json: run `make run` first")
    nav = ["<nav>"] + [f"<a href='#{html.escape(d.name)}'>{html.escape(d.name)}</a>" for d in dirs]
    family = out / "family" / "report.html"
    if family.exists():
        nav.append("<a href='family/report.html'>vehicle family report</a>")
    mrc = out / "mr_characterization"
    if (mrc / "mr_characterization.png").exists():
        nav.append("<a href='#mr_characterization'>MR damper characterisation</a>")
    nav.append("</nav>")
    body = [f"<p>Generated {datetime.datetime.now().isoformat(timespec='seconds')} from <code>{html.escape(str(out))}"
            f"</code> (source {html.escape(runinfo.source_rev() or '?')}). Every number and plot below comes from "
            "the logs of runs through the firmware and the simulator over LCM.</p>", *nav]
    failed = []
    for d in dirs:
        try:
            res = _read_metrics_json(d / "metrics.json")
        except DamperctlError as e:
            body += [f"<h2 id='{html.escape(d.name)}'>{html.escape(d.name)}</h2>",
                     f"<p class='fail'>{html.escape(str(e))}</p>"]
            failed.append(str(d / "metrics.json"))
            print(f"[run-report] {e}", file=sys.stderr, flush=True)
            continue
        body.append(f"<h2 id='{html.escape(d.name)}'>{html.escape(res.get('scenario', d.name))}</h2>")
        if res.get("failed"):
            # cases the runner gave up on (sil/runner.py: retried once, then recorded with the reason)
            body += ["<h3>Failed cases</h3>", html_table(
                ["road", "case", "attempts", "reason"],
                [[f.get("road"), f.get("case"), f.get("attempts"), f.get("reason")] for f in res["failed"]],
                ["fail"] * len(res["failed"]))]
            failed += [f"{d.name}/{f.get('road')}__{f.get('case')} (run failed)" for f in res["failed"]]
        body.append(f"<p>plant {html.escape(str(res.get('plant')))}, {res.get('rate_hz', 0):g} Hz, "
                    f"<a href='{html.escape(d.name)}/metrics.json'>metrics.json</a></p>")
        body.append(html_table(*metrics_rows(res)))
        if check_logs:
            rows, cls = [], []
            for r in res["runs"]:
                lp = d / r["log"]
                if not lp.exists():
                    rows.append([r["log"], "missing", "", ""])
                    cls.append("fail")
                    continue
                try:
                    c = check_log(lp, require_run_info=False)
                except DamperctlError as e:
                    c = {"ok": False, "problems": [str(e)], "warnings": [], "channels": {}}
                rows.append([r["log"], "OK" if c["ok"] else "FAIL", c["channels"].get("SENSORS", {}).get("count", 0),
                             "; ".join(c["problems"] + c["warnings"]) or "-"])
                cls.append("ok" if c["ok"] else "fail")
                if not c["ok"]:
                    failed.append(str(lp))
                if progress:
                    print(f"[run-report] check-log {lp.relative_to(out)}: {'OK' if c['ok'] else 'FAIL'}",
                          file=sys.stderr, flush=True)
            body += ["<h3>Log integrity (damperctl check-log)</h3>",
                     html_table(["log", "integrity", "samples", "problems / warnings"], rows, cls)]
        pngs = [p for pat in ("time_*.png", "frf_*.png", "floors_*.png") for p in sorted(d.glob(pat))]
        # MR hysteresis loops in the loop, from the logs of the runs with an MR damper
        mr_runs = []
        for r in res["runs"]:
            pf = root() / "sim" / "plants" / f"{r.get('plant', res.get('plant'))}.json"
            lp = d / r["log"]
            try:
                acts = json.loads(pf.read_text()).get("actuators", []) if lp.exists() and pf.exists() else []
                mr = any(a.get("type") == "mr_damper" for a in acts)
            except (OSError, ValueError, AttributeError, TypeError):
                mr = False                          # not a plant file: no hysteresis loop
            if mr:
                mr_runs.append(lp)
        if mr_runs:
            if progress:
                print(f"[run-report] hysteresis loops from {len(mr_runs)} logs of {d.name}", file=sys.stderr, flush=True)
            scn = root() / "scenarios" / f"{d.name}.yaml"
            runs = []
            for p in mr_runs:
                try:
                    runs.append(Run(p, scn if scn.exists() else None))
                except DamperctlError as e:       # check-log above already flags the log
                    print(f"[run-report] no hysteresis loop from {p.name}: {e}", file=sys.stderr, flush=True)
            for g in _groups(runs):
                p = hysteresis_figure(d, g[0].info["road_id"], g, _labels(g))
                if p:
                    pngs.append(p)
        body += [img(p.relative_to(out), p.stem) for p in pngs]
    if (mrc / "mr_characterization.png").exists():
        body += ["<h2 id='mr_characterization'>MR damper characterisation (damperctl-mr-char)</h2>",
                 img((mrc / "mr_characterization.png").relative_to(out), "mr_characterization")]
    if family.exists():
        body += ["<h2>Vehicle family</h2>", "<p><a href='family/report.html'>out/family/report.html</a>: frequency "
                 "responses, hump positions, comfort table, SIL frequency-response check.</p>"]
    page = out / "report.html"
    tmp = page.with_suffix(".html.part")
    tmp.write_text(html_page("damperctl: make run", body))
    tmp.replace(page)
    return page, failed
