#!/usr/bin/env python3
"""Target cost: ARM (Thumb-2) instructions per controller step on the Cortex-M4F, for every design
in fw_designs[], counted from QEMU's instruction trace of the bench image.

The bench image (firmware/target/bench/bench_main.c) runs, per design, one step between calls to
bench_begin() and bench_end(). QEMU runs it with -singlestep -d exec,nochain (one logged line per
executed instruction, with its function) and -icount shift=0; the instructions between the return
of bench_begin and the entry of bench_end are counted, minus the same count for an empty region
(the marker call itself). Regions per design:
  controller  controller_update(): u = sat(C x + D y), x = A x + B y, finiteness checks
  app         fw_app_on_sample(): sequence, supervisor checks, controller, command
  can_io      fw_can_rx_frame() of the sample's NumY frames + fw_can_tx_command()
  can_io_tagged  the same in a keyed run: + SENSOR_TAG verified, + ACT_TAG made (CAN frame tags)
printed against the multiply-adds of the realization the firmware runs (fw_gains.h): the stored
entries of A (by its row groups: 2x2 blocks of a modal form, the upper triangle of a Schur form;
including the zeros of two real modes stored as one 2-row group), nx nw of B (nw = ny + nu with
anti-windup), nu nx of C and nu ny of D.
Road preview (issue 23), per design with preview gains (fw_previews): ``previews`` with a
ROAD_PREVIEW frame taken (fw_app_on_preview, 61 points: checks and copy) and the firmware step
right after it (fw_app_on_sample with the preview: feedback, FW_PREVIEW_CHUNK samples of the frame
resampled into the buffer, the feedforward mid-fade), their sum (the worst step) against
PREVIEW_STEP_LIMIT, beside the design's step without the preview (app_instructions).
Instructions, not cycles (the M4 issues at most one per cycle, so instructions / f_cpu is a lower
bound of the time). Deterministic: same image, same count.

Per design also: order_synthesized (the synthesis' state count), order_realized (the firmware's),
and float32_rel_error (host/damperctl/sil/accuracy.py: the float32 firmware over the design's
scenario run against a float64 evaluation of the synthesized, untransformed controller); skipped
with --no-accuracy (the ctest determinism check).

usage: target_cost.py [--image ELF] [--json out/bench/target_cost.json] [--keep-trace DIR] [--no-accuracy]
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
DEFAULT_IMAGE = ROOT / "build" / "cmake" / "fw_target" / "damperctl_mps2_bench.elf"
REGIONS = ("controller", "app", "can_io", "can_io_tagged")
PREVIEW_STEP_LIMIT = 2000  # [instructions] the preview step on the Cortex-M4F (issue 23)
F_CPU_HZ = 168e6  # STM32F407 SYSCLK, for the lower-bound time column


def run_trace(image: Path, workdir: Path):
    qemu = shutil.which("qemu-system-arm")
    if qemu is None:
        raise SystemExit("qemu-system-arm not found (Debian: qemu-system-arm)")
    console, trace = workdir / "console.txt", workdir / "trace.log"
    cmd = [
        qemu,
        "-M",
        "mps2-an386",
        "-cpu",
        "cortex-m4",
        "-icount",
        "shift=0",
        "-nodefaults",
        "-nic",
        "none",
        "-display",
        "none",
        "-monitor",
        "none",
        "-serial",
        "none",
        "-chardev",
        f"file,id=sh0,path={console}",
        "-semihosting-config",
        "enable=on,target=native,chardev=sh0",
        "-singlestep",
        "-d",
        "exec,nochain",
        "-D",
        str(trace),
        "-kernel",
        str(image),
    ]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        raise SystemExit(f"bench image failed under QEMU (exit {p.returncode}): {p.stderr[-400:]}")
    return console.read_text(), trace, cmd


def count_regions(trace: Path):
    """Instruction counts of the regions between bench_begin and bench_end, in order."""
    counts, n, state = [], 0, "idle"
    last_counted = False
    with trace.open() as f:
        for line in f:
            if line.startswith("cpu_io_recompile"):
                # icount: the TB just logged did I/O and is executed again (logged twice): drop one
                if last_counted:
                    n -= 1
                continue
            if not line.startswith("Trace "):
                continue
            sym = line.rsplit("] ", 1)[-1].strip()
            last_counted = False
            if state == "idle":
                if sym == "bench_begin":
                    state = "begin"
            elif state == "begin":
                if sym != "bench_begin":
                    state, n = "count", 1
                    last_counted = True
            elif state == "count":
                if sym == "bench_end":
                    counts.append(n)
                    state = "end"
                else:
                    n += 1
                    last_counted = True
            elif state == "end":
                if sym == "bench_begin":
                    state = "begin"
                elif sym != "bench_end":
                    state = "idle"
    return counts


def designs_from_console(text: str):
    out = []
    kinds = {0: "force", 1: "clipped_voltage", 2: "constant_voltage"}
    for m in re.finditer(
        r"^design (\d+) (\S+) nx (\d+) ny (\d+) nu (\d+) kind (\d+) a_len (\d+) nw (\d+)$", text, re.M
    ):
        out.append(
            {
                "index": int(m[1]),
                "name": m[2],
                "nx": int(m[3]),
                "ny": int(m[4]),
                "nu": int(m[5]),
                "output": kinds.get(int(m[6]), m[6]),
                "a_stored": int(m[7]),
                "nw": int(m[8]),
            }
        )
    return out


def measure(image: Path, keep: Path | None = None):
    with tempfile.TemporaryDirectory(prefix="damperctl-cost-") as td:
        work = Path(td)
        console, trace, cmd = run_trace(image, work)
        counts = count_regions(trace)
        if keep:
            keep.mkdir(parents=True, exist_ok=True)
            shutil.copy(trace, keep / "trace.log")
            (keep / "console.txt").write_text(console)
    designs = designs_from_console(console)
    sip = re.search(r"^siphash bytes (\d+)$", console, re.M)
    au = re.search(r"^auth verify (\d+) sign (\d+)$", console, re.M)
    previews = [
        {"design": m[1], "taps": int(m[2]), "nu": int(m[3]), "frame_points": int(m[4])}
        for m in re.finditer(r"^preview (\S+) taps (\d+) nu (\d+) points (\d+)$", console, re.M)
    ]
    extra = (1 if sip else 0) + (2 if au else 0) + 2 * len(previews)
    if "bench: done" not in console or len(counts) != 1 + len(REGIONS) * len(designs) + extra:
        raise SystemExit(f"bench trace incomplete: {len(counts)} regions for {len(designs)} designs\n{console}")
    overhead = counts[0]
    for d in designs:
        k = 1 + len(REGIONS) * d["index"]
        nx, ny, nu = d["nx"], d["ny"], d["nu"]
        # a constant-voltage design (passive-on MR damper) has no state-space update
        d["macs"] = d["a_stored"] + nx * d["nw"] + nu * (nx + ny)
        d["state_space_update"] = d["output"] != "constant_voltage"
        for j, r in enumerate(REGIONS):
            d[f"{r}_instructions"] = counts[k + j] - overhead
        d["controller_instructions_per_mac"] = (
            round(d["controller_instructions"] / d["macs"], 3) if d["state_space_update"] else None
        )
        d["app_us_at_168mhz_lower_bound"] = round(d["app_instructions"] / F_CPU_HZ * 1e6, 2)
    auth = {}
    if au:
        k = 1 + len(REGIONS) * len(designs) + (1 if sip else 0)
        verify, sign = counts[k] - overhead, counts[k + 1] - overhead
        auth = {
            "auth": {
                "verify_bytes": int(au[1]),
                "sign_bytes": int(au[2]),
                "verify_instructions": verify,
                "sign_instructions": sign,
                "per_step_instructions": verify + sign,
                "per_step_us_at_168mhz_lower_bound": round((verify + sign) / F_CPU_HZ * 1e6, 2),
            }
        }
        for d in designs:
            # one step of an authenticated run: SENSORS verified, the step, COMMANDS signed
            d["app_with_auth_instructions"] = d["app_instructions"] + verify + sign
            d["app_with_auth_us_at_168mhz_lower_bound"] = round(d["app_with_auth_instructions"] / F_CPU_HZ * 1e6, 2)
    k = 1 + len(REGIONS) * len(designs) + (1 if sip else 0) + (2 if au else 0)
    for i, pv in enumerate(previews):
        # issue 23: the preview controller's worst step: a frame taken (fw_app_on_preview) and the
        # firmware step after it (feedback + a chunk of the frame resampled + the feedforward)
        pv["frame_instructions"] = counts[k + 2 * i] - overhead
        pv["app_step_instructions"] = counts[k + 2 * i + 1] - overhead
        pv["worst_step_instructions"] = pv["frame_instructions"] + pv["app_step_instructions"]
        fb = next((d["app_instructions"] for d in designs if d["name"] == pv["design"]), None)
        pv["feedback_app_step_instructions"] = fb  # the same design's step without its preview
        pv["limit_instructions"] = PREVIEW_STEP_LIMIT
        pv["within_limit"] = pv["worst_step_instructions"] <= PREVIEW_STEP_LIMIT
    return {
        "machine": "qemu-system-arm -M mps2-an386 -cpu cortex-m4 (Cortex-M4F), -icount shift=0",
        "counting": "instructions executed between bench_begin() return and bench_end() entry "
        "(-singlestep -d exec,nochain), minus the empty region",
        "image": str(image.relative_to(ROOT) if image.is_relative_to(ROOT) else image),
        "qemu_command": " ".join(
            re.sub(r"path=\S+", "path=<console>", c) if "path=" in c else c
            for c in cmd[:-4] + ["-D", "<trace>", "-kernel", "<image>"]
        ),
        "marker_overhead_instructions": overhead,
        "designs": designs,
        # issue 21: the cost of one SipHash-2-4 tag (a SENSORS message and the run identity)
        **(
            {
                "siphash24_tag": {
                    "bytes": int(sip[1]),
                    "instructions": counts[1 + len(REGIONS) * len(designs)] - overhead,
                    "us_at_168mhz_lower_bound": round(
                        (counts[1 + len(REGIONS) * len(designs)] - overhead) / F_CPU_HZ * 1e6, 2
                    ),
                }
            }
            if sip
            else {}
        ),
        **auth,
        "previews": previews,
    }


def add_accuracy(res):
    """order_synthesized, order_realized, float32_rel_error (and how it was measured) per design."""
    import warnings

    sys.path.insert(0, str(ROOT / "host"))
    from damperctl.sil.accuracy import design_variants, float32_error

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # scipy's conditioning notes on the Lyapunov solves
        variants = design_variants()
    for d in res["designs"]:
        d["order_realized"] = d["nx"]
        acc = float32_error(d["name"], variants)
        if acc is None:
            d["order_synthesized"] = int(variants[d["name"]][0].Kd.nstates) if d["name"] in variants else None
            d["float32_rel_error"] = None
            continue
        d["order_synthesized"] = acc.pop("order_synthesized")
        d["float32_rel_error"] = acc.pop("float32_rel_error")
        d["float32_check"] = acc


def table(res) -> str:
    rows = [
        f"{'design':<26} {'nx':>3} {'ny':>3} {'nu':>3} {'MACs':>6} {'controller':>11} {'instr/MAC':>10} "
        f"{'app step':>9} {'CAN I/O':>8} {'tagged':>7} {'us@168MHz>=':>12} {'order':>7} {'f32 err':>9}"
    ]
    for d in res["designs"]:
        rows.append(
            f"{d['name']:<26} {d['nx']:>3} {d['ny']:>3} {d['nu']:>3} {d['macs']:>6} "
            f"{d['controller_instructions']:>11} "
            + (f"{d['controller_instructions_per_mac']:>10.2f} " if d["state_space_update"] else f"{'-':>10} ")
            + f"{d['app_instructions']:>9} {d['can_io_instructions']:>8} {d['can_io_tagged_instructions']:>7}"
            f" {d['app_us_at_168mhz_lower_bound']:>12.1f}"
            f" {str(d.get('order_realized', '')) + '/' + str(d.get('order_synthesized', '')):>7}"
            f" {('%9.2e' % d['float32_rel_error']) if d.get('float32_rel_error') is not None else '-':>9}"
            + ("" if d["state_space_update"] else "  (constant voltage: A, B, C, D unused)")
        )
    if "auth" in res:
        au = res["auth"]
        rows.append(
            f"authenticated run, per step: verify SENSORS ({au['verify_bytes']} B) {au['verify_instructions']}"
            f" + sign COMMANDS ({au['sign_bytes']} B) {au['sign_instructions']} = {au['per_step_instructions']}"
            f" instructions (>= {au['per_step_us_at_168mhz_lower_bound']} us at 168 MHz); app step with it: "
            + ", ".join(f"{d['name']} {d['app_with_auth_instructions']}" for d in res["designs"])
        )
    return "\n".join(rows)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--image", type=Path, default=DEFAULT_IMAGE)
    p.add_argument("--json", type=Path, default=ROOT / "out" / "bench" / "target_cost.json")
    p.add_argument("--keep-trace", type=Path)
    p.add_argument("--check-deterministic", action="store_true", help="measure twice, fail if the counts differ")
    p.add_argument("--no-accuracy", action="store_true", help="skip float32_rel_error and order_synthesized")
    a = p.parse_args(argv)
    if not a.image.exists():
        raise SystemExit(f"{a.image} not built: run `make flash` (or `make build`)")
    res = measure(a.image, a.keep_trace)
    if a.check_deterministic:
        again = measure(a.image)
        if again != res:
            print("FAIL: instruction counts differ between two runs of the same image", file=sys.stderr)
            return 1
        print("deterministic: two runs gave the same counts")
    if not a.no_accuracy:
        add_accuracy(res)
    print("== target cost: ARM instructions per step on the Cortex-M4F (QEMU trace) ==")
    print(table(res))
    a.json.parent.mkdir(parents=True, exist_ok=True)
    tmp = a.json.with_suffix(".json.part")
    tmp.write_text(json.dumps(res, indent=1) + "\n")
    tmp.replace(a.json)
    print(f"-> {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
