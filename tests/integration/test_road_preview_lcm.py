"""The road preview sensor through simulator, firmware and log (lockstep over LCM): the logged
ROAD_PREVIEW frames hold the road the front wheel meets d / V later (the logged TRUTH road
input), at the sensor's frame rate, invalid inside the dropout window; the export names every
height (docs/INTERFACES.md, "Road preview")."""

import numpy as np
import pytest

from damperctl.sil import lcmio
from damperctl.sil.runner import run_scenario

SCENARIO = """
scenario: preview_log
plant: quarter_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
truth_decimation: 1
roads:
  - {id: iso, type: iso, class: C, speed_kmh: 72.0, duration_s: 3.0, seed: 8608, fade_in_m: 5.0}
cases:
  - id: passive
    controller: passive
    preview: {lookahead_m: 2.0, spacing_m: 0.1, rate_hz: 100.0, dropouts: [{t0_s: 1.0, duration_s: 0.5}]}
"""


def test_logged_preview_is_the_road_the_wheel_meets_later(tmp_path):
    p = tmp_path / "preview_log.yaml"
    p.write_text(SCENARIO)
    res = run_scenario(p, out_root=tmp_path / "out", progress=False)
    (run,) = res["runs"]
    assert run["metrics"]["commands_missing"] == 0
    log = next((tmp_path / "out").rglob("*.lcmlog"))
    msgs = lcmio.read_log(log)
    frames = msgs["ROAD_PREVIEW"]
    assert len(frames) == 300  # 3 s at 100 Hz
    assert [f.seq for f in frames] == list(range(300))
    truth = msgs["TRUTH"]
    t_truth = np.array([m.utime for m in truth]) * 1e-6
    r_truth = np.array([m.road[0] for m in truth])
    v = 20.0
    checked = 0
    for f in frames:
        t = f.utime * 1e-6
        assert f.n_points == 21 and f.n_tracks == 1 and f.spacing_m == pytest.approx(0.1)
        if 1.0 <= t < 1.5:
            assert f.valid == 0 and not any(f.height[0])
            continue
        assert f.valid == 1
        for j in range(0, 21, 5):
            t_meet = t + j * 0.1 / v  # the front wheel reaches point j this much later
            if t_meet > t_truth[-1]:
                continue
            r = np.interp(t_meet, t_truth, r_truth)  # TRUTH every 1 ms: 2 cm of road between samples
            assert f.height[0][j] == pytest.approx(r, abs=2e-5), (t, j)
            checked += 1
    assert checked > 800

    from damperctl.logs.export import read_events

    events, _ = read_events(log)
    rec = next(r for ch, _, r in events if ch == "ROAD_PREVIEW")
    assert sorted(rec["height"]) == [f"road_{j:02d}" for j in range(21)]
