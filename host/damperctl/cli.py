"""damperctl command line: design, synthesis and code generation, SIL runs, logs and reports."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .errors import DamperctlError

ROOT = Path(__file__).resolve().parents[2]


def cmd_gains(args):
    """Synthesize every design; write firmware/gen/*.h, fw_designs.c and sim/plants/*.json."""
    from . import codegen
    from .design import run_design
    from .models import build_model
    from .params import load_params
    designs = sorted(Path(p) for p in (args.designs or (ROOT / "designs").glob("*.yaml")))
    fw_dir, plant_dir = Path(args.firmware_out), Path(args.plants_out)
    names, digests, written = [], [], []
    for p in designs:
        d = run_design(p)
        extra = [ROOT / d.clipped["plant"]] if d.clipped and "plant" in d.clipped else []
        digest = codegen.input_hash(d.inputs + extra)
        for name, kind in codegen.firmware_variants(d):
            path = fw_dir / f"{name}_gains.h"
            if codegen.write_if_changed(path, codegen.gains_header(d, digest, name, kind)):
                written.append(path)
            names.append(name)
            digests.append(digest)
        print(f"gains: {d.summary()}", file=sys.stderr)
    path = fw_dir / "fw_designs.c"
    if codegen.write_if_changed(path, codegen.designs_table(names, digests)):
        written.append(path)
    for p in sorted((ROOT / "params").glob("*.yaml")):
        base = load_params(p)
        # one plant file per device variant (building: mr_damper, ideal_force, hydraulic, none)
        variants = [{"device": d} for d in ("mr_damper", "ideal_force", "hydraulic", "none")] \
            if base.plant == "building" else [None]
        for over in variants:
            plant = build_model(load_params(p, overrides=over))
            path = plant_dir / f"{plant.model.name}.json"
            if codegen.write_if_changed(path, codegen.plant_file(plant, codegen.input_hash([p]))):
                written.append(path)
    for w in written:
        print(f"gains: wrote {w.relative_to(ROOT) if w.is_relative_to(ROOT) else w}", file=sys.stderr)
    if not written:
        print("gains: all generated files up to date", file=sys.stderr)


def cmd_design(args):
    from .analysis import linear_metrics, ratios
    from .design import run_design
    d = run_design(args.file)
    print(d.summary())
    V = args.speed_kmh / 3.6
    p = linear_metrics(d.plant, None, [], args.iso_class, V)
    a = linear_metrics(d.plant, d.Kd, d.measurements, args.iso_class, V, dt=d.dt)
    r = ratios(a, p)
    print(f"linear model (sampled loop at {1 / d.dt:g} Hz), ISO class {args.iso_class} at {args.speed_kmh:g} km/h: "
          "closed loop, passive, ratio")
    for k in a:
        fmt = lambda v: "[" + ", ".join(f"{x:.4g}" for x in v) + "]" if isinstance(v, list) else f"{v:.4g}"  # noqa: E731
        print(f"  {k:<22} {fmt(a[k]):>22} {fmt(p[k]):>22} {fmt(r.get(k, float('nan'))):>18}")


def cmd_run(args):
    from .runner import DEFAULT_SCENARIOS, run_scenario, table
    files = list(args.scenarios) + (DEFAULT_SCENARIOS if args.default else [])
    if not files:
        raise DamperctlError("no scenario given: damperctl run SCENARIO.yaml... or --default")
    out = Path(args.out)
    for f in files:
        res = run_scenario(ROOT / f if not Path(f).is_absolute() else f, out_root=out, plots=not args.no_plots)
        print(table(res))
        print(f"-> {out / res['scenario'] / 'metrics.json'}")
    if args.default:
        from .semiactive import building_case_plots, mr_characterization
        mr = mr_characterization(out / "mr_characterization")
        print("MR damper, 2.5 Hz 1.5 cm: peak force " + ", ".join(f"{v} V {s['force_peak_n']:.0f} N" for v, s in mr.items()))
        building_case_plots(out / "building_el_centro")
        from .family import family_report
        checks = family_report(out / "family")
        for sc, c in checks.items():
            if c:
                print(f"{sc}: SIL vs host frequency response, worst of comfort outputs ({c['output']}), 0.5-15 Hz: "
                      f"{c['max_abs_db']:.2f} dB at {c['at_hz']:.2f} Hz ({'PASS' if c['pass'] else 'FAIL'} <= 1 dB; "
                      f"{c['notch_bins_excluded']} of {c['bins']} bins in wheelbase notches excluded)")
        print(f"-> {out / 'family' / 'report.html'}")


def cmd_tune(args):
    import yaml
    from .synthesis.tune import tune
    limits = dict(kv.split("=") for kv in args.limit)
    d, s, r = tune(args.file, args.comfort, {k: float(v) for k, v in limits.items()}, args.iso_class,
                   args.speed_kmh, n_random=args.random, n_nm=args.iterations, seed=args.seed, spread=args.spread)
    print(f"# score {s:.4f}; ratios closed loop / passive: " +
          ", ".join(f"{k} {v}" for k, v in r.items() if k in set(args.comfort) | set(limits)))
    print(yaml.safe_dump({"weights": d["weights"], "gamma_factor": d["gamma_factor"]}, sort_keys=True))


def cmd_bench(args):
    from .bench import run_bench
    if not args.realtime_only:
        run_bench(Path(args.out), seconds=args.seconds)
    if args.realtime_seconds > 0:
        from .bench import run_realtime_bench
        run_realtime_bench(Path(args.out), seconds=args.realtime_seconds)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="damperctl", description=__doc__.splitlines()[0] + " See README.md.")
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("gains", help="synthesize designs and write gain headers and plant files")
    g.add_argument("designs", nargs="*", help="design files (default: designs/*.yaml)")
    g.add_argument("--firmware-out", default=str(ROOT / "firmware" / "gen"))
    g.add_argument("--plants-out", default=str(ROOT / "sim" / "plants"))
    g.set_defaults(fn=cmd_gains)
    d = sub.add_parser("design", help="synthesize one design and report gamma, order and linear ISO metrics")
    d.add_argument("file")
    d.add_argument("--iso-class", default="C", choices=list("ABCDEFGH"))
    d.add_argument("--speed-kmh", type=float, default=72.0)
    d.set_defaults(fn=cmd_design)
    r = sub.add_parser("run", help="run scenarios through firmware + simulator over LCM, write out/<scenario>/")
    r.add_argument("scenarios", nargs="*", help="scenario files (scenarios/*.yaml)")
    r.add_argument("--default", action="store_true", help="run the default scenarios (make run)")
    r.add_argument("--out", default=str(ROOT / "out"))
    r.add_argument("--no-plots", action="store_true")
    r.set_defaults(fn=cmd_run)
    t = sub.add_parser("tune", help="search the weights of a design on the linear model (prints YAML)")
    t.add_argument("file")
    t.add_argument("--comfort", nargs="+", default=["body_acc_wk_rms"], help="metrics to minimise (ratio)")
    t.add_argument("--limit", nargs="*", default=["susp_travel_rms=0.95", "tyre_load_rms_ratio=1.07"],
                   help="constraints METRIC=MAX_RATIO")
    t.add_argument("--iso-class", default="C", choices=list("ABCDEFGH"))
    t.add_argument("--speed-kmh", type=float, default=72.0)
    t.add_argument("--random", type=int, default=60)
    t.add_argument("--iterations", type=int, default=250)
    t.add_argument("--spread", type=float, default=1.0, help="decades of the random search around the file's values")
    t.add_argument("--seed", type=int, default=0)
    t.set_defaults(fn=cmd_tune)
    b = sub.add_parser("bench", help="SIL rate over LCM and in-process, LCM round trip -> out/bench/sil_rate.json")
    b.add_argument("--out", default=str(ROOT / "out" / "bench"))
    b.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per measurement")
    b.add_argument("--realtime-seconds", type=float, default=60.0,
                   help="real-time run (SCHED_FIFO) beside cyclictest -> out/bench/realtime.json (0: skip)")
    b.add_argument("--realtime-only", action="store_true", help="only the real-time run")
    b.set_defaults(fn=cmd_bench)
    from .cli_logs import register as register_log_commands  # report, run-report, check-log, replay, golden, watch
    register_log_commands(sub)
    args = ap.parse_args(argv)
    try:
        args.fn(args)
    except DamperctlError as e:
        print(f"damperctl: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("damperctl: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())
