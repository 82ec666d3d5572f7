"""The in-process SIL's road preview path (damperctl-sil-inproc, the program sweeps run) against the
LCM run of the same scenario case: the same sensor model (sim/preview.hpp: look-ahead, spacing,
height noise, latency, frame loss, a dropout), the same message conversion (preview_msg.h), the
same firmware preview step, so the same float32 command at every sample for the same seed. And the
preview is live on both paths: without the sensor the commands differ."""

import json
import subprocess

import numpy as np

from damperctl.sil import lcmio, runinfo
from damperctl.sil.runner import run_scenario

INPROC = "sil/damperctl-sil-inproc"

SCENARIO = """
scenario: inproc_preview_eq
plant: quarter_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {id: iso, type: iso, class: C, speed_kmh: 72.0, duration_s: 4.0, seed: 77, fade_in_m: 20.0}
cases:
  - id: preview
    controller: quarter_preview
    preview_s: 0.1
    preview:
      lookahead_m: 3.0
      spacing_m: 0.05
      noise_m: 0.003
      latency_s: 0.02
      rate_hz: 100.0
      loss: 0.1
      dropouts: [{t0_s: 2.0, duration_s: 0.5}]
"""


def inproc_commands(tmp_path, plant, args, controller, name):
    io = tmp_path / f"{name}.csv"
    r = subprocess.run(
        [lcmio.binary(INPROC), "--plant", str(plant), *args, "--controller", controller, "--io-csv", str(io)],
        capture_output=True,
        text=True,
        timeout=120,
        env=lcmio.env_with_lcm_lib(),
    )
    assert r.returncode == 0, r.stderr
    a = np.loadtxt(io, delimiter=",", ndmin=2)
    # k, mode, y[2], force: --io-csv prints each float32 with 9 digits (float32 round trip)
    return a[:, 0].astype(int), a[:, -1].astype(np.float32)


def test_inproc_preview_commands_equal_the_lcm_run(tmp_path):
    p = tmp_path / "inproc_preview_eq.yaml"
    p.write_text(SCENARIO)
    res = run_scenario(p, out_root=tmp_path / "out", progress=False)
    (run,) = res["runs"]
    assert run["metrics"]["commands_missing"] == 0
    log = next((tmp_path / "out").rglob("*.lcmlog"))
    info = runinfo.read(log)
    args = json.loads(info["sim_args"])
    i = args.index("--mode")  # lockstep over LCM; the in-process program is lockstep by construction
    del args[i : i + 2]
    assert "--preview-noise-m" in args and "--preview-dropout" in args and "--preview-loss" in args
    plant = tmp_path / "plant.json"
    plant.write_text(info["plant_json"])
    msgs = lcmio.read_log(log)
    assert len(msgs["ROAD_PREVIEW"]) > 300  # 400 frames due, ~10 % lost
    lcm = {c.sample_seq: np.float32(c.force[0]) for c in msgs["COMMANDS"]}

    k, f = inproc_commands(tmp_path, plant, args, info["controller"], "preview")
    assert len(k) == 4000 and set(k) == set(lcm)
    f_lcm = np.array([lcm[x] for x in k], dtype=np.float32)
    assert np.array_equal(f, f_lcm), f"max |diff| {np.max(np.abs(f - f_lcm))} N"

    # without the sensor the same controller commands feedback alone: the preview path is live
    bare = [a for j, a in enumerate(args) if not a.startswith("--preview") and not args[j - 1].startswith("--preview")]
    _, f_bare = inproc_commands(tmp_path, plant, bare, info["controller"], "bare")
    assert np.max(np.abs(f_bare - f_lcm)) > 50.0
