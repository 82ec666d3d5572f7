"""Bring your own C controller (issue 24, docs/CONTROLLERS.md): a controller written outside the
repository against the firmware's out-of-tree interface (firmware/core/controller.h,
``controller_oot_init / _test / _update``), built with the firmware core into a firmware binary and
run through the same firmware-in-the-loop path over LCM (simulator, lockstep, supervisor, logs,
metrics) against the passive car.

A controller folder holds one C file and a manifest ``controller.yaml``::

    name: my_skyhook          # C identifier: the firmware's design name
    plant: quarter_car        # sim/plants/<plant>.json: which car (its sensors and actuators)
    source: controller.c      # default controller.c
    ny: 2                     # optional: the measurements the controller expects (checked)
    nu: 1                     # optional: the actuators it drives (checked)
    u_max: [3000.0]           # optional [N]: force limit per actuator (default: the plant's f_max)

What is checked before a run, each reported as a ControllerError naming the file and the reason:
the manifest (keys, types, the plant), the sizes against the plant, the compile (the compiler's own
messages), and the controller's cost: a bench harness steps it ``BENCH_STEPS`` times and a median
step above ``BUDGET_FRACTION`` of the firmware period is "too slow for the rate". In the run, the
firmware's supervisor judges it: a non-finite output trips FAULT_OUTPUT (passive output) and the
verdict names the trips and their reason from the log's last CONTROLLER_STATUS.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from ..config.errors import DamperctlError
from ..config.root import firmware_core_files, root

MANIFEST = "controller.yaml"
KEYS = {"name", "plant", "source", "ny", "nu", "u_max", "description", "v_max"}
CFLAGS = ("-std=c99", "-O3", "-DNDEBUG", "-Wall", "-Wextra")
BENCH_STEPS = 2000
BUDGET_FRACTION = 0.5  # of the firmware period: the step's share of it (the rest: HAL, LCM, supervisor)
FAULT_BITS = {
    1: "NONFINITE (a measurement not finite)",
    2: "RANGE (a measurement outside the design's plausible range)",
    4: "STALE (no sample in time)",
    8: "COUNT (wrong number of measurements)",
    16: "OUTPUT (the controller's output was not finite)",
}
STATES = {0: "INIT", 1: "RUN", 2: "FAILSAFE", 3: "PASSIVE"}


class ControllerError(DamperctlError):
    """A controller that cannot be built or run (the message names the file and the reason)."""


@dataclass
class Controller:
    """A controller folder, checked: its manifest, the plant it is for, and its build."""

    folder: Path
    name: str
    plant: str
    source: Path
    ny: int
    nu: int
    u_max: list
    v_max: float
    mr: bool
    binary: Path | None = None  # the firmware over LCM (damperctl try)
    inproc: Path | None = None  # the in-process SIL with this controller (damperctl suite --controller)
    bench: dict = field(default_factory=dict)


def fault_text(bits: int) -> str:
    return ", ".join(t for b, t in FAULT_BITS.items() if bits & b) or "none"


def load(folder: Path | str) -> Controller:
    """The checked manifest of a controller folder (module doc)."""
    import yaml

    folder = Path(folder).resolve()
    mf = folder / MANIFEST
    if not mf.is_file():
        raise ControllerError(f"{mf}: no such file (a controller folder holds {MANIFEST} and its C file)")
    try:
        d = yaml.safe_load(mf.read_text())
    except yaml.YAMLError as e:
        raise ControllerError(f"{mf}: not YAML ({str(e).splitlines()[0]})") from None
    if not isinstance(d, dict):
        raise ControllerError(f"{mf}: must be a mapping of {', '.join(sorted(KEYS))}")
    unknown = sorted(set(d) - KEYS)
    if unknown:
        raise ControllerError(f"{mf}: {unknown[0]}: unknown key (known: {', '.join(sorted(KEYS))})")
    name = d.get("name")
    if not isinstance(name, str) or not re.fullmatch(r"[a-z_][a-z0-9_]{0,47}", name) or name == "passive":
        raise ControllerError(f"{mf}: name: must be a lower-case C identifier other than passive (got {name!r})")
    plant = d.get("plant")
    pf = root() / "sim" / "plants" / f"{plant}.json"
    if not isinstance(plant, str) or not re.fullmatch(r"[A-Za-z0-9_]+", plant) or not pf.is_file():
        known = sorted(p.stem for p in (root() / "sim" / "plants").glob("*.json"))
        raise ControllerError(f"{mf}: plant: no such plant file sim/plants/{plant}.json (known: {', '.join(known)})")
    p = json.loads(pf.read_text())
    ny, nu = len(p.get("sensors", [])), len(p.get("actuators", []))
    if p.get("kind") != "vehicle" or nu < 1:
        raise ControllerError(f"{mf}: plant: {plant} is not a vehicle with actuators (kind {p.get('kind')!r})")
    for key, n, what in (("ny", ny, "measurements"), ("nu", nu, "actuators")):
        if key in d and d[key] != n:
            raise ControllerError(
                f"{mf}: {key}: the controller is written for {d[key]!r} {what}, plant {plant} has {n} "
                f"({', '.join(x['name'] for x in p['sensors' if key == 'ny' else 'actuators'])}): wrong sizes"
            )
    src = folder / str(d.get("source", "controller.c"))
    if not src.is_file():
        raise ControllerError(f"{mf}: source: no such file {src}")
    acts = p["actuators"]
    u_max = d.get("u_max", [float(a.get("f_max", 3000.0)) for a in acts])
    if (
        not isinstance(u_max, list)
        or len(u_max) != nu
        or not all(isinstance(x, (int, float)) and 0 < x < 1e7 for x in u_max)
    ):
        raise ControllerError(f"{mf}: u_max: must be {nu} positive forces [N] (got {u_max!r})")
    mr = any(a.get("type") == "mr_damper" for a in acts)
    v_max = float(d.get("v_max", 2.25))
    return Controller(folder, name, plant, src, ny, nu, [float(x) for x in u_max], v_max, mr)


def _gains_c(c: Controller, plant: dict) -> str:
    """The firmware design table of the out-of-tree build: one design, output_kind OUT_OF_TREE."""

    def arr(v):
        return "{" + ", ".join(f"{float(x)!r}f" for x in v) + "}"

    # supervisor plausibility: the range the shipped designs of this plant use for each role would
    # be a guess here; a generous one (1e4 SI) catches only garbage, NaN is caught separately
    y_lim = [1.0e4] * c.ny
    return (
        "/* GENERATED by damperctl (out-of-tree controller build) -- do not edit */\n"
        "#include <stddef.h>\n"
        '#include "fw_config.h"\n'
        '#include "fw_gains.h"\n'
        '#include "preview.h"\n'
        f"static const float u_min[{c.nu}] = {arr([-x for x in c.u_max])};\n"
        f"static const float u_max[{c.nu}] = {arr(c.u_max)};\n"
        f"static const float y_min[{c.ny}] = {arr([-x for x in y_lim])};\n"
        f"static const float y_max[{c.ny}] = {arr(y_lim)};\n"
        f"static const float d0[{c.nu * c.ny}] = {{0.0f}};\n"
        "static const fw_gains_t oot_gains = {\n"
        f'    "{c.name}", "", 0, {c.ny}, {c.nu}, 1.0f / (float)FW_RATE_HZ,\n'
        "    NULL, NULL, NULL, d0, u_min, u_max, y_min, y_max,\n"
        f"    FW_OUTPUT_OUT_OF_TREE, {c.v_max!r}f, NULL, 0, NULL, 0\n"
        "};\n"
        "const fw_gains_t *const fw_designs[] = {&oot_gains};\n"
        "const unsigned fw_n_designs = 1;\n"
        "/* no road preview: the table firmware/core/preview.h declares, empty (C99: one NULL entry) */\n"
        "const fw_preview_gains_t *const fw_previews[] = {NULL};\n"
        "const unsigned fw_n_previews = 0u;\n"
    )


BENCH_C = r"""
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "controller.h"
static int cmp(const void *a, const void *b) {
    long x = *(const long *)a, y = *(const long *)b; return (x > y) - (x < y);
}
int main(int argc, char **argv) {
    unsigned ny = (unsigned)atoi(argv[1]), nu = (unsigned)atoi(argv[2]), n = (unsigned)atoi(argv[3]), k, i;
    static long ns[100000];
    float y[FW_MAX_NY] = {0}, f[FW_MAX_NU], v[FW_MAX_NU];
    const char *why;
    controller_oot_init();
    why = controller_oot_test((uint8_t)ny, (uint8_t)nu);
    if (why != NULL) { printf("{\"test\": \"%s\"}\n", why); return 0; }
    for (k = 0; k < n && k < 100000u; k++) {
        struct timespec t0, t1;
        for (i = 0; i < ny; i++) y[i] = 0.01f * (float)((k * 7u + i * 13u) % 17u) - 0.08f;
        for (i = 0; i < FW_MAX_NU; i++) f[i] = v[i] = 0.0f;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        controller_oot_update(y, (uint8_t)ny, f, v, (uint8_t)nu);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        ns[k] = (t1.tv_sec - t0.tv_sec) * 1000000000L + (t1.tv_nsec - t0.tv_nsec);
    }
    qsort(ns, k, sizeof ns[0], cmp);
    printf("{\"test\": null, \"steps\": %u, \"median_ns\": %ld, \"p99_ns\": %ld}\n", k, ns[k / 2], ns[(k * 99u) / 100u]);
    return 0;
}
"""


def _cc() -> str:
    import os

    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise ControllerError("no C compiler found (cc, gcc or $CC)")
    return cc


def _cxx() -> str:
    import os

    cxx = os.environ.get("CXX") or shutil.which("c++") or shutil.which("g++")
    if not cxx:
        raise ControllerError("no C++ compiler found (c++, g++ or $CXX) to link the in-process SIL")
    return cxx


def _run(cmd, what: str, c: Controller, cwd: Path, timeout: float = 300.0):
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise ControllerError(f"{c.source}: {what} did not finish in {timeout:.0f} s") from None
    if r.returncode != 0:
        msg = (r.stderr or r.stdout).strip().splitlines()
        raise ControllerError(f"{c.source}: {what} failed (exit {r.returncode}):\n" + "\n".join(msg[-25:]))
    return r


def build(c: Controller, out: Path, progress: bool = True) -> Controller:
    """Compile the controller with the firmware core (-DFW_OUT_OF_TREE) into out/damperctl-fw (the
    firmware over LCM, ``damperctl try``) and out/damperctl-sil-inproc (the same objects linked
    with the plant loop of the in-process SIL, ``damperctl suite --controller``), after the compile
    check and the bench (module doc). Needs the project's CMake build (make build) for the
    firmware's HAL, LCM and auth libraries and the simulator's library."""
    r = root()
    fw = r / "firmware"
    bdir = r / "build" / "cmake"
    main_o = bdir / "firmware" / "CMakeFiles" / "damperctl-fw.dir" / "main_sil.c.o"
    libs = [
        bdir / "firmware" / "libdamperctl_fw_hal_lcm.a",
        bdir / "firmware" / "libdamperctl_fw_preview_msg.a",  # ROAD_PREVIEW -> frame (hal_lcm and inproc)
        bdir / "firmware" / "libdamperctl_fw_posix.a",
        bdir / "posix" / "libdamperctl_rt_posix.a",
        bdir / "auth" / "libdamperctl_auth.a",
        bdir / "libdamperctl_msgs_c.a",
    ]
    msgs_lib = libs[-1]  # the messages' encoders and decoders (the in-process SIL's too, as over LCM)
    preview_msg_lib = libs[1]
    inproc_o = bdir / "sil" / "CMakeFiles" / "damperctl-sil-inproc.dir" / "inproc_main.cpp.o"
    sim_lib = bdir / "sim" / "libdamperctl_sim.a"
    missing = [p for p in [main_o, inproc_o, sim_lib, *libs] if not p.is_file()]
    if missing:
        raise ControllerError(f"{missing[0]}: missing: build the firmware first (make build)")
    import lcm

    lcm_lib = Path(lcm.__file__).resolve().parents[1] / "lib"
    lcm_so = sorted(lcm_lib.glob("liblcm.so*"))
    if not lcm_so:
        raise ControllerError(f"{lcm_lib}: no liblcm.so (the lcm wheel of requirements.txt)")
    out.mkdir(parents=True, exist_ok=True)
    plant = json.loads((r / "sim" / "plants" / f"{c.plant}.json").read_text())
    (out / "oot_designs.c").write_text(_gains_c(c, plant))
    inc = [f"-I{fw / 'core'}"]
    say = print if progress else (lambda *a, **k: None)
    say(f"[controller] {c.name}: compiling {c.source.name} with the firmware core", flush=True)
    _run(
        [_cc(), *CFLAGS, "-DFW_OUT_OF_TREE", *inc, "-c", str(c.source), "-o", str(out / "user.o")], "compiling", c, out
    )
    bench = out / "bench"
    (out / "bench.c").write_text(BENCH_C)
    _run(
        [
            _cc(),
            "-std=c99",
            "-O3",
            "-DFW_OUT_OF_TREE",
            *inc,
            str(out / "bench.c"),
            str(out / "user.o"),
            "-o",
            str(bench),
            "-lm",
        ],
        "linking the bench (a missing controller_oot_* function?)",
        c,
        out,
    )
    res = _run([str(bench), str(c.ny), str(c.nu), str(BENCH_STEPS)], "the bench run", c, out, timeout=120.0)
    try:
        c.bench = json.loads(res.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        raise ControllerError(f"{c.source}: the bench printed no result (the controller wrote to stdout?)") from None
    if c.bench.get("test"):
        raise ControllerError(
            f"{c.source}: controller_oot_test({c.ny}, {c.nu}) refused plant {c.plant}: {c.bench['test']} (wrong sizes?)"
        )
    period_ns = 1e9 / _rate()
    med = float(c.bench["median_ns"])
    say(
        f"[controller] {c.name}: median step {med / 1e3:.2f} us ({med / period_ns * 100:.2f} % of the period)",
        flush=True,
    )
    if med > BUDGET_FRACTION * period_ns:
        raise ControllerError(
            f"{c.source}: too slow for the rate: median step {med / 1e3:.0f} us over {c.bench['steps']} steps, "
            f"budget {BUDGET_FRACTION * period_ns / 1e3:.0f} us ({BUDGET_FRACTION:.0%} of the {period_ns / 1e3:.0f} us "
            f"period at {_rate():.0f} Hz)"
        )
    objs = []
    for f in firmware_core_files(".c"):
        o = out / f"core_{f[:-2]}.o"
        _run(
            [_cc(), *CFLAGS, "-Werror", "-DFW_OUT_OF_TREE", *inc, "-c", str(fw / "core" / f), "-o", str(o)],
            f"compiling firmware/core/{f}",
            c,
            out,
        )
        objs.append(str(o))
    _run(
        [_cc(), *CFLAGS, *inc, "-c", str(out / "oot_designs.c"), "-o", str(out / "oot_designs.o")],
        "compiling the design table",
        c,
        out,
    )
    binary = out / "damperctl-fw"
    _run(
        [
            _cc(),
            "-O3",
            str(main_o),
            *objs,
            str(out / "user.o"),
            str(out / "oot_designs.o"),
            *map(str, libs),
            str(lcm_so[0]),
            f"-Wl,-rpath,{lcm_lib}",
            "-lm",
            "-lpthread",
            "-o",
            str(binary),
        ],
        "linking the firmware",
        c,
        out,
    )
    inproc = out / "damperctl-sil-inproc"
    _run(
        [
            _cxx(),
            "-O3",
            str(inproc_o),
            *objs,
            str(out / "user.o"),
            str(out / "oot_designs.o"),
            str(sim_lib),
            str(preview_msg_lib),
            str(msgs_lib),
            "-lm",
            "-o",
            str(inproc),
        ],
        "linking the in-process SIL",
        c,
        out,
    )
    c.binary, c.inproc = binary, inproc
    say(f"[controller] {c.name}: firmware {binary}, in-process SIL {inproc}", flush=True)
    return c


def _rate() -> float:
    m = re.search(r"#define FW_RATE_HZ (\d+)", (root() / "firmware" / "core" / "fw_config.h").read_text())
    return float(m.group(1)) if m else 1000.0


_BUILT: dict = {}


def firmware_for(folder: Path | str) -> Path:
    """The firmware binary of a controller folder, built on first use in this process (the runner's
    cases with controller_dir)."""
    c = load(folder)
    key = (str(c.folder), c.source.stat().st_mtime_ns, (c.folder / MANIFEST).stat().st_mtime_ns)
    if key not in _BUILT:
        _BUILT[key] = build(c, root() / "out" / "controllers" / c.name / "build", progress=False).binary
    return _BUILT[key]


def build_controller(folder: Path | str, out: Path | str | None = None, progress: bool = True) -> Controller:
    """Check and build an out-of-tree controller folder (the suite calls this): the firmware
    binary is ``Controller.binary``; raises ControllerError with the reason."""
    c = load(folder)
    return build(c, Path(out) if out else root() / "out" / "controllers" / c.name / "build", progress)
