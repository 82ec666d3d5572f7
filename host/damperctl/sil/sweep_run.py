"""``damperctl sweep``: the points of a sweep file on Dask distributed, results to DIR.

An embedded ``LocalCluster`` (one single-threaded worker process per CPU, or ``--workers N``) or an
existing cluster (``--scheduler tcp://HOST:PORT``). The points are cut into tasks of
``batch_points`` points (``sweep.run_points``: one ``damperctl-sil-inproc --batch`` process per
task), results stream back with ``as_completed`` and are appended to DIR/parts.jsonl as they
arrive, so Ctrl-C keeps what finished and ``--resume`` skips it. At the end (or on Ctrl-C)
DIR/results.parquet (rows sorted by point id, then run), DIR/summary.json and the plots are written
(docs/SWEEPS.md).
"""

from __future__ import annotations

import json
import logging
import math
import os
import sys
import time
from pathlib import Path

from ..config.errors import DamperctlError
from ..config.root import root
from . import sweep as sw

PARTS = "parts.jsonl"
RETRYABLE = ("task_error",)  # rows of a task that did not run (not of a run that failed): redone by --resume


def _chunks(pts, n):
    return [pts[i : i + n] for i in range(0, len(pts), n)]


def _start_cluster(workers: int | None, scheduler: str | None):
    """(client, cluster or None, description)."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as e:
            raise DamperctlError(f"--scheduler {scheduler}: cannot connect ({e})") from None
        return client, None, scheduler
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        silence_logs=logging.ERROR,
        scheduler_port=0,
    )
    return Client(cluster), cluster, f"LocalCluster({n} workers)"


def _n_workers(client) -> int:
    return int(sum(client.nthreads().values()))


def read_parts(path: Path, sha: str):
    """Rows of DIR/parts.jsonl written for the sweep file with this sha256 (a torn last line is
    dropped: the process died while writing it)."""
    rows = []
    if not path.exists():
        return rows
    with path.open() as f:
        for i, line in enumerate(f):
            try:
                d = json.loads(line)
            except json.JSONDecodeError:
                continue
            if i == 0:
                if d.get("sweep_sha256") != sha:
                    return None
                continue
            rows.extend(d.get("rows", []))
    return rows


def read_results(path: Path):
    import pyarrow.parquet as pq

    t = pq.read_table(path)
    return [{k: v for k, v in r.items() if v is not None} for r in t.to_pylist()]


def _columns(rows, sweep):
    head = ["point", "run", "role", "controller", "plant", *sweep.axes, "status", "exit_code", "message", *sw.COUNTS]
    head += [k for k in ("past_bump_stop",) if any(k in r for r in rows)]
    rest = sorted({k for r in rows for k in r} - set(head))
    metrics = [k for k in rest if not k.startswith("ratio_") and k != "wk_ratio"]
    ratios = ["wk_ratio"] * any("wk_ratio" in r for r in rows) + [k for k in rest if k.startswith("ratio_")]
    return head, metrics, ratios


def write_parquet(path: Path, rows, sweep):
    """results.parquet: rows sorted by (point, run in the sweep's run order), a fixed schema."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    order = {r.run: i for i, r in enumerate(sweep.runs)}
    rows = sorted(rows, key=lambda r: (r["point"], order.get(r["run"], len(order)), r["run"]))
    head, metrics, ratios = _columns(rows, sweep)
    types = {
        "point": pa.int64(),
        "exit_code": pa.int64(),
        "past_bump_stop": pa.bool_(),
        **{k: pa.int64() for k in sw.COUNTS},
    }
    for a in sweep.axes:
        t = sw.AXES[a].kind
        types[a] = pa.string() if t is str else pa.int64() if t is int else pa.float64()
    cols = {}
    for k in head + metrics + ratios:
        t = types.get(
            k, pa.string() if k in ("run", "role", "controller", "plant", "status", "message") else pa.float64()
        )
        cols[k] = pa.array([r.get(k) for r in rows], type=t)
    table = pa.table(cols)
    tmp = path.with_suffix(".parquet.part")
    pq.write_table(table, tmp)
    tmp.replace(path)
    return rows


def _stats(vals):
    import numpy as np

    v = np.sort(np.array([x for x in vals if x is not None and math.isfinite(x)]))
    if not v.size:
        return {}
    q = lambda p: float(np.quantile(v, p))  # noqa: E731
    return {
        "n": int(v.size),
        "median": q(0.5),
        "p90": q(0.9),
        "p99": q(0.99),
        "max": float(v[-1]),
        "min": float(v[0]),
        "fraction_improved": float(np.mean(v < 1.0)),
    }


def summarize(rows, sweep, planned, wall_s, runs_this, workers, where, interrupted, out: Path):
    from .sweep_point import point_rerun

    by_point = {}
    for r in rows:
        by_point.setdefault(r["point"], []).append(r)
    ok_points = sum(1 for rs in by_point.values() if all(r["status"] == sw.STATUS_OK for r in rs))
    failures = {}
    for r in rows:
        if r["status"] != sw.STATUS_OK:
            failures[r["status"]] = failures.get(r["status"], 0) + 1
    design_rows = [
        r for r in rows if r["role"] == "design" and r.get("wk_ratio") is not None and math.isfinite(r["wk_ratio"])
    ]
    worst = sorted(design_rows, key=lambda r: (-r["wk_ratio"], r["point"], r["run"]))[:10]
    worst_out = []
    for r in worst:
        entry = {
            "point": r["point"],
            "design": r["run"],
            "controller": r["controller"],
            "plant": r["plant"],
            "wk_ratio": r["wk_ratio"],
            "ratios": {k[len("ratio_") :]: v for k, v in r.items() if k.startswith("ratio_")},
            "params": {a: r[a] for a in sweep.axes},
            **{k: r[k] for k in ("peak_travel_m", "past_bump_stop") if k in r},
        }
        entry.update(point_rerun(sweep, r["point"], out))
        worst_out.append(entry)
    failed_rows = [r for r in rows if r["status"] != sw.STATUS_OK]
    s = {
        "sweep": sweep.name,
        "file": str(sweep.path),
        "sweep_sha256": sweep.text_sha256,
        "sampling": sweep.sampling,
        "points_planned": planned,
        "points": len(by_point),
        "ok": ok_points,
        "failed": len(by_point) - ok_points,
        "runs": len(rows),
        "runs_ok": len(rows) - len(failed_rows),
        "runs_failed": len(failed_rows),
        "failures_by_status": failures,
        "failed_runs": [{k: r.get(k) for k in ("point", "run", "status", "message")} for r in failed_rows[:50]],
        "complete": not interrupted and len(by_point) == planned,
        "wall_s": wall_s,
        "runs_this_invocation": runs_this,
        "runs_per_s": runs_this / wall_s if wall_s > 0 else 0.0,
        "workers": workers,
        "cluster": where,
        "duration_s": sweep.road["duration_s"],
        "rate_hz": sweep.rate_hz,
        "designs": {d.run: _stats([r.get("wk_ratio") for r in rows if r["run"] == d.run]) for d in sweep.designs},
        "worst": worst_out,
        "bump_stop": bump_stop_summary(rows),
    }
    return s


def bump_stop_summary(rows) -> dict:
    """Every run (point, design or passive) whose peak suspension travel exceeds the plant's bump
    stop (sil.sweep.flag_bump_stop): {"runs_checked", "runs_past", "points_past": [point ids],
    "past": [{"point", "run", "role", "peak_travel_m"}]} in point, then run order."""
    checked = [r for r in rows if "past_bump_stop" in r]
    past = sorted((r for r in checked if r["past_bump_stop"]), key=lambda r: (r["point"], r["run"]))
    return {
        "runs_checked": len(checked),
        "runs_past": len(past),
        "points_past": sorted({r["point"] for r in past}),
        "past": [{k: r[k] for k in ("point", "run", "role", "peak_travel_m")} for r in past],
    }


def run_sweep(
    path,
    workers=None,
    scheduler=None,
    out=None,
    max_points=None,
    resume=False,
    progress=True,
    plots=None,
    batch_points=None,
    figures=None,
):
    """The sweep of file ``path`` -> (summary dict, interrupted). ``plots(rows, sweep, summary, out)``
    (reports.sweep_plots.sweep_plots: reports sit above sil) writes the plots, returns their names;
    ``figures(rows, sweep)`` (reports.sweep_bound.bound_figures) adds summary["bound"] before."""
    t0 = time.monotonic()
    sweep = sw.load_sweep(path)
    sw.check_nominal_plants(sweep)
    out = Path(out) if out else root() / "out" / "sweeps" / sweep.name
    out.mkdir(parents=True, exist_ok=True)
    pts = sw.points(sweep, max_points)
    planned = len(pts)
    parts = out / PARTS
    done_rows = []
    if resume:
        old = []
        res = out / "results.parquet"
        summ = out / "summary.json"
        if res.exists():
            prev = json.loads(summ.read_text()).get("sweep_sha256") if summ.exists() else None
            if prev != sweep.text_sha256:
                raise DamperctlError(
                    f"--resume: {res} holds results of another version of {sweep.path} "
                    "(sweep file changed): use another --out or run without --resume"
                )
            old = read_results(res)
        p = read_parts(parts, sweep.text_sha256)
        if p is None:
            raise DamperctlError(f"--resume: {parts} was written for another version of {sweep.path}")
        want = {p_[0] for p_ in pts}
        n_runs = len(sweep.runs)
        seen = {}
        for r in old + p:
            seen[(r["point"], r["run"])] = r  # later (parts) wins over older results
        per = {}
        for r in seen.values():
            if r["point"] in want:
                per.setdefault(r["point"], []).append(r)
        for pid, rs in per.items():
            if len(rs) == n_runs and not any(r["status"] in RETRYABLE for r in rs):
                done_rows.extend(rs)
    else:
        for f in ("results.parquet", "summary.json"):
            (out / f).unlink(missing_ok=True)
    done_points = {r["point"] for r in done_rows}
    todo = [p for p in pts if p[0] not in done_points]
    with parts.open("w") as f:  # rewritten: the header, then the rows kept
        f.write(json.dumps({"sweep_sha256": sweep.text_sha256, "sweep": sweep.name}) + "\n")
        if done_rows:
            f.write(json.dumps({"rows": done_rows}) + "\n")
    rows = list(done_rows)
    runs_per_point = len(sweep.runs)
    interrupted = False
    workers_n, where = 0, "none"
    timing = {}
    if todo:
        pl = sw.plan(sweep)
        t_c = time.monotonic()
        client, cluster, where = _start_cluster(workers, scheduler)
        try:
            if cluster is not None:
                client.wait_for_workers(len(cluster.workers), timeout=120)
            workers_n = _n_workers(client)
            timing["cluster_start_s"] = time.monotonic() - t_c
            t_r = time.monotonic()
            rows_new, interrupted = _run_tasks(
                client,
                pl,
                _chunks(todo, batch_points or sweep.batch_points),
                parts,
                progress,
                total=planned * runs_per_point,
                initial=len(done_rows),
                name=sweep.name,
            )
            if interrupted:  # tasks cut short by Ctrl-C are not results: --resume runs them
                rows_new = [r for r in rows_new if r["status"] not in RETRYABLE]
            rows += rows_new
            timing["runs_s"] = time.monotonic() - t_r
        finally:
            try:
                client.close()
                if cluster is not None:
                    cluster.close()
            except Exception:  # noqa: BLE001 (shutting down after Ctrl-C: nothing left to save)
                pass
    t_w = time.monotonic()
    rows = write_parquet(out / "results.parquet", rows, sweep)
    runs_this = len(rows) - len(done_rows)
    wall = time.monotonic() - t0
    summary = summarize(rows, sweep, planned, wall, runs_this, workers_n, where, interrupted, out)
    if figures and rows:
        summary["bound"] = figures(rows, sweep)
    if plots and rows:
        summary["plots"] = plots(rows, sweep, summary, out)
    timing["results_and_plots_s"] = time.monotonic() - t_w
    summary["timing"] = timing
    summary["wall_s"] = time.monotonic() - t0
    summary["runs_per_s"] = runs_this / summary["wall_s"] if summary["wall_s"] > 0 else 0.0
    from .runner import write_json_atomic

    write_json_atomic(out / "summary.json", summary)
    if summary["complete"]:
        parts.unlink(missing_ok=True)
    return summary, interrupted


def _run_tasks(client, pl, chunks, parts: Path, progress, total, initial, name):
    """Submit one task per chunk, collect rows as tasks finish (appending them to parts.jsonl).
    Returns (rows, interrupted)."""
    from distributed import as_completed

    futures = [
        client.submit(sw.run_points, pl, c, pure=False, retries=2, key=f"sweep-{name}-{i:06d}-{os.getpid()}")
        for i, c in enumerate(chunks)
    ]
    chunk_of = {f.key: c for f, c in zip(futures, chunks)}
    bar = None
    if progress:
        from tqdm import tqdm

        tty = sys.stderr.isatty()
        bar = tqdm(
            total=total,
            initial=initial,
            unit="run",
            file=sys.stderr,
            dynamic_ncols=True,
            mininterval=0.5 if tty else 10.0,
            desc=f"sweep {name}",
            smoothing=0.1,
        )
    rows, failed = [], 0
    try:
        with parts.open("a") as f:
            for fut in as_completed(futures):
                got = future_rows(fut, pl, chunk_of[fut.key])
                f.write(json.dumps({"rows": got}) + "\n")
                f.flush()
                rows.extend(got)
                failed += sum(1 for r in got if r["status"] != sw.STATUS_OK)
                if bar:
                    bar.set_postfix(failed=failed, refresh=False)
                    bar.update(len(got))
                fut.release()
    except KeyboardInterrupt:
        for fut in futures:
            fut.cancel()
        if bar:
            bar.close()
        print(
            f"\nsweep {name}: interrupted; keeping the {len(rows)} runs that finished (--resume continues)",
            file=sys.stderr,
        )
        return rows, True
    if bar:
        bar.close()
    return rows, False


def future_rows(fut, pl, chunk):
    """The rows of one finished Dask task of run_points(pl, chunk): its result, or one task_error
    row per (point, run) it held when the task failed or the scheduler lost it."""
    if fut.status == "finished":
        return fut.result()
    try:
        err = fut.exception()
    except BaseException as e:  # noqa: BLE001 (cancelled: the scheduler lost it)
        err = e
    return [
        _task_error_row(pl, pid, vals, run, f"{type(err).__name__}: {err}") for pid, vals in chunk for run in pl["runs"]
    ]


def _task_error_row(pl, pid, values, run, message):
    return {
        "point": pid,
        "run": run["run"],
        "role": run["role"],
        "controller": run["controller"],
        "plant": run["plant"],
        **{a: values[a] for a in pl["axes"]},
        "status": "task_error",
        "exit_code": -1,
        "message": message,
    }
