"""Bring your own C controller to the benchmark suite (issue 24): ``damperctl suite SUITE
--controller DIR`` builds the example out-of-tree controller (examples/controllers/skyhook_c,
copied outside the repository) with the firmware core and scores it through the suite's
firmware-in-the-loop path (damperctl-sil-inproc linked with it) on the same leaderboard as the
project's designs; broken ones (written here) get their reason and the firmware supervisor's
verdict, never a traceback."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pyarrow.parquet as pq
import pytest

from .conftest import ROOT

EXAMPLE = ROOT / "examples" / "controllers" / "skyhook_c"
SUITE = """\
suite: ctl_suite
version: 1
description: the out-of-tree controller test
seeds: [1, 2, 3]
duration_s: 8.0
timeout_s: 60.0
batch_points: 3
models:
  - {id: quarter, scenario: scenarios/quarter_hinf.yaml, cases: [hinf]}
  - {id: half, scenario: scenarios/half_hinf.yaml, cases: [hinf]}
roads:
  - {id: iso, base: iso_C_72kmh, classes: [C], speeds_kmh: [72.0]}
points:
  - {id: nominal}
scores: {roads: [iso]}
limits: none
"""


def _suite(tmp_path, folder, workers=2):
    f = tmp_path / "ctl_suite.yaml"
    f.write_text(SUITE)
    out = tmp_path / f"o{workers}"
    r = subprocess.run(
        [sys.executable, "-m", "damperctl", "suite", str(f), "--controller", str(folder), "--workers", str(workers)]
        + ["--out", str(out), "--no-progress"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert "Traceback" not in r.stdout + r.stderr, r.stdout + r.stderr
    return r, out


def _copy(tmp_path, name, old=None, new=None, manifest=None):
    d = tmp_path / name
    shutil.copytree(EXAMPLE, d)
    m = (d / "controller.yaml").read_text().replace("name: skyhook_c", f"name: {name}")
    (d / "controller.yaml").write_text(manifest(m) if manifest else m)
    if old is not None:
        src = (d / "controller.c").read_text()
        assert old in src
        (d / "controller.c").write_text(src.replace(old, new))
    return d


def test_the_example_scores_on_the_leaderboard(tmp_path):
    mine = tmp_path / "my_controller"  # outside the repository, as a user would have it
    shutil.copytree(EXAMPLE, mine)
    r, out = _suite(tmp_path, mine)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "out-of-tree controller skyhook_c on model quarter: PASS" in r.stdout
    rows = pq.read_table(out / "results.parquet").to_pylist()
    # the quarter car only (the half car is another plant): passive, hinf, skyhook_c on 3 seeds,
    # one passive row per seed (the controller's build drove the same passive car: merge_external)
    assert {x["model"] for x in rows} == {"quarter"}
    assert sorted((x["case"], x["seed"]) for x in rows) == sorted(
        (c, s) for c in ("hinf", "passive@quarter_car", "skyhook_c") for s in (1, 2, 3)
    )
    assert {x["status"] for x in rows} == {"ok"}
    # the firmware's supervisor never tripped; it ended in RUN (1) on the controlled cars and in
    # PASSIVE (3) on the passive ones
    assert {(x["role"], x["supervisor_trips"], x["supervisor_state"]) for x in rows} == {
        ("design", 0, 1),
        ("baseline", 0, 3),
    }
    s = json.loads((out / "scores.json").read_text())
    c = next(c for c in s["controllers"] if c["case"] == "skyhook_c")
    assert c["verdict"] == "PASS" and c["reasons"] == [] and c["external"]["dir"] == str(mine)
    assert c["supervisor"]["reported"] == 3 and c["supervisor"]["runs_tripped"] == 0
    h = c["headline"]["comfort"]
    # skyhook damping of the body on ISO C at 72 km/h: less body acceleration than passive on
    # every seed (damperctl try on the 60 s record measured W_k 0.914), more than H-infinity
    hinf = next(x for x in s["controllers"] if x["case"] == "hinf")["headline"]["comfort"]
    assert h["n"] == 3 and 0.5 < h["mean"] < 1.0 and h["hi"] < 1.0, h
    assert hinf["mean"] < h["mean"], (hinf, h)
    assert c["headline"]["travel"]["mean"] < 1.0
    html = (out / "index.html").read_text()
    assert "skyhook_c (out of tree:" in html and f"{h['mean']:.3f} [{h['lo']:.3f}, {h['hi']:.3f}]" in html
    # one worker: the same results and scores
    r1, out1 = _suite(tmp_path, mine, workers=1)
    assert r1.returncode == 0, r1.stdout + r1.stderr
    assert pq.read_table(out1 / "results.parquet").equals(pq.read_table(out / "results.parquet"))
    s1 = json.loads((out1 / "scores.json").read_text())
    for x in (s, s1):  # what the machine measured: the run's timing, the bench of each build
        x.pop("run")
        for c in x["controllers"]:
            c.get("external", {}).pop("bench", None)
    assert s1 == s


def test_a_nan_controller_fails_with_the_supervisor_verdict(tmp_path):
    d = _copy(tmp_path, "nan_ctl", "force[0] = -C_SKY * v_body;", "force[0] = -C_SKY * v_body * NAN;")
    r, out = _suite(tmp_path, d)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "out-of-tree controller nan_ctl on model quarter: FAIL" in r.stdout
    assert "the firmware supervisor tripped on 3 of 3 runs" in r.stdout
    assert "times on nan_ctl: fault OUTPUT (the controller's output was not finite) (state at the end" in r.stdout
    c = next(c for c in json.loads((out / "scores.json").read_text())["controllers"] if c["case"] == "nan_ctl")
    assert c["verdict"] == "FAIL" and c["supervisor"]["trips"] > 3
    # every output is NaN, so the supervisor puts out the passive output on every step (trip, 100
    # good samples, re-init, trip again): the car is the passive car (comfort 1, not NaN)
    assert c["headline"]["comfort"]["mean"] == pytest.approx(1.0, abs=1e-6)


def test_wrong_sizes_are_named(tmp_path):
    d = _copy(tmp_path, "big_ctl", manifest=lambda m: m.replace("ny: 2", "ny: 3"))
    r, _ = _suite(tmp_path, d)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "ny: the controller is written for 3 measurements, plant quarter_car has 2" in r.stderr
    assert "wrong sizes" in r.stderr
    # the sizes the C file refuses at start-up (controller_oot_test)
    d = _copy(tmp_path, "picky_ctl", "if (ny != 2u || nu != 1u) {", "if (ny != 5u || nu != 1u) {")
    r, _ = _suite(tmp_path, d)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "picky_ctl: FAIL (not built)" in r.stdout
    assert "controller_oot_test(2, 1) refused plant quarter_car: skyhook_c needs ny = 2" in r.stdout


def test_a_slow_controller_is_refused(tmp_path):
    d = _copy(
        tmp_path,
        "slow_ctl",
        "    v_body = leak * v_body + dt * y[0];",
        "    for (volatile long i = 0; i < 1000000L; i++) {\n    }\n    v_body = leak * v_body + dt * y[0];",
    )
    r, _ = _suite(tmp_path, d)
    assert r.returncode == 1, r.stdout + r.stderr
    assert "slow_ctl: FAIL (not built)" in r.stdout
    assert "too slow for the rate: median step" in r.stdout and "budget 500 us" in r.stdout
