"""LCM plumbing of the host: URLs, the multicast-route check, tool paths, log reading."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from ..config.errors import DamperctlError
from ..config.root import root
from .bindings import msgs  # noqa: F401  (lcmio.msgs: the name the callers use)

GROUP = "239.255.76.67"
CHANNELS = {"sensors": "SENSORS", "commands": "COMMANDS", "truth": "TRUTH", "status": "CONTROLLER_STATUS"}


def lcm_url(port: int) -> str:
    return f"udpm://{GROUP}:{port}?ttl=0"


def check_multicast_route():
    """LCM's UDP multicast must stay on loopback: refuse to run if the group routes elsewhere."""
    try:
        out = subprocess.run(["ip", "route", "get", GROUP], capture_output=True, text=True, timeout=5).stdout
    except (OSError, subprocess.TimeoutExpired):
        out = ""
    if " dev lo" not in out:
        raise DamperctlError(
            "LCM multicast is not routed on loopback here, so its traffic would leave this machine.\n"
            "  fix (as root):  ip route add 224.0.0.0/4 dev lo\n"
            "  or run inside a private network namespace, as `make run` does:  scripts/netns-run damperctl ..."
        )


def lcm_bin(name: str) -> str:
    """The real LCM tool binary shipped in the lcm wheel (site-packages/bin), not the Python
    wrapper on PATH (signals to the wrapper would leave the binary running)."""
    import lcm

    p = Path(lcm.__file__).resolve().parents[1] / "bin" / name
    if not p.exists():
        raise DamperctlError(f"{p} not found: the lcm wheel is incomplete (reinstall with `make venv`)")
    return str(p)


def binary(rel: str) -> str:
    p = root() / "build" / "cmake" / rel
    if not p.exists():
        raise DamperctlError(f"{p} not built: run `make build`")
    return str(p)


def env_with_lcm_lib():
    import lcm

    env = dict(os.environ)
    lib = str(Path(lcm.__file__).resolve().parents[1] / "lib")
    env["LD_LIBRARY_PATH"] = lib + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    return env


def read_log(path):
    """Decode a damperctl log: {channel: list of decoded messages in log order}. ``path``: a log file
    or a ``logfile.scan`` of one. Messages that do not decode as their channel's type are skipped
    (check-log counts them); a file that is no LCM log raises a named DamperctlError."""
    from . import logfile

    s = path if isinstance(path, logfile.Scan) else logfile.scan(path)
    m = msgs()
    types = {
        "SENSORS": m.sensor_sample_t,
        "COMMANDS": m.actuator_command_t,
        "TRUTH": m.plant_truth_t,
        "CONTROLLER_STATUS": m.controller_status_t,
        "ROAD_PREVIEW": m.road_preview_t,
    }
    out = {c: [] for c in types}
    for ev in s.events:
        t = types.get(ev.channel)
        if t is None:
            continue
        msg = logfile.decode(t, ev.data)
        if msg is not None:
            out[ev.channel].append(msg)
    return out
