"""Benchmark suites (issue 24, host/damperctl/sil/suite.py): the interval on a known sample, the
travel flag on synthetic results, the acceptance on ensemble means, and named errors for bad
suite files. No runs."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from damperctl.config.errors import ConfigError, DamperctlError
from damperctl.reports import suite_scores as sc_
from damperctl.sil import suite as su

ROOT = Path(__file__).resolve().parents[2]
GOOD = """\
suite: {name}
version: 1
seeds: [1, 2, 3, 4]
duration_s: 5.0
models:
  - {{id: quarter, scenario: scenarios/quarter_hinf.yaml, cases: [hinf, hinf_act]}}
roads:
  - {{id: iso, base: iso_C_72kmh, classes: [C, D], speeds_kmh: [72.0]}}
  - {{id: hump_70kmh, base: hump_70kmh}}
points:
  - {{id: nominal}}
  - {{corners: {{payload_kg: [0.0, 300.0], tyre_stiffness_scale: [0.8, 1.2]}}, prefix: box}}
scores: {{roads: [iso]}}
limits: scenarios
"""


def write(tmp_path, text=None, name="t", **replace):
    t = GOOD.format(name=name) if text is None else text
    for old, new in replace.items():
        t = t.replace(old.replace("__", " "), new)
    p = tmp_path / f"{name}.yaml"
    p.write_text(t)
    return p


def test_t_interval_on_a_known_sample():
    # 1..5: mean 3, s = sqrt(2.5); t(0.975, 4) = 2.7764 (Student-t tables) -> half width 1.9632
    ti = sc_.t_interval([1.0, 2.0, 3.0, 4.0, 5.0])
    assert ti["n"] == 5 and ti["mean"] == pytest.approx(3.0)
    assert ti["half_width"] == pytest.approx(2.7764 * math.sqrt(2.5) / math.sqrt(5), rel=1e-4)
    assert ti["lo"] == pytest.approx(3.0 - 1.9632, abs=1e-3) and ti["hi"] == pytest.approx(3.0 + 1.9632, abs=1e-3)
    # two samples: t(0.975, 1) = 12.706
    ti = sc_.t_interval([0.9, 1.1])
    assert ti["half_width"] == pytest.approx(12.706 * math.sqrt(0.02) / math.sqrt(2), rel=1e-4)
    # a constant sample has no width; one sample says n = 1; NaN and None are not samples
    assert sc_.t_interval([0.7] * 6)["half_width"] == pytest.approx(0.0, abs=1e-12)
    assert sc_.t_interval([0.5, float("nan"), None]) == {"mean": 0.5, "lo": 0.5, "hi": 0.5, "n": 1, "half_width": 0.0}
    assert sc_.t_interval([]) == {}


def test_pct_of_bound():
    assert sc_.pct_of_bound(1.0, 0.6) == pytest.approx(0.0)  # passive: none of the way
    assert sc_.pct_of_bound(0.6, 0.6) == pytest.approx(100.0)  # at the bound
    assert sc_.pct_of_bound(0.8, 0.6) == pytest.approx(50.0)


def test_shipped_suites_load_and_are_versioned():
    for f in sorted((ROOT / "suites").glob("*.yaml")):
        s = su.load_suite(f)
        assert s.version >= 1 and len(s.seeds) >= 2
    d = su.load_suite(ROOT / "suites" / "default.yaml")
    assert len(d.seeds) >= 8
    assert {g.model for g in d.groups} >= {"quarter", "quarter_passenger", "half", "half_passenger"}
    iso = d.roads["iso"]["conditions"]
    assert {f"iso_{c}_{v}kmh" for c in "ABCD" for v in (36, 72, 108)} <= set(iso)
    assert {"iso_C_72kmh_lf", "hump_70kmh", "payload_step", "accel_bias"} <= set(d.roads)
    assert len([p for p in d.box if p.startswith("box_")]) == 4  # payload x tyre corners
    # the realistic actuator variant reaches the batch job of the *_act and *_real cases
    runs = {r.run: r for g in d.groups if g.model == "quarter" for r in g.sweep.runs}
    assert runs["hinf_act"].sim_args == ["--actuator", "realistic"] and runs["hinf"].sim_args == []
    # the baselines of issue 24 are cases of the default suite: passive on every model, the
    # H-infinity designs, and on the MR quarter car skyhook, groundhook and the LQ designs
    cases = {(g.model, r.controller) for g in d.groups for r in g.sweep.runs}
    assert {m for m, ctl in cases if ctl == "passive"} == {g.model for g in d.groups}
    assert {("quarter", "quarter_hinf"), ("half", "half_hinf"), ("full", "full_car_hinf")} <= cases
    assert {("quarter_mr", f"quarter_mr_{x}") for x in ("skyhook", "groundhook", "lq", "lq_sa")} <= cases


def _synthetic(suite, travel, model="quarter", case="hinf"):
    """Rows of one design on the suite's ISO C 72 km/h nominal condition: given travel ratios per seed."""
    rows = []
    for seed, tr in zip(suite.seeds, travel):
        common = {
            "model": model,
            "road": "iso",
            "condition": "iso_C_72kmh",
            "seed": seed,
            "box_point": "nominal",
            "status": "ok",
        }
        rows.append(
            {
                **common,
                "case": "passive@quarter_car",
                "role": "baseline",
                "susp_travel_rms": 0.02,
                "body_acc_wk_rms": 1.0,
                "tyre_load_rms_ratio": 0.1,
            }
        )
        rows.append(
            {
                **common,
                "case": case,
                "role": "design",
                "wk_ratio": 0.7,
                "susp_travel_rms": 0.02 * tr,
                "ratio_susp_travel_rms": tr,
                "body_acc_wk_rms": 0.7,
                "tyre_load_rms_ratio": 0.105,
                "ratio_tyre_load_rms_ratio": 1.05,
            }
        )
    return rows


def test_travel_flag_on_synthetic_results(tmp_path):
    s = su.load_suite(write(tmp_path))
    # mean below passive, but the spread puts the upper 95 % bound above it: flagged
    wide = _synthetic(s, [0.7, 1.2, 0.75, 1.15])
    sc = sc_.score(s, wide)
    c = next(c for c in sc["controllers"] if c["case"] == "hinf")
    assert c["headline"]["travel"]["mean"] < 1.0 < c["headline"]["travel"]["hi"]
    assert c["travel_flag"] is True and c["travel_flag_conditions"] == ["iso_C_72kmh@nominal"]
    # the same mean, tight: not flagged
    tight = _synthetic(s, [0.94, 0.96, 0.95, 0.95])
    c = next(c for c in sc_.score(s, tight)["controllers"] if c["case"] == "hinf")
    assert c["headline"]["travel"]["hi"] < 1.0 and c["travel_flag"] is False
    # the scenario's travel limit (<= 1.0 x passive on iso_C_72kmh) is judged on the mean
    acc = {(a["case"], a["metric"]): a for a in sc_.score(s, wide)["acceptance"]}
    a = acc[("hinf", "susp_travel_rms")]
    assert a["mean"] == pytest.approx(0.95) and a["pass"] is True and a["upper_passes"] is False
    assert acc[("hinf", "tyre_load_rms_ratio")]["mean"] == pytest.approx(1.05)
    assert acc[("hinf", "body_acc_wk_rms")]["mean"] == pytest.approx(0.7)
    worse = _synthetic(s, [1.05, 1.1, 1.02, 1.08])
    assert not {(a["case"], a["metric"]): a for a in sc_.score(s, worse)["acceptance"]}[("hinf", "susp_travel_rms")][
        "pass"
    ]


def test_page_shows_intervals_and_the_flag(tmp_path):
    from damperctl.reports.suite_page import suite_page

    s = su.load_suite(write(tmp_path))
    sc = sc_.score(s, _synthetic(s, [0.7, 1.2, 0.75, 1.15]))
    sc_._attach_external(sc)
    html = suite_page(sc, tmp_path).read_text()
    assert "TRAVEL &gt; passive" in html
    ti = sc["controllers"][1]["headline"]["travel"]
    assert f"{ti['mean']:.3f} [{ti['lo']:.3f}, {ti['hi']:.3f}]" in html


@pytest.mark.parametrize(
    "replace, key, value",
    [
        ({"version: 1": "version: 0"}, "version", "0"),
        ({"seeds: [1, 2, 3, 4]": "seeds: [1]"}, "seeds", "[1]"),
        ({"seeds: [1, 2, 3, 4]": "seeds: [1, 1]"}, "seeds", "[1, 1]"),
        ({"seeds: [1, 2, 3, 4]": "seeds: [1, -2]"}, "seeds[1]", "-2"),
        ({"cases: [hinf, hinf_act]": "cases: [hinf, nope]"}, "models[0].cases[1]", "'nope'"),
        ({"cases: [hinf, hinf_act]": "cases: [passive]"}, "models[0].cases[0]", "'passive'"),
        ({"base: hump_70kmh": "base: belgian"}, "roads[1].base", "'belgian'"),
        ({"classes: [C, D]": "classes: [C, Z]"}, "roads[0].classes[1]", "'Z'"),
        ({"base: hump_70kmh}": "base: hump_70kmh, classes: [C]}"}, "roads[1].base", "'hump_70kmh'"),
        ({"payload_kg: [0.0, 300.0]": "payload_kg: [300.0, 0.0]"}, "points[1].corners.payload_kg", "[300.0, 0.0]"),
        ({"{id: nominal}": "{id: nominal, road_seed: 3}"}, "points[0].road_seed", "3"),
        ({"scores: {roads: [iso]}": "scores: {roads: [isso]}"}, "scores.roads[0]", "'isso'"),
        ({"limits: scenarios": "limits: maybe"}, "limits", "'maybe'"),
        ({"scenario: scenarios/quarter_hinf.yaml": "scenario: scenarios/none.yaml"}, "models[0].scenario", "none.yaml"),
        ({"duration_s: 5.0": "duration_s: 5.0\nwarp: 9"}, "warp", "9"),
    ],
)
def test_bad_suite_file_names_file_key_value(tmp_path, replace, key, value):
    p = write(tmp_path, **{k.replace(" ", "__"): v for k, v in replace.items()})
    with pytest.raises(ConfigError) as e:
        su.load_suite(p)
    msg = str(e.value)
    assert str(p) in msg or p.name in msg
    assert e.value.key == key, msg
    assert value in msg, msg


def test_a_box_axis_that_changes_nothing_is_an_error(tmp_path):
    p = write(tmp_path, **{"{id:__nominal}": "{id: nominal, mr_force_scale: 0.8}"})
    with pytest.raises(ConfigError) as e:
        su.load_suite(p)
    assert e.value.key == "models[0].points" and "MR damper" in str(e.value)


def test_name_must_match_file(tmp_path):
    p = write(tmp_path, text=GOOD.format(name="other"), name="t")
    with pytest.raises(ConfigError) as e:
        su.load_suite(p)
    assert e.value.key == "suite"


def test_cli_reports_a_bad_file_without_a_traceback(tmp_path):
    p = write(tmp_path, **{"cases:__[hinf,__hinf_act]": "cases: [hinf, nope]"})
    r = subprocess.run(
        [sys.executable, "-m", "damperctl", "suite", str(p), "--list"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and "models[0].cases[1]" in r.stderr and "nope" in r.stderr
    r = subprocess.run(
        [sys.executable, "-m", "damperctl", "suite", str(tmp_path / "missing.yaml")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and "no such suite file" in r.stderr and "Traceback" not in r.stderr


def test_missing_file_is_a_damperctl_error(tmp_path):
    with pytest.raises(DamperctlError):
        su.load_suite(tmp_path / "nothing.yaml")


def test_sweep_design_on_the_realistic_actuator_runs_it(tmp_path):
    """A sweep (or suite) case with ``actuator: realistic`` passes --actuator to the batch job and to
    the point's scenario (before, the variant was dropped and the ideal actuator ran)."""
    import json

    from damperctl.sil import sweep as sw
    from damperctl.sil.sweep_point import write_point_scenario

    p = tmp_path / "act.yaml"
    p.write_text(
        "sweep: act\ndesigns:\n  - {scenario: scenarios/quarter_hinf.yaml, case: hinf_act}\nroad: iso_C_72kmh\n"
        "duration_s: 4.0\nsampling: grid\naxes:\n  road_seed: [1]\n"
    )
    s = sw.load_sweep(p)
    run = next(r for r in s.runs if r.role == "design")
    assert run.controller == "quarter_hinf_act" and run.sim_args == ["--actuator", "realistic"]
    pl = sw.plan(s)
    d = next(r for r in pl["runs"] if r["role"] == "design")
    text = sw.plant_json(ROOT, d["params"], {})
    job = sw.job_of(pl, d, {"road_seed": 1}, text, 0)
    i = job["args"].index("--actuator")
    assert job["args"][i + 1] == "realistic"
    base = next(r for r in pl["runs"] if r["role"] == "baseline")
    assert "--actuator" not in sw.job_of(pl, base, {"road_seed": 1}, text, 1)["args"]
    scn = write_point_scenario(s, 0, tmp_path / "pt" / "act_p0.yaml")
    import yaml

    cases = {c["id"]: c for c in yaml.safe_load(scn.read_text())["cases"]}
    assert cases["quarter_hinf_act"]["actuator"] == "realistic" and "actuator" not in cases["passive_quarter_car"]
    assert json.loads((tmp_path / "pt" / "act_p0__quarter_hinf_act.plant.json").read_text())["actuators"]


# --- an out-of-tree controller on the suite (damperctl suite --controller; sil/external.py) -----


def _ctl(tmp_path, name="my_ctl", plant="quarter_car"):
    from damperctl.sil.external import Controller

    exe = tmp_path / "damperctl-sil-inproc"
    exe.write_bytes(b"not run here")
    return Controller(tmp_path, name, plant, tmp_path / "controller.c", 2, 1, [3000.0], 2.25, False, inproc=exe)


def test_add_controller_adds_one_group_per_model_road_of_its_plant(tmp_path):
    text = GOOD.format(name="t").replace(
        "models:\n",
        "models:\n  - {id: half, scenario: scenarios/half_hinf.yaml, cases: [hinf]}\n",
    )
    s = su.load_suite(write(tmp_path, text))
    assert [g.model for g in s.groups] == ["half", "half", "quarter", "quarter"]
    t = su.add_controller(s, _ctl(tmp_path))
    # the half car's plant is not the controller's: its groups are left out; the quarter car's
    # two roads get a group each: its passive car and the controller, through the controller's build
    assert [(g.model, g.road, g.binary is not None) for g in t.groups] == [
        ("quarter", "iso", False),
        ("quarter", "hump_70kmh", False),
        ("quarter", "iso", True),
        ("quarter", "hump_70kmh", True),
    ]
    g = t.groups[2]
    assert [(r.run, r.role, r.controller, r.plant, r.baseline) for r in g.sweep.runs] == [
        ("passive@quarter_car", "baseline", "passive", "quarter_car", None),
        ("my_ctl", "design", "my_ctl", "quarter_car", "passive@quarter_car"),
    ]
    assert g.points == t.groups[0].points and g.binary == str(tmp_path / "damperctl-sil-inproc")
    (pl, chunk, gi), *_ = [x for x in su.tasks(t) if x[2] == 2]
    assert pl["binary"] == g.binary and pl["binary_sha256"] != su.tasks(t)[0][0]["binary_sha256"]
    # scored as one more case of the model, with its verdict
    sc = sc_.score(t, [])
    c = next(c for c in sc["controllers"] if c["case"] == "my_ctl")
    assert c["external"]["dir"] == str(tmp_path) and c["verdict"] == "PASS"


def test_add_controller_names_a_plant_no_model_runs_and_a_taken_name(tmp_path):
    from damperctl.sil.external import ControllerError

    s = su.load_suite(write(tmp_path))
    with pytest.raises(ControllerError, match=r"no model of suite t runs plant half_car .*quarter: quarter_car"):
        su.add_controller(s, _ctl(tmp_path, plant="half_car"))
    with pytest.raises(ControllerError, match=r"name: hinf is a case of model quarter"):
        su.add_controller(s, _ctl(tmp_path, name="hinf"))


def _rows_of(t, gi, case, role, value, trips=0, status="ok"):
    g = t.groups[gi]
    return {
        "_group": gi,
        "model": g.model,
        "road": g.road,
        "condition": "iso_C_72kmh",
        "seed": 1,
        "box_point": "nominal",
        "case": case,
        "role": role,
        "status": status,
        "message": "",
        "body_acc_wk_rms": value,
        "supervisor_trips": trips,
        "supervisor_state": 2 if trips else 1,
        "supervisor_fault_reason": 16 if trips else 0,
    }


def test_merge_external_keeps_one_passive_car_and_checks_the_builds_agree(tmp_path):
    s = su.load_suite(write(tmp_path))
    t = su.add_controller(s, _ctl(tmp_path))
    rows = [
        _rows_of(t, 0, "passive@quarter_car", "baseline", 1.0),
        _rows_of(t, 2, "passive@quarter_car", "baseline", 1.0),
        _rows_of(t, 2, "my_ctl", "design", 0.9),
    ]
    out = su.merge_external(t, [dict(r) for r in rows])
    assert [(r["case"], r["body_acc_wk_rms"]) for r in out] == [("passive@quarter_car", 1.0), ("my_ctl", 0.9)]
    assert all("_group" not in r for r in out)
    rows[1]["body_acc_wk_rms"] = 1.0 + 1e-12  # the controller's build drives another passive car
    with pytest.raises(DamperctlError, match=r"passive car of quarter iso_C_72kmh seed 1 nominal differs"):
        su.merge_external(t, [dict(r) for r in rows])


def test_a_tripping_controller_fails_with_the_supervisor_verdict(tmp_path):
    from damperctl.reports.suite_page import suite_page

    s = su.load_suite(write(tmp_path))
    t = su.add_controller(s, _ctl(tmp_path))
    rows = [_rows_of(t, 0, "passive@quarter_car", "baseline", 1.0)]
    rows += [dict(_rows_of(t, 2, "my_ctl", "design", 1.0, trips=n), seed=k) for k, n in ((1, 15), (2, 0), (3, 7))]
    sc = sc_.score(t, su.merge_external(t, rows))
    c = next(c for c in sc["controllers"] if c["case"] == "my_ctl")
    assert c["supervisor"]["runs_tripped"] == 2 and c["supervisor"]["trips"] == 22
    assert c["verdict"] == "FAIL"
    assert c["reasons"][0] == (
        "the firmware supervisor tripped on 2 of 3 runs (22 trips): fault OUTPUT (the controller's output was not finite)"
    )
    assert c["reasons"][1] == (
        "iso_C_72kmh seed 1 nominal: the firmware supervisor tripped 15 times on my_ctl: fault OUTPUT "
        "(the controller's output was not finite) (state at the end FAILSAFE)"
    )
    html = suite_page(sc, tmp_path).read_text()
    assert "tripped on 2 of 3 runs" in html and "Out-of-tree controller my_ctl" in html
