"""Scores of a benchmark suite (issue 24): per controller the headline comfort, travel and tyre
figures (ratios to passive), every condition's, the bound, the travel flag and the scenarios'
acceptance limits judged on the ensemble means, each a mean over the suite's road seeds with a
two-sided 95 % Student-t interval; scores.json and the leaderboard (reports/suite_page.py).
Rows come from sil.suite.run_suite (results.parquet)."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import TYPE_CHECKING

from ..config.root import root
from ..models import metric_table as T
from ..sil import sweep as sw
from .summary import pct_of_bound

if TYPE_CHECKING:
    from ..sil.suite import Suite

CONFIDENCE = 0.95
# the three headline scores: name -> the per-run figure
SCORES = (
    ("comfort", "W_k RMS of the body (worst seat on the passenger models) / passive"),
    ("travel", "suspension travel RMS, worst corner / passive"),
    ("tyre", "dynamic tyre load RMS over static, worst wheel / passive"),
)


def finish(suite, rows, info, out: Path) -> dict:
    """scores.json and index.html of a finished suite run (sil.suite.run_suite) -> the scores."""
    from ..sil.runner import write_json_atomic
    from .suite_page import suite_page

    scores = score(suite, rows)
    scores["run"] = info
    scores["binary_sha256"] = info.get("binary_sha256")
    _attach_external(scores)
    write_json_atomic(Path(out) / "scores.json", scores)
    suite_page(scores, out)
    return scores


# --- scores -------------------------------------------------------------------------------------


def t_interval(values, confidence=CONFIDENCE) -> dict:
    """Mean and two-sided Student-t interval of independent samples: mean +- t_{n-1} s / sqrt(n),
    s the sample standard deviation (ddof 1). One sample: the interval is that value (``n`` says
    so); none: {}."""
    import numpy as np
    from scipy import stats

    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if not v.size:
        return {}
    m = float(v.mean())
    if v.size == 1:
        return {"mean": m, "lo": m, "hi": m, "n": 1, "half_width": 0.0}
    h = float(stats.t.ppf(0.5 + confidence / 2, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return {"mean": m, "lo": m - h, "hi": m + h, "n": int(v.size), "half_width": h}


def row_scores(r: dict) -> dict:
    """comfort, travel, tyre of one design row (ratios to its passive run; the worst corner/seat)."""

    def worst(key):
        vals = [v for k, v in r.items() if k.startswith("ratio_") and T.is_column_of(k[6:], key) and v is not None]
        return max(vals) if vals else None

    return {"comfort": r.get("wk_ratio"), "travel": worst("susp_travel_rms"), "tyre": worst("tyre_load_rms_ratio")}


def _bound_of(params_rel: str):
    """(W_k ratio, road class, speed km/h) of out/bounds/<model>.json (``damperctl bound``), or None."""
    f = root() / "out" / "bounds" / f"{Path(params_rel).stem}.json"
    if not f.is_file():
        return None
    try:
        d = json.loads(f.read_text())
        return float(d["no_preview"]["wk_ratio"]), str(d["road"]).removeprefix("ISO ").strip(), float(d["speed_kmh"])
    except (ValueError, KeyError, TypeError):
        return None


def score(suite: Suite, rows: list) -> dict:
    """scores.json: per controller (model, case) the headline scores (per seed: the mean over the
    score roads' conditions and the box points; then mean and t-interval over seeds), per condition
    and box point the same over seeds, the bound where ``damperctl bound`` wrote one, the flag
    (upper 95 % bound of travel above passive) and the acceptance limits judged on the means."""
    by_ctl = {}
    for r in rows:
        by_ctl.setdefault((r["model"], r["case"]), []).append(r)
    ok = lambda r: r["status"] == sw.STATUS_OK  # noqa: E731
    controllers = []
    for g in suite.groups:  # model order of the file, runs in their order
        for run in g.sweep.runs:
            key = (g.model, run.run)
            if key in [(c["model"], c["case"]) for c in controllers]:
                continue
            controllers.append(
                {
                    "model": g.model,
                    "case": run.run,
                    "role": run.role,
                    "controller": run.controller,
                    "plant": run.plant,
                    "params": run.params,
                    "scenario": g.scenario,
                    "actuator": run.sim_args[1] if run.sim_args else "ideal",
                    **({"external": g.external} if g.external and run.role == "design" else {}),
                }
            )
    out_ctl = []
    for c in controllers:
        rs = by_ctl.get((c["model"], c["case"]), [])
        entry = dict(c, runs=len(rs), runs_failed=sum(1 for r in rs if not ok(r)))
        if c["role"] == "baseline":
            entry["absolute"] = _passive_absolute(suite, rs)
            out_ctl.append(entry)
            continue
        entry["supervisor"] = supervisor_summary(rs)
        if "external" in c:
            entry["verdict"], entry["reasons"] = external_verdict(entry, rs)
        entry["headline"] = _headline(suite, [r for r in rs if ok(r)])
        entry["conditions"] = _conditions(suite, [r for r in rs if ok(r)])
        b = _bound_of(c["params"])
        if b is not None:
            bw, bcls, bkmh = b
            cond = f"iso_{bcls}_{bkmh:.0f}kmh"
            vals = [
                pct_of_bound(r["wk_ratio"], bw)
                for r in rs
                if ok(r)
                and r["condition"] == cond
                and r["box_point"] == _nominal(suite)
                and r.get("wk_ratio") is not None
            ]
            entry["bound"] = {
                "wk_ratio": bw,
                "condition": cond,
                "box_point": _nominal(suite),
                "pct_of_bound": t_interval(vals),
                "source": f"out/bounds/{Path(c['params']).stem}.json",
            }
        tr = entry["headline"].get("travel", {})
        entry["travel_flag"] = bool(tr) and tr["hi"] > 1.0
        entry["travel_flag_conditions"] = [
            f"{x['condition']}@{x['box_point']}"
            for x in entry["conditions"]
            if x.get("travel", {}).get("hi", 0.0) > 1.0
        ]
        out_ctl.append(entry)
    acceptance = judge_limits(suite, rows) if suite.judge_limits else []
    return {
        "suite": suite.name,
        "version": suite.version,
        "file": _rel(suite.path),
        "suite_sha256": suite.text_sha256,
        "description": suite.description,
        "confidence": CONFIDENCE,
        "interval": "two-sided Student-t over the road seeds: mean +- t(0.975, n-1) s / sqrt(n)",
        "seeds": suite.seeds,
        "score_roads": suite.score_roads,
        "box_points": suite.box,
        "roads": suite.roads,
        "scores": {k: d for k, d in SCORES},
        "runs": len(rows),
        "runs_failed": sum(1 for r in rows if not ok(r)),
        "failed_runs": [
            {k: r.get(k) for k in ("model", "condition", "seed", "box_point", "case", "status", "message")}
            for r in rows
            if not ok(r)
        ][:50],
        "controllers": out_ctl,
        "acceptance": acceptance,
    }


def supervisor_summary(rows: list) -> dict:
    """The firmware supervisor over a controller's runs (the rows' ``supervisor_*`` columns,
    sil.sweep.SUPERVISOR): runs in which it tripped, the trips, the fault bits of those runs
    (OR'ed) and their states at the end; ``reported``: runs whose batch result carried the status."""
    from ..sil.external import STATES, fault_text

    rep = [r for r in rows if r.get("status") == sw.STATUS_OK and (r.get("supervisor_trips") or 0) >= 0]
    hit = [r for r in rep if (r.get("supervisor_trips") or 0) > 0]
    bits = 0
    for r in hit:
        bits |= int(r.get("supervisor_fault_reason") or 0)
    return {
        "reported": len(rep),
        "runs_tripped": len(hit),
        "trips": sum(int(r["supervisor_trips"]) for r in hit),
        "fault_reason": bits,
        "faults_text": fault_text(bits),
        "states_at_end": sorted({STATES.get(r.get("supervisor_state"), str(r.get("supervisor_state"))) for r in hit}),
    }


def external_verdict(entry: dict, rows: list) -> tuple:
    """PASS / FAIL and the reasons of an out-of-tree controller on the suite (``damperctl suite
    --controller``): FAIL when a run failed or the firmware supervisor tripped on one (the reason
    names where, how often, the fault and the state at the end: sil.external_run.supervisor_reason,
    as ``damperctl try`` says it), the worst runs first."""
    from ..sil.external_run import supervisor_reason

    name = entry["case"]
    reasons = []
    bad = [r for r in rows if r["status"] != sw.STATUS_OK]
    for r in bad[:5]:
        reasons.append(f"{_where(r)}: run failed ({r['status']}): {r.get('message')}")
    if len(bad) > 5:
        reasons.append(f"... {len(bad)} runs failed in all")
    sup = entry["supervisor"]
    if sup["runs_tripped"]:
        hit = sorted(
            (r for r in rows if r["status"] == sw.STATUS_OK and (r.get("supervisor_trips") or 0) > 0),
            key=lambda r: (-r["supervisor_trips"], _where(r)),
        )
        reasons.append(
            f"the firmware supervisor tripped on {sup['runs_tripped']} of {sup['reported']} runs "
            f"({sup['trips']} trips): fault {sup['faults_text']}"
        )
        for r in hit[:3]:
            reasons.append(
                supervisor_reason(
                    _where(r), name, r["supervisor_trips"], int(r["supervisor_fault_reason"]), r["supervisor_state"]
                )
            )
    return ("FAIL" if reasons else "PASS"), reasons


def _where(r: dict) -> str:
    seed = "" if r.get("seed") is None else f" seed {r['seed']}"
    return f"{r['condition']}{seed} {r['box_point']}"


def _rel(p):
    try:
        return str(Path(p).resolve().relative_to(root()))
    except ValueError:
        return str(p)


def _nominal(suite):
    return "nominal" if "nominal" in suite.box else next(iter(suite.box))


def _per_seed(rows, fig):
    per = {}
    for r in rows:
        v = row_scores(r)[fig]
        if v is not None and math.isfinite(v):
            per.setdefault(r["seed"], []).append(v)
    return per


def _headline(suite, rows):
    rs = [r for r in rows if r["road"] in suite.score_roads]
    out = {}
    for fig, _ in SCORES:
        per = _per_seed(rs, fig)
        out[fig] = t_interval([sum(v) / len(v) for _, v in sorted(per.items(), key=lambda kv: (kv[0] is None, kv[0]))])
    return out


def _conditions(suite, rows):
    groups = {}
    for r in rows:
        groups.setdefault((r["road"], r["condition"], r["box_point"]), []).append(r)
    out = []
    for (road, cond, pid), rs in groups.items():
        e = {"road": road, "condition": cond, "box_point": pid}
        for fig, _ in SCORES:
            e[fig] = t_interval([row_scores(r)[fig] for r in rs])
        out.append(e)
    return out


def _passive_absolute(suite, rows):
    """The passive car's absolute figures on each condition at the nominal point (mean, interval)."""
    out = []
    nom = _nominal(suite)
    conds = {}
    for r in rows:
        if r["status"] == sw.STATUS_OK and r["box_point"] == nom:
            conds.setdefault((r["road"], r["condition"]), []).append(r)
    for (road, cond), rs in conds.items():
        keys = sorted(
            {
                k
                for r in rs
                for k in r
                if T.is_column_of(k, "body_acc_wk_rms")
                or T.is_column_of(k, "susp_travel_rms")
                or T.is_column_of(k, "tyre_load_rms_ratio")
                or T.is_column_of(k, "passenger_acc_wk_rms")
            }
        )
        out.append({"road": road, "condition": cond, **{k: t_interval([r.get(k) for r in rs]) for k in keys}})
    return out


def _limit_value(row, base, lim):
    """The figure of an acceptance limit on one run: the worst entry (or ``index``) of the metric,
    a ratio to the passive run (``ref: passive``) or absolute (``ref: null``); None when the batch
    path has no such metric (frf_check_db, log_mb, sa_bound_pct...)."""
    cols = [k for k in row if T.is_column_of(k, lim.metric) and not k.startswith("ratio_")]
    cols = [k for k in cols if k == lim.metric or re.fullmatch(re.escape(lim.metric) + r"_[A-Za-z0-9]+", k)]
    if not cols:
        return None
    if lim.index is not None:
        cols = cols[lim.index : lim.index + 1]
    final = lim.metric.endswith("_final")
    vals = []
    for k in cols:
        v = row[k]
        v = abs(v) if final else v
        if lim.ref is None:
            vals.append(v)
        else:
            b = base.get(k)
            b = abs(b) if (final and b is not None) else b
            vals.append(v / b if b else float("nan"))
    return max(vals)


def judge_limits(suite: Suite, rows: list) -> list:
    """The model scenarios' acceptance limits on the ensemble means: for every limit whose road is
    a condition of the suite (at the nominal box point), the mean over seeds of the per-seed figure
    (``_limit_value``) with its interval; pass when the mean holds."""
    from .acceptance import holds, load_limits

    nom = _nominal(suite)
    by = {}
    for r in rows:
        by[(r["model"], r["condition"], r["box_point"], r["seed"], r["case"])] = r
    out, seen = [], set()
    for g in suite.groups:
        conds = suite.roads[g.road]["conditions"]
        for lim in load_limits(root() / g.scenario, g.scenario_name):
            if lim.road not in conds or isinstance(lim.value, str) or lim.ref not in (None, "passive"):
                continue
            for run in g.sweep.designs:
                key = (g.model, lim.road, lim.metric, run.run, lim.op, lim.value)
                if key in seen or (lim.cases and run.run not in lim.cases and "*" not in lim.cases):
                    continue
                seen.add(key)
                vals, missing = [], False
                for seed in suite.seeds if suite.roads[g.road]["random"] else [None]:
                    r = by.get((g.model, lim.road, nom, seed, run.run))
                    b = by.get((g.model, lim.road, nom, seed, run.baseline))
                    if r is None or b is None or r["status"] != sw.STATUS_OK or b["status"] != sw.STATUS_OK:
                        continue
                    v = _limit_value(r, b, lim)
                    if v is None:
                        missing = True
                        break
                    vals.append(v)
                if missing:
                    continue
                ti = t_interval(vals) or {"mean": None, "lo": None, "hi": None, "n": 0, "half_width": None}
                out.append(
                    {
                        "model": g.model,
                        "case": run.run,
                        "controller": run.controller,
                        "road": lim.road,
                        "metric": lim.metric,
                        "op": lim.op,
                        "limit": lim.value,
                        "ref": lim.ref,
                        "source": lim.source,
                        **ti,
                        "pass": ti["n"] > 0 and holds(ti["mean"], lim.op, lim.value),
                        "upper_passes": ti["n"] > 0 and holds(ti["hi"], lim.op, lim.value),
                    }
                )
    return out


def _attach_external(scores: dict) -> None:
    """Robustness verdicts (out/robustness/<design>.json) and firmware cost
    (out/bench/target_cost.json) of each controller, where those files exist."""
    cost = {}
    f = root() / "out" / "bench" / "target_cost.json"
    if f.is_file():
        try:
            for d in json.loads(f.read_text()).get("designs", []):
                cost[d["name"]] = {
                    k: d.get(k)
                    for k in ("controller_instructions", "app_instructions", "app_us_at_168mhz_lower_bound", "nx")
                }
        except (ValueError, KeyError, TypeError, AttributeError):
            cost = {}
    for c in scores["controllers"]:
        if c["role"] != "design":
            continue
        if "external" in c:  # an out-of-tree controller: no robustness file; its cost is its bench's
            c["robustness"] = None
            c["firmware_cost"] = None
            continue
        rf = root() / "out" / "robustness" / f"{c['controller']}.json"
        c["robustness"] = None
        if rf.is_file():
            try:
                v = json.loads(rf.read_text())["verdict"]
                c["robustness"] = {
                    "pass": all(bool(x) for x in v.values()),
                    "verdict": v,
                    "source": f"out/robustness/{c['controller']}.json",
                }
            except (ValueError, KeyError, TypeError, AttributeError):
                c["robustness"] = None
        c["firmware_cost"] = cost.get(c["controller"])
