"""An out-of-tree controller's run (``damperctl try --controller DIR``, sil/external.py): the
passive car and the controller through firmware and simulator over LCM, and the verdict with the
firmware supervisor's final state."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..config.root import root
from .external import _BUILT, MANIFEST, STATES, Controller, ControllerError, fault_text


def template_scenario(plant: str) -> Path:
    """The shipped scenario that runs this plant (its roads, rate and simulator settings)."""
    import yaml

    found = []
    for f in sorted((root() / "scenarios").glob("*.yaml")):
        s = yaml.safe_load(f.read_text())
        plants = {s.get("plant")} | {c.get("plant") for c in s.get("cases", []) if isinstance(c, dict)}
        if plant in plants:
            iso = any(r.get("type") == "iso" for r in s.get("roads", []) if isinstance(r, dict))
            found.append((not iso, f.name, f))  # one with ISO roads first (not the Belgian block alone)
    if found:
        return min(found)[2]
    raise ControllerError(f"no scenario of scenarios/ runs plant {plant}")


def write_scenario(c: Controller, folder: Path, roads: list[str] | None = None, template: Path | None = None) -> Path:
    """folder/<name>_oot.yaml: the template scenario's roads (or ``roads`` of them), cases passive
    and the controller on its plant."""
    import yaml

    template = template or template_scenario(c.plant)
    t = yaml.safe_load(template.read_text())
    all_roads = t["roads"]
    if roads:
        known = [r["id"] for r in all_roads]
        bad = [r for r in roads if r not in known]
        if bad:
            raise ControllerError(f"{template}: roads: no road {bad[0]!r} (known: {', '.join(known)})")
        all_roads = [r for r in all_roads if r["id"] in roads]
    name = f"{c.name}_oot"
    # the template's passive car (the MR scenario's passive case is the passive car, not the MR
    # damper at 0 V), else passive on the controller's plant
    passive = next(
        (dict(k) for k in t.get("cases", []) if isinstance(k, dict) and k.get("controller") == "passive"),
        {"id": "passive", "controller": "passive"},
    )
    passive = {"id": "passive", "controller": "passive", "plant": passive.get("plant") or t.get("plant") or c.plant}
    s = {k: t[k] for k in ("description", "plant", "rate_hz", "substeps", "mode", "truth_decimation") if k in t}
    s = {
        "scenario": name,
        **s,
        "description": f"out-of-tree controller {c.name} ({c.folder}) vs passive",
        "roads": all_roads,
        "cases": [
            passive,
            {"id": c.name, "controller": c.name, "plant": c.plant, "controller_dir": str(c.folder)},
        ],
    }
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / f"{name}.yaml"
    p.write_text(yaml.safe_dump(s, sort_keys=False))
    return p


METRICS = ("body_acc_wk_rms", "susp_travel_rms", "tyre_load_rms_ratio")


def supervisor_reason(where: str, name: str, trips: int, fault_reason: int, state) -> str:
    """The verdict's reason for a run in which the firmware supervisor tripped (``damperctl try``
    and ``damperctl suite --controller``): where, how often, the fault bits named, the state at
    the end (fw_state_t number or name)."""
    st = STATES.get(state, state) if isinstance(state, int) else state
    return (
        f"{where}: the firmware supervisor tripped {trips} times on {name}: fault {fault_text(fault_reason)}"
        f" (state at the end {st})"
    )


def _last_status(log: Path) -> dict:
    from . import lcmio

    st = lcmio.read_log(log)["CONTROLLER_STATUS"]
    if not st:
        return {}
    m = st[-1]
    return {k: getattr(m, k) for k in ("state", "fault_reason", "faults", "steps", "step_time_max_ns")}


def run(
    c: Controller, folder: Path, roads: list[str] | None = None, template: Path | None = None, progress: bool = True
) -> dict[str, Any]:
    """The controller and the passive car through firmware and simulator over LCM; the verdict.

    Returns {"verdict": "PASS"|"FAIL", "reasons": [...], "roads": [{road, ratios, supervisor}],
    "scenario": path, "out": folder}. PASS: every run finished, the firmware's supervisor never
    tripped on the controller's runs, and the metrics are finite."""
    from .runner import run_scenario

    scen = write_scenario(c, folder, roads, template)
    if c.binary is not None:  # built already (damperctl try): the runner uses this build
        st = (c.source.stat().st_mtime_ns, (c.folder / MANIFEST).stat().st_mtime_ns)
        _BUILT[(str(c.folder), *st)] = c.binary
    res = run_scenario(scen, out_root=folder, progress=progress, tolerant=True)
    outdir = folder / scen.stem
    reasons, rows = [], []
    for f in res.get("failed", []):
        reasons.append(f"{f['road']} / {f['case']}: run failed: {f['reason']}")
    by = {(r["road"], r["case"]): r for r in res.get("runs", [])}
    for rd in sorted({r["road"] for r in res.get("runs", [])} | {f["road"] for f in res.get("failed", [])}):
        row: dict[str, Any] = {"road": rd}
        mine, ref = by.get((rd, c.name)), by.get((rd, "passive"))
        logs = sorted(outdir.glob(f"{rd}__{c.name}*.lcmlog"))
        sup = _last_status(logs[0]) if logs else {}
        row["supervisor"] = {
            **sup,
            "state": STATES.get(sup.get("state"), sup.get("state")),
            "faults_text": fault_text(int(sup.get("fault_reason", 0) or 0)),
        }
        if sup.get("faults"):
            reasons.append(
                supervisor_reason(rd, c.name, sup["faults"], int(sup.get("fault_reason", 0) or 0), sup.get("state"))
            )
        if mine and ref:
            ratios = {}
            for m in METRICS:
                a, b = mine["metrics"].get(m), ref["metrics"].get(m)
                if isinstance(a, list):
                    a, b = max(a), max(b)
                ratios[m] = (a / b) if (a is not None and b) else None
            row["ratio_to_passive"] = ratios
            row["metrics"] = {m: mine["metrics"].get(m) for m in METRICS}
        rows.append(row)
    verdict = "FAIL" if reasons else "PASS"
    out = {
        "controller": c.name,
        "plant": c.plant,
        "verdict": verdict,
        "reasons": reasons,
        "roads": rows,
        "bench": c.bench,
        "scenario": str(scen),
        "out": str(outdir),
    }
    (folder / "verdict.json").write_text(json.dumps(out, indent=1, default=str))
    return out


def table(v: dict) -> str:
    lines = [f"{'road':<16} " + " ".join(f"{m:>20}" for m in METRICS) + "   supervisor"]
    for r in v["roads"]:
        rat = r.get("ratio_to_passive", {})
        cells = " ".join(f"{rat[m]:>20.3f}" if rat.get(m) is not None else f"{'-':>20}" for m in METRICS)
        s = r["supervisor"]
        lines.append(
            f"{r['road']:<16} {cells}   {s.get('state')}, trips {s.get('faults', '?')}, {s.get('faults_text')}"
        )
    lines.append(f"(ratios to passive; worst corner on cars with several) -> {v['verdict']}")
    lines += [f"  {x}" for x in v["reasons"]]
    return "\n".join(lines)
