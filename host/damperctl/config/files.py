"""Loading YAML configuration with strict, named checks.

A ``Spec`` describes the keys of a mapping: required or optional, type, range. Unknown keys,
missing keys, wrong types and out-of-range values raise ``ConfigError`` naming file, key, value.
"""
from __future__ import annotations

import functools
import hashlib
import math
import re
from dataclasses import dataclass
from pathlib import Path

import yaml

from .errors import ConfigError


def load_yaml(path) -> dict:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise ConfigError(path, "<file>", str(path), f"cannot read: {e.strerror or e}") from None
    except UnicodeDecodeError as e:
        raise ConfigError(path, "<file>", str(path), f"not UTF-8 text (byte {e.start})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ConfigError(path, "<file>", str(path), f"not valid YAML: {e}") from None
    except RecursionError:
        raise ConfigError(path, "<file>", str(path), "nested too deeply") from None
    if not isinstance(data, dict):
        raise ConfigError(path, "<top>", type(data).__name__, "expected a mapping at the top level")
    return data


@dataclass(frozen=True)
class Field:
    kind: type | tuple = float           # float, int, str, bool, dict, list
    required: bool = True
    default: object = None
    lo: float | None = None              # inclusive bounds for numbers
    hi: float | None = None
    choices: tuple | None = None
    positive: bool = False               # strictly > 0
    pattern: str | None = None           # strings: must match this regular expression in full


# Ids that become file names (scenario, road, case, ...): letters, digits, _ . - ; not . or ..
ID_PATTERN = r"(?!\.\.?$)[A-Za-z0-9_.-]{1,100}"
ID = Field(str, pattern=ID_PATTERN)


def check(path, prefix: str, data, spec: dict) -> dict:
    """Check mapping ``data`` against ``spec`` {key: Field}; return it with defaults filled in."""
    if not isinstance(data, dict):
        raise ConfigError(path, prefix or "<top>", data, "expected a mapping")
    for k in data:
        if not isinstance(k, str):
            raise ConfigError(path, _join(prefix, repr(k)), k, "keys must be strings (quote it in the YAML)")
    unknown = sorted(set(data) - set(spec))
    if unknown:
        k = unknown[0]
        raise ConfigError(path, _join(prefix, k), data[k], f"unknown key (allowed: {', '.join(sorted(spec))})")
    out = {}
    for key, f in spec.items():
        name = _join(prefix, key)
        if key not in data:
            if f.required:
                raise ConfigError(path, name, None, "missing required key")
            out[key] = f.default
            continue
        out[key] = check_value(path, name, data[key], f)
    return out


def check_value(path, name, v, f: Field):
    kinds = f.kind if isinstance(f.kind, tuple) else (f.kind,)
    if float in kinds and isinstance(v, int) and not isinstance(v, bool):
        if not is_finite_number(v):
            raise ConfigError(path, name, v, "must be a finite number")
        v = float(v)
    if isinstance(v, bool) and bool not in kinds:
        raise ConfigError(path, name, v, f"expected {'/'.join(k.__name__ for k in kinds)}")
    if not isinstance(v, kinds):
        raise ConfigError(path, name, v, f"expected {'/'.join(k.__name__ for k in kinds)}")
    if isinstance(v, float) and not math.isfinite(v):
        raise ConfigError(path, name, v, "must be finite")
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        if f.positive and not v > 0:
            raise ConfigError(path, name, v, "must be > 0")
        if f.lo is not None and v < f.lo:
            raise ConfigError(path, name, v, f"must be >= {f.lo}")
        if f.hi is not None and v > f.hi:
            raise ConfigError(path, name, v, f"must be <= {f.hi}")
    if f.pattern is not None and isinstance(v, str) and not re.fullmatch(f.pattern, v):
        raise ConfigError(path, name, v, "must be 1-100 of the characters A-Z a-z 0-9 _ . - (not . or ..)"
                          if f.pattern == ID_PATTERN else f"must match {f.pattern}")
    if f.choices is not None and v not in f.choices:
        raise ConfigError(path, name, v, f"must be one of {', '.join(map(str, f.choices))}")
    return v


def is_finite_number(v) -> bool:
    """An int or float (not bool) that is finite as a float (10**400 is not)."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(v)
    except OverflowError:
        return False


def _join(prefix, key):
    return f"{prefix}.{key}" if prefix else str(key)


def file_sha256(path) -> str:
    """sha256 (hex) of a file's bytes, cached on (path, mtime, size): runs and sweeps hash the same
    binaries and plant files many times."""
    p = Path(path)
    st = p.stat()
    return _sha256_cached(str(p), st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=64)
def _sha256_cached(p: str, mtime_ns: int, size: int) -> str:
    h = hashlib.sha256()
    with open(p, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()
