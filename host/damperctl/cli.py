"""damperctl command line: design, synthesis and code generation, SIL runs, logs and reports.

Argument parsing only: each command calls functions of the subpackages (config, models, synthesis,
codegen, sil, logs, reports). Paths not given default to folders of the project root
(config.root: --root, else $DAMPERCTL_ROOT, else the working directory or its nearest parent
holding scenarios/ and params/)."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from . import __version__
from .config.clihelp import HelpFormatter
from .config.errors import DamperctlError
from .config.root import root, set_root


def _path(given, *default):
    """An option's path: as given, else root() / default."""
    return Path(given) if given else root().joinpath(*default)


def version() -> str:
    try:
        from importlib.metadata import PackageNotFoundError, version as dist_version

        return dist_version("damperctl")
    except PackageNotFoundError:
        return __version__


def cmd_gains(args):
    """Bring firmware/gen/ and sim/plants/ up to date (codegen/generate.py), or --check them."""
    from .codegen import generate

    fw = _path(args.firmware_out, "firmware", "gen")
    if args.check:
        res = generate.check(args.designs, fw)
        if args.json:
            Path(args.json).parent.mkdir(parents=True, exist_ok=True)
            Path(args.json).write_text(json.dumps(res, indent=1) + "\n")
        bad = {n: r for n, r in res["designs"].items() if not r["ok"]}
        for n, r in bad.items():
            print(f"damperctl gains --check: {n}: {generate._why(r)}", file=sys.stderr)
        same = sum(1 for r in res["designs"].values() if r["identical"])
        print(
            f"gains --check: {len(res['designs'])} firmware designs, {same} byte-identical, "
            f"{len(res['designs']) - same - len(bad)} within {res['tolerance_db']} dB and the same order, "
            f"{len(bad)} not",
            file=sys.stderr,
        )
        return 1 if bad else 0
    generate.generate(args.designs, fw, _path(args.plants_out, "sim", "plants"), regenerate=args.regenerate)


def cmd_design(args):
    from .synthesis.analysis import linear_metrics, ratios
    from .synthesis.design import run_design

    d = run_design(args.file)
    print(d.summary())
    if d.plant.model.Bg is not None:
        # the ISO road metrics below are for vehicles; the building is driven by ground motion
        print(
            f"building plant (ground-motion input): continuous closed loop stable (max real part "
            f"{d.continuous_cl_max_real:.4g} 1/s); ISO road metrics do not apply: its response is measured "
            "by `damperctl run scenarios/building_el_centro.yaml`"
        )
        return
    V = args.speed_kmh / 3.6
    p = linear_metrics(d.plant, None, [], args.iso_class, V)
    a = linear_metrics(d.plant, d.Kd, d.measurements, args.iso_class, V, dt=d.dt, actuator=d.actuator)
    r = ratios(a, p)
    print(
        f"linear model (sampled loop at {1 / d.dt:g} Hz), ISO class {args.iso_class} at {args.speed_kmh:g} km/h: "
        "closed loop, passive, ratio"
    )
    from .config.tables import text_table

    print(text_table(["metric", "closed loop", "passive", "ratio"], [[k, a[k], p[k], r.get(k)] for k in a]))


def cmd_run(args):
    """Every scenario, tolerant: a failed case (after its retry) or scenario is recorded and the
    others go on; a summary and exit 1 at the end when anything failed (sil/runner.py)."""
    from .sil.runner import DEFAULT_SCENARIOS, run_scenario, table

    files = list(args.scenarios) + (DEFAULT_SCENARIOS if args.default else [])
    if not files:
        raise DamperctlError("no scenario given: damperctl run SCENARIO.yaml... or --default")
    # one folder per run (out/runs/<run id>/), never overwritten by another run; `make run`
    # (--default) then points out/latest at it and out/<scenario> at latest/<scenario>, so the
    # paths of the last make run stay valid. With --out the results go straight into that folder.
    base = _path(args.out, "out")
    from .config.errors import ConfigError
    from .sil import lcmio

    lcmio.check_multicast_route()  # the machine, not a case: stop at once (exit 2), nothing to retry
    failures = []  # (what, reason): the run goes on, exit 1 at the end (2: a bad file)
    retries = []  # (what, reason of the first attempt) of cases that passed on the retry
    bad_files = []

    def step(what, fn):
        try:
            return fn()
        except DamperctlError as e:
            msg = str(e) if str(e).startswith(what) else f"{what}: {e}"
            print(f"damperctl: error: {msg}", file=sys.stderr, flush=True)
            failures.append((what, str(e)))
            if isinstance(e, ConfigError):
                bad_files.append(what)
            return None

    # run.json: what this run is (the report shows only its scenarios: reports.summary)
    import datetime
    from .sil.runinfo import source_rev
    from .sil.scenario import load_scenario
    from .sil import runfolders

    run_id = datetime.datetime.now().strftime("%Y%m%dT%H%M%S") + f"-{os.getpid()}"
    paths = [root() / f if not Path(f).is_absolute() else Path(f) for f in files]
    names = [step(str(p), lambda: load_scenario(p).name) or Path(p).stem for p in paths]
    out = base if args.out else base / "runs" / run_id
    out.mkdir(parents=True, exist_ok=True)
    if args.resume and not args.out:
        runfolders.seed_from_previous(base, out, names)  # unchanged cases are kept, not run again
    (out / "run.json").write_text(
        json.dumps(
            {
                "run_id": run_id,
                "commit": source_rev() or None,
                "started": datetime.datetime.now().isoformat(timespec="seconds"),
                "scenarios": names,
                "default": bool(args.default),
            },
            indent=1,
        )
        + "\n"
    )
    print(f"[run] {out}", file=sys.stderr, flush=True)
    for path in paths:
        if any(what == str(path) for what, _ in failures):
            continue  # its file did not load (named above)
        res = step(
            str(path),
            lambda: run_scenario(path, out_root=out, extra={"run_id": run_id}, tolerant=True, resume=args.resume),
        )
        if res is None:
            continue
        failures += [(f"{res['scenario']}: {x['road']}__{x['case']}", x["reason"]) for x in res.get("failed", [])]
        retries += [(f"{res['scenario']}: {x['road']}__{x['case']}", x["reason"]) for x in res.get("retried", [])]
        scn_bound = load_scenario(path).semiactive_bound
        if scn_bound and not res.get("failed"):
            from .reports.semiactive import semiactive_bound

            step(f"{res['scenario']}: semi-active bound", lambda: semiactive_bound(out / res["scenario"], scn_bound))
        if not args.no_plots and not res.get("failed"):
            from .reports.plots import result_plots

            step(f"{res['scenario']}: plots", lambda: result_plots(path, out, res))
        if not args.default:  # make run ends with the headline table of run-report instead
            print(table(res))
            print(f"-> {out / res['scenario'] / 'metrics.json'}")
    if args.default and not args.out:
        runfolders.point_latest(base, out, names)  # out/latest, out/<scenario>, out/run.json
    if not args.default and not args.out:
        print(f"-> this run's folder: {out} (report: damperctl run-report --out {out})")
    out = base  # what follows is not per run: out/mr_characterization, robustness, family
    if args.default:
        from .reports.semiactive import building_case_plots, mr_characterization

        mr = step("MR characterisation", lambda: mr_characterization(out / "mr_characterization"))
        if mr:
            print(
                "[run] MR damper, 2.5 Hz 1.5 cm: peak force "
                + ", ".join(f"{v} V {s['force_peak_n']:.0f} N" for v, s in mr.items()),
                file=sys.stderr,
            )
        if (out / "building_el_centro" / "metrics.json").exists():
            step("building plots", lambda: building_case_plots(out / "building_el_centro"))
        from .synthesis.robustness import VEHICLE_DESIGNS, write_robustness

        for name in VEHICLE_DESIGNS:  # before the family report, which tabulates them
            r = step(
                f"robustness {name}",
                lambda n=name: write_robustness(root() / "designs" / f"{n}.yaml", out / "robustness"),
            )
            if r:
                print(r["verdict_line"])
        from .reports.family import family_report

        print("[run] family report (frequency responses, comfort table, SIL check)", file=sys.stderr, flush=True)
        step("family report", lambda: family_report(out / "family"))
    if retries:
        print(f"damperctl run: {len(retries)} cases passed only on their retry:", file=sys.stderr)
        for what, why in retries:
            print(f"  {what}: first attempt: {why}", file=sys.stderr)
    if failures:
        print(f"damperctl run: {len(failures)} FAILED (the other results are in {out}):", file=sys.stderr)
        for what, why in failures:
            print(f"  {why if why.startswith(what) else what + ': ' + why}", file=sys.stderr)
        sys.exit(2 if bad_files else 1)


def cmd_try(args):
    """A design end to end: synthesize, rebuild, run passive vs the design over LCM, verdict."""
    from .workflow import reexec_in_netns, try_design, verdict_json

    if not args.no_netns:
        reexec_in_netns(args.argv)
    roads = [r for r in args.roads.split(",") if r] if args.roads else None
    if args.controller:
        return try_controller(args, roads)
    if not args.file:
        raise DamperctlError("damperctl try: name a design file, or an out-of-tree controller with --controller DIR")
    v = try_design(Path(args.file), out=Path(args.out) if args.out else None, build=not args.no_build, roads=roads)
    print(verdict_json(v) if args.json else v.text())
    if not v.passed:
        sys.exit(1)


def try_controller(args, roads):
    """damperctl try --controller DIR: an out-of-tree C controller through the firmware-in-the-loop
    path (sil/external.py, docs/CONTROLLERS.md)."""
    from .sil import external, external_run

    c = external.load(args.controller)
    folder = Path(args.out) if args.out else root() / "out" / "controllers" / c.name
    try:
        external.build(c, folder / "build")
    except external.ControllerError as e:
        v = {"controller": c.name, "verdict": "FAIL", "reasons": [f"not built: {e}"], "roads": []}
        print(json.dumps(v, indent=1) if args.json else f"damperctl try: {c.name}: FAIL (not built)\n  {e}")
        return 1
    v = external_run.run(c, folder, roads=roads, template=Path(args.file) if args.file else None)
    print(json.dumps(v, indent=1, default=str) if args.json else external_run.table(v))
    return 0 if v["verdict"] == "PASS" else 1


def cmd_robustness(args):
    """out/robustness/<design>.json (+ _box.csv): static stiffness, payload, bias, time constant,
    disk margins, parameter box (synthesis.robustness)."""
    from .synthesis.robustness import VEHICLE_DESIGNS, write_robustness

    files = list(args.designs) or [root() / "designs" / f"{n}.yaml" for n in VEHICLE_DESIGNS]
    out = _path(args.out, "out", "robustness")
    for f in files:
        r = write_robustness(f, out, n_random=args.points, seed=args.seed)
        print(r["verdict_line"])


def cmd_sa_bound(args):
    from .reports.semiactive import semiactive_bound
    from .sil.scenario import load_scenario

    scn = load_scenario(args.scenario)
    if scn.semiactive_bound is None:
        raise DamperctlError(f"{args.scenario}: no `semiactive_bound:` section (see scenarios/quarter_mr.yaml)")
    folder = Path(args.out) if args.out else root() / "out" / scn.name
    if not (folder / "metrics.json").exists():
        raise DamperctlError(f"{folder / 'metrics.json'} missing: run `damperctl run {args.scenario}` first")
    e = semiactive_bound(folder, scn.semiactive_bound, maxiter=args.maxiter)
    b = e["bound"]
    print(
        f"semi-active bound on {e['road']}: W_k {b['body_acc_wk_rms_ratio']:.3f}, travel "
        f"{b['susp_travel_rms_ratio']:.3f}, tyre load {b['tyre_load_rms_ratio_ratio']:.3f} x passive "
        f"({b['iterations']} iterations, {b['message']})"
    )
    for case, c in e["cases"].items():
        print(f"  {case:<12} W_k {c['body_acc_wk_rms_ratio']:.3f} x passive = {c['pct_of_bound']:5.1f} % of the bound")
    print(f"-> {folder / 'semiactive_bound.json'}, {folder / 'metrics.json'} (semiactive_bound)")
    return 0


def cmd_bound(args):
    """out/bounds/<model>.json: the full-information LQ comfort bound without and with preview."""
    from .synthesis.bound import write_bound

    params = Path(args.model) if args.model.endswith(".yaml") else root() / "params" / f"{args.model}.yaml"
    if not params.is_file():
        raise DamperctlError(
            f"bound: {params}: no such parameter file (give a model name of params/, e.g. quarter_car)"
        )
    res = write_bound(params, _path(args.out, "out", "bounds"), args.preview_s, args.iso_class, args.speed_kmh / 3.6)
    print(res["summary"])


def cmd_tune(args):
    import yaml
    from .synthesis.tune import TUNED_KEYS, tune

    limits = _kv(args.limit, "--limit", "METRIC=MAX_RATIO")
    d, s, r = tune(
        args.file,
        args.comfort,
        limits,
        args.iso_class,
        args.speed_kmh,
        n_random=args.random,
        n_nm=args.iterations,
        seed=args.seed,
        spread=args.spread,
        robust=not args.no_robust,
    )
    shown = set(args.comfort) | set(limits)
    print(
        f"# score {s:.4f}; ratios closed loop / passive (_lf: long-wave road): "
        + ", ".join(
            f"{k} {_round(v)}"
            for k, v in r.items()
            if k.removesuffix("_lf") in shown or k in ("stiffness", "tau_s", "alpha_bound", "unstable_corners")
        )
    )
    print(yaml.safe_dump(_round({k: d[k] for k in TUNED_KEYS if d.get(k) is not None}), sort_keys=True))


def _round(v, digits=4):
    """Tuned values to ``digits`` significant digits (nested dicts and lists)."""
    if isinstance(v, dict):
        return {k: _round(x, digits) for k, x in v.items()}
    if isinstance(v, list):
        return [_round(x, digits) for x in v]
    if isinstance(v, float):
        return float(f"{v:.{digits}g}")
    return v


def cmd_bench(args):
    from .sil.bench import run_bench, run_realtime_bench

    out = _path(args.out, "out", "bench")
    if not args.realtime_only:
        run_bench(out, seconds=args.seconds)
    if args.realtime_seconds > 0:
        run_realtime_bench(out, seconds=args.realtime_seconds)


def cmd_sweep(args):
    """Robustness sweep on Dask (sil/sweep_run.py), or one point as a scenario (--write-scenario)."""
    if args.point is not None or args.write_scenario:
        from .sil.sweep import load_sweep
        from .sil.sweep_point import write_point_scenario

        if args.point is None or not args.write_scenario:
            raise DamperctlError("--point ID and --write-scenario PATH go together")
        p = write_point_scenario(load_sweep(args.file), args.point, args.write_scenario)
        print(f"-> {p}\nrerun over LCM with logs: damperctl run {p} --out DIR")
        return
    from .sil.sweep_run import run_sweep
    from .reports.sweep_bound import bound_figures
    from .reports.sweep_plots import sweep_plots

    for k in ("workers", "max_points", "batch_points"):
        v = getattr(args, k)
        if v is not None and v < 1:
            raise DamperctlError(f"--{k.replace('_', '-')} {v}: must be >= 1")
    s, interrupted = run_sweep(
        args.file,
        workers=args.workers,
        scheduler=args.scheduler,
        out=args.out,
        max_points=args.max_points,
        resume=args.resume,
        progress=not args.no_progress,
        plots=None if args.no_plots else sweep_plots,
        batch_points=args.batch_points,
        figures=bound_figures,
    )
    print(
        f"sweep {s['sweep']}: {s['points']} of {s['points_planned']} points, {s['ok']} ok, {s['failed']} failed "
        f"({s['runs']} runs, {s['runs_failed']} failed{': ' + str(s['failures_by_status']) if s['runs_failed'] else ''}), "
        f"{s['wall_s']:.1f} s, {s['runs_per_s']:.1f} runs/s on {s['workers']} workers ({s['cluster']})"
    )
    for d, st in s["designs"].items():
        if st:
            print(
                f"  {d}: W_k ratio median {st['median']:.3f}, p90 {st['p90']:.3f}, max {st['max']:.3f}, "
                f"improved on {100 * st['fraction_improved']:.1f} % of the points"
            )
    for d in (s.get("bound") or {}).get("designs", []):
        for e in d["rows"]:
            if e["pct_of_bound"]:
                p, w = e["pct_of_bound"], e["wk_ratio"]
                cond = ", ".join(
                    f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in e["condition"].items()
                )
                print(
                    f"  {d['design']} ({cond}): W_k ratio {w['mean']:.3f} +- {w['half_width']:.3f} over {w['n']} "
                    f"seeds, {p['mean']:.0f} % of the way to the bound {e['bound']:.3f} (preview {d['preview_s']:g} s)"
                )
    if s["worst"]:
        w = s["worst"][0]
        print(f"  worst: point {w['point']} ({w['design']}) W_k ratio {w['wk_ratio']:.3f}; rerun: {w['rerun']}")
    out = Path(args.out) if args.out else root() / "out" / "sweeps" / s["sweep"]
    print(f"-> {out / 'results.parquet'}, {out / 'summary.json'}, {out / 'index.html'}")
    if interrupted:
        sys.exit(130)


def cmd_suite(args):
    """Benchmark suite on Dask (sil/suite.py) -> out/suite/<suite>/: results.parquet, scores.json,
    index.html (the leaderboard, reports/suite_page.py)."""
    from .reports.suite_scores import finish
    from .sil import suite as su

    if args.workers is not None and args.workers < 1:
        raise DamperctlError(f"--workers {args.workers}: must be >= 1")
    path = Path(args.file) if args.file else root() / "suites" / "default.yaml"
    ctl = None
    if args.controller:
        from .sil import external

        if args.estimate or args.list:
            raise DamperctlError("--controller: not with --estimate / --list (they describe the suite file alone)")
        c = external.load(args.controller)
        name = su.load_suite(path).name
        try:
            folder = Path(args.out) if args.out else root() / "out" / "suite" / f"{name}+{c.name}"
            ctl = external.build(c, folder / "build")
        except external.ControllerError as e:
            print(f"damperctl suite: {c.name}: FAIL (not built)\n  {e}")
            return 1
    if args.estimate:
        e = su.estimate(path, root() / "out" / "bench" / f"suite_cost_{path.stem}.json")
        print(
            f"suite {e['suite']} v{e['version']}: {e['runs']} runs, {e['cpu_s']:.0f} CPU s measured on a sample "
            f"-> {e['idle_wall_s_2_cores'] / 60:.1f} min on an idle 2-core machine "
            f"({e['idle_runs_per_s_2_cores']:.1f} runs/s); -> out/bench/suite_cost_{path.stem}.json"
        )
        return
    if args.list:
        s = su.load_suite(path)
        for model, road, pts, runs in su.group_summary(s):
            print(f"{model:<18} {road:<16} {pts:>5} points x {runs} runs")
        print(f"suite {s.name} v{s.version}: {su.n_runs(s)} runs, seeds {s.seeds}")
        return
    suite, rows, info, out = su.run_suite(
        path,
        workers=args.workers,
        scheduler=args.scheduler,
        out=args.out,
        progress=not args.no_progress,
        controller=ctl,
    )
    s = finish(suite, rows, info, out)
    r = s["run"]
    print(
        f"suite {s['suite']} v{s['version']}: {r['runs']} runs ({s['runs_failed']} failed) in {r['wall_s']:.1f} s, "
        f"{r['runs_per_s']:.1f} runs/s on {r['workers']} workers"
    )
    for c in s["controllers"]:
        if c["role"] != "design":
            continue
        h = c["headline"]
        txt = "  ".join(
            f"{k} {h[k]['mean']:.3f} [{h[k]['lo']:.3f}, {h[k]['hi']:.3f}]"
            for k in ("comfort", "travel", "tyre")
            if h.get(k)
        )
        sup = c.get("supervisor", {})
        trip = f"  SUPERVISOR TRIPPED on {sup['runs_tripped']} runs" if sup.get("runs_tripped") else ""
        print(f"  {c['model']:<18} {c['case']:<10} {txt}{'  TRAVEL FLAG' if c['travel_flag'] else ''}{trip}")
    fails = [a for a in s["acceptance"] if not a["pass"]]
    print(
        f"  acceptance on the ensemble means: {len(s['acceptance']) - len(fails)} of {len(s['acceptance'])} limits met"
    )
    for a in fails:
        got = "no runs" if a["mean"] is None else f"{a['mean']:.4g} [{a['lo']:.4g}, {a['hi']:.4g}]"
        print(f"    FAIL {a['model']} {a['case']} {a['road']} {a['metric']} {got} {a['op']} {a['limit']:g}")
    print(f"-> {out / 'results.parquet'}, {out / 'scores.json'}, {out / 'index.html'}")
    verdicts = [c for c in s["controllers"] if "verdict" in c]
    for c in verdicts:
        print(f"out-of-tree controller {c['case']} on model {c['model']}: {c['verdict']}")
        for x in c["reasons"]:
            print(f"  {x}")
    return 1 if any(c["verdict"] != "PASS" for c in verdicts) else 0


def cmd_sweep_bench(args):
    from .sil.sweep_bench import sweep_bench

    sweep_bench(_path(args.out, "out", "bench"), _path(args.file, "sweeps", "quarter_robust.yaml"), args.points)


def _kv(items, what, form="CHANNEL=NUMBER"):
    import math

    out = {}
    for s in items or []:
        k, sep, v = s.partition("=")
        try:
            out[k] = float(v)
        except ValueError:
            sep = ""
        if not sep or not k or not math.isfinite(out.get(k, 0.0)):
            raise DamperctlError(f"{what} '{s}': expected {form} (a finite number)")
    return out


def cmd_report(args):
    from .reports.report import comparison, metrics_rows, report, text_table

    out = _path(args.out, "out", "report")
    results, runs, pngs = report(
        args.logs, out, json_path=args.json, scenario_file=args.scenario, plots=not args.no_plots
    )
    for res in results:
        print(f"== {res['scenario']} ==")
        print(text_table(*metrics_rows(res)))
    if len(runs) > 1:
        print("== side by side ==")
        print(text_table(*comparison(runs)))
    print(f"-> {out / 'metrics.json'}" + (f", {args.json}" if args.json else ""))
    print(f"-> {out / 'report.html'} ({len(pngs)} plots)")


def cmd_run_report(args):
    from .reports.report import run_report
    from .reports.summary import text

    page, failed, summary = run_report(_path(args.out, "out"), check_logs=not args.no_check_logs)
    print(text(summary, page))
    if failed:
        print(f"log integrity FAILED for {len(failed)} logs: " + ", ".join(failed), file=sys.stderr)
        sys.exit(1)


def cmd_check_log(args):
    from .logs.logcheck import check_log, format_report

    rates, jitter = _kv(args.expect_rate, "--expect-rate"), _kv(args.max_jitter_ms, "--max-jitter-ms")
    reports, errors = [], []
    for p in args.logs:  # a file that is no log is named, the others are still checked
        try:
            reports.append(
                check_log(
                    p,
                    require_run_info=not args.allow_no_run_info,
                    expect_rate=rates,
                    max_jitter_ms=jitter,
                    max_clock_step_ms=args.max_clock_step_ms,
                )
            )
        except DamperctlError as e:
            errors.append(str(e))
            print(f"damperctl: error: {e}", file=sys.stderr)
            continue
        print(format_report(reports[-1]))
    if args.json:
        Path(args.json).write_text(
            json.dumps(reports if len(reports) > 1 else reports[0] if reports else [], indent=1) + "\n"
        )
    bad = [r["log"] for r in reports if not r["ok"]]
    print(
        f"check-log: {len(reports) - len(bad)} of {len(args.logs)} logs OK"
        + (f", {len(errors)} unreadable" if errors else "")
    )
    if errors:
        sys.exit(2)
    if bad:
        sys.exit(1)


def cmd_replay(args):
    from .logs.golden import replay

    extra = []
    if args.controller:
        extra += ["--controller", args.controller]
    for p in args.perturb_gain or []:
        extra += ["--perturb-gain", p]
    extra += ["--tol-ulp", str(args.tol_ulp), "--tol-abs", repr(args.tol_abs), "--max-print", str(args.max_print)]
    if args.no_stale_check:
        extra.append("--no-stale-check")
    worst, errors = 0, 0
    for log in args.logs:
        try:
            r = replay(log, *extra)
        except DamperctlError as e:
            print(f"damperctl: error: {e}", file=sys.stderr)
            errors += 1
            continue
        sys.stdout.write(r.stdout)
        sys.stderr.write(r.stderr)
        worst = max(worst, r.returncode)
    if errors:
        sys.exit(2)
    if worst:
        sys.exit(worst)


def cmd_golden(args):
    from .logs import golden

    d = _path(args.dir, "tests", "golden")
    if args.update:
        from .sil import lcmio

        lcmio.check_multicast_route()
        m = golden.update(d)
        print(f"golden: {len(m)} logs in {d} ({sum(x['bytes'] for x in m) / 1e6:.2f} MB); commit them")
    ok, lines = golden.check(d, progress=False)
    print("\n".join(lines))
    if not ok:
        sys.exit(1)


def cmd_watch(args):
    """One run of a scenario on a given LCM URL (for lcm-spy), lockstep capped at --speed x real time."""
    from .sil.runner import watch

    log, summ = watch(args.scenario, args.road, args.case, args.lcm_url, args.speed, _path(args.out, "out", "watch"))
    print(f"-> {log} ({summ['steps']} steps)")


def cmd_export(args):
    from .logs.export import export

    for log in args.logs:
        files, counts = export(log, args.format, args.out)
        print(
            f"{log}: "
            + ", ".join(f"{ch} {n}" for ch, n in counts.items())
            + " messages -> "
            + ", ".join(str(f) for f in files)
        )


def register_log_commands(sub):
    """report, run-report, check-log, replay, golden, watch (issue 6)."""
    r = sub.add_parser("report", help="metrics (metrics.json layout) and plots from logs alone; 2+ logs side by side")
    r.add_argument("logs", nargs="+", help="LCM logs of runs (with RUN_INFO)")
    r.add_argument("--json", help="also write the metrics JSON here")
    r.add_argument("--out", help="directory for metrics.json, plots, report.html (default: out/report)")
    r.add_argument("--scenario", help="for logs recorded before RUN_INFO: their scenario file (names <road>__<case>)")
    r.add_argument("--no-plots", action="store_true", help="metrics only")
    r.set_defaults(fn=cmd_report)
    h = sub.add_parser("run-report", help="out/report.html: tables, plots, hysteresis, log integrity of a make run")
    h.add_argument("--out", help="the make run output folder (default: out)")
    h.add_argument("--no-check-logs", action="store_true", help="skip the log integrity check of every run")
    h.set_defaults(fn=cmd_run_report)
    c = sub.add_parser("check-log", help="log integrity: seq gaps, duplicates, order, per-channel rate and jitter")
    c.add_argument("logs", nargs="+", help="LCM logs (.lcmlog)")
    c.add_argument("--json", help="also write the reports as JSON to this file")
    c.add_argument("--allow-no-run-info", action="store_true", help="logs recorded before RUN_INFO existed")
    c.add_argument("--expect-rate", nargs="*", metavar="CH=HZ", help="receive rate within 5 %% (real-time runs)")
    c.add_argument("--max-jitter-ms", nargs="*", metavar="CH=MS", help="std of the receive intervals at most MS")
    c.add_argument(
        "--max-clock-step-ms",
        type=float,
        default=1000.0,
        help="receive timestamps stepping back by at most this are a warning (wall-clock adjustments)",
    )
    c.set_defaults(fn=cmd_check_log)
    p = sub.add_parser("replay", help="feed a log's SENSORS to the firmware core, check every COMMANDS (exit 0/1/3)")
    p.add_argument("logs", nargs="+", help="LCM logs of lockstep runs (with RUN_INFO, else --controller)")
    p.add_argument("--controller", help="design name or passive (default: the log's RUN_INFO)")
    p.add_argument(
        "--perturb-gain",
        action="append",
        metavar="M:i:j:delta",
        help="add delta to entry (i, j) of matrix M (A, B, C, D) of a copy of the gains (M:i:j:*factor: multiply); repeatable",
    )
    p.add_argument("--tol-ulp", type=int, default=4, help="float32 ulps allowed per force / voltage")
    p.add_argument("--tol-abs", type=float, default=1e-6, help="or this absolute difference [N, V]")
    p.add_argument("--max-print", type=int, default=10, help="mismatches printed per log")
    p.add_argument(
        "--no-stale-check", action="store_true", help="replay even if the log's gains digest differs from the build's"
    )
    p.set_defaults(fn=cmd_replay)
    g = sub.add_parser("golden", help="replay the golden logs (tests/golden); --update records them again")
    g.add_argument("--update", action="store_true", help="record every golden log with the current build")
    g.add_argument("--dir", help="golden logs folder (default: tests/golden)")
    g.set_defaults(fn=cmd_golden)
    e = sub.add_parser(
        "export",
        help="logs to MCAP (Foxglove), CSV or Parquet, every vector entry named "
        "(names from the log's RUN_INFO plant file)",
    )
    e.add_argument("logs", nargs="+", help="LCM logs of runs (with RUN_INFO)")
    e.add_argument(
        "--format",
        required=True,
        choices=["mcap", "csv", "parquet"],
        help="mcap: one file per log, JSON schema per channel; csv/parquet: one file per channel",
    )
    e.add_argument("--out", help="output folder (default: the folder of each log)")
    e.set_defaults(fn=cmd_export)
    w = sub.add_parser("watch", help="one run of a scenario on an LCM URL at real time (to look at with lcm-spy)")
    w.add_argument("scenario", help="scenario file (scenarios/*.yaml)")
    w.add_argument("--road", help="road id (default: the last)")
    w.add_argument("--case", help="case id (default: the last)")
    w.add_argument(
        "--lcm-url",
        default=os.environ.get("DAMPERCTL_LCM_URL", "udpm://239.255.76.67:7667?ttl=0"),
        help="LCM URL the run publishes on ($DAMPERCTL_LCM_URL, else udpm://239.255.76.67:7667?ttl=0)",
    )
    w.add_argument("--speed", type=float, default=1.0, help="speed as a multiple of real time (0: as fast as possible)")
    w.add_argument("--out", help="log folder (default: out/watch)")
    w.set_defaults(fn=cmd_watch)


def cmd_fmu(args):
    from .logs.fmu import export_fmu, validate

    if args.all:
        from .logs.golden import default_dir

        manifest = json.loads((default_dir() / "MANIFEST.json").read_text())
        designs = sorted({m["controller"] for m in manifest if m["controller"] != "passive"})
    else:
        if not args.design:
            print("damperctl fmu: error: name a DESIGN (or --all)", file=sys.stderr)
            return 2
        designs = [args.design]
    if args.in_the_loop:
        return fmu_in_the_loop(args, designs)
    worst = 0
    for design in designs:
        out = Path(args.output) if (args.output and not args.all) else None
        if args.all and args.output:
            out = Path(args.output) / f"{design}.fmu"
        p = export_fmu(design, out, plant=args.plant)
        if not args.no_validate:
            problems = validate(p)
            if problems:
                print(f"[fmu] {p}: fmpy validate_fmu: {len(problems)} problems", file=sys.stderr)
                for x in problems:
                    print(f"  {x}", file=sys.stderr)
                worst = 1
                continue
            print(f"[fmu] {p}: fmpy validate_fmu: valid", flush=True)
        for log in args.check_log or []:
            from .logs.fmu_replay import check_fmu_against_log

            c = check_fmu_against_log(p, log)
            verdict = "PASS" if c.ok else "FAIL"
            print(
                f"[fmu] {log}: {verdict}: {c.samples} samples, {c.compared} values, {c.bit_identical} bit-identical, "
                f"max relative error {c.max_rel_err:.3g} (tolerance 1e-6), mode mismatches {c.mode_mismatches}",
                flush=True,
            )
            for k, name, got, ref in c.mismatches[:10]:
                print(f"  sample {k}: {name} FMU {got!r} logged {ref!r}")
            if not c.ok:
                worst = 1
    return worst


def fmu_in_the_loop(args, designs):
    """damperctl fmu DESIGN --in-the-loop SCENARIO --case ID: the FMU as the controller over LCM."""
    from .logs.fmu import export_fmu
    from .sil.fmu_bridge import in_the_loop
    from .workflow import reexec_in_netns

    if not args.no_netns:
        reexec_in_netns(args.argv)
    if len(designs) != 1 or not args.case:
        raise DamperctlError("--in-the-loop: one DESIGN and --case ID (the scenario case it runs)")
    out = root() / "out" / "fmu" / "loop" / designs[0]
    fmu = export_fmu(designs[0], Path(args.output) if args.output else out / f"{designs[0]}.fmu", plant=args.plant)
    roads = [r for r in args.roads.split(",") if r] if args.roads else None
    res = in_the_loop(fmu, Path(args.in_the_loop), args.case, out, roads)
    for r in res["roads"]:
        print(
            f"[fmu] {r['road']}: {r['identical']} of {r['samples']} commands identical to the firmware run "
            f"(max difference {r['max_abs_diff']:.3g}); W_k firmware {r['wk_fw']:.6g}, FMU {r['wk_fmu']:.6g} m/s^2"
        )
    print("[fmu] in the loop: " + ("the FMU reproduces the firmware's run" if res["ok"] else "MISMATCH"))
    return 0 if res["ok"] else 1


def register_fmu_commands(sub):
    """fmu (issue 24)."""
    f = sub.add_parser(
        "fmu",
        help="export a firmware design as an FMI 2.0 co-simulation FMU (gains header + firmware core, "
        "sources and Linux x86-64 binary), validated with fmpy -> out/fmu/<design>.fmu",
    )
    f.add_argument(
        "design", nargs="?", help="design of the firmware (firmware/gen/<design>_gains.h), e.g. quarter_hinf"
    )
    f.add_argument("-o", "--output", help="the .fmu to write (default out/fmu/<design>.fmu; with --all: a folder)")
    f.add_argument(
        "--plant",
        help="plant file stem (sim/plants/<plant>.json) that names the inputs and outputs "
        "(default: the plant the scenarios run the design on)",
    )
    f.add_argument("--all", action="store_true", help="every design of the golden logs (tests/golden/MANIFEST.json)")
    f.add_argument("--no-validate", action="store_true", help="skip fmpy's validate_fmu")
    f.add_argument(
        "--check-log",
        action="append",
        metavar="LOG",
        help="drive the FMU with LOG's SENSORS and compare with its COMMANDS (1e-6 relative); "
        "exit 1 on a mismatch (repeatable)",
    )
    f.add_argument(
        "--in-the-loop",
        metavar="SCENARIO",
        help="run the FMU as the controller over LCM (a bridge in the firmware's place, stepped at the "
        "firmware rate) on --case of SCENARIO, and the firmware on the same case; exit 1 unless every "
        "command is the same",
    )
    f.add_argument("--case", help="with --in-the-loop: the scenario case whose controller the FMU replaces")
    f.add_argument("--roads", help="with --in-the-loop: comma-separated road ids (default: every road of the scenario)")
    f.add_argument("--no-netns", action="store_true", help="as root: do not re-run inside scripts/netns-run")
    f.set_defaults(fn=cmd_fmu)


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="damperctl", description=__doc__.splitlines()[0] + " See README.md.", formatter_class=HelpFormatter
    )
    ap.add_argument("--version", action="version", version=f"damperctl {version()}")
    ap.add_argument(
        "--root",
        help="project folder (default: $DAMPERCTL_ROOT, else the working directory or its "
        "nearest parent holding scenarios/ and params/)",
    )
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")
    _add = sub.add_parser
    sub.add_parser = lambda *a, **k: _add(*a, **{"formatter_class": HelpFormatter, "description": k.get("help"), **k})
    g = sub.add_parser("gains", help="synthesize designs and write gain headers and plant files")
    g.add_argument("designs", nargs="*", help="design files (default: designs/*.yaml)")
    g.add_argument("--firmware-out", help="gain headers folder (default: firmware/gen)")
    g.add_argument("--plants-out", help="plant files folder (default: sim/plants)")
    g.add_argument(
        "--check",
        action="store_true",
        help="synthesize every design afresh on this machine and compare with the shipped headers "
        "(byte identity, realized order, closed-loop response [dB], spectral radius, comfort); "
        "exit 1 if one differs by more than 0.01 dB or in order",
    )
    g.add_argument("--json", metavar="FILE", help="with --check: write the comparison as JSON")
    g.add_argument(
        "--regenerate",
        action="store_true",
        help="rewrite every file from this machine's synthesis, also when its input stamp matches "
        "(by default a shipped file whose inputs are unchanged is kept as committed)",
    )
    g.set_defaults(fn=cmd_gains)
    d = sub.add_parser("design", help="synthesize one design and report gamma, order and linear ISO metrics")
    d.add_argument("file", help="design file (designs/*.yaml; its name is the design's name)")
    d.add_argument(
        "--iso-class", default="C", choices=list("ABCDEFGH"), help="ISO 8608 road class of the linear metrics"
    )
    d.add_argument("--speed-kmh", type=float, default=72.0, help="vehicle speed on that road [km/h]")
    d.set_defaults(fn=cmd_design)
    r = sub.add_parser("run", help="run scenarios through firmware + simulator over LCM, write out/<scenario>/")
    r.add_argument("scenarios", nargs="*", help="scenario files (scenarios/*.yaml)")
    r.add_argument("--default", action="store_true", help="run the default scenarios (make run)")
    r.add_argument("--out", help="output folder (default: out)")
    r.add_argument("--no-plots", action="store_true", help="metrics only, no time-history or frequency-response plots")
    r.add_argument(
        "--resume",
        action="store_true",
        help="keep cases whose log and metrics are complete and whose inputs are unchanged",
    )
    r.set_defaults(fn=cmd_run)
    tr = sub.add_parser(
        "try",
        help="a design end to end: synthesize, rebuild firmware, run passive vs the design "
        "on the ISO and robustness roads over LCM, print the verdict (exit 1: FAIL)",
    )
    tr.add_argument(
        "file",
        nargs="?",
        help="design file (e.g. designs/my_car.yaml: a copy of a shipped one, your car in "
        "`parameters:`, your limits in `limits:`); with --controller: the scenario whose roads to run "
        "(default: the shipped scenario of the controller's plant)",
    )
    tr.add_argument(
        "--controller",
        metavar="DIR",
        help="an out-of-tree C controller folder (controller.yaml + one C file, docs/CONTROLLERS.md): build it "
        "with the firmware core and run it vs passive through the firmware-in-the-loop path",
    )
    tr.add_argument("--out", help="run folder (default: a new out/try/<design>/<run id>/; out/try/<design>/latest)")
    tr.add_argument(
        "--roads",
        help="comma-separated road ids (default: every ISO and robustness road of the "
        "shipped scenario of this kind of car)",
    )
    tr.add_argument("--no-build", action="store_true", help="do not regenerate gains or rebuild (already built)")
    tr.add_argument("--no-netns", action="store_true", help="as root: do not re-run inside scripts/netns-run")
    tr.add_argument("--json", action="store_true", help="print the verdict as JSON")
    tr.set_defaults(fn=cmd_try)
    t = sub.add_parser("tune", help="search the weights of a design on the linear model (prints YAML)")
    t.add_argument("file", help="design file whose weights are searched (not written: paste the printed YAML)")
    t.add_argument("--comfort", nargs="+", default=["body_acc_wk_rms"], help="metrics to minimise (ratio)")
    t.add_argument(
        "--limit",
        nargs="*",
        default=["susp_travel_rms=0.95", "tyre_load_rms_ratio=1.07"],
        help="constraints METRIC=MAX_RATIO",
    )
    t.add_argument("--iso-class", default="C", choices=list("ABCDEFGH"), help="ISO 8608 road class of the score")
    t.add_argument("--speed-kmh", type=float, default=72.0, help="vehicle speed on that road [km/h]")
    t.add_argument("--random", type=int, default=60, help="designs tried in the random walk (first phase)")
    t.add_argument("--iterations", type=int, default=250, help="designs evaluated by Nelder-Mead (second phase)")
    t.add_argument(
        "--spread",
        type=float,
        default=1.0,
        help="step of the random walk from the best point so far [decades] (x 0.5, normal)",
    )
    t.add_argument("--seed", type=int, default=0, help="seed of the random walk")
    t.add_argument(
        "--no-robust",
        action="store_true",
        help="ignore the robustness limits (static stiffness, time "
        "constant, disk margin, accelerometer bias, parameter-box corners) while tuning",
    )
    t.set_defaults(fn=cmd_tune)
    rb = sub.add_parser(
        "robustness",
        help="static stiffness, payload sag, accelerometer bias, slowest time constant, "
        "disk margins and parameter box of vehicle designs -> out/robustness/",
    )
    rb.add_argument(
        "designs",
        nargs="*",
        help="design files (default: every vehicle H-infinity design, synthesis.robustness.VEHICLE_DESIGNS)",
    )
    rb.add_argument("--out", help="output folder (default: out/robustness)")
    rb.add_argument(
        "--points", type=int, default=200, help="seeded random points of the parameter box beside its 16 corners"
    )
    rb.add_argument("--seed", type=int, default=0, help="seed of the parameter box's random points")
    rb.set_defaults(fn=cmd_robustness)
    bd = sub.add_parser(
        "bound",
        help="full-information LQ comfort bound of a vehicle model under the acceptance "
        "constraints, without and with preview -> out/bounds/<model>.json",
    )
    bd.add_argument("model", help="vehicle model: a parameter file name of params/ (quarter_car) or a .yaml path")
    bd.add_argument(
        "--preview-s",
        type=float,
        nargs="*",
        default=[0.02, 0.05, 0.1, 0.2],
        help="preview times [s] (road known that far ahead)",
    )
    bd.add_argument("--iso-class", default="C", choices=list("ABCDEFGH"), help="ISO 8608 road class")
    bd.add_argument("--speed-kmh", type=float, default=72.0, help="vehicle speed [km/h]")
    bd.add_argument("--out", help="output folder (default: out/bounds)")
    bd.set_defaults(fn=cmd_bound)
    sb_ = sub.add_parser(
        "sa-bound",
        help="semi-active bound: best dissipative damper force history on a run's road record, every MR "
        "law as a share of it (pct_of_bound) -> out/<scenario>/semiactive_bound.json and metrics.json",
    )
    sb_.add_argument("scenario", help="scenario file with a semiactive_bound section (scenarios/quarter_mr.yaml)")
    sb_.add_argument("--out", help="the scenario's run folder (default: out/<scenario>)")
    sb_.add_argument("--maxiter", type=int, default=None, help="L-BFGS-B iterations (default: the scenario's)")
    sb_.set_defaults(fn=cmd_sa_bound)
    b = sub.add_parser("bench", help="SIL rate over LCM and in-process, LCM round trip -> out/bench/sil_rate.json")
    b.add_argument("--out", help="output folder (default: out/bench)")
    b.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per measurement")
    b.add_argument(
        "--realtime-seconds",
        type=float,
        default=60.0,
        help="real-time run (SCHED_FIFO) beside cyclictest -> out/bench/realtime.json (0: skip)",
    )
    b.add_argument("--realtime-only", action="store_true", help="only the real-time run")
    b.set_defaults(fn=cmd_bench)
    w = sub.add_parser("sweep", help="robustness sweep of a sweeps/*.yaml file on Dask -> out/sweeps/<name>/")
    w.add_argument("file", help="sweep file (sweeps/<name>.yaml, docs/SWEEPS.md)")
    w.add_argument("--workers", type=int, help="LocalCluster workers (default: one per CPU)")
    w.add_argument("--scheduler", help="tcp://HOST:PORT of a running Dask scheduler (instead of a LocalCluster)")
    w.add_argument("--out", help="results folder (default: out/sweeps/<name>)")
    w.add_argument("--max-points", type=int, help="only the first N points")
    w.add_argument("--resume", action="store_true", help="skip the points whose runs are already in --out")
    w.add_argument("--batch-points", type=int, help="points per Dask task (default: the file's batch_points)")
    w.add_argument("--no-plots", action="store_true", help="results only, no sweep plots")
    w.add_argument("--no-progress", action="store_true", help="no progress bar")
    w.add_argument("--point", type=int, help="with --write-scenario: the point to write as a scenario")
    w.add_argument("--write-scenario", metavar="PATH", help="write point --point as scenario PATH (+ its plant files)")
    w.set_defaults(fn=cmd_sweep)
    su = sub.add_parser(
        "suite",
        help="benchmark suite (suites/<name>.yaml) on Dask -> out/suite/<name>/ results.parquet, scores.json, "
        "index.html (leaderboard; docs/SUITE.md)",
    )
    su.add_argument("file", nargs="?", help="suite file (default: suites/default.yaml)")
    su.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per CPU)")
    su.add_argument("--scheduler", help="an existing Dask scheduler tcp://HOST:PORT instead of a LocalCluster")
    su.add_argument("--out", help="results folder (default: out/suite/<name>)")
    su.add_argument("--list", action="store_true", help="print the suite's models, roads and run counts; run nothing")
    su.add_argument(
        "--estimate",
        action="store_true",
        help="measure the CPU cost of one point of every model and road serially and extrapolate the suite's "
        "time on an idle 2-core machine -> out/bench/suite_cost_<name>.json; run nothing else",
    )
    su.add_argument(
        "--controller",
        metavar="DIR",
        help="an out-of-tree C controller folder (controller.yaml + one C file, docs/CONTROLLERS.md): build it "
        "with the firmware core and score it beside the project's designs on the suite's models of its plant "
        "-> out/suite/<name>+<controller>/ (exit 1: not built, a run failed or the supervisor tripped)",
    )
    su.add_argument("--no-progress", action="store_true", help="no progress bar")
    su.set_defaults(fn=cmd_suite)
    sb = sub.add_parser("sweep-bench", help="sweep rate serial vs Dask 1 and 2 workers -> out/bench/sweep_rate.json")
    sb.add_argument("--file", help="sweep file (default: sweeps/quarter_robust.yaml)")
    sb.add_argument("--points", type=int, default=150, help="points per measurement")
    sb.add_argument("--out", help="output folder (default: out/bench)")
    sb.set_defaults(fn=cmd_sweep_bench)
    register_log_commands(sub)
    register_fmu_commands(sub)
    args = ap.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)
    try:
        if args.root:
            set_root(args.root)
        rc = args.fn(args)
    except DamperctlError as e:
        print(f"damperctl: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("damperctl: interrupted", file=sys.stderr)
        return 130
    return rc if isinstance(rc, int) else 0


if __name__ == "__main__":
    sys.exit(main())
