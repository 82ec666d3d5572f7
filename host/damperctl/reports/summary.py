"""The headline summary of a `make run`: one row per scenario, road and case with the key metrics
as ratios to the reference case (passive), the acceptance figure beside each (reports.acceptance)
and PASS/FAIL. The same rows are out/summary.json, the first table of out/report.html and the
table `make run` ends with (``text``).

Only what one `make run` produced counts: ``out/run.json`` (written by ``damperctl run``) names
its run id, commit and scenarios, and a scenario folder whose metrics.json carries another run id
is left out (``current_dirs``)."""

from __future__ import annotations

import json
from pathlib import Path

from ..config.errors import DamperctlError
from ..config.root import root
from ..config.tables import cell, text_table
from ..sil.runner import DEFAULT_SCENARIOS
from .acceptance import EXTRA_FIGURES, Figure, figures_for, holds, limits_for

BUILDING_CASES = ("uncontrolled", "passive_off", "passive_on", "clipped_optimal", "ideal_active", "active_bracing")


def read_metrics(path: Path) -> dict:
    """A scenario's metrics.json, checked for the layout the page needs; named DamperctlError else."""
    try:
        res = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise DamperctlError(f"{path}: not readable JSON ({e})") from None
    runs = res.get("runs") if isinstance(res, dict) else None
    if not isinstance(runs, list):
        raise DamperctlError(f"{path}: expected an object with a 'runs' list")
    for i, r in enumerate(runs):
        if not (
            isinstance(r, dict)
            and isinstance(r.get("log"), str)
            and isinstance(r.get("metrics"), dict)
            and "road" in r
            and "case" in r
            and "/" not in r["log"]
            and r["log"] not in ("", ".", "..")
        ):
            raise DamperctlError(f"{path}: runs[{i}]: expected an object with road, case, log (a file name), metrics")
    if not isinstance(res.get("failed", []), list) or not all(isinstance(f, dict) for f in res.get("failed", [])):
        raise DamperctlError(f"{path}: 'failed' must be a list of objects")
    if not isinstance(res.get("rate_hz", 0), (int, float)):
        raise DamperctlError(f"{path}: rate_hz: expected a number (got {res.get('rate_hz')!r})")
    return res


def read_run(out: Path) -> dict | None:
    p = Path(out) / "run.json"
    if not p.exists():
        return None
    try:
        run = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise DamperctlError(f"{p}: not readable JSON ({e})") from None
    if not isinstance(run, dict) or not isinstance(run.get("scenarios", []), list):
        raise DamperctlError(f"{p}: expected an object with a 'scenarios' list")
    return run


def current_dirs(out: Path):
    """(scenario folders of this run in DEFAULT_SCENARIOS order, run.json or None, problems).
    Without run.json (an output folder from before it existed) every <name>/metrics.json counts."""
    out = Path(out)
    run = read_run(out)
    problems = []
    order = [Path(s).stem for s in DEFAULT_SCENARIOS]
    if run is None:
        dirs = [p.parent for p in out.glob("*/metrics.json")]
    else:
        dirs = []
        for name in run.get("scenarios", []):
            m = out / name / "metrics.json"
            if not m.exists():
                problems.append(f"{name}: no {m} (the run stopped before it)")
                continue
            try:
                res = read_metrics(m)
            except DamperctlError as e:
                problems.append(str(e))
                continue
            if res.get("run_id") != run.get("run_id"):
                problems.append(f"{name}: {m} is from another run")
                continue
            dirs.append(m.parent)
    dirs.sort(key=lambda d: (order.index(d.name) if d.name in order else len(order), d.name))
    return dirs, run, problems


def scenario_file(name: str, scn_dir: Path) -> Path:
    """The scenario file a result folder ran: its copy in the folder (``scenario.yaml``, written by
    the runner), else scenarios/<name>.yaml of the project."""
    own = Path(scn_dir) / "scenario.yaml"
    return own if own.is_file() else root() / "scenarios" / f"{name}.yaml"


def _road_types(name: str, res: dict, scn_dir: Path | None = None) -> dict:
    """road id -> road entry (id, type) from the scenario file, else guessed from the metrics."""
    from ..sil.scenario import load_scenario

    p = scenario_file(name, scn_dir) if scn_dir is not None else root() / "scenarios" / f"{name}.yaml"
    try:
        return {r["id"]: r for r in load_scenario(p).roads}
    except Exception:  # noqa: BLE001 (a scenario file edited since the run: guess)
        out = {}
        for r in res["runs"]:
            t = (
                "earthquake"
                if "peak_disp_m" in r["metrics"]
                else "hump"
                if "hump" in r["road"]
                else "iso"
                if "iso" in r["road"]
                else "other"
            )
            out[r["road"]] = {"id": r["road"], "type": t}
        return out


def _pick(v, index, absolute):
    vals = v if isinstance(v, list) else [v]
    if index is not None:
        vals = [vals[index]] if index < len(vals) else []
    return [abs(x) for x in vals] if absolute else list(vals)


def _value(metrics, fig: Figure, ref_metrics):
    """(worst value, is_ratio): the worst ratio to the reference, or the worst absolute value."""
    if fig.metric not in metrics:
        return None, False
    v = _pick(metrics[fig.metric], fig.index, fig.absolute)
    if fig.ref and ref_metrics is not None and fig.metric in ref_metrics:
        p = _pick(ref_metrics[fig.metric], fig.index, fig.absolute)
        ratios = [a / b for a, b in zip(v, p) if b]
        return (max(ratios) if ratios else None), True
    if not v:
        return None, False
    return (max(v) if fig.absolute or fig.ref is None else v[0] if len(v) == 1 else max(v)), False


def _extras(out: Path, name: str, run: dict, scn_dir: Path, res: dict | None = None) -> dict:
    """Figures that are not run metrics: the family FRF check (hinf on the ISO road), the size of
    the run's log and a semi-active law's % of the semi-active bound (metrics.json's
    ``semiactive_bound``, reports/semiactive.py)."""
    m = {}
    b = (res or {}).get("semiactive_bound")
    if isinstance(b, dict) and run["road"] == b.get("road") and run["case"] in b.get("cases", {}):
        m["sa_bound_pct"] = b["cases"][run["case"]]["pct_of_bound"]
    log = scn_dir / run["log"]
    if log.exists():
        m["log_mb"] = log.stat().st_size / 1e6
    chk = out / "family" / "frf_check.json"
    if chk.exists() and run["road"] == "iso_C_72kmh" and run["case"] == "hinf":
        c = json.loads(chk.read_text()).get(name)
        if c:
            m["frf_check_db"] = c["max_abs_db"]
    return m


def _load_copy(path: Path, name: str):
    """A run folder's copy of its scenario (scenario.yaml), loaded under its own name."""
    import tempfile

    from ..sil.scenario import load_scenario

    with tempfile.TemporaryDirectory() as td:
        p = Path(td) / f"{name}.yaml"
        p.write_bytes(Path(path).read_bytes())
        return load_scenario(p)


BOUND_FIGURE = Figure("wk_bound_pct", "of W_k bound", "%", ref=None)


def bound_ratio(out: Path, plant: str, road: dict, preview_s: float | None = None) -> float | None:
    """The comfort bound's W_k ratio (out/bounds/<plant>.json, ``damperctl bound``) of a road:
    without preview, or of preview time ``preview_s`` [s] when it is > 0. None when there is no
    bound of that road (ISO class and speed; not the long-wave road) or not of that preview time,
    or when the bound is no improvement (ratio >= 1)."""
    p = Path(out) / "bounds" / f"{plant}.json"
    from ..synthesis.bound import ISO_F_LO

    if not p.is_file() or road.get("type") != "iso":
        return None
    if (road.get("n_min") or 0.0) * road.get("speed_kmh", 0.0) / 3.6 < ISO_F_LO:
        return None  # a long-wave road: the bound's ISO figure does not describe it
    try:
        b = json.loads(p.read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if b.get("road") != f"ISO {road.get('class')}" or abs(b.get("speed_kmh", -1) - road.get("speed_kmh", -2)) > 1e-6:
        return None
    t = float(preview_s or 0.0)
    if t > 0:
        rows = [r for r in b.get("preview", []) if abs(r.get("t_s", -1) - t) < 1e-9]
        if not rows:
            return None
        ratio = float(rows[0]["wk_ratio"])
    else:
        ratio = float(b["no_preview"]["wk_ratio"])
    return ratio if ratio < 1.0 else None


def pct_of_bound(ratio: float, bound: float) -> float:
    """% of the way from passive (ratio 1) to the bound: 100 (1 - ratio) / (1 - bound)."""
    return 100.0 * (1.0 - ratio) / (1.0 - bound) if bound < 1.0 else float("nan")


def bound_pct(out: Path, plant: str, road: dict, case: dict | None, wk: float, wk_passive: float) -> float | None:
    """[%] of the way from passive to the comfort bound (``bound_ratio``): 100 (1 - wk / wk_passive)
    / (1 - bound ratio), against the no-preview bound, or the bound of the case's preview time
    (``preview_s`` of the case) when it previews the road. None when there is no such bound."""
    if not wk_passive:
        return None
    ratio = bound_ratio(out, plant, road, (case or {}).get("preview_s"))
    return None if ratio is None else pct_of_bound(wk / wk_passive, ratio)


def scenario_rows(out: Path, scn_dir: Path, res: dict) -> tuple[list, list]:
    """(rows, problems) of one scenario's metrics.json."""
    name = res.get("scenario", scn_dir.name)
    roads = _road_types(name, res, scn_dir)
    sfile = scenario_file(name, scn_dir)
    by = {(r["road"], r["case"]): r for r in res["runs"]}
    problems = []
    miss = sum(r["metrics"].get("commands_missing", 0) for r in res["runs"])
    if miss:
        problems.append(f"{name}: {miss} commands missing over its runs (must be 0)")
    if name == "building_el_centro":
        absent = [c for c in BUILDING_CASES if c not in {r["case"] for r in res["runs"]}]
        if absent:
            problems.append(f"{name}: cases missing: {', '.join(absent)}")
    rows = []
    ratio_of = {}  # (road, case, metric) -> ratio, for "case:<id>" limits
    pending = []
    plant, cases, road_entries = None, {}, {}
    from ..sil.scenario import load_scenario

    for f in (sfile, root() / "scenarios" / f"{name}.yaml"):
        try:  # the run's copy (scenario.yaml), else the project's file of that name
            scn = load_scenario(f) if f.name != "scenario.yaml" else _load_copy(f, name)
            plant, cases = scn.plant, {c["id"]: c for c in scn.cases}
            road_entries = {x["id"]: x for x in scn.roads}
            break
        except Exception:  # noqa: BLE001, S112 (a scenario file edited since the run: no bound figure)
            continue
    for r in res["runs"]:
        metrics = {**r["metrics"], **_extras(out, name, r, scn_dir, res)}
        road = roads.get(r["road"], {"id": r["road"], "type": "other"})
        ref_run = by.get((r["road"], "passive"))
        if plant and ref_run and r["case"] != "passive" and "body_acc_wk_rms" in metrics:
            pct = bound_pct(
                out,
                plant,
                road_entries.get(r["road"], road),
                cases.get(r["case"]),
                metrics["body_acc_wk_rms"],
                ref_run["metrics"].get("body_acc_wk_rms", 0.0),
            )
            if pct is not None:
                metrics["wk_bound_pct"] = pct
        figs = figures_for(road, metrics)
        figs += [
            f for f in EXTRA_FIGURES if f.metric in metrics and limits_for(name, r["road"], f.metric, r["case"], sfile)
        ]
        if "wk_bound_pct" in metrics:
            figs.append(BOUND_FIGURE)
        cells, is_ref = [], False
        for f in figs:
            ref = by.get((r["road"], f.ref)) if f.ref else None
            this_is_ref = f.ref == r["case"]
            is_ref |= this_is_ref
            v, is_ratio = _value(metrics, f, None if this_is_ref or ref is None else ref["metrics"])
            c = {
                "metric": f.metric,
                "label": f.label,
                "value": v,
                "ratio": is_ratio,
                "unit": "" if is_ratio else f.unit,
                "ref": f.ref if is_ratio else None,
                "index": f.index,
                "limit": None,
                "op": None,
                "ok": None,
                "limit_text": None,
            }
            if is_ratio:
                ratio_of[(r["road"], r["case"], f.metric)] = v
            lims = [
                lim
                for lim in limits_for(name, r["road"], f.metric, r["case"], sfile)
                if lim.index == f.index and (lim.ref is None) == (not is_ratio)
            ]
            if lims:
                pending.append((c, lims[0], r["road"]))
            cells.append(c)
        rows.append(
            {
                "scenario": name,
                "road": r["road"],
                "road_type": road["type"],
                "case": r["case"],
                "controller": r.get("controller"),
                "reference": is_ref and not any(c["ratio"] for c in cells),
                "figures": cells,
                "detail": f"#{name}",
                "log": f"{scn_dir.name}/{r['log']}",
                "past_bump_stop": list(r.get("past_bump_stop") or []),
            }
        )
    for c, lim, road in pending:
        limit = lim.value
        if isinstance(limit, str) and limit.startswith("case:"):
            limit = ratio_of.get((road, limit[5:], c["metric"]))
            c["limit_text"] = f"{lim.value[5:]}'s"
        c["limit"], c["op"] = limit, lim.op
        c["ok"] = None if (c["value"] is None or limit is None) else bool(holds(c["value"], lim.op, limit))
        if c["ok"] is None:
            c["ok"] = False  # a stated figure that cannot be computed fails
    for row in rows:
        oks = [c["ok"] for c in row["figures"] if c["op"]]
        row["verdict"] = ("FAIL" if not all(oks) else "PASS") if oks else ("reference" if row["reference"] else "-")
    return rows, problems


def build(out: Path | None = None, log_problems=()) -> dict:
    """The summary dict (out/summary.json layout)."""
    import datetime

    out = Path(out or root() / "out")
    dirs, run, problems = current_dirs(out)
    rows = []
    for d in dirs:
        try:
            res = read_metrics(d / "metrics.json")
        except DamperctlError as e:
            problems.append(str(e))
            continue
        r, p = scenario_rows(out, d, res)
        rows += r
        problems += p
        problems += [
            f"{res.get('scenario', d.name)}: {f.get('road')}__{f.get('case')} failed "
            f"({f.get('attempts')} attempts): {f.get('reason')}"
            for f in res.get("failed", [])
        ]
    problems += list(log_problems)
    if run is None:
        problems.insert(0, f"no {out / 'run.json'}: every scenario folder of {out} is shown, whichever run made it")
    verdicts = [r["verdict"] for r in rows]
    return {
        "run_id": (run or {}).get("run_id"),
        "commit": (run or {}).get("commit"),
        "started": (run or {}).get("started"),
        "generated": datetime.datetime.now().isoformat(timespec="seconds"),
        "pass": bool(rows) and "FAIL" not in verdicts and not problems,
        "rows": rows,
        "problems": problems,
    }


def figure_text(c) -> str:
    """One figure as the cell text: 'label value (op limit)', the comparison turned round when it
    fails ('tyre load 1.12 > 1.1')."""
    if c["value"] is None:
        v = "-"
    elif c["ratio"]:
        v = f"{c['value']:.3f}"
    else:
        v = f"{cell(c['value'], 3)} {c['unit']}".rstrip() if c["unit"] not in ("", "-") else cell(c["value"], 3)
    s = f"{c['label']} {v}"
    if c["op"]:
        lim = c["limit_text"] or ("-" if c["limit"] is None else cell(c["limit"], 3))
        op = c["op"] if c["ok"] else {"<=": ">", "<": ">="}[c["op"]]
        s += f" {op} {lim}"
    return s


def verdict_text(row) -> str:
    """The verdict cell of a row, with the corners past the bump stop when there are any
    ('PASS; past bump stop: front 171 mm > 150 mm')."""
    hits = row.get("past_bump_stop") or []
    if not hits:
        return row["verdict"]
    return f"{row['verdict']}; past bump stop: " + ", ".join(
        f"{h['corner']} {1e3 * h['peak_travel_m']:.0f} mm > {1e3 * h['bump_stop_m']:.0f} mm" for h in hits
    )


def table_rows(summary):
    """(head, rows) of the headline table; figure columns as many as the widest row."""
    cols = named_columns(summary)
    head = ["scenario", "road", "case"] + cols + ["verdict"]
    rows = []
    for r in summary["rows"]:
        by = {c["label"]: c for c in r["figures"]}
        rows.append(
            [r["scenario"], r["road"], r["case"]]
            + [figure_text(by[k]).removeprefix(k + " ") if k in by else "" for k in cols]
            + [verdict_text(r)]
        )
    return head, rows


def text(summary, page=None) -> str:
    """The table `make run` ends with: ratios to passive (the reference rows: absolute SI values),
    the acceptance figure beside each, PASS/FAIL; problems only when there are any; the page."""
    head, rows = table_rows(summary)
    lines = [
        f"run {summary['run_id'] or '?'} (commit {summary['commit'] or '?'}): ratio to passive "
        "unless a unit is shown; 'x <= L' holds, 'x > L' fails"
    ]
    lines.append(text_table(head, rows, left=len(head)))
    for p in summary["problems"]:
        lines.append(f"PROBLEM: {p}")
    n_fail = sum(r["verdict"] == "FAIL" for r in summary["rows"])
    lines.append(
        f"{'PASS' if summary['pass'] else 'FAIL'}: {sum(r['verdict'] == 'PASS' for r in summary['rows'])} "
        f"rows pass, {n_fail} fail, {len(summary['problems'])} problems"
    )
    if page:
        lines.append(f"-> {page}")
    return "\n".join(lines)


COMFORT_TRAVEL_TYRE = ("passenger_acc_wk_rms", "body_acc_wk_rms", "susp_travel_rms", "tyre_load_rms_ratio")


def verdict_charts(out: Path, summary: dict) -> list[dict]:
    """One chart per design (each controlled case of a scenario): its comfort, travel and tyre
    load on the scenario's ISO roads (road type ``iso`` in the scenario file) as ratios to passive,
    one bar per road, each with its limit line (the scenario's ``limits:``); a bar past its limit
    is red and hatched. Written to out/summary_<scenario>__<case>.png; returns
    [{"png", "scenario", "case", "caption"}] in the summary's row order."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    charts = []
    designs = dict.fromkeys((r["scenario"], r["case"]) for r in summary["rows"] if not r["reference"])
    for name, case in designs:
        rows = [
            r
            for r in summary["rows"]
            if r["scenario"] == name and r["case"] == case and r.get("road_type") == "iso" and not r["reference"]
        ]
        labels = list(
            dict.fromkeys(
                c["label"]
                for r in rows
                for c in r["figures"]
                if c["ratio"] and c["metric"] in COMFORT_TRAVEL_TYRE and c["value"] is not None
            )
        )
        if not labels:
            continue
        width = 0.8 / len(rows)
        fig, ax = plt.subplots(figsize=(max(4.5, 1.6 * len(labels) * max(1, len(rows)) / 2 + 2.0), 3.2))
        for j, r in enumerate(rows):
            by = {c["label"]: c for c in r["figures"] if c["ratio"] and c["metric"] in COMFORT_TRAVEL_TYRE}
            legend = r["road"]  # on the road's first bar
            for i, lab in enumerate(labels):
                c = by.get(lab)
                if c is None or c["value"] is None:
                    continue
                x = i - 0.4 + width * (j + 0.5)
                bad = c["ok"] is False
                ax.bar(
                    x,
                    c["value"],
                    width * 0.9,
                    color=f"C{j}",
                    edgecolor="#c0392b" if bad else "none",
                    hatch="//" if bad else None,
                    linewidth=1.5,
                    label=legend,
                )
                legend = None
                if isinstance(c["limit"], (int, float)):
                    ax.hlines(c["limit"], x - width * 0.5, x + width * 0.5, colors="k", linewidth=2)
        ax.axhline(1.0, color="0.5", linestyle="--", linewidth=0.8)
        ax.set_xticks(range(len(labels)), labels, fontsize=8)
        ax.set_ylabel("ratio to passive")
        ax.legend(fontsize=7, loc="upper left", framealpha=0.8)
        ax.set_title(f"{name}: {case} (black: limit, dashed: passive)", fontsize=9)
        fig.tight_layout()
        png = f"summary_{name}__{case}.png"
        fig.savefig(Path(out) / png, dpi=90)
        plt.close(fig)
        charts.append(
            {
                "png": png,
                "scenario": name,
                "case": case,
                "caption": f"{name}, {case}: ratios to passive on the ISO roads with their limits",
            }
        )
    return charts


def named_columns(summary: dict) -> list[str]:
    """The figure columns of the headline table: every figure label, in the order first met."""
    return list(dict.fromkeys(c["label"] for r in summary["rows"] for c in r["figures"]))
