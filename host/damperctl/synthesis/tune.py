"""Weight tuning for a design file: random search then Nelder-Mead over the log of chosen weight
parameters, scoring the linear model on an ISO road (``damperctl tune``).

Score = worst comfort ratio (closed loop / passive) over the ``comfort`` metrics, plus a steep
penalty where a constraint ratio exceeds its limit. Prints the best weights as YAML to paste into
the design file; nothing is written.
"""
from __future__ import annotations

import copy
import math
import sys

import numpy as np
import scipy.optimize

from ..config.errors import DamperctlError
from .analysis import linear_metrics, ratios
from .design import load_design_file, run_design


def _flat(v):
    return v if isinstance(v, list) else [v]


def tunables(d):
    """Positive weight parameters (gain, f_*) and the gamma factor, as (path, value)."""
    out = [(("weights", w, k), float(v)) for w, spec in sorted(d["weights"].items())
           for k, v in sorted(spec.items()) if k in ("gain", "f_c", "f_lo", "f_hi")]
    return out + [(("gamma_factor",), float(d["gamma_factor"]))]


def apply(d, paths, x):
    d = copy.deepcopy(d)
    for path, v in zip(paths, x):
        node = d
        for p in path[:-1]:
            node = node[p]
        node[path[-1]] = float(v)
    d["gamma_factor"] = max(1.0, d["gamma_factor"])
    for w in d["weights"].values():
        if "f_lo" in w and "f_hi" in w and w["f_hi"] <= w["f_lo"]:
            w["f_hi"] = w["f_lo"] * 1.05
    return d


def score(path, d, comfort, limits, road_class, speed_mps, passive):
    try:
        des = run_design(path, overrides={k: d[k] for k in ("weights", "gamma_factor")})
    except DamperctlError:
        return math.inf, None
    m = linear_metrics(des.plant, des.Kd, des.measurements, road_class, speed_mps, nf=600, dt=des.dt)
    r = ratios(m, passive)
    s = max(max(_flat(r[k])) for k in comfort)
    for k, lim in limits.items():
        s += 20.0 * max(0.0, max(_flat(r[k])) - lim)
    return s, r


def tune(path, comfort, limits, road_class="C", speed_kmh=72.0, n_random=60, n_nm=250, seed=0, spread=1.0):
    d0 = load_design_file(path)
    items = tunables(d0)
    paths = [p for p, _ in items]
    x0 = np.log10([v for _, v in items])
    des0 = run_design(path)
    V = speed_kmh / 3.6
    passive = linear_metrics(des0.plant, None, [], road_class, V, nf=600)
    f = lambda x: score(path, apply(d0, paths, 10 ** x), comfort, limits, road_class, V, passive)[0]  # noqa: E731
    rng = np.random.default_rng(seed)
    best_x, best = x0, f(x0)
    for i in range(n_random):
        x = x0 + rng.uniform(-spread, spread, size=len(x0))
        s = f(x)
        if s < best:
            best_x, best = x, s
            print(f"tune: random {i}: score {s:.4f}", file=sys.stderr, flush=True)
    res = scipy.optimize.minimize(f, best_x, method="Nelder-Mead", options={"maxfev": n_nm, "xatol": 1e-3, "fatol": 1e-4})
    d = apply(d0, paths, 10 ** res.x)
    s, r = score(path, d, comfort, limits, road_class, V, passive)
    return d, s, r
