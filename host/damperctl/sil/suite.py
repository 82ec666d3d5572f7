"""Benchmark suites (issue 24): a frozen, versioned set of models, roads, speeds, seeds,
parameter-box points and actuator variants (suites/<name>.yaml, docs/SUITE.md), run on Dask with
the sweep machinery (``sweep.run_points``: one ``damperctl-sil-inproc --batch`` process per task).

Every figure is a ratio to the passive car of the model's scenario on the same car, road and seed
(the sweep's ``wk_ratio`` / ``ratio_<metric>`` columns), and every score is the mean over the
suite's road seeds with a two-sided 95 % Student-t interval (``t_interval``). Nothing here draws a
page (reports/suite_page.py) or talks to Dask directly (``run_suite`` takes the cluster helpers of
sil/sweep_run.py).
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import math
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from ..config.errors import ConfigError, DamperctlError
from ..config.files import ID, ID_PATTERN, Field, check, load_yaml
from ..config.root import root
from ..models import metric_table as T
from . import sweep as sw
from .scenario import load_scenario

CONFIDENCE = 0.95
# the three headline scores: (name, the per-run figure, what it is)
SCORES = (
    ("comfort", "W_k RMS of the body (worst seat on the passenger models) / passive"),
    ("travel", "suspension travel RMS, worst corner / passive"),
    ("tyre", "dynamic tyre load RMS over static, worst wheel / passive"),
)
BOX_AXES = ("payload_kg", "tyre_stiffness_scale", "spring_scale", "damping_scale", "f_max_n", "mr_force_scale")
NEUTRAL = {"payload_kg": 0.0, "f_max_n": None}  # the scales' neutral value is 1.0

SUITE_SPEC = {
    "suite": ID,
    "version": Field(int, lo=1, hi=1_000_000),
    "description": Field(str, required=False, default=""),
    "seeds": Field((list, dict)),
    "duration_s": Field(float, required=False, default=None, positive=True, hi=3600.0),
    "timeout_s": Field(float, required=False, default=120.0, positive=True, hi=3600.0),
    "batch_points": Field(int, required=False, default=8, lo=1, hi=100_000),
    "models": Field(list),
    "roads": Field(list),
    "points": Field(list),
    "scores": Field(dict),
    "limits": Field(str, choices=("scenarios", "none")),
}
MODEL_SPEC = {
    "id": ID,
    "scenario": Field(str),
    "cases": Field(list),
    "baseline": Field(str, required=False, default="passive", pattern=ID_PATTERN),
    "roads": Field(list, required=False, default=None),
    "points": Field(list, required=False, default=None),
}
ROAD_SPEC = {
    "id": ID,
    "base": ID,
    "classes": Field(list, required=False, default=None),
    "speeds_kmh": Field(list, required=False, default=None),
    "duration_s": Field(float, required=False, default=None, positive=True, hi=3600.0),
}
SEEDS_SPEC = {"first": Field(int, lo=0, hi=2**31 - 1), "count": Field(int, lo=2, hi=10_000)}
SCORES_SPEC = {"roads": Field(list)}


@dataclass
class Group:
    """One model on one suite road: a sweep of its own (one base road for every run of it)."""

    model: str
    road: str  # suite road id
    sweep: sw.Sweep  # runs, base road, rate; axes unused (the points carry their values)
    points: list  # [(point id, values, meta)] meta: condition, seed, box point id
    scenario: str  # scenario file (relative)
    limits: list  # acceptance.Limit of the model's scenario


@dataclass
class Suite:
    name: str
    version: int
    path: Path
    description: str
    text_sha256: str
    seeds: list
    groups: list  # Group
    score_roads: list  # suite road ids of the headline scores
    box: dict  # box point id -> {axis: value}
    roads: dict  # suite road id -> {"conditions": [...], "random": bool}
    timeout_s: float
    batch_points: int
    judge_limits: bool


def _err(path, key, value, problem):
    return ConfigError(path, key, value, problem)


def _seeds(path, raw) -> list:
    if isinstance(raw, dict):
        d = check(path, "seeds", raw, SEEDS_SPEC)
        return list(range(d["first"], d["first"] + d["count"]))
    if len(raw) < 2:
        raise _err(path, "seeds", raw, "at least 2 seeds (an interval needs two)")
    for i, s in enumerate(raw):
        sw._check_axis_value(path, f"seeds[{i}]", s, sw.AXES["road_seed"])
    if len(set(raw)) != len(raw):
        raise _err(path, "seeds", raw, "repeated seed")
    return [int(s) for s in raw]


def _box_points(path, raw) -> dict:
    """points: [{id, axis: value...}] or {corners: {axis: [lo, hi]}, prefix}: the 2^k corners."""
    out = {}
    for i, e in enumerate(raw):
        key = f"points[{i}]"
        if not isinstance(e, dict):
            raise _err(path, key, e, "expected a mapping {id, <axis>: value...} or {corners: {<axis>: [lo, hi]}}")
        if "corners" in e:
            extra = set(e) - {"corners", "prefix"}
            if extra:
                k = sorted(extra)[0]
                raise _err(path, f"{key}.{k}", e[k], "unknown key (allowed: corners, prefix)")
            c = e["corners"]
            if not isinstance(c, dict) or not c:
                raise _err(path, f"{key}.corners", c, "expected {<axis>: [lo, hi], ...}")
            lists = []
            for a, v in c.items():
                if a not in BOX_AXES:
                    raise _err(path, f"{key}.corners.{a}", v, f"not a parameter-box axis ({', '.join(BOX_AXES)})")
                lo, hi = (sw._check_axis_value(path, f"{key}.corners.{a}[{j}]", x, sw.AXES[a]) for j, x in
                          enumerate(sw._pair(path, f"{key}.corners.{a}", v)))
                if not lo < hi:
                    raise _err(path, f"{key}.corners.{a}", v, "needs lo < hi")
                lists.append([(a, lo, "lo"), (a, hi, "hi")])
            prefix = e.get("prefix", "corner")
            for combo in itertools.product(*lists):
                pid = prefix + "_" + "_".join(f"{a}_{tag}" for a, _, tag in combo)
                out[pid] = {a: v for a, v, _ in combo}
            continue
        pid = e.get("id")
        if not isinstance(pid, str) or not re.fullmatch(ID_PATTERN, pid):
            raise _err(path, f"{key}.id", pid, "expected a point id (letters, digits, _ . -)")
        vals = {}
        for a, v in e.items():
            if a == "id":
                continue
            if a not in BOX_AXES:
                raise _err(path, f"{key}.{a}", v, f"not a parameter-box axis ({', '.join(BOX_AXES)})")
            vals[a] = sw._check_axis_value(path, f"{key}.{a}", v, sw.AXES[a])
        if pid in out:
            raise _err(path, f"{key}.id", pid, "duplicate point id")
        out[pid] = vals
    if not out:
        raise _err(path, "points", raw, "no points (give at least {id: nominal})")
    return out


def _road_conditions(path, i, r, base) -> tuple:
    """(conditions [(id, values)], random) of one suite road on one scenario's base road."""
    key = f"roads[{i}]"
    if r["classes"] is None and r["speeds_kmh"] is None:
        rid = r["id"]
        return [(rid, {})], base["type"] == "iso"
    if base["type"] != "iso":
        raise _err(path, f"{key}.base", r["base"], f"classes / speeds_kmh need an ISO base road (is {base['type']})")
    classes = r["classes"] or [base["class"]]
    speeds = r["speeds_kmh"] or [base["speed_kmh"]]
    cls = [sw._check_axis_value(path, f"{key}.classes[{j}]", c, sw.AXES["road_class"]) for j, c in enumerate(classes)]
    spd = [sw._check_axis_value(path, f"{key}.speeds_kmh[{j}]", v, sw.AXES["speed_kmh"]) for j, v in enumerate(speeds)]
    if len(set(cls)) != len(cls) or len(set(spd)) != len(spd):
        raise _err(path, key, r, "repeated class or speed")
    return [(f"iso_{c}_{v:.0f}kmh", {"road_class": c, "speed_kmh": v}) for c in cls for v in spd], True


def load_suite(path) -> Suite:
    """Check a suite file (ConfigError naming file, key and value) and expand its runs."""
    from ..reports.acceptance import load_limits

    path = Path(path)
    if not path.is_file():
        raise DamperctlError(f"{path}: no such suite file (suites/<name>.yaml, docs/SUITE.md)")
    d = check(path, "", load_yaml(path), SUITE_SPEC)
    if path.stem != d["suite"]:
        raise _err(path, "suite", d["suite"], f"must equal the file name {path.stem!r}")
    seeds = _seeds(path, d["seeds"])
    box = _box_points(path, d["points"])
    roads = [check(path, f"roads[{i}]", r, ROAD_SPEC) for i, r in enumerate(d["roads"])]
    road_ids = [r["id"] for r in roads]
    if not roads:
        raise _err(path, "roads", d["roads"], "no roads")
    if len(set(road_ids)) != len(road_ids):
        raise _err(path, "roads", road_ids, "duplicate road id")
    sc = check(path, "scores", d["scores"], SCORES_SPEC)
    for j, rid in enumerate(sc["roads"]):
        if rid not in road_ids:
            raise _err(path, f"scores.roads[{j}]", rid, f"not a road of the suite ({', '.join(road_ids)})")
    if not sc["roads"]:
        raise _err(path, "scores.roads", sc["roads"], "name at least one road")
    if not d["models"]:
        raise _err(path, "models", d["models"], "no models")
    index = sw.plant_params_index(str(root()))
    groups, model_ids, road_info = [], [], {}
    for i, m in enumerate(d["models"]):
        m = check(path, f"models[{i}]", m, MODEL_SPEC)
        if m["id"] in model_ids:
            raise _err(path, f"models[{i}].id", m["id"], "duplicate model id")
        model_ids.append(m["id"])
        sp = root() / m["scenario"]
        if not sp.is_file():
            raise _err(path, f"models[{i}].scenario", m["scenario"], f"no such file ({sp})")
        scn = load_scenario(sp)
        cases = {c["id"]: c for c in scn.cases}
        if m["baseline"] not in cases or cases[m["baseline"]]["controller"] != "passive":
            raise _err(path, f"models[{i}].baseline", m["baseline"], f"no passive case of {m['scenario']}")
        if not m["cases"]:
            raise _err(path, f"models[{i}].cases", m["cases"], "no cases")
        runs, baselines = [], {}
        for j, cid in enumerate(m["cases"]):
            k = f"models[{i}].cases[{j}]"
            if cid not in cases:
                raise _err(path, k, cid, f"no case of {m['scenario']} (cases: {', '.join(cases)})")
            case = cases[cid]
            if case["controller"] == "passive":
                raise _err(path, k, cid, "is the passive car (the baseline of every point): name a controlled case")
            stems = []
            for c in (cases[m["baseline"]], case):
                stem = scn.case_plant_file(c).stem
                if stem not in index:
                    raise _err(path, k, cid, f"plant {stem!r} is built by no vehicle parameter file of params/")
                stems.append(stem)
            bid = f"passive@{stems[0]}"
            baselines.setdefault(bid, sw.Run(bid, "baseline", "passive", stems[0], index[stems[0]]))
            if any(r.run == cid for r in runs):
                raise _err(path, k, cid, "repeated case")
            runs.append(sw.Run(cid, "design", case["controller"], stems[1], index[stems[1]], baseline=bid,
                               sim_args=sw.actuator_args(case)))
        runs = list(baselines.values()) + runs
        m_roads = m["roads"] if m["roads"] is not None else road_ids
        for j, rid in enumerate(m_roads):
            if rid not in road_ids:
                raise _err(path, f"models[{i}].roads[{j}]", rid, f"not a road of the suite ({', '.join(road_ids)})")
        m_points = m["points"] if m["points"] is not None else list(box)
        for j, pid in enumerate(m_points):
            if pid not in box:
                raise _err(path, f"models[{i}].points[{j}]", pid, f"not a point of the suite ({', '.join(box)})")
        for pid in m_points:  # a box axis must change every car of the model
            if "mr_force_scale" in box[pid] and not any(
                "mr_damper" in sw._base_params(str(root() / r.params)).devices for r in runs
            ):
                raise _err(path, f"models[{i}].points", pid,
                           f"point {pid} sets mr_force_scale but no car of model {m['id']} has an MR damper")
            for a in box[pid]:
                for r in runs:
                    try:
                        sw.axis_parameters(str(root() / r.params), a)
                    except DamperctlError as e:
                        raise _err(path, f"models[{i}].points", pid, str(e)) from None
        lim = load_limits(sp, scn.name) if d["limits"] == "scenarios" else []
        for ri, r in enumerate(roads):
            if r["id"] not in m_roads:
                continue
            base = next((x for x in scn.roads if x["id"] == r["base"]), None)
            if base is None:
                raise _err(path, f"roads[{ri}].base", r["base"],
                           f"no road of {m['scenario']} (model {m['id']}; roads: "
                           f"{', '.join(x['id'] for x in scn.roads)}); restrict the model's roads: instead")
            if base["type"] == "earthquake":
                raise _err(path, f"roads[{ri}].base", r["base"], "suites cover the vehicle designs")
            dur = r["duration_s"] or (d["duration_s"] if base["type"] == "iso" else None) or base["duration_s"]
            conds, random = _road_conditions(path, ri, r, base)
            info = road_info.setdefault(r["id"], {"conditions": [c for c, _ in conds], "random": random})
            if info["random"] != random:
                raise _err(path, f"roads[{ri}].base", r["base"], "an ISO road for one model and not for another")
            road = dict(base, duration_s=dur)
            pts = []
            for cond, cvals in conds:
                for seed in seeds if random else [None]:
                    for pid in m_points:
                        vals = dict(cvals, **box[pid])
                        if seed is not None:
                            vals["road_seed"] = seed
                        pts.append((len(pts), vals, {"condition": cond, "seed": seed, "box_point": pid}))
            sweep = sw.Sweep(f"{d['suite']}-{m['id']}-{r['id']}", path, "", "grid", len(pts), None, {}, runs,
                             road, scn.rate_hz, scn.substeps, d["timeout_s"], d["batch_points"], "")
            groups.append(Group(m["id"], r["id"], sweep, pts, m["scenario"], lim))
    for rid in sc["roads"]:
        if rid not in road_info:
            raise _err(path, "scores.roads", rid, "no model runs this road")
    return Suite(d["suite"], d["version"], path, d["description"], hashlib.sha256(path.read_bytes()).hexdigest(),
                 seeds, groups, sc["roads"], box, road_info, d["timeout_s"], d["batch_points"],
                 d["limits"] == "scenarios")


def n_runs(suite: Suite) -> int:
    return sum(len(g.points) * len(g.sweep.runs) for g in suite.groups)


# --- running ------------------------------------------------------------------------------------


def tasks(suite: Suite):
    """[(plan, chunk of points, group index)]: the Dask tasks, in a fixed order."""
    out = []
    for gi, g in enumerate(suite.groups):
        pl = sw.plan(g.sweep)
        bare = [(pid, vals) for pid, vals, _ in g.points]
        for i in range(0, len(bare), suite.batch_points):
            out.append((pl, bare[i : i + suite.batch_points], gi))
    return out


def _annotate(suite: Suite, gi: int, rows: list) -> list:
    g = suite.groups[gi]
    meta = {pid: m for pid, _, m in g.points}
    vals = {pid: v for pid, v, _ in g.points}
    out = []
    for r in rows:
        m = meta[r["point"]]
        box = suite.box[m["box_point"]]
        row = {"model": g.model, "road": g.road, "condition": m["condition"], "seed": m["seed"],
               "box_point": m["box_point"], "speed_kmh": vals[r["point"]].get("speed_kmh", g.sweep.road["speed_kmh"]),
               **{a: box.get(a) for a in BOX_AXES}}
        row.update({k: v for k, v in r.items() if k != "point"})
        row["case"] = row.pop("run")
        out.append(row)
    return out


def run_suite(path, workers=None, scheduler=None, out=None, progress=True, page=None):
    """Run a suite file -> (scores dict, out dir). ``page(scores, out)`` writes the leaderboard."""
    from .sweep_run import _n_workers, _start_cluster

    t0 = time.monotonic()
    suite = load_suite(path)
    checked = {}
    for g in suite.groups:
        for r in g.sweep.runs:
            checked.setdefault(r.plant, r)
    sw.check_nominal_plants(sw.Sweep("", suite.path, "", "grid", 0, None, {}, list(checked.values()), {}, 0, 0, 0, 0, ""))
    out = Path(out) if out else root() / "out" / "suite" / suite.name
    out.mkdir(parents=True, exist_ok=True)
    todo = tasks(suite)
    total = n_runs(suite)
    client, cluster, where = _start_cluster(workers, scheduler)
    rows = []
    try:
        if cluster is not None:
            client.wait_for_workers(len(cluster.workers), timeout=120)
        n_w = _n_workers(client)
        t_r = time.monotonic()
        rows = _run(client, suite, todo, progress, total)
        runs_s = time.monotonic() - t_r
    finally:
        try:
            client.close()
            if cluster is not None:
                cluster.close()
        except Exception:  # noqa: BLE001 (shutting down: nothing left to save)
            pass
    rows = sort_rows(rows)
    write_results(out / "results.parquet", rows)
    scores = score(suite, rows)
    wall = time.monotonic() - t0
    scores["run"] = {"runs": len(rows), "wall_s": wall, "runs_s": runs_s, "runs_per_s": len(rows) / runs_s if runs_s > 0 else 0.0,
                     "workers": n_w, "cluster": where, "loadavg_1min": _loadavg()}
    _attach_external(scores)
    from .runner import write_json_atomic

    write_json_atomic(out / "scores.json", scores)
    if page:
        page(scores, out)
    return scores, out


def _loadavg():
    try:
        import os

        return os.getloadavg()[0]
    except OSError:
        return None


def _run(client, suite, todo, progress, total):
    from distributed import as_completed

    futures = [
        client.submit(sw.run_points, pl, chunk, pure=False, retries=2, key=f"suite-{suite.name}-{i:06d}")
        for i, (pl, chunk, _) in enumerate(todo)
    ]
    group_of = {f.key: gi for f, (_, _, gi) in zip(futures, todo)}
    chunk_of = {f.key: (pl, c) for f, (pl, c, _) in zip(futures, todo)}
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total, unit="run", file=sys.stderr, dynamic_ncols=True,
                   mininterval=0.5 if sys.stderr.isatty() else 10.0, desc=f"suite {suite.name}", smoothing=0.1)
    rows, failed = [], 0
    for fut in as_completed(futures):
        if fut.status == "finished":
            got = fut.result()
        else:
            from .sweep_run import _task_error_row

            try:
                err = fut.exception()
            except BaseException as e:  # noqa: BLE001 (cancelled: the scheduler lost it)
                err = e
            pl, chunk = chunk_of[fut.key]
            got = [_task_error_row(pl, pid, vals, run, f"{type(err).__name__}: {err}")
                   for pid, vals in chunk for run in pl["runs"]]
        got = _annotate(suite, group_of[fut.key], got)
        rows.extend(got)
        failed += sum(1 for r in got if r["status"] != sw.STATUS_OK)
        if bar:
            bar.set_postfix(failed=failed, refresh=False)
            bar.update(len(got))
        fut.release()
    if bar:
        bar.close()
    return rows


HEAD = ("model", "road", "condition", "seed", "box_point", "case", "role", "controller", "plant", "speed_kmh",
        *BOX_AXES, "status", "exit_code", "message", *sw.COUNTS)


def sort_rows(rows):
    key = lambda r: (r["model"], r["road"], r["condition"], r["box_point"], -1 if r["seed"] is None else r["seed"],  # noqa: E731
                     r["role"] != "baseline", r["case"])
    return sorted(rows, key=key)


def column_unit(col: str) -> str:
    """The unit of a results column: the metric table's for a metric column (``key`` or
    ``key_<location>``), "1" for a ratio, else the box axis's."""
    if col == "wk_ratio" or col.startswith("ratio_"):
        return "1 (controlled / passive)"
    units = {"payload_kg": "kg", "f_max_n": "N", "speed_kmh": "km/h", "tyre_stiffness_scale": "1",
             "spring_scale": "1", "damping_scale": "1", "mr_force_scale": "1", "peak_travel_m": "m"}
    if col in units:
        return units[col]
    for m in sorted(T.TABLE, key=lambda m: -len(m.key)):
        if T.is_column_of(col, m.key):
            return m.unit
    return ""


def write_results(path: Path, rows):
    """results.parquet: one row per (model, road condition, seed, box point, case), a fixed column
    order, each metric column's unit in its Arrow field metadata (``unit``)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rest = sorted({k for r in rows for k in r} - set(HEAD))
    strings = {"model", "road", "condition", "box_point", "case", "role", "controller", "plant", "status", "message"}
    ints = {"seed", "exit_code", *sw.COUNTS}
    fields, cols = [], []
    for k in (*HEAD, *rest):
        t = pa.string() if k in strings else pa.int64() if k in ints else pa.bool_() if k == "past_bump_stop" else pa.float64()
        u = column_unit(k)
        fields.append(pa.field(k, t, metadata={"unit": u} if u else None))
        cols.append(pa.array([r.get(k) for r in rows], type=t))
    table = pa.Table.from_arrays(cols, schema=pa.schema(fields))
    tmp = path.with_suffix(".parquet.part")
    pq.write_table(table, tmp)
    tmp.replace(path)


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


def pct_of_bound(ratio: float, bound: float) -> float:
    """% of the way from passive (ratio 1) to the bound: 100 (1 - ratio) / (1 - bound)."""
    return 100.0 * (1.0 - ratio) / (1.0 - bound) if bound < 1.0 else float("nan")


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
            controllers.append({"model": g.model, "case": run.run, "role": run.role, "controller": run.controller,
                                "plant": run.plant, "params": run.params, "scenario": g.scenario,
                                "actuator": run.sim_args[1] if run.sim_args else "ideal"})
    out_ctl = []
    for c in controllers:
        rs = by_ctl.get((c["model"], c["case"]), [])
        entry = dict(c, runs=len(rs), runs_failed=sum(1 for r in rs if not ok(r)))
        if c["role"] == "baseline":
            entry["absolute"] = _passive_absolute(suite, rs)
            out_ctl.append(entry)
            continue
        entry["headline"] = _headline(suite, [r for r in rs if ok(r)])
        entry["conditions"] = _conditions(suite, [r for r in rs if ok(r)])
        b = _bound_of(c["params"])
        if b is not None:
            bw, bcls, bkmh = b
            cond = f"iso_{bcls}_{bkmh:.0f}kmh"
            vals = [pct_of_bound(r["wk_ratio"], bw) for r in rs
                    if ok(r) and r["condition"] == cond and r["box_point"] == _nominal(suite)]
            entry["bound"] = {"wk_ratio": bw, "condition": cond, "box_point": _nominal(suite),
                              "pct_of_bound": t_interval(vals), "source": f"out/bounds/{Path(c['params']).stem}.json"}
        tr = entry["headline"].get("travel", {})
        entry["travel_flag"] = bool(tr) and tr["hi"] > 1.0
        entry["travel_flag_conditions"] = [f"{x['condition']}@{x['box_point']}" for x in entry["conditions"]
                                           if x.get("travel", {}).get("hi", 0.0) > 1.0]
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
        "failed_runs": [{k: r.get(k) for k in ("model", "condition", "seed", "box_point", "case", "status", "message")}
                        for r in rows if not ok(r)][:50],
        "controllers": out_ctl,
        "acceptance": acceptance,
    }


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
        keys = sorted({k for r in rs for k in r if T.is_column_of(k, "body_acc_wk_rms") or T.is_column_of(k, "susp_travel_rms")
                       or T.is_column_of(k, "tyre_load_rms_ratio") or T.is_column_of(k, "passenger_acc_wk_rms")})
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
    from ..reports.acceptance import holds

    nom = _nominal(suite)
    by = {}
    for r in rows:
        by[(r["model"], r["condition"], r["box_point"], r["seed"], r["case"])] = r
    out, seen = [], set()
    for g in suite.groups:
        conds = suite.roads[g.road]["conditions"]
        for lim in g.limits:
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
                out.append({"model": g.model, "case": run.run, "controller": run.controller, "road": lim.road,
                            "metric": lim.metric, "op": lim.op, "limit": lim.value,
                            "ref": lim.ref, "source": lim.source, **ti,
                            "pass": ti["n"] > 0 and holds(ti["mean"], lim.op, lim.value),
                            "upper_passes": ti["n"] > 0 and holds(ti["hi"], lim.op, lim.value)})
    return out


def _attach_external(scores: dict) -> None:
    """Robustness verdicts (out/robustness/<design>.json) and firmware cost
    (out/bench/target_cost.json) of each controller, where those files exist."""
    cost = {}
    f = root() / "out" / "bench" / "target_cost.json"
    if f.is_file():
        try:
            for d in json.loads(f.read_text()).get("designs", []):
                cost[d["name"]] = {k: d.get(k) for k in ("controller_instructions", "app_instructions",
                                                          "app_us_at_168mhz_lower_bound", "nx")}
        except (ValueError, KeyError, TypeError, AttributeError):
            cost = {}
    for c in scores["controllers"]:
        if c["role"] != "design":
            continue
        rf = root() / "out" / "robustness" / f"{c['controller']}.json"
        c["robustness"] = None
        if rf.is_file():
            try:
                v = json.loads(rf.read_text())["verdict"]
                c["robustness"] = {"pass": all(bool(x) for x in v.values()), "verdict": v,
                                   "source": f"out/robustness/{c['controller']}.json"}
            except (ValueError, KeyError, TypeError, AttributeError):
                c["robustness"] = None
        c["firmware_cost"] = cost.get(c["controller"])


def group_summary(suite: Suite) -> list:
    """[(model, road, points, runs per point)] (``damperctl suite --list``)."""
    return [(g.model, g.road, len(g.points), len(g.sweep.runs)) for g in suite.groups]


_ = dataclasses  # (kept for Run/Sweep construction by callers)


def estimate(path, out_json=None, points_per_group=1, progress=True) -> dict:
    """The suite's CPU cost, measured (``damperctl suite --estimate``): the first
    ``points_per_group`` points of every (model, road) group run serially through
    ``sweep.run_points`` (no Dask), their CPU seconds (this process and the batch process:
    as sweep_bench.timed_task) per run, times the group's runs. ``idle_wall_s_2_cores`` is the total
    over 2 cores (what an idle 2-core machine needs, Dask overhead aside); ``wall_s`` what the
    sample took here, with the load average (a busy machine stretches wall time, not CPU time)."""
    import os

    from .runner import write_json_atomic
    suite = load_suite(path)
    t0 = time.monotonic()
    groups, total_cpu, total_runs = [], 0.0, 0
    g0 = suite.groups[0]  # warm-up, not timed: imports and caches (as sweep_bench's warm-up task)
    sw.run_points(sw.plan(g0.sweep), [(pid, vals) for pid, vals, _ in g0.points[:1]])
    for g in suite.groups:
        pl = sw.plan(g.sweep)
        chunk = [(pid, vals) for pid, vals, _ in g.points[:points_per_group]]
        t = os.times()
        got = sw.run_points(pl, chunk)
        u = os.times()
        cpu = (u.user + u.system + u.children_user + u.children_system) - (
            t.user + t.system + t.children_user + t.children_system
        )
        n = len(got)
        bad = [f"{r['run']}: {r['status']} {r['message']}" for r in got if r["status"] != sw.STATUS_OK]
        runs = len(g.points) * len(g.sweep.runs)
        per = cpu / n
        groups.append({"model": g.model, "road": g.road, "duration_s": g.sweep.road["duration_s"],
                       "runs": runs, "sample_runs": n, "sample_failed": bad, "cpu_s_per_run": per, "cpu_s": per * runs})
        total_cpu += per * runs
        total_runs += runs
        if progress:
            print(f"[suite estimate] {g.model} {g.road}: {per * 1e3:.0f} ms CPU per run x {runs} runs"
                  + (f"; FAILED in the sample: {bad}" if bad else ""), file=sys.stderr)
    res = {"suite": suite.name, "version": suite.version, "runs": total_runs, "cpu_s": total_cpu,
           "idle_wall_s_2_cores": total_cpu / 2.0, "idle_runs_per_s_2_cores": 2.0 * total_runs / total_cpu,
           "wall_s": time.monotonic() - t0, "loadavg_1min": os.getloadavg()[0], "cpu_count": os.cpu_count(),
           "points_per_group": points_per_group, "groups": groups}
    if out_json:
        Path(out_json).parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(Path(out_json), res)
    return res
