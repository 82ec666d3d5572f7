"""Sweep files (host/damperctl/sil/sweep.py): named errors, points, plant overrides. No runs."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

from damperctl.config.errors import ConfigError
from damperctl.sil import sweep as sw

GOOD = """\
sweep: {name}
designs:
  - {{scenario: scenarios/quarter_hinf.yaml, case: hinf}}
road: iso_C_72kmh
duration_s: 4.0
sampling: monte_carlo
points: 50
seed: 7
axes:
{axes}
"""
AXES = """\
  payload_kg: {uniform: [0.0, 300.0]}
  tyre_stiffness_scale: {normal: [1.0, 0.1], within: [0.7, 1.3]}
  road_class: {choice: [A, B, C, D, E]}
  road_seed: {uniform: [1, 1000]}
"""


def write(tmp_path, name="t", axes=AXES, text=None):
    p = tmp_path / f"{name}.yaml"
    p.write_text(
        text if text is not None else GOOD.format(name=name, axes=textwrap.indent(axes.strip("\n"), "") + "\n")
    )
    return p


def test_shipped_sweeps_load(root):
    q = sw.load_sweep(root / "sweeps" / "quarter_robust.yaml")
    assert q.n_points >= 2000
    assert [r.controller for r in q.runs] == ["passive", "quarter_hinf"]
    f = sw.load_sweep(root / "sweeps" / "family_robust.yaml")
    # every vehicle design of the default run (and the semi-active variant) against its passive car; the
    # full car is not in it: its ISO road has two tracks, a sweep point is one road for every design
    assert {d.controller for d in f.designs} == {
        "quarter_hinf",
        "quarter_passenger_hinf",
        "half_hinf",
        "half_passenger_hinf",
        "quarter_hinf_clipped",
    }
    assert all(r.controller == "passive" for r in f.runs if r.role == "baseline")


@pytest.mark.parametrize(
    "axes, key, value",
    [
        ("  tyre_pressure: {uniform: [1, 2]}\n", "axes.tyre_pressure", "uniform"),
        ("  payload_kg: {uniform: [300.0, 0.0]}\n", "axes.payload_kg.uniform", "300.0"),
        ("  payload_kg: {uniform: [0.0, 99999.0]}\n", "axes.payload_kg.uniform[1]", "99999.0"),
        ("  speed_kmh: {normal: [80.0, -5.0]}\n", "axes.speed_kmh.normal[1]", "-5.0"),
        ("  road_class: {choice: [B, Z]}\n", "axes.road_class.choice[1]", "'Z'"),
        ("  spring_scale: {values: [1.0, 1.1]}\n", "axes.spring_scale.values", "[1.0, 1.1]"),
        ("  damping_scale: {uniform: [0.5, 1.0], within: [0, 1]}\n", "axes.damping_scale.within", "[0, 1]"),
    ],
)
def test_bad_axes_are_named_errors(tmp_path, axes, key, value):
    p = write(tmp_path, axes=axes)
    with pytest.raises(ConfigError) as e:
        sw.load_sweep(p)
    assert e.value.key == key
    assert value in str(e.value) and str(p) in str(e.value)


def test_bad_design_and_cli_exit_2(tmp_path, root):
    p = write(tmp_path, text=GOOD.format(name="t", axes=AXES).replace("case: hinf", "case: no_such_case"))
    r = subprocess.run(
        [sys.executable, "-m", "damperctl", "sweep", str(p), "--no-progress"],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 2, r.stderr
    assert f"{p}: designs[0].case: no case of scenarios/quarter_hinf.yaml" in r.stderr and "'no_such_case'" in r.stderr
    assert "Traceback" not in r.stderr
    p = write(tmp_path, axes="  payload_kg: {uniform: [0.0, -1.0]}\n")
    r = subprocess.run(
        [sys.executable, "-m", "damperctl", "sweep", str(p)], cwd=root, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 2 and "axes.payload_kg.uniform[1]" in r.stderr and "-1.0" in r.stderr, r.stderr
    p = write(tmp_path, text=GOOD.format(name="other", axes=AXES))
    with pytest.raises(ConfigError, match="sweep: must equal the file name"):
        sw.load_sweep(p)


def test_monte_carlo_points_are_seeded_prefix_stable_and_in_range(tmp_path):
    s = sw.load_sweep(write(tmp_path))
    a, b = sw.points(s), sw.points(s, 20)
    assert len(a) == 50 and [p[0] for p in a] == list(range(50))
    assert a[:20] == b  # --max-points takes a prefix of the same points
    assert sw.points(sw.load_sweep(write(tmp_path))) == a  # same file, same points
    pay = [v["payload_kg"] for _, v in a]
    tyre = [v["tyre_stiffness_scale"] for _, v in a]
    assert all(0.0 <= x <= 300.0 for x in pay) and len(set(pay)) == 50
    assert all(0.7 <= x <= 1.3 for x in tyre)
    assert {v["road_class"] for _, v in a} <= set("ABCDE") and len({v["road_class"] for _, v in a}) > 2
    assert all(isinstance(v["road_seed"], int) and 1 <= v["road_seed"] <= 1000 for _, v in a)
    # an axis's draws do not depend on the other axes (one stream per axis)
    s2 = sw.load_sweep(write(tmp_path, axes="  payload_kg: {uniform: [0.0, 300.0]}\n"))
    assert [v["payload_kg"] for _, v in sw.points(s2)] == pay


def test_grid_is_the_product_in_file_order(tmp_path):
    text = (
        GOOD.format(
            name="g",
            axes="  road_class: [B, D]\n  speed_kmh: {linspace: [40.0, 100.0, 3]}\n  spring_scale: {value: 0.9}\n",
        )
        .replace("points: 50\nseed: 7\n", "")
        .replace("monte_carlo", "grid")
    )
    s = sw.load_sweep(write(tmp_path, name="g", text=text))
    pts = sw.points(s)
    assert [(v["road_class"], v["speed_kmh"]) for _, v in pts] == [
        ("B", 40.0),
        ("B", 70.0),
        ("B", 100.0),
        ("D", 40.0),
        ("D", 70.0),
        ("D", 100.0),
    ]
    assert all(v["spring_scale"] == 0.9 for _, v in pts)
    bad = text.replace("sampling: grid\n", "sampling: grid\npoints: 10\n")
    with pytest.raises(ConfigError, match="points"):
        sw.load_sweep(write(tmp_path, name="g", text=bad))


def test_plant_overrides_reach_the_plant_file(root):
    nominal = json.loads((root / "sim" / "plants" / "quarter_car.json").read_text())
    assert (
        sw.plant_json(root, "params/quarter_car.yaml", {}) == (root / "sim" / "plants" / "quarter_car.json").read_text()
    )
    v = json.loads(
        sw.plant_json(
            root,
            "params/quarter_car.yaml",
            {
                "payload_kg": 100.0,
                "tyre_stiffness_scale": 0.8,
                "spring_scale": 1.1,
                "damping_scale": 0.5,
                "f_max_n": 2000.0,
            },
        )
    )
    g = 9.81
    assert v["M"][0][0] == pytest.approx(nominal["M"][0][0] + 100.0)
    # K = [[k, -k], [-k, k + k_t]]; C likewise with c and c_t
    assert v["K"][0][0] == pytest.approx(1.1 * 18615.0)
    assert v["K"][1][1] - v["K"][0][0] == pytest.approx(0.8 * 500000.0)
    assert v["C"][0][0] == pytest.approx(0.5 * 1000.0)
    assert v["actuators"][0]["f_max"] == 2000.0
    tyre = next(o for o in v["outputs"] if o["name"] == "tyre_load")
    assert tyre["static"] == pytest.approx((900.0 + 100.0 + 90.0) * g, rel=1e-6)  # the loaded car's static load
    mr = json.loads(sw.plant_json(root, "params/quarter_car_mr.yaml", {"mr_force_scale": 2.0}))
    mr0 = json.loads((root / "sim" / "plants" / "quarter_car_mr.json").read_text())
    assert mr["actuators"][0]["mr"]["c0a"] == pytest.approx(2 * mr0["actuators"][0]["mr"]["c0a"])
    assert mr["actuators"][0]["mr"]["gamma"] == mr0["actuators"][0]["mr"]["gamma"]  # shape unchanged


def test_sensor_axes_are_per_sensor_options(root):
    plant = json.loads((root / "sim" / "plants" / "quarter_car.json").read_text())  # body_acc [m/s^2], travel [m]
    assert sw.sim_args_of(plant, {}) == []
    assert sw.sim_args_of(plant, {"accel_noise_mps2": 0.05, "travel_bias_m": 0.001}) == [
        "--sensor-noise",
        "0.05,0.0",
        "--sensor-bias",
        "0.0,0.001",
    ]


def test_full_car_axes_act_on_every_corner_by_role(root):
    """The plant axes find the full car's parameters by their role tags: the payload on the one
    sprung mass, each scale on all four corners (fl, fr, rl, rr); the robustness box scales the
    sprung mass with both of its inertias."""
    from damperctl.config.params import load_params
    from damperctl.synthesis import robustness as R

    p = root / "params" / "full_car.yaml"
    assert sw.axis_parameters(p, "payload_kg") == ["m"]
    for axis, name in (("tyre_stiffness_scale", "k_t"), ("spring_scale", "k"), ("damping_scale", "c")):
        assert sw.axis_parameters(p, axis) == [f"{name}_{c}" for c in ("fl", "fr", "rl", "rr")]
    v0 = load_params(p).values
    v = R.scaled_params(load_params(p), {"sprung_mass": 1.4, "spring": 0.9}).values
    for k in ("m", "I_p", "I_r"):
        assert v[k] == pytest.approx(1.4 * v0[k])
    assert all(v[f"k_{c}"] == pytest.approx(0.9 * v0[f"k_{c}"]) for c in ("fl", "fr", "rl", "rr"))
    assert all(v[f"m_t_{c}"] == v0[f"m_t_{c}"] for c in ("fl", "fr", "rl", "rr"))
