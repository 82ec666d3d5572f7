"""Benchmark suites (issue 24): a frozen, versioned set of models, roads, speeds, seeds,
parameter-box points and actuator variants (suites/<name>.yaml, docs/SUITE.md), run on Dask with
the sweep machinery (``sweep.run_points``: one ``damperctl-sil-inproc --batch`` process per task).

Every figure is a ratio to the passive car of the model's scenario on the same car, road and seed
(the sweep's ``wk_ratio`` / ``ratio_<metric>`` columns), and every score is the mean over the
suite's road seeds with a two-sided 95 % Student-t interval (reports/suite_scores.py, which also
draws the leaderboard: reports sit above sil). ``run_suite`` uses the cluster helpers of
sil/sweep_run.py.
"""

from __future__ import annotations

import hashlib
import itertools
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
    scenario_name: str
    # an out-of-tree controller's group (add_controller): its in-process SIL binary, and what the
    # scores say of it ({"dir", "name", "bench"}); None: the project's build
    binary: str | None = None
    external: dict | None = None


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
                lo, hi = (
                    sw._check_axis_value(path, f"{key}.corners.{a}[{j}]", x, sw.AXES[a])
                    for j, x in enumerate(sw._pair(path, f"{key}.corners.{a}", v))
                )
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
            runs.append(
                sw.Run(
                    cid,
                    "design",
                    case["controller"],
                    stems[1],
                    index[stems[1]],
                    baseline=bid,
                    sim_args=sw.actuator_args(case),
                )
            )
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
                raise _err(
                    path,
                    f"models[{i}].points",
                    pid,
                    f"point {pid} sets mr_force_scale but no car of model {m['id']} has an MR damper",
                )
            for a in box[pid]:
                for r in runs:
                    try:
                        sw.axis_parameters(str(root() / r.params), a)
                    except DamperctlError as e:
                        raise _err(path, f"models[{i}].points", pid, str(e)) from None
        for ri, r in enumerate(roads):
            if r["id"] not in m_roads:
                continue
            base = next((x for x in scn.roads if x["id"] == r["base"]), None)
            if base is None:
                raise _err(
                    path,
                    f"roads[{ri}].base",
                    r["base"],
                    f"no road of {m['scenario']} (model {m['id']}; roads: "
                    f"{', '.join(x['id'] for x in scn.roads)}); restrict the model's roads: instead",
                )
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
            sweep = sw.Sweep(
                f"{d['suite']}-{m['id']}-{r['id']}",
                path,
                "",
                "grid",
                len(pts),
                None,
                {},
                runs,
                road,
                scn.rate_hz,
                scn.substeps,
                d["timeout_s"],
                d["batch_points"],
                "",
            )
            groups.append(Group(m["id"], r["id"], sweep, pts, m["scenario"], scn.name))
    for rid in sc["roads"]:
        if rid not in road_info:
            raise _err(path, "scores.roads", rid, "no model runs this road")
    return Suite(
        d["suite"],
        d["version"],
        path,
        d["description"],
        hashlib.sha256(path.read_bytes()).hexdigest(),
        seeds,
        groups,
        sc["roads"],
        box,
        road_info,
        d["timeout_s"],
        d["batch_points"],
        d["limits"] == "scenarios",
    )


def add_controller(suite: Suite, c) -> Suite:
    """The suite restricted to the models whose designs run the plant of the out-of-tree
    controller ``c`` (sil/external.py, built: ``c.inproc``), with, for each of their (model, road)
    groups, one group more: the model's passive car and the controller on its plant (ideal
    actuator), through ``c.inproc`` (the firmware core with the controller, the project's plant
    loop). Its passive runs repeat the model group's (run_suite checks they agree and keeps one);
    the controller is scored as one more case of the model (reports/suite_scores.py).
    ControllerError when no model runs the plant or the name is a case of a model."""
    import dataclasses

    from .external import ControllerError

    extra, models = [], []
    for g in suite.groups:
        mine = [r for r in g.sweep.designs if r.plant == c.plant]
        if not mine:
            continue
        if any(r.run == c.name for r in g.sweep.runs):
            raise ControllerError(
                f"{c.folder / 'controller.yaml'}: name: {c.name} is a case of model {g.model} of suite "
                f"{suite.name} ({', '.join(r.run for r in g.sweep.runs)}): choose another name"
            )
        base = next(r for r in g.sweep.runs if r.run == mine[0].baseline)
        run = sw.Run(c.name, "design", c.name, c.plant, mine[0].params, baseline=base.run)
        sweep = dataclasses.replace(g.sweep, name=f"{g.sweep.name}+{c.name}", runs=[base, run])
        ext = {"name": c.name, "dir": str(c.folder), "plant": c.plant, "bench": dict(c.bench)}
        extra.append(dataclasses.replace(g, sweep=sweep, binary=str(c.inproc), external=ext))
        if g.model not in models:
            models.append(g.model)
    if not extra:
        runs = sorted({f"{g.model}: {', '.join(sorted({r.plant for r in g.sweep.designs}))}" for g in suite.groups})
        raise ControllerError(
            f"{c.folder / 'controller.yaml'}: plant: no model of suite {suite.name} runs plant {c.plant} "
            f"(the models' design plants: {'; '.join(runs)})"
        )
    groups = [g for g in suite.groups if g.model in models] + extra
    return dataclasses.replace(
        suite, groups=groups, roads={k: v for k, v in suite.roads.items() if any(g.road == k for g in groups)}
    )


def n_runs(suite: Suite) -> int:
    return sum(len(g.points) * len(g.sweep.runs) for g in suite.groups)


# --- running ------------------------------------------------------------------------------------


def tasks(suite: Suite):
    """[(plan, chunk of points, group index)]: the Dask tasks, in a fixed order."""
    out = []
    for gi, g in enumerate(suite.groups):
        pl = sw.plan(g.sweep)
        if g.binary:  # an out-of-tree controller's build (add_controller)
            pl.update(binary=g.binary, binary_sha256=sw.binary_sha256(root(), g.binary))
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
        row = {
            "model": g.model,
            "road": g.road,
            "condition": m["condition"],
            "seed": m["seed"],
            "box_point": m["box_point"],
            "speed_kmh": vals[r["point"]].get("speed_kmh", g.sweep.road["speed_kmh"]),
            **{a: box.get(a) for a in BOX_AXES},
        }
        row.update({k: v for k, v in r.items() if k != "point"})
        row["case"] = row.pop("run")
        row["_group"] = gi  # run_suite's (merge_external), not a column
        out.append(row)
    return out


def merge_external(suite: Suite, rows: list) -> list:
    """The rows of a run with an out-of-tree controller (add_controller): its groups' passive runs
    went through the controller's build; where both are ok they must equal the model group's
    passive runs through the project's build (the same plant loop; the passive firmware outputs
    nothing), and are then dropped, so each passive car is one row. DamperctlError when they
    differ (the two builds would not share the car)."""
    key = lambda r: (r["model"], r["road"], r["condition"], r["seed"], r["box_point"], r["case"])  # noqa: E731
    ours = {key(r): r for r in rows if not suite.groups[r["_group"]].binary}
    out = []
    for r in rows:
        g = suite.groups[r.pop("_group")]
        if g.binary and r["role"] == "baseline":
            o = ours.get(key(r))
            if o is not None and o["status"] == r["status"] == sw.STATUS_OK:
                diff = [k for k in sorted(set(o) | set(r)) if k in sw.COUNTS or isinstance(o.get(k), float)]
                diff = [k for k in diff if o.get(k) != r.get(k) and not (o.get(k) != o.get(k) and r.get(k) != r.get(k))]
                if diff:
                    raise DamperctlError(
                        f"{g.binary}: the passive car of {r['model']} {r['condition']} seed {r['seed']} "
                        f"{r['box_point']} differs from the project's build ({diff[0]}: {r.get(diff[0])!r} vs "
                        f"{o.get(diff[0])!r}): rebuild the controller after `make build`"
                    )
            if o is not None:
                continue
        out.append(r)
    return out


def run_suite(path, workers=None, scheduler=None, out=None, progress=True, controller=None):
    """Run a suite file on Dask and write OUT/results.parquet -> (suite, rows, run info, out dir).
    ``controller``: an out-of-tree controller, built (sil/external.build_controller): the suite's
    models that run its plant, with it (``add_controller``); default OUT out/suite/<suite>+<name>.
    The scores, scores.json and the leaderboard are reports.suite_scores.finish's."""
    from .sweep_run import _n_workers, _start_cluster

    t0 = time.monotonic()
    suite = load_suite(path)
    if controller is not None:
        suite = add_controller(suite, controller)
    checked = {}
    for g in suite.groups:
        for r in g.sweep.runs:
            checked.setdefault(r.plant, r)
    sw.check_nominal_plants(
        sw.Sweep("", suite.path, "", "grid", 0, None, {}, list(checked.values()), {}, 0, 0, 0, 0, "")
    )
    name = suite.name + (f"+{controller.name}" if controller is not None else "")
    out = Path(out) if out else root() / "out" / "suite" / name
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
    rows = sort_rows(merge_external(suite, rows))
    write_results(out / "results.parquet", rows)
    info = {
        "runs": len(rows),
        "wall_s": time.monotonic() - t0,
        "runs_s": runs_s,
        "runs_per_s": len(rows) / runs_s if runs_s > 0 else 0.0,
        "workers": n_w,
        "cluster": where,
        "loadavg_1min": _loadavg(),
        # what ran: the firmware core with its generated gains and the simulator, one binary
        "binary_sha256": sw.binary_sha256(root()),
    }
    if controller is not None:
        info["controller_binary_sha256"] = sw.binary_sha256(root(), controller.inproc)
    return suite, rows, info, out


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

        bar = tqdm(
            total=total,
            unit="run",
            file=sys.stderr,
            dynamic_ncols=True,
            mininterval=0.5 if sys.stderr.isatty() else 10.0,
            desc=f"suite {suite.name}",
            smoothing=0.1,
        )
    from .sweep_run import future_rows

    rows, failed = [], 0
    for fut in as_completed(futures):
        got = _annotate(suite, group_of[fut.key], future_rows(fut, *chunk_of[fut.key]))
        rows.extend(got)
        failed += sum(1 for r in got if r["status"] != sw.STATUS_OK)
        if bar:
            bar.set_postfix(failed=failed, refresh=False)
            bar.update(len(got))
        fut.release()
    if bar:
        bar.close()
    return rows


HEAD = (
    "model",
    "road",
    "condition",
    "seed",
    "box_point",
    "case",
    "role",
    "controller",
    "plant",
    "speed_kmh",
    *BOX_AXES,
    "status",
    "exit_code",
    "message",
    *sw.COUNTS,
)


def sort_rows(rows):
    key = lambda r: (
        r["model"],
        r["road"],
        r["condition"],
        r["box_point"],
        -1 if r["seed"] is None else r["seed"],  # noqa: E731
        r["role"] != "baseline",
        r["case"],
    )
    return sorted(rows, key=key)


def column_unit(col: str) -> str:
    """The unit of a results column: the metric table's for a metric column (``key`` or
    ``key_<location>``), "1" for a ratio, else the box axis's."""
    if col == "wk_ratio" or col.startswith("ratio_"):
        return "1 (controlled / passive)"
    units = {
        "payload_kg": "kg",
        "f_max_n": "N",
        "speed_kmh": "km/h",
        "tyre_stiffness_scale": "1",
        "spring_scale": "1",
        "damping_scale": "1",
        "mr_force_scale": "1",
        "peak_travel_m": "m",
    }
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
        t = (
            pa.string()
            if k in strings
            else pa.int64()
            if k in ints
            else pa.bool_()
            if k == "past_bump_stop"
            else pa.float64()
        )
        u = column_unit(k)
        fields.append(pa.field(k, t, metadata={"unit": u} if u else None))
        cols.append(pa.array([r.get(k) for r in rows], type=t))
    table = pa.Table.from_arrays(cols, schema=pa.schema(fields))
    tmp = path.with_suffix(".parquet.part")
    pq.write_table(table, tmp)
    tmp.replace(path)


def group_summary(suite: Suite) -> list:
    """[(model, road, points, runs per point)] (``damperctl suite --list``)."""
    return [(g.model, g.road, len(g.points), len(g.sweep.runs)) for g in suite.groups]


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
    groups, total_cpu, total_runs, total_py = [], 0.0, 0, 0.0
    g0 = suite.groups[0]  # warm-up, not timed: imports and caches (as sweep_bench's warm-up task)
    sw.run_points(sw.plan(g0.sweep), [(pid, vals) for pid, vals, _ in g0.points[:1]])
    for g in suite.groups:
        pl = sw.plan(g.sweep)
        chunk = [(pid, vals) for pid, vals, _ in g.points[:points_per_group]]
        t = os.times()
        got = sw.run_points(pl, chunk)
        u = os.times()
        py = (u.user + u.system) - (t.user + t.system)  # this process: plant files, jobs, metrics
        batch = (u.children_user + u.children_system) - (t.children_user + t.children_system)  # the runs
        cpu = py + batch
        n = len(got)
        bad = [f"{r['run']}: {r['status']} {r['message']}" for r in got if r["status"] != sw.STATUS_OK]
        runs = len(g.points) * len(g.sweep.runs)
        per = cpu / n
        groups.append(
            {
                "model": g.model,
                "road": g.road,
                "duration_s": g.sweep.road["duration_s"],
                "runs": runs,
                "sample_runs": n,
                "sample_failed": bad,
                "cpu_s_per_run": per,
                "cpu_s_per_run_python": py / n,
                "cpu_s_per_run_batch": batch / n,
                "cpu_s": per * runs,
            }
        )
        total_cpu += per * runs
        total_py += py / n * runs
        total_runs += runs
        if progress:
            print(
                f"[suite estimate] {g.model} {g.road}: {per * 1e3:.0f} ms CPU per run "
                f"({batch / n * 1e3:.0f} ms the batch process) x {runs} runs"
                + (f"; FAILED in the sample: {bad}" if bad else ""),
                file=sys.stderr,
            )
    res = {
        "suite": suite.name,
        "version": suite.version,
        "runs": total_runs,
        "cpu_s": total_cpu,
        # where it goes: this process (plant files of the points, jobs, the metric rows) and the
        # batch processes (start-up, plant loop, firmware core, statistics)
        "cpu_s_python": total_py,
        "cpu_s_batch": total_cpu - total_py,
        "idle_wall_s_2_cores": total_cpu / 2.0,
        "idle_runs_per_s_2_cores": 2.0 * total_runs / total_cpu,
        "wall_s": time.monotonic() - t0,
        "loadavg_1min": os.getloadavg()[0],
        "cpu_count": os.cpu_count(),
        "points_per_group": points_per_group,
        "groups": groups,
    }
    if out_json:
        Path(out_json).parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(Path(out_json), res)
    return res
