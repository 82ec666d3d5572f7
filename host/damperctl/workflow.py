"""`damperctl try DESIGN`: a design end to end, in one command.

1. synthesize the design (``synthesis.design.run_design``; errors name file, key and value);
2. regenerate the gain headers and the firmware's design table (``damperctl gains`` over every
   design of ``designs/`` plus this one) and rebuild firmware and simulator (``cmake --build``),
   one progress line per step, the tools' output in ``build/try-*.log``;
3. write a scenario into a new run folder ``out/try/<design>/<run id>/``: the ISO and robustness
   roads of the shipped scenario of the same kind of car, passive vs the design, both on the
   design's own car (its parameter file with its ``parameters:``; plant file ``plants/``);
4. run it through firmware and simulator over LCM (``sil.runner.run_scenario``);
5. judge every headline figure against the limits: the shipped scenario's ``limits:`` for those
   roads, replaced or extended by the design's own ``limits:``; print the verdict table.

Separate runs never share a folder; ``out/try/<design>/latest`` names the last one.
"""

from __future__ import annotations

import datetime
import json
import os
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .config.errors import ConfigError, DamperctlError
from .config.root import root

if TYPE_CHECKING:  # pragma: no cover
    from .models.actuators import ActuatorDynamics
    from .synthesis.design import Design

# the shipped scenario of each kind of car: its roads and limits are the defaults of `try`
TEMPLATES = {
    "quarter_car": "quarter_hinf",
    "quarter_car_passenger": "quarter_passenger_hinf",
    "half_car": "half_hinf",
    "half_car_passenger": "half_passenger_hinf",
    "full_car": "full_car_hinf",
}
# the programs `try` runs (the build shows their relinking)
MAIN_TARGETS = ("damperctl-fw", "damperctl-sim", "damperctl-sil-inproc")
# figures that need more than the two runs of `try` (the family report's SIL vs model check)
NOT_IN_TRY = ("frf_check_db",)


@dataclass
class Verdict:
    """The outcome of ``damperctl try``.

    Attributes
    ----------
    design : str
        The design's name.
    passed : bool
        Every judged figure holds and no run failed.
    rows : list of dict
        One per judged figure: road, case, metric, value (ratio to passive, or SI when absolute),
        op, limit, ok, source.
    folder : pathlib.Path
        The run folder (scenario file, plant file, logs, metrics.json, summary.json).
    problems : list of str
        Failed runs, figures that could not be computed.
    """

    design: str
    passed: bool
    rows: list[dict[str, Any]] = field(default_factory=list)
    folder: Path = Path(".")
    problems: list[str] = field(default_factory=list)

    def text(self) -> str:
        """The verdict as the terminal shows it."""
        from .config.tables import text_table

        head = ["road", "case", "figure", "value", "limit", "verdict"]
        rows = [
            [
                r["road"],
                r["case"],
                r["label"],
                "-" if r["value"] is None else f"{r['value']:.5g}" + ("" if r["ratio"] else f" {r['unit']}"),
                f"{r['op']} {r['limit']:.4g}" if isinstance(r["limit"], (int, float)) else str(r["limit"]),
                "PASS" if r["ok"] else "FAIL",
            ]
            for r in self.rows
        ]
        lines = [
            f"== {self.design}: values are ratios to passive on the same car and road unless a unit is shown ==",
            text_table(head, rows, left=3),
        ]
        lines += [f"PROBLEM: {p}" for p in self.problems]
        n_ok = sum(1 for r in self.rows if r["ok"])
        lines.append(
            f"{'PASS' if self.passed else 'FAIL'}: {self.design}: {n_ok} of {len(self.rows)} figures "
            f"hold, {len(self.problems)} problems -> {self.folder}"
        )
        return "\n".join(lines)


def _say(msg: str, progress: bool = True) -> None:
    if progress:
        print(msg, file=sys.stderr, flush=True)


def _rel(p: Path) -> str:
    p = Path(p).resolve()
    return str(p.relative_to(root())) if p.is_relative_to(root()) else str(p)


def regenerate_and_build(design_path: Path, progress: bool = True) -> None:
    """Gain headers + design table for every design (and this one), then ``cmake --build``."""
    build = root() / "build"
    build.mkdir(parents=True, exist_ok=True)
    designs = sorted((root() / "designs").glob("*.yaml"))
    if design_path.resolve() not in [d.resolve() for d in designs]:
        designs.append(design_path)
    log = build / "try-gains.log"
    _say(f"[gains]   damperctl gains: {len(designs)} designs -> firmware/gen/ (log: {_rel(log)})", progress)
    t0 = time.monotonic()
    with open(log, "w") as f:
        p = subprocess.run(
            [sys.executable, "-m", "damperctl", "--root", str(root()), "gains", *map(str, designs)],
            stdout=f,
            stderr=subprocess.STDOUT,
        )
    if p.returncode != 0:
        raise DamperctlError(f"damperctl gains failed (exit {p.returncode}):\n{log.read_text()[-2000:]}")
    wrote = [ln for ln in log.read_text().splitlines() if ln.startswith("gains: wrote")]
    _say(f"[gains]   {len(wrote)} files written in {time.monotonic() - t0:.0f} s", progress)
    cmake_dir = build / "cmake"
    if not (cmake_dir / "CMakeCache.txt").exists():
        raise DamperctlError(
            f"{_rel(cmake_dir)} is not configured: run `make build` once (it installs and "
            "configures what the build needs), then `damperctl try` again"
        )
    blog = build / "try-build.log"
    _say(f"[build]   cmake --build {_rel(cmake_dir)} (log: {_rel(blog)})", progress)
    t0 = time.monotonic()
    jobs = str(min(2, os.cpu_count() or 1))
    shown = 0
    with open(blog, "w") as f:
        proc = subprocess.Popen(
            ["cmake", "--build", str(cmake_dir), "-j", jobs],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        assert proc.stdout is not None
        for line in proc.stdout:
            f.write(line)
            m = re.match(r"\[\s*(\d+)%\]\s+(.*)", line)
            if m and progress:
                what = m.group(2).strip()
                # what a design change rebuilds: the design table and the programs that link it
                if "fw_designs.c" in what or (what.startswith("Linking") and any(t in what for t in MAIN_TARGETS)):
                    shown += 1
                    print(f"[build]   {what}", file=sys.stderr, flush=True)
        rc = proc.wait()
    if rc != 0:
        tail = "".join(ln for ln in blog.read_text().splitlines(True) if "error" in ln.lower())[-2000:]
        raise DamperctlError(f"the build failed (exit {rc}); {_rel(blog)}:\n{tail}")
    _say(f"[build]   done in {time.monotonic() - t0:.0f} s" + ("" if shown else " (all up to date)"), progress)


def _template(d: Design) -> Path:
    plant: Any = d.plant
    kind = plant.params.plant
    name = TEMPLATES.get(kind)
    if name is None:
        raise DamperctlError(
            f"{d.path}: damperctl try runs vehicle designs (plant kinds: {', '.join(TEMPLATES)}); "
            f"this one is a {kind}: run its scenario with `damperctl run`"
        )
    return root() / "scenarios" / f"{name}.yaml"


def merged_limits(d: Design, template: Path, road_ids: list[str], template_case: str) -> list[dict[str, Any]]:
    """The limits of ``try``: the shipped scenario's for the chosen roads (its own controlled
    case renamed to the design), then the design's ``limits:`` replacing entries of the same road,
    metric, index and ref, or adding new ones."""
    import yaml

    from .config.files import load_yaml
    from .reports.acceptance import load_limits

    load_limits(template)  # checked
    load_limits(d.path)
    base = [dict(e) for e in (load_yaml(template).get("limits") or [])]
    out = []
    for e in base:
        if e.get("road") not in road_ids or e.get("metric") in NOT_IN_TRY:
            continue
        if e.get("cases"):
            # the template's controlled case becomes the design; its other controlled cases (e.g. the
            # realistic-actuator ones) are not in a try run: the limit stays for the cases that are
            cases = [d.name if c == template_case else c for c in e["cases"]]
            e["cases"] = [c for c in cases if c in ("*", d.name, "passive")]
            if not e["cases"]:
                continue
        out.append(e)
    own = [dict(e) for e in (load_yaml(d.path).get("limits") or [])]
    for e in own:
        if e.get("road") not in road_ids:
            raise ConfigError(
                d.path,
                "limits",
                e,
                f"road '{e.get('road')}' is not run by damperctl try (roads: {', '.join(road_ids)})",
            )

        def same(x: dict) -> bool:
            return all(x.get(k) == e.get(k) for k in ("road", "metric", "index")) and x.get("ref", "passive") == e.get(
                "ref", "passive"
            )

        out = [x for x in out if not same(x)] + [{**e, "source": e.get("source", f"{d.path.name}")}]
    yaml.safe_dump(out)  # plain data
    return out


def write_try_scenario(d: Design, folder: Path, roads: list[str] | None = None) -> Path:
    """The scenario of ``try`` in ``folder`` (returns its path): passive vs the design on the
    design's own car, the ISO and robustness roads of the shipped scenario of its kind."""
    import yaml

    from .codegen.gains import input_hash, plant_file
    from .config.files import load_yaml

    template = _template(d)
    t = load_yaml(template)
    ctrl = [c for c in t["cases"] if c.get("controller") != "passive"]
    template_case = ctrl[0]["id"] if ctrl else "hinf"
    chosen = [r for r in t["roads"] if r.get("type") in ("iso", "flat")]
    if roads:
        unknown = [r for r in roads if r not in {x["id"] for x in chosen}]
        if unknown:
            raise DamperctlError(
                f"--roads {','.join(roads)}: {unknown[0]} is not an ISO or robustness road of "
                f"{_rel(template)} (has: {', '.join(x['id'] for x in chosen)})"
            )
        chosen = [r for r in chosen if r["id"] in roads]
    plants = folder / "plants"
    plants.mkdir(parents=True, exist_ok=True)
    pf = plants / f"{d.name}_car.json"
    pf.write_text(plant_file(d.plant, input_hash(d.inputs)))
    ids = [r["id"] for r in chosen]
    # a design made for an actuator variant runs on it (the simulator's model of that variant)
    act: ActuatorDynamics | None = d.actuator  # type: ignore[assignment]  # Design.actuator: object
    actuator = {"actuator": act.name} if act is not None and not act.is_ideal else {}
    scn = {
        "scenario": d.name,
        "description": f"damperctl try {_rel(d.path)}: passive vs {d.name} on the design's car",
        "plant": t["plant"],
        "rate_hz": 1.0 / d.dt,
        "substeps": t.get("substeps", 10),
        "mode": "lockstep",
        "roads": chosen,
        "cases": [
            # beside the scenario file (config paths are relative: the scenario's folder or the project)
            {"id": "passive", "controller": "passive", "plant_file": pf.relative_to(folder).as_posix()},
            {"id": d.name, "controller": d.name, "plant_file": pf.relative_to(folder).as_posix(), **actuator},
        ],
        "limits": merged_limits(d, template, ids, template_case),
    }
    path = folder / f"{d.name}.yaml"
    path.write_text(
        f"# written by damperctl try from {_rel(d.path)} and {_rel(template)}\n"
        + yaml.safe_dump(scn, sort_keys=False, width=120)
    )
    return path


def _notes(d: Design, progress: bool) -> None:
    if d.clipped and "plant" in d.clipped:
        _say(
            f"note: {_rel(d.path)}: `clipped:` also builds {d.name}_clipped, this controller on the MR-damper car "
            f"{d.clipped['plant']} (not your car); delete the `clipped:` block if you do not want it",
            progress,
        )


def _unit(metric: str) -> str:
    """The unit of a limited figure: the metric table's (models.metric_table, the one definition),
    or an extra figure's (reports.acceptance.EXTRA_FIGURES: log size, FRF check); '' if neither."""
    from .models import metric_table as T
    from .reports.acceptance import EXTRA_FIGURES

    extra = {f.metric: f.unit for f in EXTRA_FIGURES}
    if metric in extra:
        return extra[metric]
    try:
        return T.unit_of(metric)
    except KeyError:
        return ""


def verdict_of(d: Design, folder: Path, res: dict[str, Any]) -> Verdict:
    """Every limit of the `try` scenario judged on its runs: the worst entry of a per-wheel or
    per-seat metric, as a ratio to the reference case of the same road unless the limit is absolute
    (``ref: null``; signed final means by magnitude)."""
    from .reports.acceptance import Figure, holds, scenario_limits
    from .reports.summary import _value

    scn_file = folder / f"{d.name}.yaml"
    by = {(r["road"], r["case"]): r for r in res["runs"]}
    problems = [f"{f.get('road')}__{f.get('case')} failed: {f.get('reason')}" for f in res.get("failed", [])]
    rows: list[dict[str, Any]] = []
    for lim in scenario_limits(d.name, scn_file):
        cases = [
            c for c in ("passive", d.name) if "*" in lim.cases or c in lim.cases or (not lim.cases and c != lim.ref)
        ]
        for case in cases:
            run = by.get((lim.road, case))
            if run is None:
                problems.append(f"{lim.road}__{case}: no run, so no {lim.metric}")
                continue
            metrics = dict(run["metrics"])
            log = folder / d.name / run["log"]
            if log.exists():
                metrics["log_mb"] = log.stat().st_size / 1e6
            ref = by.get((lim.road, lim.ref)) if lim.ref else None
            fig = Figure(
                lim.metric,
                lim.metric,
                _unit(lim.metric),
                index=lim.index,
                ref=lim.ref,
                absolute=lim.metric.endswith("_final"),
            )
            v, is_ratio = _value(metrics, fig, None if ref is None or ref is run else ref["metrics"])
            limit: Any = lim.value
            if isinstance(limit, str):  # "case:<id>": that case's ratio
                other = by.get((lim.road, limit[5:]))
                limit = None if other is None or ref is None else _value(other["metrics"], fig, ref["metrics"])[0]
            ok = v is not None and limit is not None and bool(holds(v, lim.op, float(limit)))
            if v is None:
                problems.append(f"{lim.road}__{case}: {lim.metric} could not be computed")
            rows.append(
                {
                    "road": lim.road,
                    "case": case,
                    "metric": lim.metric,
                    "label": lim.metric,
                    "value": v,
                    "ratio": is_ratio,
                    "unit": "" if is_ratio else fig.unit,
                    "op": lim.op,
                    "limit": limit,
                    "ok": ok,
                    "source": lim.source,
                }
            )
    if not rows and not problems:
        problems.append("no figure has a limit: add `limits:` to the design file")
    passed = bool(rows) and all(r["ok"] for r in rows) and not problems
    return Verdict(d.name, passed, rows, folder, problems)


def try_design(
    path: Path, out: Path | None = None, build: bool = True, progress: bool = True, roads: list[str] | None = None
) -> Verdict:
    """`damperctl try`: see the module doc. Returns the Verdict (also written to
    <folder>/verdict.json)."""
    from .sil import lcmio
    from .sil.runner import run_scenario, write_json_atomic
    from .synthesis.design import run_design

    path = Path(path)
    if not path.is_file():
        raise DamperctlError(f"{path}: no such design file")
    lcmio.check_multicast_route()  # before minutes of work
    t_all = time.monotonic()
    _say(f"[design]  {_rel(path)}: synthesizing", progress)
    d = run_design(path)
    _say(f"[design]  {d.summary()}", progress)
    _notes(d, progress)
    _template(d)
    if build:
        regenerate_and_build(path, progress)
    run_id = datetime.datetime.now().strftime("%Y%m%dT%H%M%S") + f"-{os.getpid()}"
    folder = Path(out) if out else root() / "out" / "try" / d.name / run_id
    folder.mkdir(parents=True, exist_ok=True)
    scn = write_try_scenario(d, folder, roads)
    _say(f"[run]     {_rel(scn)}: passive vs {d.name} through firmware and simulator over LCM", progress)
    res = run_scenario(scn, out_root=folder, progress=progress, tolerant=True, extra={"run_id": run_id})
    v = verdict_of(d, folder, res)
    write_json_atomic(
        folder / "verdict.json",
        {
            "design": v.design,
            "pass": v.passed,
            "rows": v.rows,
            "problems": v.problems,
            "run_id": run_id,
            "wall_s": round(time.monotonic() - t_all, 1),
        },
    )
    if out is None:
        latest = folder.parent / "latest"
        if latest.is_symlink() or not latest.exists():
            latest.unlink(missing_ok=True)
            latest.symlink_to(folder.name)
    return v


def reexec_in_netns(argv: list[str]) -> None:
    """As root outside a network namespace without the multicast route: run this command again
    inside scripts/netns-run (a private namespace whose loopback carries LCM), as `make run` does."""
    from .sil import lcmio

    try:
        lcmio.check_multicast_route()
        return
    except DamperctlError:
        pass
    netns = root() / "scripts" / "netns-run"
    if os.geteuid() == 0 and not os.environ.get("DAMPERCTL_IN_NETNS") and netns.exists():
        sys.stdout.flush()
        sys.stderr.flush()
        os.execv(str(netns), [str(netns), sys.executable, "-m", "damperctl", *argv])


def verdict_json(v: Verdict) -> str:
    return json.dumps({"design": v.design, "pass": v.passed, "rows": v.rows, "problems": v.problems}, indent=1)
