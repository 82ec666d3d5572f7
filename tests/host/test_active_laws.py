"""Active skyhook and groundhook (method law, synthesis/semiactive.py law_controller): the laws of
the semi-active designs on the car with the ideal force actuator, not clipped. The law is the one
definition of the semi-active path (same gains, same estimator), the skyhook damps the body mode
as a damper to the inertial frame would, the groundhook damps the wheel hop, and a design file
yields one force-output firmware controller."""

import numpy as np
import pytest

from damperctl.codegen.gains import firmware_variants, gains_header
from damperctl.config.errors import ConfigError
from damperctl.config.params import load_params
from damperctl.config.root import root
from damperctl.synthesis import semiactive as SA
from damperctl.synthesis.analysis import closed_loop
from damperctl.synthesis.design import run_design

EST = {"integrator_hz": 0.05, "derivative_hz": 40.0}


def _design(name):
    return run_design(root() / "designs" / f"{name}.yaml")


@pytest.mark.parametrize(
    "law",
    [
        {"type": "skyhook", "c_sky": 12000.0},
        {"type": "groundhook", "c_ground": 500.0},
        {"type": "hybrid", "c_sky": 3000.0, "c_ground": 2000.0, "alpha": 0.25},
    ],
)
def test_active_law_is_the_semiactive_law_without_the_force_column(law):
    Ka, Ks = SA.law_controller(law, EST), SA.semiactive_controller(law, EST)
    assert (Ka.ninputs, Ka.noutputs, Ks.ninputs) == (2, 1, 3)
    for f in (0.5, 1.2, 3.0, 11.0):
        s = 2j * np.pi * f
        np.testing.assert_allclose(Ka(s)[0], Ks(s)[0, :2], rtol=1e-12, atol=1e-12)
        assert Ks(s)[0, 2] == 0.0


def _modes(d, K):
    """(body, wheel) closed-loop mode of the car: the lightly damped pole pairs nearest the body
    and wheel-hop frequencies, each as (frequency [Hz], damping ratio)."""
    cl = closed_loop(d.plant, K, d.measurements, [])
    p = np.linalg.eigvals(cl.A)
    p = p[np.imag(p) > 0]
    f = np.abs(p) / (2 * np.pi)
    z = -np.real(p) / np.abs(p)
    body, wheel = np.argmin(np.abs(f - 1.0)), np.argmin(np.abs(f - 12.0))
    return (f[body], z[body]), (f[wheel], z[wheel])


def test_active_skyhook_damps_the_body_as_a_damper_to_the_sky():
    """Body mode of m s^2 + (c + c_sky) s + k_s = 0 with k_s the suspension and tyre springs in
    series (the wheel barely moves at 1 Hz on the stiff tyre): its damping ratio is
    (c + c_sky) / (2 sqrt(k_s m)); the passive car's is c / (2 sqrt(k_s m)). Checked at
    c_sky = 3000 N s/m (ratio about 0.5); the design's c_sky puts the ratio above 1: no
    oscillating body mode is left (no complex pole pair between 0.3 and 3 Hz)."""
    path = root() / "designs" / "quarter_skyhook.yaml"
    d = run_design(path, {"law": {"type": "skyhook", "c_sky": 3000.0}})
    v = load_params(d.plant_path).values
    m, k, c, kt = v["m"], v["k"], v["c"], v["k_t"]
    ks = k * kt / (k + kt)
    (_, zb0), _ = _modes(d, None)
    (_, zb), _ = _modes(d, d.K)
    assert zb0 == pytest.approx(c / (2 * np.sqrt(ks * m)), rel=0.1)
    assert zb == pytest.approx((c + 3000.0) / (2 * np.sqrt(ks * m)), rel=0.1)
    d = run_design(path)
    assert (c + d.law["c_sky"]) / (2 * np.sqrt(ks * m)) > 1.0
    p = np.linalg.eigvals(closed_loop(d.plant, d.K, d.measurements, []).A)
    f = np.abs(p) / (2 * np.pi)
    assert not np.any((np.imag(p) > 0) & (f > 0.3) & (f < 3.0)), p
    assert d.continuous_cl_max_real < 0 and d.discrete_radius < 1.0


def test_active_groundhook_damps_the_wheel_hop():
    """The wheel mode m_t s^2 + (c + c_ground + c_t) s + (k + k_t) (body still at 12 Hz): the
    groundhook adds c_ground to the wheel's damping, ratio up by (c + c_t + c_ground) / (c + c_t);
    it leaves the body mode less damped than passive (its force pushes the body)."""
    d = _design("quarter_groundhook")
    v = load_params(d.plant_path).values
    c, ct = v["c"], v["c_t"]
    cg = d.law["c_ground"]
    (_, zb0), (_, zw0) = _modes(d, None)
    (_, zb), (_, zw) = _modes(d, d.K)
    assert zw / zw0 == pytest.approx((c + ct + cg) / (c + ct), rel=0.1)
    assert zb < zb0


@pytest.mark.parametrize("name", ["quarter_skyhook", "quarter_groundhook"])
def test_active_law_design_yields_one_force_controller(name):
    d = _design(name)
    assert d.method == "law" and d.clipped is None
    assert firmware_variants(d.name, d.clipped) == [(name, "force")]
    h = gains_header(d, "0" * 64, kind="force")
    assert "damper_force" not in h and "VOLTAGE" not in h
    assert d.summary().startswith(f"{name}: active {d.law['type']} law")


def test_law_design_errors_name_the_key(tmp_path):
    src = (root() / "designs" / "quarter_skyhook.yaml").read_text()
    bad = tmp_path / "bad_law.yaml"
    bad.write_text(src.replace("type: skyhook", "type: sky"))
    with pytest.raises(ConfigError) as e:
        run_design(bad)
    assert e.value.key == "law.type"
    mr = tmp_path / "mr_car.yaml"
    mr.write_text(
        src.replace("params/quarter_car.yaml", "params/quarter_car_mr.yaml")
        .replace("measurements: [body_acc, susp_travel]", "measurements: [body_acc, susp_travel, damper_force]")
        .replace(
            "  susp_travel: [-0.15, 0.15]  # [m] bump-stop to bump-stop\n",
            "  susp_travel: [-0.15, 0.15]\n  damper_force: [-5000.0, 5000.0]\n",
        )
    )
    with pytest.raises(ConfigError) as e:
        run_design(mr)
    assert e.value.key == "plant"


# --- the vehicle LQG (synthesis/lqg.py with the road as the disturbance) ----------------------------


def test_vehicle_lqg_road_model_is_the_plant_through_the_road_filter():
    """vehicle_ss from the road's white noise w to a signal is the car's response to r and r_dot
    with r = w / (s + w_r): G_r(s) / (s + w_r) + G_rdot(s) s / (s + w_r)."""
    from damperctl.models.statespace import plant_ss
    from damperctl.synthesis.lqg import vehicle_ss

    d = _design("quarter_lqg")
    sig = ["body_acc", "susp_travel", "tyre_defl"]
    A, Bu, Bw, C, Du, Dw = vehicle_ss(d.plant, sig, 0.1)
    wr = 2 * np.pi * 0.1
    G = plant_ss(d.plant, sig)
    for f in (0.3, 1.2, 5.0, 12.0):
        s = 2j * np.pi * f
        H = C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, Bw) + Dw
        Gs = G(s)
        np.testing.assert_allclose(H[:, 0], (Gs[:, 0] + s * Gs[:, 1]) / (s + wr), rtol=1e-9)
        Hu = C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, Bu) + Du
        np.testing.assert_allclose(Hu[:, 0], Gs[:, 2], rtol=1e-9)


def test_quarter_lqg_meets_its_constraint_on_the_design_road():
    """The LQG's linear prediction on ISO C 72 km/h: better comfort than passive and the skyhook,
    tyre load within the scenario's 1.1 x passive, less travel than passive."""
    from damperctl.synthesis.analysis import linear_metrics

    d, sky = _design("quarter_lqg"), _design("quarter_skyhook")
    assert d.continuous_cl_max_real < 0 and d.discrete_radius < 1.0
    p = linear_metrics(d.plant, None, d.measurements, "C", 20.0)
    m = linear_metrics(d.plant, d.Kd, d.measurements, "C", 20.0, dt=d.dt)
    ms = linear_metrics(sky.plant, sky.Kd, sky.measurements, "C", 20.0, dt=sky.dt)
    assert m["body_acc_wk_rms"] < 0.8 * p["body_acc_wk_rms"]
    assert m["body_acc_wk_rms"] < ms["body_acc_wk_rms"]
    assert m["tyre_load_rms_ratio"] <= 1.1 * p["tyre_load_rms_ratio"]
    assert m["susp_travel_rms"] < p["susp_travel_rms"]


def test_vehicle_lqg_needs_its_road_filter(tmp_path):
    src = (root() / "designs" / "quarter_lqg.yaml").read_text()
    bad = tmp_path / "no_road.yaml"
    bad.write_text(src.replace("road_filter: {corner_hz: 0.1}\n", ""))
    with pytest.raises(ConfigError) as e:
        run_design(bad)
    assert e.value.key == "road_filter"
    b = (root() / "designs" / "building_lqg.yaml").read_text()
    bad = tmp_path / "building_road.yaml"
    bad.write_text(b + "road_filter: {corner_hz: 0.1}\n")
    with pytest.raises(ConfigError) as e:
        run_design(bad)
    assert e.value.key == "road_filter"


# --- the laws and the LQG on the cars with several actuators (half, passenger, full) ---------------


@pytest.mark.parametrize("name", ["quarter_skyhook", "quarter_groundhook"])
def test_vehicle_law_on_the_quarter_car_is_law_controller(name):
    """One corner, measurements [body_acc, susp_travel]: the mixing is the identity and the
    controller is law_controller's, state for state."""
    d = _design(name)
    K = SA.law_controller(d.law, EST, d.plant)
    for a, b in ((d.K.A, K.A), (d.K.B, K.B), (d.K.C, K.C), (d.K.D, K.D)):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    "name", ["half_skyhook", "quarter_passenger_skyhook", "half_passenger_skyhook", "full_car_skyhook"]
)
def test_corner_mixing_gives_the_body_point_of_every_actuator(name):
    """The weights on the accelerometers reproduce the coordinates of each actuator's upper point
    on the body (heave + lever x pitch + lateral arm x roll), the seat accelerometers standing for
    their mounting points; each corner takes its own travel sensor."""
    d = _design(name)
    model = d.plant.model
    mix = SA.corner_mixing(d.plant, d.measurements)
    assert len(mix) == len(model.actuators)
    z = np.zeros(model.n)
    rows = np.array(
        [z if d.plant.signal(m).role == "susp_travel" else SA._observed_row(d.plant, m) for m in d.measurements]
    )
    for act, (w, j) in zip(model.actuators, mix):
        np.testing.assert_allclose(w @ rows, model.point_row(act.upper), atol=1e-12)
        assert d.plant.signal(d.measurements[j]).location == act.location
    assert d.K.noutputs == len(model.actuators) and d.K.ninputs == len(d.measurements)


def test_corner_mixing_refuses_a_corner_the_accelerometers_do_not_see():
    d = _design("half_skyhook")
    with pytest.raises(ValueError, match="do not observe the body at actuator front"):
        SA.corner_mixing(d.plant, ["body_acc", "susp_travel_front", "susp_travel_rear"])
    with pytest.raises(ValueError, match="actuator rear: expected one susp_travel"):
        SA.corner_mixing(d.plant, ["body_acc", "pitch_acc", "susp_travel_front"])


def _body_modes(d, K, lo=0.5, hi=3.0):
    """Damping ratios of the closed loop's complex pole pairs between lo and hi Hz, sorted by frequency."""
    p = np.linalg.eigvals(closed_loop(d.plant, K, d.measurements, []).A)
    p = p[np.imag(p) > 0]
    f = np.abs(p) / (2 * np.pi)
    sel = (f > lo) & (f < hi)
    return f[sel][np.argsort(f[sel])], (-np.real(p) / np.abs(p))[sel][np.argsort(f[sel])]


def test_half_car_skyhook_damps_heave_and_pitch():
    """At a small c_sky (3000 N s/m per axle, the modes stay oscillatory) both body modes of the
    half car, heave and pitch, are better damped than the passive car's: a damper to the sky at
    each axle damps the body's motion at both, whatever mode shape."""
    path = root() / "designs" / "half_skyhook.yaml"
    d = run_design(path, {"law": {"type": "skyhook", "c_sky": 3000.0}})
    f0, z0 = _body_modes(d, None)
    f1, z1 = _body_modes(d, d.K)
    assert len(f0) == 2 and len(f1) == 2, (f0, f1)
    assert np.all(z1 > z0 + 0.05), (z0, z1)


def test_half_car_groundhook_damps_both_wheel_hops():
    """The groundhook adds c_ground to each axle's wheel damping: both wheel-hop modes (8-15 Hz)
    are better damped than passive's."""
    d = _design("half_groundhook")
    f0, z0 = _body_modes(d, None, 8.0, 15.0)
    f1, z1 = _body_modes(d, d.K, 8.0, 15.0)
    assert len(f0) == 2 and len(f1) == 2, (f0, f1)
    assert np.all(z1 > z0), (z0, z1)


def test_vehicle_lqg_road_model_per_road_input():
    """On the half car (two road inputs) each road's white noise w_i reaches a signal through that
    road's r_i = w_i / (s + w_r): G_ri(s) / (s + w_r) + G_rdi(s) s / (s + w_r)."""
    from damperctl.models.statespace import plant_ss
    from damperctl.synthesis.lqg import vehicle_ss

    d = _design("half_lqg")
    sig = ["body_acc", "pitch_acc", "susp_travel_rear", "tyre_defl_front"]
    A, Bu, Bw, C, Du, Dw = vehicle_ss(d.plant, sig, 0.1)
    assert Bw.shape[1] == 2 and Bu.shape[1] == 2
    wr = 2 * np.pi * 0.1
    G = plant_ss(d.plant, sig)
    for f in (0.3, 1.2, 5.0, 12.0):
        s = 2j * np.pi * f
        H = C @ np.linalg.solve(s * np.eye(A.shape[0]) - A, Bw) + Dw
        Gs = G(s)
        for i in range(2):
            np.testing.assert_allclose(H[:, i], (Gs[:, i] + s * Gs[:, 2 + i]) / (s + wr), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize(
    "name, track",
    [("half_lqg", None), ("quarter_passenger_lqg", None), ("half_passenger_lqg", None), ("full_car_lqg", 1.8)],
)
def test_vehicle_lqg_meets_its_tyre_constraint_on_the_design_road(name, track):
    """The linear prediction on ISO C 72 km/h (the full car on its scenario's two tracks): the
    LQG's comfort better than passive, the worst tyre load within its 1.1 x passive."""
    from damperctl.models import roles as R
    from damperctl.synthesis.analysis import linear_metrics, ratios

    d = _design(name)
    assert d.K.noutputs == len(d.plant.model.actuators)
    p = linear_metrics(d.plant, None, d.measurements, "C", 20.0, track_m=track)
    m = linear_metrics(d.plant, d.Kd, d.measurements, "C", 20.0, dt=d.dt, track_m=track)
    r = ratios(m, p)
    comfort = (
        "passenger_acc_wk_rms"
        if R.comfort_role([d.plant.signal(o) for o in d.plant.default_outputs]) == "seat_acc"
        else "body_acc_wk_rms"
    )
    worst = [max(v) if isinstance(v, list) else v for v in (r[comfort], r["tyre_load_rms_ratio"])]
    assert worst[0] < 0.9 and worst[1] <= 1.1, worst


def test_seat_accelerometers_stand_for_their_mounting_points():
    """Half car with passengers: seat 1 sits at +d1 ahead of the centre of gravity, seat 2 at -d2
    (params/half_car_passenger.yaml); their accelerometers stand for the body at those points
    (heave + lever x pitch), so the front axle's body point (+b1) is the lever-rule extrapolation
    of the two."""
    d = _design("half_passenger_skyhook")
    v = load_params(d.plant_path).values
    model = d.plant.model
    ih, ip = model.index("body"), model.index("body.pitch")
    for name, arm in (("passenger_acc_1", v["d1"]), ("passenger_acc_2", -v["d2"])):
        row = SA._observed_row(d.plant, name)
        assert row[ih] == 1.0 and row[ip] == pytest.approx(arm) and np.count_nonzero(row) == 2
    (w, _), _ = SA.corner_mixing(d.plant, d.measurements)
    d1, d2, b1 = v["d1"], v["d2"], v["b1"]
    # a_front = a_h + b1 a_p with a_1 = a_h + d1 a_p, a_2 = a_h - d2 a_p
    np.testing.assert_allclose(w[:2], [(d2 + b1) / (d1 + d2), (d1 - b1) / (d1 + d2)], rtol=1e-12)
