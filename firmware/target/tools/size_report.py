#!/usr/bin/env python3
"""Flash and RAM use of damperctl Cortex-M4F images against the budget; exit 1 when over budget,
when a newlib object or a double-precision helper got linked in.

  flash = .isr_vector + .text (code + const data: the gains) + .ARM.exidx + .data (its load image)
  RAM   = .data + .bss + .stack (the stack is reserved by the linker script, common/sections.ld)

usage: size_report.py [--flash-budget B] [--ram-budget B] [--top N] [--json OUT] [--quiet-if-ok] ELF...
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

FLASH_SECTIONS = (".isr_vector", ".text", ".ARM.exidx", ".data")
RAM_SECTIONS = (".data", ".bss", ".stack")
DOUBLE_HELPERS = re.compile(r"__aeabi_(d[a-z0-9]+|[filu]2d|ul2d|l2d)\b|__(add|sub|mul|div)df3\b")


def sections(elf):
    out = subprocess.run(
        ["arm-none-eabi-size", "-A", "-d", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    sec = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 3 and f[0].startswith(".") and f[1].isdigit():
            sec[f[0]] = int(f[1])
    return sec


def symbols(elf):
    out = subprocess.run(
        ["arm-none-eabi-nm", "-S", "--size-sort", "-C", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    syms = []
    for line in out.splitlines():
        f = line.split()
        if len(f) == 4:
            syms.append((f[3], int(f[1], 16), f[2]))
    return syms


def linked_budgets(elf):
    """(FLASH_BUDGET, RAM_BUDGET) [bytes]: the absolute symbols common/sections.ld links into the image."""
    out = subprocess.run(["arm-none-eabi-nm", str(elf)], capture_output=True, text=True, check=True).stdout
    got = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 3 and f[1] in "aA" and f[2] in ("FLASH_BUDGET", "RAM_BUDGET"):
            got[f[2]] = int(f[0], 16)
    return got.get("FLASH_BUDGET", 64 * 1024), got.get("RAM_BUDGET", 16 * 1024)


def report(elf: Path, flash_budget, ram_budget, top):
    linked = linked_budgets(elf)
    flash_budget = linked[0] if flash_budget is None else flash_budget
    ram_budget = linked[1] if ram_budget is None else ram_budget
    sec = sections(elf)
    syms = symbols(elf)
    flash = sum(sec.get(s, 0) for s in FLASH_SECTIONS)
    ram = sum(sec.get(s, 0) for s in RAM_SECTIONS)
    names = {s[0] for s in syms}
    doubles = sorted(n for n in names if DOUBLE_HELPERS.search(n))
    mp = elf.with_suffix(".map")
    newlib = []
    if mp.exists():
        newlib = sorted(set(re.findall(r"lib(?:c|m|nosys|g|rdimon)(?:_nano)?\.a", mp.read_text())))
    sized = [s for s in syms if s[2] in "tTrRdDbB"]
    return {
        "image": elf.name,
        "flash_bytes": flash,
        "flash_budget": flash_budget,
        "ram_bytes": ram,
        "ram_budget": ram_budget,
        "sections": sec,
        "largest": [(n, z) for n, z, _ in sorted(sized, key=lambda s: -s[1])[:top]],
        "double_helpers": doubles,
        "newlib_archives": newlib,
        "ok": flash <= flash_budget and ram <= ram_budget and not doubles and not newlib,
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("elf", nargs="+", type=Path)
    p.add_argument("--flash-budget", type=int, default=None, help="[bytes] (default: the image's FLASH_BUDGET)")
    p.add_argument("--ram-budget", type=int, default=None, help="[bytes] (default: the image's RAM_BUDGET)")
    p.add_argument("--top", type=int, default=6)
    p.add_argument("--json", type=Path)
    p.add_argument("--quiet-if-ok", action="store_true", help="one line per image unless something is wrong")
    a = p.parse_args(argv)
    reps = [report(e, a.flash_budget, a.ram_budget, a.top) for e in a.elf]
    for r in reps:
        s = r["sections"]
        print(
            f"{r['image']}: flash {r['flash_bytes']} B of {r['flash_budget']} ({100 * r['flash_bytes'] / r['flash_budget']:.1f} %), "
            f"RAM {r['ram_bytes']} B of {r['ram_budget']} ({100 * r['ram_bytes'] / r['ram_budget']:.1f} %)"
            + ("" if r["ok"] else "  <-- FAIL")
        )
        if a.quiet_if_ok and r["ok"]:
            continue
        print(
            f"    flash: .isr_vector {s.get('.isr_vector', 0)} + .text {s.get('.text', 0)} + .ARM.exidx "
            f"{s.get('.ARM.exidx', 0)} + .data {s.get('.data', 0)};  RAM: .data {s.get('.data', 0)} + .bss "
            f"{s.get('.bss', 0)} + stack {s.get('.stack', 0)}"
        )
        print("    largest symbols: " + ", ".join(f"{n} {z}" for n, z in r["largest"]))
        print(
            f"    newlib linked: {', '.join(r['newlib_archives']) or 'no (-nostdlib; libgcc only)'}; "
            f"double-precision helpers: {', '.join(r['double_helpers']) or 'none'}"
        )
    if a.json:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps(reps, indent=1) + "\n")
    bad = [r["image"] for r in reps if not r["ok"]]
    if bad:
        print(
            f"size_report: FAIL: {', '.join(bad)} over budget or linking newlib / double-precision code",
            file=sys.stderr,
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
