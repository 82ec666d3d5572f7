"""An FMU as the controller in the loop (issue 24): a bridge process that stands in for the firmware
on LCM and steps a co-simulation FMU once per SENSORS sample (docs/FMU.md "In the loop").

It speaks the firmware's side of the lockstep protocol (docs/INTERFACES.md): CONTROLLER_STATUS
(INIT) every 50 ms until the first sample; for each new sample (seq above the last) the FMU's
inputs are set to y, its outputs read (the command for that sample) and ``fmi2DoStep`` taken at
the firmware period; a repeated sample gets the same COMMANDS bytes again; every message is
tagged with the run's key (``--auth-key-file``), a SENSORS whose tag does not verify is dropped
and counted (rx_forged). The FMU's Integer outputs ``mode`` and ``fault_reason`` (an FMU of
``damperctl fmu``) fill the command's mode and the status; an FMU without them: mode 0.

    python -m damperctl.sil.fmu_bridge --fmu F.fmu --lcm-url URL [--auth-key-file K] [--controller NAME]
"""

from __future__ import annotations

import argparse
import select
import signal
import sys
import time
from pathlib import Path

STATUS_EVERY = 1000  # steps
INIT_PERIOD_S = 0.05
PEER_TIMEOUT_S = 1.0


class Bridge:
    def __init__(self, fmu_path: Path, url: str, key_file: str | None, name: str | None):
        import lcm
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        from . import lcmio
        from .auth import Auth

        self.m = lcmio.msgs()
        self.auth = Auth.from_key_file(key_file) if key_file else Auth(None)
        md = read_model_description(str(fmu_path))
        self.dt = (
            float(md.defaultExperiment.stepSize) if md.defaultExperiment and md.defaultExperiment.stepSize else 1e-3
        )
        v = md.modelVariables
        self.in_vr = [x.valueReference for x in v if x.causality == "input"]
        self.force_vr = [
            x.valueReference for x in v if x.causality == "output" and x.type == "Real" and x.name.startswith("force_")
        ]
        outs = {x.name: x for x in v if x.causality == "output"}
        acts = [n[len("force_") :] for n in outs if n.startswith("force_")]
        self.volt_vr = [outs[f"voltage_{a}"].valueReference if f"voltage_{a}" in outs else None for a in acts]
        self.mode_vr = outs["mode"].valueReference if "mode" in outs else None
        self.fault_vr = outs["fault_reason"].valueReference if "fault_reason" in outs else None
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(str(fmu_path)),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName="damperctl_fmu_bridge",
        )
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.name = name or md.modelName
        self.lc = lcm.LCM(url)
        self.lc.subscribe("SENSORS", self.on_sensors)
        self.last_seq = -1
        self.last_cmd: bytes | None = None
        self.cmd_seq = 0
        self.status_seq = 0
        self.steps = 0
        self.fault_reason = 0
        self.faults = 0
        self.mode_prev = 0
        self.rx = {"rx_malformed": 0, "rx_duplicate": 0, "rx_out_of_order": 0, "rx_forged": 0}
        self.step_time_max_ns = 0
        self.last_rx = None

    def publish_status(self):
        s = self.m.controller_status_t()
        s.utime = int(time.time() * 1e6)
        s.seq = self.status_seq
        self.status_seq += 1
        s.state = 0 if self.last_seq < 0 else (2 if self.mode_prev == 2 else 1)
        s.fault_reason = self.fault_reason
        s.controller = self.name
        s.steps = self.steps
        s.last_sample_seq = self.last_seq
        s.rx_malformed = self.rx["rx_malformed"]
        s.rx_oversized = 0
        s.rx_duplicate = self.rx["rx_duplicate"]
        s.rx_out_of_order = self.rx["rx_out_of_order"]
        s.faults = self.faults
        s.deadline_overruns = 0
        s.step_time_max_ns = min(self.step_time_max_ns, 2**31 - 1)
        s.rx_forged = self.rx["rx_forged"]
        s.auth_tag = 0
        self.lc.publish("CONTROLLER_STATUS", self.auth.encode(s))

    def on_sensors(self, channel, data):
        from .logfile import decode

        self.last_rx = time.monotonic()
        if not self.auth.verify(data):
            self.rx["rx_forged"] += 1
            return
        s = decode(self.m.sensor_sample_t, data)
        if s is None:
            self.rx["rx_malformed"] += 1
            return
        if s.seq == self.last_seq and self.last_cmd is not None:
            self.lc.publish("COMMANDS", self.last_cmd)  # lockstep re-send: the same bytes
            return
        if s.seq < self.last_seq:
            self.rx["rx_out_of_order"] += 1
            return
        t0 = time.perf_counter_ns()
        ny = len(self.in_vr)
        y = list(s.y)[:ny]
        self.fmu.setReal(self.in_vr, [float(x) for x in y])
        force = self.fmu.getReal(self.force_vr)
        volt = [self.fmu.getReal([vr])[0] if vr is not None else 0.0 for vr in self.volt_vr]
        mode = self.fmu.getInteger([self.mode_vr])[0] if self.mode_vr is not None else 0
        if self.fault_vr is not None:
            self.fault_reason = self.fmu.getInteger([self.fault_vr])[0]
        self.fmu.doStep(currentCommunicationPoint=self.steps * self.dt, communicationStepSize=self.dt)
        self.step_time_max_ns = max(self.step_time_max_ns, time.perf_counter_ns() - t0)
        if mode == 2 and self.mode_prev != 2:
            self.faults += 1
        self.mode_prev = mode
        c = self.m.actuator_command_t()
        c.utime = s.utime
        c.seq = self.cmd_seq
        self.cmd_seq += 1
        c.sample_seq = s.seq
        c.mode = mode
        c.n_u = len(force)
        c.force = [float(x) for x in force] + [0.0] * (4 - len(force))
        c.voltage = [float(x) for x in volt] + [0.0] * (4 - len(volt))
        c.auth_tag = 0
        self.last_cmd = self.auth.encode(c)
        self.last_seq = s.seq
        self.steps += 1
        self.lc.publish("COMMANDS", self.last_cmd)
        if self.steps % STATUS_EVERY == 0:
            self.publish_status()

    def loop(self) -> int:
        stop = {"now": False}

        def on_stop(signo, frame):
            stop["now"] = True

        signal.signal(signal.SIGTERM, on_stop)
        signal.signal(signal.SIGINT, on_stop)
        fd = self.lc.fileno()
        next_init = 0.0
        while not stop["now"]:
            now = time.monotonic()
            if self.last_seq < 0 and now >= next_init:
                self.publish_status()
                next_init = now + INIT_PERIOD_S
            if self.last_rx is not None and now - self.last_rx > PEER_TIMEOUT_S:
                self.publish_status()
                return 4  # the simulator is gone (as damperctl-fw: exit 4)
            try:
                r, _, _ = select.select([fd], [], [], 0.01)
            except InterruptedError:
                continue
            if r:
                self.lc.handle()
        self.publish_status()
        self.fmu.terminate()
        self.fmu.freeInstance()
        return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m damperctl.sil.fmu_bridge", description=__doc__.splitlines()[0])
    ap.add_argument("--fmu", required=True, help="the co-simulation FMU (FMI 2.0) to run as the controller")
    ap.add_argument("--lcm-url", required=True, help="LCM provider URL of the run")
    ap.add_argument("--auth-key-file", help="the run's key file (damperctl run writes one per case)")
    ap.add_argument("--controller", help="name in CONTROLLER_STATUS (default: the FMU's modelName)")
    ap.add_argument("--mode", default="lockstep", choices=["lockstep"], help="lockstep only")
    a = ap.parse_args(argv)
    return Bridge(Path(a.fmu), a.lcm_url, a.auth_key_file, a.controller).loop()


def firmware_cmd(fmu: Path | str):
    """run_scenario's firmware_cmd: every non-passive case's firmware is the bridge running ``fmu``."""
    from . import lcmio

    def per_outdir(outdir):
        def cmd(url, case, scn):
            if case["controller"] == "passive":
                return [
                    lcmio.binary("firmware/damperctl-fw"),
                    "--lcm-url",
                    url,
                    "--controller",
                    "passive",
                    "--mode",
                    scn.mode,
                ]
            return [
                sys.executable,
                "-m",
                "damperctl.sil.fmu_bridge",
                "--fmu",
                str(fmu),
                "--lcm-url",
                url,
                "--controller",
                case["controller"],
            ]

        return cmd

    return per_outdir


if __name__ == "__main__":
    sys.exit(main())


def in_the_loop(
    fmu: Path | str,
    scenario: Path | str,
    case_id: str,
    out: Path,
    roads: list[str] | None = None,
    progress: bool = True,
) -> dict:
    """Run one case of a scenario twice through the simulator over LCM: with the firmware, and with
    the FMU in its place (the bridge); compare the two runs' COMMANDS sample by sample.

    Returns {"roads": [{road, samples, identical, max_abs_diff, wk_fw, wk_fmu}], "ok": bool}:
    ok when every command of the FMU run equals the firmware run's (lockstep runs are
    deterministic, so an FMU of the same controller must give the same run)."""
    import yaml

    from ..config.errors import DamperctlError
    from . import lcmio
    from .runner import run_scenario

    scenario = Path(scenario)
    s = yaml.safe_load(scenario.read_text())
    cases = [c for c in s.get("cases", []) if isinstance(c, dict) and c.get("id") == case_id]
    if not cases:
        raise DamperctlError(f"{scenario}: cases: no case {case_id!r}")
    keep = [r for r in s["roads"] if roads is None or r["id"] in roads]
    if not keep:
        raise DamperctlError(f"{scenario}: roads: none of {roads}")
    name = f"{s['scenario']}_fmu"
    s.update(scenario=name, roads=keep, cases=cases)
    for k in ("limits", "frequency_response", "semiactive_bound"):
        s.pop(k, None)
    out.mkdir(parents=True, exist_ok=True)
    p = out / f"{name}.yaml"
    p.write_text(yaml.safe_dump(s, sort_keys=False))
    a = run_scenario(p, out_root=out / "firmware", progress=progress)
    b = run_scenario(p, out_root=out / "fmu", progress=progress, firmware_cmd=firmware_cmd(fmu))
    rows, ok = [], True
    wk = {(r["road"], "fw"): r["metrics"].get("body_acc_wk_rms") for r in a["runs"]}
    wk.update({(r["road"], "fmu"): r["metrics"].get("body_acc_wk_rms") for r in b["runs"]})
    for r in keep:
        stem = f"{r['id']}__{case_id}.lcmlog"
        ca = {c.sample_seq: c for c in lcmio.read_log(out / "firmware" / name / stem)["COMMANDS"]}
        cb = {c.sample_seq: c for c in lcmio.read_log(out / "fmu" / name / stem)["COMMANDS"]}
        same, worst = 0, 0.0
        for k, c in ca.items():
            d = cb.get(k)
            if d is None:
                continue
            diff = max(abs(x - y) for x, y in zip(list(c.force) + list(c.voltage), list(d.force) + list(d.voltage)))
            worst = max(worst, diff)
            same += int(diff == 0.0 and c.mode == d.mode)
        good = same == len(ca) == len(cb)
        ok &= good
        rows.append(
            {
                "road": r["id"],
                "samples": len(ca),
                "identical": same,
                "max_abs_diff": worst,
                "wk_fw": wk.get((r["id"], "fw")),
                "wk_fmu": wk.get((r["id"], "fmu")),
                "ok": good,
            }
        )
    return {"ok": ok, "roads": rows, "case": case_id, "scenario": str(scenario), "fmu": str(fmu)}
