"""Running scenarios: simulator + firmware + damperctl-logger per (road, case), on a private LCM URL.

Each run writes ``out/<scenario>/<road>__<case>.lcmlog`` (renamed from ``.part`` only when the
run succeeded); ``metrics.json`` is computed from the logs and written atomically at the end.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from ..config.errors import DamperctlError
from ..config.root import root
from . import lcmio
from .metrics import run_metrics
from .scenario import load_scenario, sim_road_args

DEFAULT_SCENARIOS = ["scenarios/quarter_hinf.yaml", "scenarios/quarter_passenger_hinf.yaml",
                     "scenarios/half_hinf.yaml", "scenarios/half_passenger_hinf.yaml",
                     "scenarios/quarter_mr.yaml", "scenarios/building_el_centro.yaml"]


# Lockstep: simulator and firmware wake each other once per message; on this kind of VM a
# wake-up on the other CPU costs tens of microseconds, on the same CPU a few. So both run on
# one CPU and the logger (which must keep every message) on the other.
LOOP_CPU, LOGGER_CPU = ("taskset", "-c", "1"), ("taskset", "-c", "0")
LOGGER_RECV_BUF = 4 * 1024 * 1024  # [bytes] (net.core.rmem_max caps it)


def _pin(cmd):
    """CPU pinning prefix, when this machine has two CPUs and taskset."""
    return cmd if (os.cpu_count() or 1) >= 2 and shutil.which("taskset") else ()


def _port(k: int) -> int:
    return 20000 + (os.getpid() * 16 + k) % 40000


def _stop(proc, sig=signal.SIGTERM, timeout=5.0):
    if proc is None or proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        return
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def run_one(scn, road, case, outdir: Path, port: int, extra_sim_args=(), logger=True, firmware_cmd=None):
    """One lockstep (or real-time) run. Returns (log path or None, sim summary dict).
    firmware_cmd(url, case, scn) -> argv replaces the SIL firmware (PIL: sil/pil.py)."""
    extra_sim_args = (*map(str, case.get("sim_args") or ()), *extra_sim_args)  # the case's own options first
    url = lcmio.lcm_url(port)
    env = lcmio.env_with_lcm_lib()
    stem = f"{road['id']}__{case['id']}"
    part = outdir / f"{stem}.lcmlog.part"
    final = outdir / f"{stem}.lcmlog"
    summary = outdir / f".{stem}.summary.json"
    log_p = fw = None
    # Lockstep: the simulator sees every message of the run and writes the log itself (sim
    # --log, event times in simulated time; docs/INTERFACES.md). Real time: damperctl-logger on the bus.
    sim_logs = logger and scn.mode == "lockstep"
    run_info_file = outdir / f".{stem}.run_info"
    try:
        part.unlink(missing_ok=True)
        if logger and not sim_logs:
            # damperctl-logger: lcm-logger's file format with an unbounded subscription queue
            # (tools/damperctl_logger.c says why), and a larger socket receive buffer
            log_url = url + "&recv_buf_size=" + str(LOGGER_RECV_BUF)
            log_p = subprocess.Popen([*_pin(LOGGER_CPU), lcmio.binary("tools/damperctl-logger"), "--lcm-url",
                                      log_url, str(part)], env=env, start_new_session=True,
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            t0 = time.monotonic()
            while not part.exists():
                if log_p.poll() is not None or time.monotonic() - t0 > 10:
                    raise DamperctlError(f"logger did not start on {url}: {log_p.stderr.read().decode()[-400:]}")
                time.sleep(0.02)
        from . import runinfo  # RUN_INFO: the log's first event says what the run is
        info = runinfo.build(scn, road, case, extra_sim_args)
        runinfo.publish(url, info)  # on the bus too (lcm-spy, a logger beside the run)
        log_args = []
        if sim_logs:
            run_info_file.write_bytes(info.encode())
            log_args = ["--log", str(part), "--run-info", str(run_info_file)]
        fw_argv = firmware_cmd(url, case, scn) if firmware_cmd else [
            lcmio.binary("firmware/damperctl-fw"), "--lcm-url", url, "--controller", case["controller"], "--mode", scn.mode]
        fw = subprocess.Popen([*_pin(LOOP_CPU), *fw_argv], env=env, start_new_session=True,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        sim_cmd = [*_pin(LOOP_CPU), lcmio.binary("sim/damperctl-sim"), "--plant", str(scn.case_plant_file(case)),
                   *sim_road_args(road),
                   "--rate", repr(scn.rate_hz), "--substeps", str(scn.substeps), "--lcm-url", url,
                   "--mode", scn.mode, "--summary-json", str(summary), *log_args, *extra_sim_args]
        sim = subprocess.run(sim_cmd, env=env, capture_output=True, text=True,
                             timeout=60 + 20 * road.get("duration_s", 60.0))
        if sim.returncode != 0:
            fw_err = ""
            if fw.poll() is not None:
                fw_err = f"\n  firmware exited {fw.returncode}: {fw.stderr.read().decode()[-400:]}"
            raise DamperctlError(f"simulator failed (exit {sim.returncode}) on {stem}: "
                                 f"{sim.stderr.strip()[-600:]}{fw_err}")
        _stop(fw)
        if fw.returncode not in (0, -signal.SIGTERM):
            raise DamperctlError(f"firmware exited {fw.returncode} on {stem}: {fw.stderr.read().decode()[-400:]}")
        if log_p is not None:
            time.sleep(0.2)  # the firmware's last status is in flight
            _stop(log_p, signal.SIGINT)
            if log_p.returncode != 0:
                raise DamperctlError(f"logger failed on {stem}: {log_p.stderr.read().decode()[-400:]}")
        if logger:
            part.replace(final)
        result = json.loads(summary.read_text())
        summary.unlink()
        return (final if logger else None), result
    finally:
        _stop(fw)
        _stop(log_p, signal.SIGINT)
        run_info_file.unlink(missing_ok=True)


def write_json_atomic(path: Path, data):
    tmp = path.with_suffix(".json.part")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=False) + "\n")
    tmp.replace(path)


def run_scenario(path, out_root: Path | None = None, progress=True, name=None,
                 firmware_cmd=None, extra_sim_args=(), run_extra=None, extra=None):
    """Every road x case of a scenario through firmware and simulator; metrics from the logs to
    out_root/<name or scenario>/metrics.json (written atomically at the end; out_root defaults to
    out/ of the project). Plots of the result: reports.plots.result_plots.

    For other firmware in the loop (PIL, CAN tunnel): ``firmware_cmd(outdir)`` returns run_one's
    firmware_cmd; ``run_extra(outdir, case)`` adds per-run data; ``extra`` top-level data."""
    out_root = out_root or root() / "out"
    scn = load_scenario(path)
    lcmio.check_multicast_route()
    if not scn.plant_file.exists():
        raise DamperctlError(f"{scn.plant_file} missing: run `make gains`")
    plant_files = {}
    for case in scn.cases:
        p = scn.case_plant_file(case)
        if not p.exists():
            raise DamperctlError(f"{p} missing (case {case['id']}): run `make gains`")
        plant_files[case["id"]] = json.loads(p.read_text())
    plant_file = json.loads(scn.plant_file.read_text())
    name = name or scn.name
    outdir = out_root / name
    outdir.mkdir(parents=True, exist_ok=True)
    fw_cmd = firmware_cmd(outdir) if firmware_cmd else None
    runs, k = [], 0
    total = len(scn.roads) * len(scn.cases)
    for road in scn.roads:
        for case in scn.cases:
            k += 1
            t0 = time.monotonic()
            for attempt in (1, 2):
                log, summ = run_one(scn, road, case, outdir, _port(k + 100 * attempt), extra_sim_args,
                                    firmware_cmd=fw_cmd)
                _, m = run_metrics(road["type"], lcmio.read_log(log), plant_files[case["id"]], scn.rate_hz)
                if m["steps"] == summ["steps"]:
                    break
                # the log must hold every sample the simulator published: never compute metrics
                # from a partial log; one retry, then fail loudly
                msg = (f"{log.name}: the log holds {m['steps']} of the {summ['steps']} samples the "
                       "simulator published (logger lost messages)")
                if attempt == 2:
                    raise DamperctlError(msg)
                print(f"warning: {msg}; running it again", file=sys.stderr)
            run = {"road": road["id"], "case": case["id"], "controller": case["controller"],
                   "plant": scn.case_plant_file(case).stem, "log": log.name, "metrics": m}
            if run_extra:
                run.update(run_extra(outdir, case))
            runs.append(run)
            if progress:
                print(f"[{name} {k}/{total}] {road['id']:<14} {case['id']:<8} {summ['sim_s']:6.1f} s simulated "
                      f"in {time.monotonic() - t0:5.1f} s ({summ['realtime_factor']:.2f}x), "
                      f"{m['commands_missing']} commands missing", file=sys.stderr, flush=True)
    result = {"scenario": name, "plant": scn.plant, "plant_sha256": plant_file["input_sha256"],
              "rate_hz": scn.rate_hz, "runs": runs, **(extra or {})}
    write_json_atomic(outdir / "metrics.json", result)
    return result


def table(result) -> str:
    """The metrics table of a scenario: one row per run, every metric (lists joined by '/')."""
    from ..config.tables import text_table
    keys = []
    for r in result["runs"]:
        keys += [k for k in r["metrics"] if k not in keys]
    rows = [[r["road"], r["case"]] + [r["metrics"].get(k) for k in keys] for r in result["runs"]]
    return f"== {result['scenario']} ==\n" + text_table(["road", "case"] + keys, rows, left=2)


def watch(scenario, road_id, case_id, lcm_url: str, speed: float, out: Path):
    """One lockstep run of a scenario on a given LCM URL (for lcm-spy), capped at speed x real time
    (0: as fast as possible). road_id / case_id None: the scenario's last. Returns (log, summary)."""
    import dataclasses
    import re
    m = re.fullmatch(r"udpm://([0-9.]+):(\d+)\?ttl=0", lcm_url)
    if not m or m.group(1) != lcmio.GROUP:
        raise DamperctlError(f"--lcm-url '{lcm_url}': the runner uses udpm://{lcmio.GROUP}:PORT?ttl=0")
    lcmio.check_multicast_route()
    scn = load_scenario(scenario)
    road = next((r for r in scn.roads if r["id"] == road_id), None) if road_id else scn.roads[-1]
    case = next((c for c in scn.cases if c["id"] == case_id), None) if case_id else scn.cases[-1]
    if road is None or case is None:
        raise DamperctlError(f"{scenario}: no road '{road_id}' or case '{case_id}'")
    scn = dataclasses.replace(scn, mode="lockstep")
    out.mkdir(parents=True, exist_ok=True)
    print(f"watch: {scn.name} {road['id']} {case['id']} on {lcm_url} at {speed:g}x real time", file=sys.stderr)
    return run_one(scn, road, case, out, int(m.group(2)), extra_sim_args=("--max-speed", repr(speed)))
