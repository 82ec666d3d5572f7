"""A 0.5 s road preview dropout in the middle of a run (issue 23), through firmware and simulator
over LCM on ISO C at 72 km/h: the preview controller (designs/quarter_preview.yaml, 3 mm noise)
falls back to its feedback alone without a force step larger than the feedback's own force rms,
and during the dropout (once the feedforward has faded out) its comfort is within 10 % of the
feedback-only controller's (quarter_hinf, the same feedback) over the same stretch of the same
road. Outside the dropout the preview must be the better one (else the test would not see a
dropout at all)."""

import json

import numpy as np

from damperctl.config.root import root
from damperctl.models.comfort import wk_filter
from damperctl.sil import lcmio
from damperctl.sil.metrics import log_arrays
from damperctl.sil.runner import run_scenario

T0, DUR = 7.25, 0.5  # [s] the dropout
SCENARIO = f"""
scenario: preview_dropout
plant: quarter_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {{id: iso, type: iso, class: C, speed_kmh: 72.0, duration_s: 15.0, seed: 8608, fade_in_m: 20.0}}
cases:
  - {{id: hinf, controller: quarter_hinf}}
  - id: preview_dropout
    controller: quarter_preview
    preview: {{lookahead_m: 3.0, spacing_m: 0.05, noise_m: 0.003, rate_hz: 100.0, dropouts: [{{t0_s: {T0}, duration_s: {DUR}}}]}}
"""


def _arrays(out, case):
    log = next(out.rglob(f"iso__{case}.lcmlog"))
    plant = json.loads((root() / "sim" / "plants" / "quarter_car.json").read_text())
    return log_arrays(lcmio.read_log(log), plant)


def test_dropout_falls_back_without_a_step(tmp_path):
    p = tmp_path / "preview_dropout.yaml"
    p.write_text(SCENARIO)
    res = run_scenario(p, out_root=tmp_path / "out", progress=False)
    assert all(r["metrics"]["commands_missing"] == 0 for r in res["runs"])
    fb, pv = _arrays(tmp_path / "out", "hinf"), _arrays(tmp_path / "out", "preview_dropout")
    t = pv["t"]
    assert np.array_equal(t, fb["t"])
    f_fb, f_pv = fb["force"][:, 0], pv["force"][:, 0]
    assert pv["sensor_seqs"] and f_fb.size == f_pv.size
    settled = t >= 2.0
    fb_rms = float(np.sqrt(np.mean(f_fb[settled] ** 2)))
    # no force step: while the feedforward fades out (the buffer's horizon runs out 40 ms into the
    # dropout, alpha reaches 0 50 ms later) and while it fades back in (the first frame after the
    # dropout, 50 ms), the force changes per period by less than the feedback's own rms
    fade_out = (t >= T0 + 0.03) & (t <= T0 + 0.11)
    fade_in = (t >= T0 + DUR) & (t <= T0 + DUR + 0.07)
    for name, w in (("fade-out", fade_out), ("fade-in", fade_in)):
        steps = np.abs(np.diff(f_pv))[w[1:]]
        assert steps.max() < fb_rms, (name, steps.max(), fb_rms)
    # comfort during the dropout, after the fade (the buffer's 50 ms beyond the horizon + 50 ms
    # fade), within 10 % of the feedback alone on the same road
    fs = 1000.0
    a_fb, a_pv = wk_filter(fb["z"]["body_acc"], fs), wk_filter(pv["z"]["body_acc"], fs)
    inside = (t >= T0 + 0.1) & (t < T0 + DUR)
    rms = lambda a, m: float(np.sqrt(np.mean(a[m] ** 2)))  # noqa: E731
    assert abs(rms(a_pv, inside) / rms(a_fb, inside) - 1.0) <= 0.10, (rms(a_pv, inside), rms(a_fb, inside))
    # and outside it the preview helps (else no dropout would be visible)
    outside = settled & ((t < T0) | (t > T0 + DUR + 0.5))
    assert rms(a_pv, outside) < 0.9 * rms(a_fb, outside)
