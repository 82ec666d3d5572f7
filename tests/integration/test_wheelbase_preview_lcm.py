"""Wheelbase preview on the half car (issue 23), through firmware and simulator over LCM on ISO C
at 72 km/h, with no preview sensor: the rear axle's feedforward over the front road the firmware
estimates from the car's own measurements (designs/half_preview.yaml) makes the rear seat's W_k
at least 15 % better than the same feedback without preview (half_passenger_hinf), with and
without sensor noise, within the actuators' force limit and the travel and tyre-load limits of
the half car's acceptance. The comfort figures are the project's metrics of each run's log
(sil.metrics); nothing is compared with a recorded output."""

from damperctl.sil.runner import run_scenario

NOISE = "[0.02, 0.02, 0.0002, 0.0002]"  # [m/s^2, m/s^2, m, m]: the estimator's design noise
SCENARIO = f"""
scenario: wheelbase_preview
plant: half_car_passenger
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {{id: iso, type: iso, class: C, speed_kmh: 72.0, duration_s: 30.0, seed: 8608, fade_in_m: 20.0}}
cases:
  - {{id: passive, controller: passive}}
  - {{id: hinf, controller: half_passenger_hinf}}
  - {{id: preview, controller: half_preview}}
  - {{id: hinf_noise, controller: half_passenger_hinf, sensor_noise: {NOISE}}}
  - {{id: preview_noise, controller: half_preview, sensor_noise: {NOISE}}}
"""
REAR_SEAT = 1  # passenger_2 sits at -d2 (models.vehicles.half_car)


def test_wheelbase_preview_rear_seat_15_percent(tmp_path):
    p = tmp_path / "wheelbase_preview.yaml"
    p.write_text(SCENARIO)
    res = run_scenario(p, out_root=tmp_path / "out", progress=False)
    m = {r["case"]: r["metrics"] for r in res["runs"]}
    assert all(x["commands_missing"] == 0 for x in m.values())
    for fb, pv in (("hinf", "preview"), ("hinf_noise", "preview_noise")):
        seat_fb = m[fb]["passenger_acc_wk_rms"][REAR_SEAT]
        seat_pv = m[pv]["passenger_acc_wk_rms"][REAR_SEAT]
        assert seat_pv <= 0.85 * seat_fb, (pv, seat_pv, seat_fb)
        # the feedforward stays within the actuators (no saturation buys the figure) and the
        # car within the half car's acceptance (travel, tyre load per wheel vs passive)
        assert max(m[pv]["force_peak"]) < 4000.0, m[pv]["force_peak"]
        for k, lim in (("susp_travel_rms", 1.1), ("tyre_load_rms_ratio", 1.1)):
            assert all(a <= lim * b for a, b in zip(m[pv][k], m["passive"][k], strict=True)), (k, m[pv][k])
