"""The project root: the folder holding scenarios/, params/ and designs/ (and, after `make build`,
build/ and sim/plants/). Found once, by one rule, never from where the package is installed:

1. an explicit path (``damperctl --root DIR``, through :func:`set_root`),
2. else the environment variable ``DAMPERCTL_ROOT``,
3. else the working directory or the nearest of its parents that holds ``scenarios/`` and
   ``params/``.

Every path the package reads or writes by default is ``root() / ...``.
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import DamperctlError

ENV = "DAMPERCTL_ROOT"
MARKERS = ("scenarios", "params")

_root: Path | None = None


def is_root(p: Path) -> bool:
    return all((p / m).is_dir() for m in MARKERS)


def find_root(explicit=None, env=None, cwd=None) -> Path:
    """The project root by the rule above (no caching; :func:`root` caches)."""
    env = os.environ if env is None else env
    for what, given in (("--root", explicit), (ENV, env.get(ENV) or None)):
        if given is not None:
            p = Path(given).expanduser().resolve()
            if not is_root(p):
                raise DamperctlError(
                    f"{what} '{given}': not a damperctl project folder (needs {' and '.join(m + '/' for m in MARKERS)})"
                )
            return p
    start = Path.cwd() if cwd is None else Path(cwd)
    start = start.resolve()
    for p in (start, *start.parents):
        if is_root(p):
            return p
    raise DamperctlError(
        f"no damperctl project folder at or above {start} (one holding "
        f"{' and '.join(m + '/' for m in MARKERS)}): run from the project, "
        f"pass --root DIR or set {ENV}"
    )


def set_root(path) -> Path:
    """Fix the root explicitly (the --root option); returns it."""
    global _root
    _root = find_root(explicit=path)
    return _root


def root() -> Path:
    """The project root, found on first use and then fixed for the process."""
    global _root
    if _root is None:
        _root = find_root()
    return _root


def firmware_core_files(suffix: str) -> tuple[str, ...]:
    """The names of firmware/core's files ending in suffix (".c", ".h"), sorted: the portable core
    every firmware build compiles whole (the damperctl_fw_core library of firmware/CMakeLists.txt,
    an FMU's sources, an out-of-tree controller's firmware), so a new core file needs no list."""
    return tuple(sorted(p.name for p in (root() / "firmware" / "core").glob("*" + suffix)))
