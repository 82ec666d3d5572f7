"""Golden logs (tests/golden/*.lcmlog) and the firmware replay (damperctl replay / golden).

A golden log is a short lockstep run of every scenario's controller cases (one log per distinct
controller and plant: every design of fw_designs[] is covered), recorded by the runner with its
RUN_INFO, trimmed to the channels the replay needs (RUN_INFO, SENSORS, ROAD_PREVIEW, COMMANDS,
CONTROLLER_STATUS; the TRUTH is dropped to keep them small). `damperctl-fw-replay` feeds its
samples to the current firmware core and designs and checks every command, bit for bit up to a
tiny tolerance. RUN_INFO records the digest of the gains that ran: when a design changes, the
replay says "stale" and `make golden` (damperctl golden --update) records them again.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

from ..config.errors import DamperctlError
from ..config.root import root
from ..sil import lcmio

KEEP = ("RUN_INFO", "SENSORS", "ROAD_PREVIEW", "COMMANDS", "CONTROLLER_STATUS")
# short roads: the hump (every vehicle scenario), the first 10 s of the record (0.2 time scale)
VEHICLE_ROAD = {
    "id": "golden_hump",
    "type": "hump",
    "speed_kmh": 70.0,
    "duration_s": 1.5,
    "height_m": 0.01,
    "length_m": 0.10,
    "start_s": 0.25,
}
EARTHQUAKE_DURATION_S = 2.0
EXIT_STALE = 3


def default_dir() -> Path:
    """The golden logs' folder: tests/golden of the project."""
    return root() / "tests" / "golden"


def replay_bin() -> str:
    return lcmio.binary("tools/damperctl-fw-replay")


def golden_scenarios(scenario_dir: Path | None = None):
    """[(scenario dict for a short run, [case ids])]: every scenario's non-passive cases, each
    (controller, plant) once (scenario_dir: the project's scenarios/)."""
    scenario_dir = scenario_dir or root() / "scenarios"
    seen, out = set(), []
    from ..sil.scenario import load_scenario

    for p in sorted(scenario_dir.glob("*.yaml")):
        load_scenario(p)  # a malformed scenario: a named ConfigError
        d = yaml.safe_load(p.read_text())
        cases = []
        for c in d["cases"]:
            key = (c["controller"], c.get("plant") or d["plant"])
            if c["controller"] == "passive" or key in seen:
                continue
            seen.add(key)
            cases.append(c)
        if not cases:
            continue
        eq = [r for r in d["roads"] if r["type"] == "earthquake"]
        road = dict(eq[0], duration_s=EARTHQUAKE_DURATION_S) if eq else dict(VEHICLE_ROAD)
        g = {k: v for k, v in d.items() if k not in ("roads", "cases", "frequency_response", "semiactive_bound")}
        g.update(roads=[road], cases=cases, description=f"golden log run of {p.name} (damperctl golden)")
        out.append((g, [c["id"] for c in cases]))
    return out


def expected_logs(scenario_dir: Path | None = None):
    return [f"{g['scenario']}__{c}.lcmlog" for g, cases in golden_scenarios(scenario_dir) for c in cases]


def filter_log(src: Path, dst: Path, keep=KEEP) -> int:
    """Copy the events of the kept channels, PERIODS blocks expanded (same timestamps, renumbered:
    damperctl-fw-replay reads one event per message); returns the count."""
    from ..sil.logfile import write_expanded

    return write_expanded(src, dst, keep)


def update(golden_dir: Path | None = None, progress=True):
    """Record every golden log again with the current build (runner + firmware + simulator)."""
    golden_dir = golden_dir or default_dir()
    from .logcheck import assert_log_ok
    from ..sil.runinfo import read
    from ..sil.runner import run_scenario

    golden_dir.mkdir(parents=True, exist_ok=True)
    manifest, written = [], []
    with tempfile.TemporaryDirectory(prefix="damperctl-golden-") as tmp:
        tmp = Path(tmp)
        for g, _ in golden_scenarios():
            p = tmp / f"{g['scenario']}.yaml"
            p.write_text(yaml.safe_dump(g, sort_keys=False))
            res = run_scenario(p, out_root=tmp / "out", progress=progress)
            for r in res["runs"]:
                src = tmp / "out" / g["scenario"] / r["log"]
                assert_log_ok(src)  # a golden log must be a complete run
                dst = golden_dir / f"{g['scenario']}__{r['case']}.lcmlog"
                n = filter_log(src, dst)
                info = read(dst)
                if not info or not info["design_gains_digest"]:
                    raise DamperctlError(f"{dst}: RUN_INFO without a gains digest (is damperctl-fw-replay built?)")
                written.append(dst.name)
                manifest.append(
                    {
                        "log": dst.name,
                        "scenario": g["scenario"],
                        "road": r["road"],
                        "case": r["case"],
                        "controller": r["controller"],
                        "design_gains_digest": info["design_gains_digest"],
                        "design_input_sha256": info["design_input_sha256"],
                        "samples": r["metrics"]["steps"],
                        "events": n,
                        "bytes": dst.stat().st_size,
                        "source_rev": info["source_rev"],
                    }
                )
                if progress:
                    print(
                        f"golden: {dst.relative_to(root()) if dst.is_relative_to(root()) else dst} "
                        f"({dst.stat().st_size / 1e3:.0f} kB, {r['controller']})",
                        file=sys.stderr,
                        flush=True,
                    )
    for old in golden_dir.glob("*.lcmlog"):
        if old.name not in written:
            old.unlink()
            print(f"golden: removed {old.name} (no such case any more)", file=sys.stderr)
    (golden_dir / "MANIFEST.json").write_text(json.dumps(manifest, indent=1) + "\n")
    return manifest


def log_problems(log) -> list:
    """Why a log cannot pass a replay whatever the firmware answers: a damaged file (garbage, a cut
    event), undecodable or missing samples, fewer samples than RUN_INFO expects. [] for a whole log.
    The TRUTH is not needed (golden logs drop it). A file that is no LCM log raises DamperctlError."""
    return _log_check(log)["problems"]


def _log_check(log) -> dict:
    from .logcheck import check_log

    return check_log(log, require_run_info=False, require_truth=False)


class ReplayResult:
    """damperctl-fw-replay's verdict on one log (returncode 0 pass, 1 fail, 3 stale), stdout, stderr."""

    def __init__(self, returncode, stdout, stderr):
        self.returncode, self.stdout, self.stderr = returncode, stdout, stderr


def replay(log, *args, check=False):
    """Run damperctl-fw-replay on one log: a ReplayResult (returncode 0 pass, 1 fail, 3 stale).
    A damaged or partial log FAILS (1) before the replay runs: a replay of a part of a run cannot
    pass. Raises DamperctlError (named) when the file is no log or the replay tool crashes."""
    checked = _log_check(log)
    problems = checked["problems"]
    if problems:
        r = ReplayResult(
            1, f"{log}: the log is damaged or partial:\n" + "".join(f"  {p}\n" for p in problems) + "FAIL\n", ""
        )
    else:
        from ..sil.logfile import write_expanded

        with tempfile.TemporaryDirectory(prefix="damperctl-replay-") as tmp:
            feed = log
            if checked["period_blocks"]:
                # a block log (sim --log): damperctl-fw-replay reads one event per message
                feed = Path(tmp) / Path(log).name
                write_expanded(log, feed)
            try:
                p = subprocess.run(
                    [replay_bin(), str(feed), *map(str, args)],
                    capture_output=True,
                    text=True,
                    errors="replace",
                    env=lcmio.env_with_lcm_lib(),
                    timeout=120,
                )
            except subprocess.TimeoutExpired:
                raise DamperctlError(f"damperctl-fw-replay on {log}: no answer within 120 s") from None
        if feed != log:  # name the user's log, not the expanded copy
            p.stdout, p.stderr = p.stdout.replace(str(feed), str(log)), p.stderr.replace(str(feed), str(log))
        if p.returncode not in (0, 1, 2, EXIT_STALE):
            raise DamperctlError(
                f"damperctl-fw-replay crashed on {log} (exit {p.returncode}): {(p.stdout + p.stderr).strip()[-400:]}"
            )
        if p.returncode == 2:
            raise DamperctlError(f"damperctl-fw-replay on {log}: {p.stderr.strip()[-400:]}")
        r = ReplayResult(p.returncode, p.stdout, p.stderr)
    if check and r.returncode != 0:
        raise DamperctlError(f"replay of {log} failed (exit {r.returncode}):\n{r.stdout}{r.stderr}")
    return r


def check(golden_dir: Path | None = None, progress=True):
    """Replay every golden log; returns (ok, lines). Missing or stale logs say `make golden`."""
    golden_dir = golden_dir or default_dir()
    lines, ok = [], True
    have = sorted(golden_dir.glob("*.lcmlog"))
    missing = sorted(set(expected_logs()) - {p.name for p in have})
    if missing:
        ok = False
        lines.append(f"missing golden logs {missing}: the scenarios have cases without one; run `make golden`")
    for p in have:
        try:
            r = replay(p, "--quiet")
        except DamperctlError as e:
            r = ReplayResult(2, "", f"{e}\n")
        state = {0: "PASS", 1: "FAIL", EXIT_STALE: "STALE"}.get(r.returncode, f"ERROR {r.returncode}")
        ok &= r.returncode == 0
        msg = f"{state:5} {p.name}"
        if r.returncode != 0:
            msg += "\n" + (r.stdout + r.stderr).strip()
        lines.append(msg)
        if progress:
            print(msg, file=sys.stderr, flush=True)
    if any(line.startswith("STALE") for line in lines):
        lines.append("golden logs are stale (the designs changed since they were recorded): run `make golden`")
    return ok, lines
