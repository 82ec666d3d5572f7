"""damperctl sweep on Dask (issue 10): a 200-point sweep on a 2-worker and a 1-worker LocalCluster,
through a real `dask scheduler` + 2 `dask worker` processes on loopback (results identical), a
worker killed mid-sweep (no row lost or duplicated), Ctrl-C and --resume, failed runs as rows,
metrics against the log-based metric set, and a point rerun over LCM with the same result."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from damperctl.sil import sweep as sw
from damperctl.sil.metrics import vehicle_metrics

ROOT = Path(__file__).resolve().parents[2]
POINTS = 120
SWEEP = """\
sweep: {name}
designs:
  - {{scenario: scenarios/quarter_hinf.yaml, case: hinf}}
road: iso_C_72kmh
duration_s: 8.0
timeout_s: {timeout}
sampling: monte_carlo
points: {points}
seed: 11
batch_points: 4
axes:
  payload_kg: {{uniform: [0.0, 300.0]}}
  tyre_stiffness_scale: {{normal: [1.0, 0.1], within: [0.7, 1.3]}}
  spring_scale: {{uniform: [0.95, 1.1]}}
  damping_scale: {{uniform: [0.5, 1.2]}}
  f_max_n: {{uniform: [1500.0, 3000.0]}}
  road_class: {{choice: [A, B, C, D, E]}}
  speed_kmh: {{uniform: [30.0, 120.0]}}
  road_seed: {{uniform: [1, 100000]}}
  accel_noise_mps2: {{uniform: [0.0, 0.05]}}
  accel_bias_mps2: {{uniform: [-0.02, 0.02]}}
  travel_noise_m: {{uniform: [0.0, 0.0005]}}
"""
TIMEOUT = 900


def sweep_file(d: Path, name="it_sweep", points=POINTS, timeout=60.0) -> Path:
    p = d / f"{name}.yaml"
    p.write_text(SWEEP.format(name=name, points=points, timeout=timeout))
    return p


def cli(*args, **kw):
    return subprocess.run(
        [sys.executable, "-m", "damperctl", *map(str, args)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=TIMEOUT,
        **kw,
    )


def popen(*args):
    return subprocess.Popen(
        [sys.executable, "-m", "damperctl", *map(str, args)],
        cwd=ROOT,
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )


def table(out: Path):
    return pq.read_table(out / "results.parquet")


def check_rows(t, n_points=POINTS):
    rows = t.to_pylist()
    keys = [(r["point"], r["run"]) for r in rows]
    assert len(keys) == len(set(keys)), "duplicated rows"
    assert keys == sorted(keys, key=lambda k: (k[0], k[1] != "passive@quarter_car")), "rows not sorted by point"
    assert {k[0] for k in keys} == set(range(n_points)), "points lost"
    assert len(rows) == 2 * n_points
    return rows


def wait_for(cond, timeout, what):
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.02)


def parts_lines(out: Path) -> int:
    p = out / "parts.jsonl"
    return len(p.read_text().splitlines()) if p.exists() else 0


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    return d, sweep_file(d)


@pytest.fixture(scope="module")
def local2(work):
    d, f = work
    out = d / "local2"
    r = cli("sweep", f, "--workers", 2, "--out", out, "--no-progress")
    assert r.returncode == 0, r.stderr[-3000:]
    return out


def test_local_cluster_2_workers(work, local2):
    rows = check_rows(table(local2))
    assert all(r["status"] == "ok" and r["message"] == "" for r in rows)
    assert all(r["steps"] == 8000 and r["commands_missing"] == 0 for r in rows)
    s = json.loads((local2 / "summary.json").read_text())
    assert (s["points"], s["ok"], s["failed"], s["runs"], s["workers"]) == (POINTS, POINTS, 0, 2 * POINTS, 2)
    assert s["complete"] and s["wall_s"] > 0 and s["runs_per_s"] > 0
    # the W_k ratio of a point is its controlled run over its passive run (same car, same road)
    by = {(r["point"], r["run"]): r for r in rows}
    for p in range(POINTS):
        c, b = by[(p, "quarter_hinf")], by[(p, "passive@quarter_car")]
        assert c["wk_ratio"] == pytest.approx(c["body_acc_wk_rms"] / b["body_acc_wk_rms"], rel=1e-12)
        assert c["ratio_susp_travel_rms"] == pytest.approx(c["susp_travel_rms"] / b["susp_travel_rms"], rel=1e-12)
        assert b["force_rms"] == 0.0 and c["force_rms"] > 0.0
        assert c["payload_kg"] == b["payload_kg"] and c["road_seed"] == b["road_seed"]
    worst = s["worst"]
    assert len(worst) == 10
    ratios = sorted((r["wk_ratio"] for r in rows if r["role"] == "design"), reverse=True)
    assert [w["wk_ratio"] for w in worst] == ratios[:10]
    w = worst[0]
    # (preview_noise_m needs a design with a preview sensor: tests/integration/test_sweep_preview.py)
    assert set(w["params"]) == set(sw.AXES) - {"mr_force_scale", "travel_bias_m", "preview_noise_m"}
    assert w["rerun"].startswith("damperctl run ") and Path(w["scenario_file"]).name.endswith(
        f"_p{w['point']:06d}.yaml"
    )
    for f in (
        "wk_ratio_cdf.png",
        "wk_ratio_vs_axes.png",
        "ratio_susp_travel_rms_vs_axes.png",
        "ratio_tyre_load_rms_ratio_vs_axes.png",
        "worst.md",
        "index.html",
    ):
        assert (local2 / f).stat().st_size > 0, f
    assert not (local2 / "parts.jsonl").exists()


def test_points_past_the_bump_stop_are_flagged(work, local2):
    """Every run's flag is its own peak travel against the car's declared bump stop (the plant
    file's bump_stop parameter), in results.parquet, summary.json and the sweep page."""
    from damperctl.models import roles as R

    stop = R.bump_stops(json.loads((ROOT / "sim" / "plants" / "quarter_car.json").read_text()))[None]
    rows = check_rows(table(local2))
    for r in rows:
        assert r["past_bump_stop"] == (r["susp_travel_peak"] > stop), (r["point"], r["run"])
        assert r["peak_travel_m"] == r["susp_travel_peak"]
    s = json.loads((local2 / "summary.json").read_text())
    past = sorted((r["point"], r["run"]) for r in rows if r["past_bump_stop"])
    b = s["bump_stop"]
    assert b["runs_checked"] == len(rows) and b["runs_past"] == len(past)
    assert [(p["point"], p["run"]) for p in b["past"]] == past
    assert b["points_past"] == sorted({p for p, _ in past})
    for w in s["worst"]:
        assert w["past_bump_stop"] == (w["peak_travel_m"] > stop)
    page = (local2 / "index.html").read_text()
    assert f"Past the bump stop: {len(past)} of {len(rows)} runs" in page
    print(f"bump stop {stop} m: {len(past)} of {len(rows)} runs past it, points {b['points_past']}")


def test_one_worker_gives_identical_results(work, local2):
    d, f = work
    out = d / "local1"
    r = cli("sweep", f, "--workers", 1, "--out", out, "--no-progress", "--no-plots")
    assert r.returncode == 0, r.stderr[-3000:]
    assert table(out).equals(table(local2))
    assert json.loads((out / "summary.json").read_text())["workers"] == 1


def _free_cluster(tmp: Path, n_workers=2):
    """`dask scheduler` and n `dask worker` processes on loopback (random free ports)."""
    dask = str(Path(sys.executable).parent / "dask")
    sched_file = tmp / "scheduler.json"
    env = dict(os.environ, DAMPERCTL_ROOT=str(ROOT))
    procs = [
        subprocess.Popen(
            [
                dask,
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(sched_file),
            ],
            env=env,
            start_new_session=True,
            stdout=subprocess.DEVNULL,
            stderr=open(tmp / "scheduler.log", "w"),
        )
    ]
    wait_for(lambda: sched_file.exists() and sched_file.stat().st_size > 0, 60, "the dask scheduler")
    time.sleep(0.2)
    address = json.loads(sched_file.read_text())["address"]
    assert address.startswith("tcp://127.0.0.1:")
    for i in range(n_workers):
        procs.append(
            subprocess.Popen(
                [
                    dask,
                    "worker",
                    address,
                    "--nworkers",
                    "1",
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--host",
                    "127.0.0.1",
                    "--name",
                    f"w{i}",
                ],
                env=env,
                start_new_session=True,
                stdout=subprocess.DEVNULL,
                stderr=open(tmp / f"worker{i}.log", "w"),
            )
        )
    from distributed import Client

    with Client(address, timeout="30s") as c:
        c.wait_for_workers(n_workers, timeout=120)
    return address, procs


def _stop_all(procs):
    for p in procs:
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
    for p in procs:
        try:
            p.wait(20)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def test_scheduler_path_identical_and_a_killed_worker_loses_no_row(work, local2):
    d, f = work
    address, procs = _free_cluster(d)
    try:
        out = d / "remote"
        r = cli("sweep", f, "--scheduler", address, "--out", out, "--no-progress", "--no-plots")
        assert r.returncode == 0, r.stderr[-3000:]
        assert table(out).equals(table(local2))
        s = json.loads((out / "summary.json").read_text())
        assert s["workers"] == 2 and s["cluster"] == address

        # the same sweep again; one worker (nanny and worker process) killed once results come in
        out = d / "killed"
        sweep = popen("sweep", f, "--scheduler", address, "--out", out, "--no-progress", "--no-plots")
        wait_for(lambda: parts_lines(out) >= 2 or sweep.poll() is not None, 300, "the first results")
        assert sweep.poll() is None, "the sweep ended before a worker could be killed"
        done_at_kill = parts_lines(out) - 1
        os.killpg(procs[1].pid, signal.SIGKILL)
        procs[1].wait()
        _, err = sweep.communicate(timeout=TIMEOUT)
        assert sweep.returncode == 0, err[-3000:]
        tasks = math.ceil(POINTS / 4)
        assert done_at_kill < tasks, "the worker was killed after the sweep had finished"
        check_rows(table(out))
        assert table(out).equals(table(local2))
        s = json.loads((out / "summary.json").read_text())
        assert s["complete"] and s["failed"] == 0
    finally:
        _stop_all(procs)


def test_ctrl_c_keeps_finished_points_and_resume_completes(work, local2):
    d, f = work
    out = d / "interrupted"
    sweep = popen("sweep", f, "--workers", 2, "--out", out, "--no-progress", "--no-plots")
    wait_for(lambda: parts_lines(out) >= 3 or sweep.poll() is not None, 300, "the first results")
    assert sweep.poll() is None, "the sweep ended before Ctrl-C"
    sweep.send_signal(signal.SIGINT)
    _, err = sweep.communicate(timeout=TIMEOUT)
    assert sweep.returncode == 130, err[-3000:]
    assert "interrupted" in err
    part = table(out).to_pylist()
    s = json.loads((out / "summary.json").read_text())
    assert not s["complete"] and 0 < s["points"] < POINTS
    keys = [(r["point"], r["run"]) for r in part]
    assert len(keys) == len(set(keys)) == 2 * s["points"]  # whole points only, none twice
    full = {(r["point"], r["run"]): r for r in table(local2).to_pylist()}
    assert all(r == full[(r["point"], r["run"])] for r in part)
    r = cli("sweep", f, "--workers", 2, "--out", out, "--no-progress", "--no-plots", "--resume")
    assert r.returncode == 0, r.stderr[-3000:]
    assert table(out).equals(table(local2))
    s2 = json.loads((out / "summary.json").read_text())
    assert s2["complete"] and s2["runs_this_invocation"] == 2 * (POINTS - s["points"])


def test_failed_runs_are_rows_with_status(tmp_path):
    f = sweep_file(tmp_path, name="it_timeout", points=6, timeout=1e-4)
    out = tmp_path / "out"
    r = cli("sweep", f, "--workers", 1, "--out", out, "--no-progress", "--no-plots")
    assert r.returncode == 0, r.stderr[-3000:]
    rows = check_rows(table(out), 6)
    assert {x["status"] for x in rows} == {"timeout"}
    assert all("wall-clock limit" in x["message"] for x in rows)
    s = json.loads((out / "summary.json").read_text())
    assert (s["points"], s["ok"], s["failed"], s["failures_by_status"]) == (6, 0, 6, {"timeout": 12})


def _truth_metrics(tmp: Path, job: dict, rate_hz: float):
    """The same run alone (single-run program, --truth-csv), metrics by sil.metrics.vehicle_metrics."""
    plant_path = tmp / f"plant_{job['id']}.json"
    plant_path.write_text(json.dumps(job["plant"]))
    csv = tmp / f"truth_{job['id']}.csv"
    subprocess.run(
        [str(sw.inproc_binary(ROOT)), "--plant", str(plant_path), *job["args"], "--truth-csv", str(csv)],
        check=True,
        capture_output=True,
        timeout=120,
    )
    a = np.genfromtxt(csv, delimiter=",", names=True)
    names = [o["name"] for o in job["plant"]["outputs"]]
    arr = {
        "z": {n: a[n] for n in names},
        "force": np.column_stack([a["force_suspension"]]),
        "sensor_seqs": list(range(len(a))),
        "answered": set(range(len(a))),
        "static": {o["name"]: o["static"] for o in job["plant"]["outputs"]},
    }
    return vehicle_metrics(arr, rate_hz)


def test_sweep_metrics_are_the_scenario_metric_set(tmp_path):
    s = sw.load_sweep(sweep_file(tmp_path))
    pl = sw.plan(s)
    pid, values = sw.points(s, 4)[3]
    rows = sw.run_points(pl, [(pid, values)])
    for run, row in zip(pl["runs"], rows):
        job = sw.job_of(pl, run, values, sw.plant_json(ROOT, run["params"], values), run["run"].replace("@", "_"))
        m = _truth_metrics(tmp_path, job, s.rate_hz)
        for k in (
            "body_acc_rms",
            "body_acc_wk_rms",
            "body_acc_peak",
            "susp_travel_rms",
            "susp_travel_peak",
            "tyre_load_rms_ratio",
            "force_rms",
            "susp_travel_final",
            "force_final",
            "steps",
            "commands_missing",
        ):
            assert row[k] == pytest.approx(m[k], rel=1e-6, abs=1e-9), (run["run"], k)
    assert "ratio_susp_travel_final" not in rows[1] and "ratio_force_rms" not in rows[1]


def test_point_rerun_over_lcm_reproduces_the_row(work, local2, tmp_path):
    d, f = work
    s = json.loads((local2 / "summary.json").read_text())
    pid = s["worst"][0]["point"]
    scn = tmp_path / f"it_point_{pid}.yaml"
    r = cli("sweep", f, "--point", pid, "--write-scenario", scn)
    assert r.returncode == 0, r.stderr
    r = cli("run", scn, "--out", tmp_path / "lcm", "--no-plots")
    assert r.returncode == 0, r.stderr[-3000:]
    runs = json.loads((tmp_path / "lcm" / scn.stem / "metrics.json").read_text())["runs"]
    for run in runs:
        log = tmp_path / "lcm" / scn.stem / run["log"]
        assert log.stat().st_size > 0
    rows = {r["run"].replace("@", "_"): r for r in table(local2).to_pylist() if r["point"] == pid}
    assert {run["case"] for run in runs} == set(rows)
    for run in runs:
        row = rows[run["case"]]
        for k in ("body_acc_wk_rms", "susp_travel_rms", "tyre_load_rms_ratio", "force_rms", "steps"):
            assert run["metrics"][k] == pytest.approx(row[k], rel=1e-5), (run["case"], k)


def test_family_sweep_runs_every_design_against_its_passive_car():
    s = sw.load_sweep(ROOT / "sweeps" / "family_robust.yaml")
    pl = sw.plan(s)
    pl["road"] = dict(pl["road"], duration_s=3.0)  # short runs: this checks the plumbing
    rows = sw.run_points(pl, sw.points(s, 1))
    assert [r["run"] for r in rows] == [r.run for r in s.runs] and len(rows) == 9
    assert all(r["status"] == "ok" and r["steps"] == 3000 for r in rows), [r["message"] for r in rows]
    by = {r["run"]: r for r in rows}
    half = by["half_passenger_hinf"]
    base = by["passive@half_car_passenger"]
    seats = [half[f"passenger_acc_wk_rms_{i}"] / base[f"passenger_acc_wk_rms_{i}"] for i in (1, 2)]
    assert half["wk_ratio"] == pytest.approx(max(seats), rel=1e-12)  # the worst seat
    assert {"ratio_susp_travel_rms_front", "ratio_tyre_load_rms_ratio_rear"} <= set(half)
    mr = by["quarter_hinf_clipped"]
    assert mr["plant"] == "quarter_car_mr"
    assert next(r.baseline for r in s.runs if r.run == "quarter_hinf_clipped") == "passive@quarter_car"
    assert mr["wk_ratio"] == pytest.approx(mr["body_acc_wk_rms"] / by["passive@quarter_car"]["body_acc_wk_rms"])
