"""Processor-in-the-loop: a scenario with the real Cortex-M4F image in the loop.

The firmware of each run is the PIL image (build/cmake/fw_target/damperctl_mps2_pil.elf: the flash
image's code on QEMU's mps2-an386 board) under qemu-system-arm (-icount shift=0), its CAN frames
carried in Ethernet packets by the board's LAN9118 (one packet per sample each way, on a QEMU UDP
socket netdev; --link uart: SLIP-framed over the CMSDK UART0, one emulator event per byte),
bridged to LCM by can/damperctl_can/bridge.py. Logger and
simulator are the SIL ones (runner.run_one with its firmware_cmd hook), so the metrics are computed
the same way and written in the same layout to out/<scenario>_pil/metrics.json, then compared
with the SIL run (out/<scenario>/metrics.json; run first unless --no-sil).

usage: python -m damperctl.sil.pil [--scenario scenarios/quarter_hinf.yaml] [--image ELF] [--no-sil]
       [--tolerance 0.01] [--transport qemu|udp] [--link eth|uart] [--cases passive,hinf]   (run inside scripts/netns-run,
       as `make pil` does; with --cases the SIL reference goes to out/<scenario>_sil/)
--transport udp runs the Linux CAN firmware (damperctl-fw-can) over the UDP tunnel instead of the
PIL image (out/<scenario>_udp/).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from ..config.clihelp import HelpFormatter
from ..config.errors import DamperctlError
from ..config.root import root
from . import lcmio
from .runner import LOCKSTEP_JSON, run_scenario
from .scenario import load_scenario

IMAGE = ("build", "cmake", "fw_target", "damperctl_mps2_pil.elf")  # under the project root
COMPARED = ("body_acc_wk_rms", "susp_travel_rms", "tyre_load_rms_ratio")
# The simulator waits this long for each command: the emulated target is slower than the SIL one
# (and the first sample also waits for QEMU's start-up).
COMMAND_TIMEOUT_MS = 10000


def _port(k: int) -> int:
    return 20000 + (os.getpid() * 16 + 7 + k) % 40000


def bridge_cmd(image: Path, outdir: Path, link: str = "eth"):
    """firmware_cmd for runner.run_one: the CAN<->LCM bridge, which starts QEMU with the image."""

    def cmd(url, case, scn):
        return [
            "env",
            f"PYTHONPATH={root() / 'can'}",
            sys.executable,
            "-m",
            "damperctl_can.bridge",
            "--lcm-url",
            url,
            "--controller",
            case["controller"],
            "--mode",
            scn.mode,
            "--qemu",
            str(image),
            "--qemu-link",
            link,
            "--semihost-log",
            str(outdir / f".{case['id']}.semihost.log"),
            "--stats-json",
            str(outdir / f".{case['id']}.bridge.json"),
        ]

    return cmd


def udp_tunnel_cmd(outdir: Path, base_port: int):
    """firmware_cmd for the UDP tunnel (no kernel CAN here): the bridge starts damperctl-fw-can
    (the firmware core with the CAN HAL) and both exchange 16-byte struct can_frame datagrams."""

    def cmd(url, case, scn):
        lp, rp = base_port, base_port + 1
        fw = f"{lcmio.binary('firmware/hal/socketcan/damperctl-fw-can')} --udp {rp}:{lp} --controller passive"
        return [
            "env",
            f"PYTHONPATH={root() / 'can'}",
            sys.executable,
            "-m",
            "damperctl_can.bridge",
            "--lcm-url",
            url,
            "--controller",
            case["controller"],
            "--mode",
            scn.mode,
            "--udp",
            f"{lp}:{rp}",
            "--spawn",
            fw,
            "--stats-json",
            str(outdir / f".{case['id']}.bridge.json"),
        ]

    return cmd


def _bridge_stats(outdir, case):
    bridge = outdir / f".{case['id']}.bridge.json"
    can = json.loads(bridge.read_text()) if bridge.exists() else {}
    bridge.unlink(missing_ok=True)
    return {
        "can": {"bridge": can.get("bridge"), "host_rx": can.get("codec_rx"), "firmware_status": can.get("last_status")}
    }


def default_image() -> Path:
    return root().joinpath(*IMAGE)


# PIL cases side by side: each waits on its own emulator's round trip for most of a step (the
# packet events, the emulator's wake-up), so two cases take about the wall time of one
PIL_PARALLEL = 2


def run_in_loop(
    scenario, name: str, firmware_cmd, out_root: Path | None = None, progress=True, extra=None, parallel=1, cases=None
):
    """Every road x case of a scenario with firmware_cmd(outdir) as the firmware; metrics as SIL
    (runner.run_scenario), written to out_root/name/metrics.json with the bridge's CAN counters."""
    return run_scenario(
        scenario,
        out_root,
        progress,
        name=name,
        firmware_cmd=firmware_cmd,
        extra_sim_args=["--command-timeout-ms", str(COMMAND_TIMEOUT_MS)],
        run_extra=_bridge_stats,
        extra=extra,
        parallel=parallel,
        cases=cases,
    )


def run_pil(
    scenario, image: Path | None = None, out_root: Path | None = None, progress=True, cases=None, link: str = "eth"
):
    """The scenario with the PIL image in the loop -> out_root/<scenario>_pil/metrics.json; link:
    the image's frame link, eth (Ethernet packets) or uart (SLIP bytes)."""
    image = image or default_image()
    if not image.exists():
        raise DamperctlError(f"{image} not built: run `make flash` (or `make build`)")
    scn = load_scenario(scenario)
    info = {
        "pil": {
            "image": str(image.relative_to(root()) if image.is_relative_to(root()) else image),
            "machine": "qemu-system-arm -M mps2-an386 -cpu cortex-m4 -icount shift=0",
            "link": "CAN frames (can/damperctl.dbc) "
            + (
                "in Ethernet packets, LAN9118 on a QEMU socket netdev"
                if link == "eth"
                else "SLIP-framed over CMSDK UART0"
            ),
        }
    }
    return run_in_loop(
        scenario,
        f"{scn.name}_pil",
        lambda outdir: bridge_cmd(image, outdir, link),
        out_root,
        progress,
        info,
        PIL_PARALLEL,
        cases,
    )


def _values(v):
    return v if isinstance(v, list) else [v]


def compare(sil: dict, pil: dict, keys=COMPARED):
    """[(road, case, metric, sil, pil, relative difference)], worst element of list metrics."""
    s = {(r["road"], r["case"]): r["metrics"] for r in sil["runs"]}
    rows = []
    for r in pil["runs"]:
        ref = s.get((r["road"], r["case"]))
        if ref is None:
            continue
        for k in keys:
            if k not in r["metrics"] or not ref.get(k):
                continue
            diffs = [(abs(p - q) / abs(q), q, p) for p, q in zip(_values(r["metrics"][k]), _values(ref[k])) if q]
            rel, q, p = max(diffs)
            rows.append((r["road"], r["case"], k, q, p, rel))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="python -m damperctl.sil.pil", description=__doc__.split("\n\n")[0], formatter_class=HelpFormatter
    )
    ap.add_argument(
        "--scenario", default="scenarios/quarter_hinf.yaml", help="scenario file (relative: to the project root)"
    )
    ap.add_argument("--image", type=Path, help="PIL image (default: build/cmake/fw_target/damperctl_mps2_pil.elf)")
    ap.add_argument("--out", type=Path, help="output folder (default: out/ of the project)")
    ap.add_argument("--no-sil", action="store_true", help="compare with the existing SIL metrics, do not rerun")
    ap.add_argument(
        "--tolerance", type=float, default=0.01, help="largest relative difference PIL vs SIL of the compared metrics"
    )
    ap.add_argument(
        "--transport",
        choices=["qemu", "udp"],
        default="qemu",
        help="qemu: the PIL image (default); udp: damperctl-fw-can over the UDP tunnel",
    )
    ap.add_argument(
        "--link",
        choices=["eth", "uart"],
        default="eth",
        help="--transport qemu: the image's frame link, eth (one Ethernet packet per sample) or uart (SLIP bytes)",
    )
    ap.add_argument(
        "--cases",
        help="comma-separated case ids to run (SIL reference and in the loop; default: every case of the scenario)",
    )
    a = ap.parse_args(argv)
    cases = [c.strip() for c in a.cases.split(",") if c.strip()] if a.cases else None
    try:
        path = Path(a.scenario) if Path(a.scenario).is_absolute() else root() / a.scenario
        a.out = a.out or root() / "out"
        scn = load_scenario(path)
        # a subset of the cases: its SIL reference beside, not over, the scenario's own (make run's) results
        sil_name = scn.name if cases is None else f"{scn.name}_sil"
        sil_path = a.out / sil_name / "metrics.json"
        if not a.no_sil or not sil_path.exists():
            print(f"pil: SIL reference run of {scn.name}", file=sys.stderr, flush=True)
            run_scenario(path, out_root=a.out, progress=True, name=sil_name, cases=cases)
        t0 = time.monotonic()
        if a.transport == "qemu":
            pil = run_pil(path, a.image, a.out, cases=cases, link=a.link)
        else:
            pil = run_in_loop(
                path,
                f"{scn.name}_udp",
                lambda o: udp_tunnel_cmd(o, _port(7000)),
                a.out,
                cases=cases,
                extra={
                    "pil": {
                        "machine": "damperctl-fw-can (x86-64 Linux, CAN HAL)",
                        "link": "16-byte CAN frames over a UDP tunnel on 127.0.0.1",
                    }
                },
            )
        print(
            f"pil: {len(pil['runs'])} runs in {time.monotonic() - t0:.0f} s -> {a.out / pil['scenario'] / 'metrics.json'}",
            file=sys.stderr,
        )
    except DamperctlError as e:
        print(f"damperctl pil: {e}", file=sys.stderr)
        return 1
    rows = compare(json.loads(sil_path.read_text()), pil)
    label = "PIL" if a.transport == "qemu" else "CAN/UDP"
    print(f"== {label} ({pil['pil']['machine']}) vs SIL, {scn.name} ==")
    print(f"{'road':<14} {'case':<8} {'metric':<20} {'SIL':>12} {label:>12} {'rel. diff':>10}")
    for road, case, k, q, p, rel in rows:
        print(f"{road:<14} {case:<8} {k:<20} {q:>12.6g} {p:>12.6g} {rel:>10.2e}")
    timing_p = a.out / pil["scenario"] / LOCKSTEP_JSON
    timing = {(t["road"], t["case"]): t for t in json.loads(timing_p.read_text())["runs"]} if timing_p.exists() else {}
    for r in pil["runs"]:  # the lockstep timing per run: re-sends against samples, the measured round trip
        ls, steps = timing.get((r["road"], r["case"]), {}), r["metrics"].get("steps", 0)
        rt = ls.get("round_trip") or {}
        print(
            f"{r['road']:<14} {r['case']:<8} re-sent {ls.get('samples_resent', 0)} of {steps} samples "
            f"({100.0 * ls.get('resent_fraction', 0.0):.2f} %)"
            + (
                f", round trip {rt['srtt_ms']:.3f} ms +- {rt['rttvar_ms']:.3f} (max {rt['max_ms']:.1f}), "
                f"RTO {rt['rto_ms']:.3f} ms"
                if rt
                else ""
            )
        )
    worst = max((r[5] for r in rows), default=float("nan"))
    missing = sum(r["metrics"].get("commands_missing", 0) for r in pil["runs"])
    ok = bool(rows) and worst <= a.tolerance and missing == 0
    print(
        f"{label} vs SIL worst relative difference {worst:.2e} (<= {a.tolerance:g}); commands missing {missing}: "
        f"{'PASS' if ok else 'FAIL'}"
    )
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
