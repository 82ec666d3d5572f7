"""damperctl suite end to end (issue 24): a small suite on a 2-worker and a 1-worker LocalCluster
into tmp folders gives identical results.parquet and scores; the leaderboard shows intervals."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
import pytest

ROOT = Path(__file__).resolve().parents[2]
SUITE = """\
suite: it_suite
version: 3
description: integration test suite
seeds: [11, 12, 13]
duration_s: 6.0
timeout_s: 60.0
batch_points: 2
models:
  - {id: quarter, scenario: scenarios/quarter_hinf.yaml, cases: [hinf, hinf_act]}
roads:
  - {id: iso, base: iso_C_72kmh, classes: [C], speeds_kmh: [72.0]}
  - {id: hump_70kmh, base: hump_70kmh}
points:
  - {id: nominal}
  - {id: heavy, payload_kg: 250.0}
scores: {roads: [iso]}
limits: scenarios
"""


def cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "damperctl", *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=1200
    )


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("suite")
    f = d / "it_suite.yaml"
    f.write_text(SUITE)
    out = {}
    for w in (2, 1):
        o = d / f"w{w}"
        r = cli("suite", f, "--workers", w, "--out", o)
        assert r.returncode == 0, r.stdout + r.stderr
        out[w] = (o, r)
    return out


def test_small_suite_end_to_end(runs):
    o, r = runs[2]
    t = pq.read_table(o / "results.parquet")
    rows = t.to_pylist()
    # (iso: 3 seeds + hump: 1) x 2 points x 3 runs (passive, hinf, hinf_act), every one ok
    assert len(rows) == (3 + 1) * 2 * 3
    assert {x["status"] for x in rows} == {"ok"}
    assert t.schema.field("susp_travel_rms").metadata[b"unit"] == b"m"
    assert t.schema.field("body_acc_wk_rms").metadata[b"unit"] == b"m/s^2"
    assert {x["seed"] for x in rows if x["road"] == "iso"} == {11, 12, 13}
    assert {x["seed"] for x in rows if x["road"] == "hump_70kmh"} == {None}
    # the heavy point is the loaded car: its passive ISO runs differ from the nominal car's
    p = {(x["box_point"], x["seed"]): x for x in rows if x["role"] == "baseline" and x["road"] == "iso"}
    assert all(p[("heavy", s)]["body_acc_wk_rms"] != p[("nominal", s)]["body_acc_wk_rms"] for s in (11, 12, 13))
    s = json.loads((o / "scores.json").read_text())
    assert s["version"] == 3 and s["seeds"] == [11, 12, 13]
    hinf = next(c for c in s["controllers"] if c["case"] == "hinf")
    c = hinf["headline"]["comfort"]
    assert c["n"] == 3 and c["lo"] < c["mean"] < c["hi"]
    assert c["hi"] < 1.0  # the H-infinity design is better than passive on every seed's mean
    assert {a["metric"] for a in s["acceptance"]} >= {"body_acc_wk_rms", "susp_travel_rms", "tyre_load_rms_ratio"}
    assert all(a["n"] == 3 for a in s["acceptance"])
    html = (o / "index.html").read_text()
    assert f"{c['mean']:.3f} [{c['lo']:.3f}, {c['hi']:.3f}]" in html and "Leaderboard" in html
    assert "suite it_suite v3" in r.stdout


def test_one_and_two_workers_identical(runs):
    (o2, _), (o1, _) = runs[2], runs[1]
    assert pq.read_table(o1 / "results.parquet").equals(pq.read_table(o2 / "results.parquet"))
    s1, s2 = (json.loads((o / "scores.json").read_text()) for o in (o1, o2))
    s1.pop("run"), s2.pop("run")
    assert s1 == s2
