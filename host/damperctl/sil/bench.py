"""make bench: lockstep SIL rate over LCM UDP multicast and in-process, with the LCM round trip
on loopback measured in the same run as the baseline that bounds the LCM rate.

Writes out/bench/sil_rate.json: lcm_realtime_factor, inprocess_realtime_factor, lcm_roundtrip_us,
and the ratios against the round-trip bound (1 s / (rate x round trip)).
"""
from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from ..config.root import root
from . import lcmio
from .runner import LOOP_CPU, _pin, _port, _stop, run_one, write_json_atomic
from .scenario import load_scenario


def roundtrip(url, count=20000):
    env = lcmio.env_with_lcm_lib()
    exe = lcmio.binary("sim/damperctl-lcm-pingpong")
    # both ends on one CPU, as the SIL loop runs (runner.LOOP_CPU)
    echo = subprocess.Popen([*_pin(LOOP_CPU), exe, "--role", "echo", "--lcm-url", url], env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        time.sleep(0.3)
        out = Path("/tmp") / f"damperctl-pingpong-{_port(99)}.json"
        subprocess.run([*_pin(LOOP_CPU), exe, "--role", "ping", "--count", str(count), "--lcm-url", url, "--json", str(out)],
                       env=env, check=True, capture_output=True, timeout=120)
        res = json.loads(out.read_text())
        out.unlink()
        return res
    finally:
        _stop(echo)


def run_bench(outdir: Path, seconds=20.0):
    lcmio.check_multicast_route()
    outdir.mkdir(parents=True, exist_ok=True)
    scn = load_scenario(root() / "scenarios" / "quarter_hinf.yaml")
    road = dict(next(r for r in scn.roads if r["type"] == "iso"), duration_s=seconds)
    case = next(c for c in scn.cases if c["controller"] != "passive")
    print(f"bench: LCM round trip on loopback ...", file=sys.stderr, flush=True)
    rt = roundtrip(lcmio.lcm_url(_port(1)))
    print(f"bench: lockstep SIL over LCM, {seconds:g} s simulated, {case['controller']} ...", file=sys.stderr, flush=True)
    _, lcm_summary = run_one(scn, road, case, outdir, _port(2), logger=False)
    print("bench: lockstep SIL in-process ...", file=sys.stderr, flush=True)
    summ = outdir / ".inproc.json"
    from .scenario import sim_road_args
    inproc_road = dict(road, duration_s=max(seconds, 10 * seconds))
    subprocess.run([*_pin(LOOP_CPU), lcmio.binary("sim/damperctl-sil-inproc"), "--plant", str(scn.plant_file),
                    *sim_road_args(inproc_road), "--rate", repr(scn.rate_hz), "--substeps", str(scn.substeps),
                    "--controller", case["controller"], "--summary-json", str(summ)],
                   check=True, capture_output=True, timeout=600, env=lcmio.env_with_lcm_lib())
    inproc = json.loads(summ.read_text())
    summ.unlink()
    bound = 1e6 / (scn.rate_hz * rt["lcm_roundtrip_us"])
    res = {
        "lcm_realtime_factor": lcm_summary["realtime_factor"],
        "inprocess_realtime_factor": inproc["realtime_factor"],
        "lcm_roundtrip_us": rt["lcm_roundtrip_us"],
        "lcm_roundtrip_p99_us": rt.get("p99_us"),
        "roundtrip_bound_realtime_factor": bound,
        "lcm_rate_vs_roundtrip_bound": lcm_summary["realtime_factor"] / bound,
        "inprocess_vs_lcm": inproc["realtime_factor"] / lcm_summary["realtime_factor"],
        "rate_hz": scn.rate_hz, "substeps": scn.substeps, "controller": case["controller"],
        "lcm_sim_s": lcm_summary["sim_s"], "inprocess_sim_s": inproc["sim_s"],
        "commands_missing_lcm": lcm_summary["commands_missing"],
    }
    write_json_atomic(outdir / "sil_rate.json", res)
    print(f"LCM round trip (loopback, median)  {res['lcm_roundtrip_us']:8.1f} us  -> bound {bound:6.1f}x real time\n"
          f"lockstep SIL over LCM              {res['lcm_realtime_factor']:8.1f}x real time "
          f"({res['lcm_rate_vs_roundtrip_bound']:.2f} of the round-trip bound; target >= 20x)\n"
          f"lockstep SIL in-process            {res['inprocess_realtime_factor']:8.1f}x real time "
          f"({res['inprocess_vs_lcm']:.1f}x the LCM rate; target >= 500x)\n-> {outdir / 'sil_rate.json'}")
    return res
