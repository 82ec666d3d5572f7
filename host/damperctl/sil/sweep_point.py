"""One point of a sweep as an ordinary scenario, to rerun it over LCM with logs.

``damperctl sweep FILE --point ID --write-scenario PATH`` writes PATH (a scenario file whose name is
PATH's stem) and, beside it, the plant file of each of the point's cars; the point's sensor axes
are the cases' ``sim_args``. ``damperctl run PATH --out DIR`` then runs it through firmware,
simulator and logger as ``make run`` does: DIR/<scenario>/<road>__<case>.lcmlog, to look at with
``damperctl report`` and lcm-spy. The summary of a sweep lists that command for its worst points.
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import yaml

from ..config.errors import DamperctlError
from ..config.root import root
from . import sweep as sw
from .scenario import LOADER_KEYS


def _rel(p: Path) -> str:
    p = Path(p).resolve()
    try:
        return str(p.relative_to(root()))
    except ValueError:
        return str(p)


def _case_id(run: str) -> str:
    return run.replace("@", "_")


def point_values(sweep, point_id: int) -> dict:
    if not 0 <= point_id < sweep.n_points:
        raise DamperctlError(f"{sweep.path}: --point {point_id}: the sweep has points 0..{sweep.n_points - 1}")
    return dict(sw.points(sweep, point_id + 1)[point_id][1])


def write_point_scenario(sweep, point_id: int, path) -> Path:
    """The scenario file of one point (and its plant files beside it); returns its path."""
    path = Path(path)
    if path.suffix != ".yaml":
        raise DamperctlError(f"--write-scenario {path}: expected a .yaml path (its stem names the scenario)")
    values = point_values(sweep, point_id)
    path.parent.mkdir(parents=True, exist_ok=True)
    road = sw.road_of(sweep.road, values)
    rid = (
        f"iso_{road['class']}_{road['speed_kmh']:.0f}kmh_seed{road['seed']}"
        if road["type"] == "iso"
        else f"{road['type']}_{road['speed_kmh']:.0f}kmh"
    )
    # keys at their default (None: e.g. one track) are left out, as a scenario file would
    road = {k: v for k, v in dict(road, id=rid).items() if k not in LOADER_KEYS and v is not None}
    cases = []
    for r in sweep.runs:
        text = sw.plant_json(root(), r.params, values)
        pf = path.parent / f"{path.stem}__{_case_id(r.run)}.plant.json"
        pf.write_text(text)
        case = {"id": _case_id(r.run), "controller": r.controller, "plant_file": pf.name}
        if r.sim_args[:1] == ["--actuator"]:  # the case's actuator variant (sweep.actuator_args)
            case["actuator"] = r.sim_args[1]
        args = sw.sim_args_of(json.loads(text), values)  # [--sensor-noise, "a,b", --sensor-bias, "c,d"]
        for opt, val in zip(args[::2], args[1::2]):
            case[opt.removeprefix("--").replace("-", "_")] = [float(x) for x in val.split(",")]
        if r.preview is not None:  # the case's preview sensor, its noise the point's
            noise = values.get("preview_noise_m")
            case["preview"] = dict(r.preview, **({"noise_m": float(noise)} if noise is not None else {}))
            if r.preview_s is not None:
                case["preview_s"] = r.preview_s
        cases.append(case)
    doc = {
        "scenario": path.stem,
        "description": f"point {point_id} of sweep {sweep.name} ({_rel(sweep.path)}): "
        + ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in values.items()),
        "plant": sweep.runs[0].plant,
        "rate_hz": sweep.rate_hz,
        "substeps": sweep.substeps,
        "mode": "lockstep",
        "roads": [road],
        "cases": cases,
    }
    head = (
        f"# Written by `damperctl sweep {_rel(sweep.path)} --point {point_id} --write-scenario {_rel(path)}`:\n"
        f"# point {point_id} of the sweep as a scenario (the plant files beside it are its cars).\n"
        f"# Rerun over LCM with logs: damperctl run {_rel(path)} --out DIR\n"
    )
    path.write_text(head + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=200))
    return path


def point_rerun(sweep, point_id: int, out: Path) -> dict:
    """Write the point's scenario under OUT/points/ and return the commands that rerun it."""
    scn = write_point_scenario(sweep, point_id, Path(out) / "points" / f"{sweep.name}_p{point_id:06d}.yaml")
    lcm_out = Path(out) / "points"
    from .scenario import load_scenario

    s = load_scenario(scn)
    logs = [f"{_rel(lcm_out / s.name / (s.roads[0]['id'] + '__' + c['id'] + '.lcmlog'))}" for c in s.cases]
    return {
        "scenario_file": _rel(scn),
        "rerun": f"damperctl run {shlex.quote(_rel(scn))} --out {shlex.quote(_rel(lcm_out))}",
        "logs": logs,
        "report": "damperctl report " + " ".join(shlex.quote(x) for x in logs),
    }
