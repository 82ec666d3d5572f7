"""damperctl subcommands around logs (issue 6): report, run-report, check-log, replay, golden, watch.
Registered into the main parser by cli.main (register(sub))."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from .errors import DamperctlError

ROOT = Path(__file__).resolve().parents[2]


def _kv(items, what):
    out = {}
    for s in items or []:
        k, sep, v = s.partition("=")
        try:
            out[k] = float(v)
        except ValueError:
            sep = ""
        if not sep or not k:
            raise DamperctlError(f"{what} '{s}': expected CHANNEL=NUMBER")
    return out


def cmd_report(args):
    from .report import comparison, metrics_rows, report, text_table
    results, runs, pngs = report(args.logs, Path(args.out), json_path=args.json, scenario_file=args.scenario,
                                 plots=not args.no_plots)
    for res in results:
        print(f"== {res['scenario']} ==")
        print(text_table(*metrics_rows(res)))
    if len(runs) > 1:
        print("== side by side ==")
        print(text_table(*comparison(runs)))
    print(f"-> {Path(args.out) / 'metrics.json'}" + (f", {args.json}" if args.json else ""))
    print(f"-> {Path(args.out) / 'report.html'} ({len(pngs)} plots)")


def cmd_run_report(args):
    from .report import run_report
    page, failed = run_report(Path(args.out), check_logs=not args.no_check_logs)
    print(f"-> {page}")
    if failed:
        print(f"log integrity FAILED for {len(failed)} logs: " + ", ".join(failed), file=sys.stderr)
        sys.exit(1)


def cmd_check_log(args):
    from .logcheck import check_log, format_report
    reports = [check_log(p, require_run_info=not args.allow_no_run_info,
                         expect_rate=_kv(args.expect_rate, "--expect-rate"),
                         max_jitter_ms=_kv(args.max_jitter_ms, "--max-jitter-ms"),
                         max_clock_step_ms=args.max_clock_step_ms) for p in args.logs]
    for r in reports:
        print(format_report(r))
    if args.json:
        Path(args.json).write_text(json.dumps(reports if len(reports) > 1 else reports[0], indent=1) + "\n")
    bad = [r["log"] for r in reports if not r["ok"]]
    print(f"check-log: {len(reports) - len(bad)} of {len(reports)} logs OK")
    if bad:
        sys.exit(1)


def cmd_replay(args):
    from .golden import replay
    extra = []
    if args.controller:
        extra += ["--controller", args.controller]
    for p in args.perturb_gain or []:
        extra += ["--perturb-gain", p]
    if args.tol_ulp is not None:
        extra += ["--tol-ulp", args.tol_ulp]
    if args.tol_abs is not None:
        extra += ["--tol-abs", args.tol_abs]
    if args.no_stale_check:
        extra.append("--no-stale-check")
    worst = 0
    for log in args.logs:
        r = replay(log, *extra)
        sys.stdout.write(r.stdout)
        sys.stderr.write(r.stderr)
        worst = max(worst, r.returncode)
    if worst:
        sys.exit(worst)


def cmd_golden(args):
    from . import golden
    d = Path(args.dir)
    if args.update:
        from . import lcmio
        lcmio.check_multicast_route()
        m = golden.update(d)
        print(f"golden: {len(m)} logs in {d} ({sum(x['bytes'] for x in m) / 1e6:.2f} MB); commit them")
    ok, lines = golden.check(d, progress=False)
    print("\n".join(lines))
    if not ok:
        sys.exit(1)


def cmd_watch(args):
    """One run of a scenario on a given LCM URL (for lcm-spy), lockstep capped at --speed x real time."""
    import dataclasses
    import re

    from . import lcmio
    from .runner import run_one
    from .scenario import load_scenario
    m = re.fullmatch(r"udpm://([0-9.]+):(\d+)\?ttl=0", args.lcm_url)
    if not m or m.group(1) != lcmio.GROUP:
        raise DamperctlError(f"--lcm-url '{args.lcm_url}': the runner uses udpm://{lcmio.GROUP}:PORT?ttl=0")
    lcmio.check_multicast_route()
    scn = load_scenario(args.scenario)
    road = next((r for r in scn.roads if r["id"] == args.road), None) if args.road else scn.roads[-1]
    case = next((c for c in scn.cases if c["id"] == args.case), None) if args.case else scn.cases[-1]
    if road is None or case is None:
        raise DamperctlError(f"{args.scenario}: no road '{args.road}' or case '{args.case}'")
    scn = dataclasses.replace(scn, mode="lockstep")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"watch: {scn.name} {road['id']} {case['id']} on {args.lcm_url} at {args.speed:g}x real time",
          file=sys.stderr)
    log, summ = run_one(scn, road, case, out, int(m.group(2)), extra_sim_args=("--max-speed", repr(args.speed)))
    print(f"-> {log} ({summ['steps']} steps)")


def register(sub):
    import os
    r = sub.add_parser("report", help="metrics (metrics.json layout) and plots from logs alone; 2+ logs side by side")
    r.add_argument("logs", nargs="+", help="LCM logs of runs (with RUN_INFO)")
    r.add_argument("--json", help="also write the metrics JSON here")
    r.add_argument("--out", default=str(ROOT / "out" / "report"), help="directory for metrics.json, plots, report.html")
    r.add_argument("--scenario", help="for logs recorded before RUN_INFO: their scenario file (names <road>__<case>)")
    r.add_argument("--no-plots", action="store_true")
    r.set_defaults(fn=cmd_report)
    h = sub.add_parser("run-report", help="out/report.html: tables, plots, hysteresis, log integrity of a make run")
    h.add_argument("--out", default=str(ROOT / "out"))
    h.add_argument("--no-check-logs", action="store_true")
    h.set_defaults(fn=cmd_run_report)
    c = sub.add_parser("check-log", help="log integrity: seq gaps, duplicates, order, per-channel rate and jitter")
    c.add_argument("logs", nargs="+")
    c.add_argument("--json", help="write the reports as JSON")
    c.add_argument("--allow-no-run-info", action="store_true", help="logs recorded before RUN_INFO existed")
    c.add_argument("--expect-rate", nargs="*", metavar="CH=HZ", help="receive rate within 5 %% (real-time runs)")
    c.add_argument("--max-jitter-ms", nargs="*", metavar="CH=MS", help="std of the receive intervals at most MS")
    c.add_argument("--max-clock-step-ms", type=float, default=1000.0,
                   help="receive timestamps stepping back by at most this are a warning (wall-clock adjustments)")
    c.set_defaults(fn=cmd_check_log)
    p = sub.add_parser("replay", help="feed a log's SENSORS to the firmware core, check every COMMANDS (exit 0/1/3)")
    p.add_argument("logs", nargs="+")
    p.add_argument("--controller", help="design name or passive (default: the log's RUN_INFO)")
    p.add_argument("--perturb-gain", action="append", metavar="M:i:j:delta", help="alter a copy of the gains")
    p.add_argument("--tol-ulp")
    p.add_argument("--tol-abs")
    p.add_argument("--no-stale-check", action="store_true")
    p.set_defaults(fn=cmd_replay)
    g = sub.add_parser("golden", help="replay the golden logs (tests/golden); --update records them again")
    g.add_argument("--update", action="store_true", help="record every golden log with the current build")
    g.add_argument("--dir", default=str(ROOT / "tests" / "golden"))
    g.set_defaults(fn=cmd_golden)
    w = sub.add_parser("watch", help="one run of a scenario on an LCM URL at real time (to look at with lcm-spy)")
    w.add_argument("scenario")
    w.add_argument("--road", help="road id (default: the last)")
    w.add_argument("--case", help="case id (default: the last)")
    w.add_argument("--lcm-url", default=os.environ.get("DAMPERCTL_LCM_URL", "udpm://239.255.76.67:7667?ttl=0"))
    w.add_argument("--speed", type=float, default=1.0, help="x real time (0: as fast as possible)")
    w.add_argument("--out", default=str(ROOT / "out" / "watch"))
    w.set_defaults(fn=cmd_watch)
