"""Running scenarios: simulator + firmware + damperctl-logger per (road, case), on a private LCM URL.

Each run writes ``out/<scenario>/<road>__<case>.lcmlog`` (renamed from ``.part`` only when the
run succeeded); ``metrics.json`` is computed from the logs and written atomically at the end.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..config.errors import DamperctlError
from ..config.files import file_sha256
from ..config.progress import Progress
from ..config.root import root
from . import auth, lcmio, logfile, verdict
from .logcheck import check_log
from .metrics import past_bump_stop, run_metrics, units_table
from .scenario import LOADER_KEYS, case_sim_args, load_scenario, sim_road_args

DEFAULT_SCENARIOS = [
    "scenarios/quarter_hinf.yaml",
    "scenarios/quarter_preview.yaml",
    "scenarios/quarter_passenger_hinf.yaml",
    "scenarios/half_hinf.yaml",
    "scenarios/half_passenger_hinf.yaml",
    "scenarios/half_preview.yaml",
    "scenarios/full_car_hinf.yaml",
    "scenarios/half_belgian_block.yaml",
    "scenarios/quarter_mr.yaml",
    "scenarios/building_el_centro.yaml",
]


# Lockstep: simulator and firmware wake each other once per message; on this kind of VM a
# wake-up on the other CPU costs tens of microseconds, on the same CPU a few. So both run on
# one CPU and the logger (which must keep every message) on the other.
LOOP_CPU, LOGGER_CPU = ("taskset", "-c", "1"), ("taskset", "-c", "0")
LOGGER_RECV_BUF = 4 * 1024 * 1024  # [bytes] (net.core.rmem_max caps it)


def _die_with_runner():
    """preexec of every child: SIGKILL when the runner dies (PR_SET_PDEATHSIG; also a kill -9 of
    the runner), so no simulator or firmware runs on unsupervised."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        if os.getppid() == 1:  # the runner died before prctl
            os._exit(1)
    except (OSError, AttributeError):
        pass


def _popen(argv, **kw):
    return subprocess.Popen(argv, start_new_session=True, preexec_fn=_die_with_runner, **kw)  # noqa: PLW1509


def _pin(cmd):
    """CPU pinning prefix, when this machine has two CPUs and taskset."""
    return cmd if (os.cpu_count() or 1) >= 2 and shutil.which("taskset") else ()


def _port(k: int) -> int:
    return 20000 + (os.getpid() * 16 + k) % 40000


def _stop(proc, sig=signal.SIGTERM, timeout=5.0):
    if proc is None or proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        return
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


class RunFailed(DamperctlError):
    """One run (road x case) failed: the runner retries it once, then records it as failed."""


STOP_S = 2.0  # [s] a dead process's peers are stopped within this
POLL_S = 0.05


def _err(proc, n=400) -> str:
    """The tail of a finished process's stderr (its pipe, or the file in proc.errfile)."""
    try:
        f = getattr(proc, "errfile", None)
        if f is not None:
            f.seek(0)
            data = f.read()
        else:
            data = proc.stderr.read() if proc.stderr else b""
    except (OSError, ValueError):
        data = b""
    text = data.decode(errors="replace") if isinstance(data, bytes) else (data or "")
    return text.strip()[-n:]


def _exit_text(rc) -> str:
    if rc is not None and rc < 0:
        try:
            return f"killed by {signal.Signals(-rc).name}"
        except ValueError:
            return f"killed by signal {-rc}"
    return f"exit {rc}"


def _supervise(procs: dict, stem: str, timeout: float):
    """Wait for the simulator to finish while firmware and logger keep running. When any of them
    ends first (or the simulator fails), stop the rest at once (SIGTERM, SIGKILL after half of
    STOP_S) and raise RunFailed naming the one that died."""
    sim = procs["simulator"]
    t0 = time.monotonic()
    while True:
        # a firmware that ends cleanly on its own (exit 0) is not dead: the simulator decides the run
        dead = [n for n, p in procs.items() if p.poll() is not None and not (n == "firmware" and p.returncode == 0)]
        if dead == ["simulator"] and sim.returncode == 0:
            return
        if dead:
            name = (
                "simulator"
                if "simulator" in dead and sim.returncode != 0
                else next(n for n in dead if n != "simulator")
                if any(n != "simulator" for n in dead)
                else dead[0]
            )
            p = procs[name]
            t_dead = time.monotonic()
            others = [n for n in procs if n != name and procs[n].poll() is None]
            _stop_all({n: procs[n] for n in others}, STOP_S * 0.75)
            took = time.monotonic() - t_dead
            why = _err(p)
            raise RunFailed(
                f"{stem}: the {name} died mid-run ({_exit_text(p.returncode)}"
                f"{'; its stderr: ' + why if why else ''}); stopped the "
                f"{' and the '.join(others) or 'others'} in {took:.2f} s"
            )
        if time.monotonic() - t0 > timeout:
            _stop_all(procs, STOP_S * 0.75)
            raise RunFailed(f"{stem}: the simulator did not finish within {timeout:.0f} s; stopped every process")
        time.sleep(POLL_S)


def _stop_all(procs: dict, grace: float):
    """Signal every process at once (the logger SIGINT: it flushes its queue), SIGKILL what is
    still running after grace seconds."""
    for n, p in procs.items():
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGINT if n == "logger" else signal.SIGTERM)
            except ProcessLookupError:
                pass
    end = time.monotonic() + grace
    for p in procs.values():
        try:
            p.wait(max(0.0, end - time.monotonic()))
        except subprocess.TimeoutExpired:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait()


def _keep_partial(part: Path, dst: Path) -> str:
    """The log of a failed run, kept for a look (check-log flags it): ' (partial log: NAME)'."""
    if part.exists():
        part.replace(dst)
        return f" (partial log: {dst.name})"
    return ""


def _firmware_binary(scn, case) -> str:
    """The SIL firmware of a case: damperctl-fw, or the one built from its out-of-tree controller
    (case controller_dir: sil/external.py, built once per process)."""
    if not case.get("controller_dir"):
        return lcmio.binary("firmware/damperctl-fw")
    from .external import firmware_for

    return str(firmware_for(Path(scn.path).parent / case["controller_dir"]))


def run_one(scn, road, case, outdir: Path, port: int, extra_sim_args=(), logger=True, firmware_cmd=None, watch=None):
    """One lockstep (or real-time) run. Returns (log path or None, sim summary dict).
    firmware_cmd(url, case, scn) -> argv replaces the SIL firmware (PIL: sil/pil.py).
    Simulator, firmware and logger are watched together: when one of them dies, the others are
    stopped within STOP_S and RunFailed names it; the log so far stays as <stem>.partial.lcmlog.
    watch({name: Popen}) is called once all have started (tests)."""
    extra_sim_args = (*case_sim_args(case), *extra_sim_args)  # the case's own (named) options first
    url = lcmio.lcm_url(port)
    env = lcmio.env_with_lcm_lib()
    stem = f"{road['id']}__{case['id']}"
    part = outdir / f"{stem}.lcmlog.part"
    final = outdir / f"{stem}.lcmlog"
    summary = outdir / f".{stem}.summary.json"
    log_p = fw = sim = None
    # Lockstep: the simulator sees every message of the run and writes the log itself (sim
    # --log, event times in simulated time; docs/INTERFACES.md). Real time: damperctl-logger on the bus.
    sim_logs = logger and scn.mode == "lockstep"
    run_info_file = outdir / f".{stem}.run_info"
    # the run's secret (sil/auth.py): fresh for every run (each attempt too), for the firmware and
    # the simulator only, in a mode-0600 file of the run's folder, deleted when the run ends
    key_file = outdir / f".{stem}.key"
    try:
        part.unlink(missing_ok=True)
        key_file.unlink(missing_ok=True)
        auth.write_key_file(key_file, auth.new_secret())
        if logger and not sim_logs:
            # damperctl-logger: lcm-logger's file format with an unbounded subscription queue
            # (tools/damperctl_logger.c says why), and a larger socket receive buffer
            log_url = url + "&recv_buf_size=" + str(LOGGER_RECV_BUF)
            log_p = _popen(
                [*_pin(LOGGER_CPU), lcmio.binary("tools/damperctl-logger"), "--lcm-url", log_url, str(part)],
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.PIPE,
            )
            t0 = time.monotonic()
            while not part.exists():
                if log_p.poll() is not None or time.monotonic() - t0 > 10:
                    raise RunFailed(f"logger did not start on {url}: {_err(log_p)}")
                time.sleep(0.02)
        from . import runinfo  # RUN_INFO: the log's first event says what the run is

        info = runinfo.build(scn, road, case, extra_sim_args)
        runinfo.publish(url, info)  # on the bus too (lcm-spy, a logger beside the run)
        log_args = []
        if sim_logs:
            run_info_file.write_bytes(info.encode())
            log_args = [
                "--log",
                str(part),
                "--run-info",
                str(run_info_file),
                "--truth-decimation",
                str(scn.truth_decimation),
            ]
        fw_argv = (
            firmware_cmd(url, case, scn)
            if firmware_cmd
            else [
                _firmware_binary(scn, case),
                "--lcm-url",
                url,
                "--controller",
                case["controller"],
                "--mode",
                scn.mode,
            ]
        ) + ["--auth-key-file", str(key_file)]
        fw = _popen([*_pin(LOOP_CPU), *fw_argv], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        sim_cmd = [
            *_pin(LOOP_CPU),
            lcmio.binary("sim/damperctl-sim"),
            "--plant",
            str(scn.case_plant_file(case)),
            *sim_road_args(road),
            "--rate",
            repr(scn.rate_hz),
            "--substeps",
            str(scn.substeps),
            "--lcm-url",
            url,
            "--mode",
            scn.mode,
            "--summary-json",
            str(summary),
            "--auth-key-file",
            str(key_file),
            *log_args,
            *extra_sim_args,
        ]
        sim_err = tempfile.TemporaryFile()  # a file, not a pipe: the simulator never blocks on it
        sim = _popen(sim_cmd, env=env, stdout=subprocess.DEVNULL, stderr=sim_err)
        sim.errfile = sim_err
        procs = {"simulator": sim, "firmware": fw, **({"logger": log_p} if log_p is not None else {})}
        if watch:
            watch(procs)
        try:
            _supervise(procs, stem, timeout=60 + 20 * road.get("duration_s", 60.0))
        except DamperctlError as e:
            raise RunFailed(str(e) + _keep_partial(part, outdir / f"{stem}.partial.lcmlog")) from None
        if sim.returncode != 0:
            raise RunFailed(
                f"simulator failed (exit {sim.returncode}) on {stem}: {_err(sim, 600)}"
                + _keep_partial(part, outdir / f"{stem}.partial.lcmlog")
            )
        _stop(fw)
        if fw.returncode not in (0, -signal.SIGTERM):
            raise RunFailed(f"firmware exited {fw.returncode} on {stem}: {_err(fw)}")
        if log_p is not None:
            time.sleep(0.2)  # the firmware's last status is in flight
            _stop(log_p, signal.SIGINT)
            if log_p.returncode != 0:
                raise RunFailed(f"logger failed on {stem}: {_err(log_p)}")
        if logger:
            part.replace(final)
        result = json.loads(summary.read_text())
        summary.unlink()
        return (final if logger else None), result
    finally:
        if sim is not None and sim.poll() is None:
            _stop(sim)
        _stop(fw)
        _stop(log_p, signal.SIGINT)
        run_info_file.unlink(missing_ok=True)
        key_file.unlink(missing_ok=True)
        summary.unlink(missing_ok=True)  # a failed run's (maybe half-written) simulator summary


# Beside metrics.json: the simulator's lockstep timing of each run of the last `damperctl run`
# (cases kept by --resume have none): {"scenario", "runs": [{"road", "case", "samples_resent",
# "resent_fraction", "round_trip": {...}}]}. Not in metrics.json: `damperctl report` reproduces
# that from the logs alone, and timing is not in a log.
LOCKSTEP_JSON = "lockstep.json"


def resent_text(summ) -> str:
    """', re-sent 1.2 % of samples (61)' above 0.1 % of the samples, else '' (the odd spurious
    re-send of a loaded machine is not news; lockstep.json has every count)."""
    n, steps = summ.get("samples_resent") or 0, summ.get("steps") or 0
    pct = 100.0 * n / steps if steps else (float("inf") if n else 0.0)
    return f", re-sent {pct:.1f} % of samples ({n})" if pct > 0.1 else ""


def lockstep_stats(summ) -> dict:
    """The simulator's re-send figures of one lockstep run (its --summary-json): re-sends, their
    fraction of the samples, the round trip it measured and its final RTO (sim/rto.hpp)."""
    d = {"samples_resent": summ.get("samples_resent", 0), "resent_fraction": summ.get("resent_fraction", 0.0)}
    if "round_trip" in summ:
        d["round_trip"] = summ["round_trip"]
    return d


def write_json_atomic(path: Path, data):
    """path written through path.part and a rename: a full disk (ENOSPC) or another write error
    leaves the previous file as it was and raises a DamperctlError naming path and the cause."""
    tmp = path.with_suffix(".json.part")
    try:
        with open(tmp, "w") as f:
            f.write(json.dumps(data, indent=1, sort_keys=False) + "\n")
            f.flush()
            os.fsync(f.fileno())
        tmp.replace(path)
    except OSError as e:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass
        raise DamperctlError(f"{path}: cannot write: {e.strerror or e} (what was complete before is kept)") from None


def lock_out(outdir: Path):
    """An exclusive lock on outdir (its .lock file, flock) for one run; a second run into the same
    folder stops at once with a named error. Returns the open lock file (keep it until the end)."""
    import fcntl

    try:
        f = open(outdir / ".lock", "a+")
    except OSError as e:
        raise DamperctlError(f"{outdir}: cannot create its lock file: {e.strerror or e}") from None
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        raise DamperctlError(
            f"{outdir}: another damperctl run writes into this folder now (its .lock is held): "
            "wait for it, or give another --out"
        ) from None
    return f


# the host code that turns a log into metrics: a change re-runs the cases (--resume)
METRICS_SOURCES = ("sil/metrics.py", "models/comfort.py", "sil/logfile.py")


def case_inputs(scn, road, case, extra_sim_args=()) -> dict:
    """What one run depends on, {name: sha256 or value}: the case's plant file, the design's gain
    header, the firmware and simulator binaries, the scenario entry (road, case, rate, substeps,
    mode), the ground-motion record, the simulator options, the metric code. Stored per case
    (<road>__<case>.case.json) for `damperctl run --resume`."""
    pkg = Path(__file__).resolve().parents[1]
    gains = root() / "firmware" / "gen" / f"{case['controller']}_gains.h"
    d = {
        "plant_file": file_sha256(scn.case_plant_file(case)),
        "gains_header": file_sha256(gains) if gains.exists() else None,
        "firmware": file_sha256(Path(lcmio.binary("firmware/damperctl-fw"))),
        "simulator": file_sha256(Path(lcmio.binary("sim/damperctl-sim"))),
        "scenario_entry": hashlib.sha256(
            json.dumps(
                {
                    "road": {k: v for k, v in road.items() if k not in LOADER_KEYS},
                    "case": case,
                    "rate_hz": scn.rate_hz,
                    "substeps": scn.substeps,
                    "mode": scn.mode,
                    "plant": scn.plant,
                    "sim_args": list(map(str, extra_sim_args)),
                    "truth_decimation": scn.truth_decimation,
                },
                sort_keys=True,
            ).encode()
        ).hexdigest(),
        "metrics_code": hashlib.sha256(b"".join((pkg / m).read_bytes() for m in METRICS_SOURCES)).hexdigest(),
    }
    if road.get("record_path"):
        d["record"] = file_sha256(Path(road["record_path"]))
    if road.get("profile_path"):
        d["profile"] = file_sha256(Path(road["profile_path"]))
    return d


def _digest(inputs: dict) -> str:
    return hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()


def _resumable(outdir: Path, stem: str, digest: str):
    """The stored run entry of a case whose log and metrics are complete and whose inputs are
    unchanged, else None."""
    rec_p, log = outdir / f"{stem}.case.json", outdir / f"{stem}.lcmlog"
    try:
        rec = json.loads(rec_p.read_text())
        if (
            rec.get("digest") == digest
            and log.is_file()
            and log.stat().st_size == rec.get("log_bytes")
            and file_sha256(log) == rec.get("log_sha256")
            and isinstance(rec.get("run"), dict)
            and isinstance(rec["run"].get("metrics"), dict)
        ):
            return rec["run"]
    except (OSError, ValueError, AttributeError):
        pass
    return None


def run_scenario(
    path,
    out_root: Path | None = None,
    progress=True,
    name=None,
    firmware_cmd=None,
    extra_sim_args=(),
    run_extra=None,
    extra=None,
    tolerant=False,
    resume=False,
    parallel=1,
    cases=None,
):
    """Every road x case of a scenario through firmware and simulator; metrics from the logs to
    out_root/<name or scenario>/metrics.json (written atomically at the end; out_root defaults to
    out/ of the project). Plots of the result: reports.plots.result_plots.

    A run that fails (a process died, the log lost messages, a timeout) is run once more (listed
    in the result's "retried": {road, case, reason of the first failure}). If it fails again: ``tolerant`` records it in the result's "failed" list ({road, case, controller,
    attempts, reason}) and goes on with the other cases; else raises DamperctlError.
    Each finished case leaves <road>__<case>.case.json beside its log (its inputs' digest, the log's
    sha256, its metrics); ``resume`` keeps such cases instead of running them again when the log is
    intact and the inputs (case_inputs) are unchanged. ``parallel``: cases run side by side (the
    processor-in-the-loop path: each case waits on its own emulator's round trip); the result is in
    the scenario's order either way.

    For other firmware in the loop (PIL, CAN tunnel): ``firmware_cmd(outdir)`` returns run_one's
    firmware_cmd; ``run_extra(outdir, case)`` adds per-run data; ``extra`` top-level data (no resume).
    ``cases``: only these case ids of the scenario (in the scenario's order; an unknown id is an error)."""
    out_root = out_root or root() / "out"
    scn = load_scenario(path)
    if cases is not None:
        unknown = sorted(set(cases) - {c["id"] for c in scn.cases})
        if unknown:
            known = ", ".join(c["id"] for c in scn.cases)
            raise DamperctlError(f"{scn.path}: no case {', '.join(unknown)} (cases: {known})")
        scn.cases = [c for c in scn.cases if c["id"] in set(cases)]
    lcmio.check_multicast_route()
    if not scn.plant_file.exists():
        raise DamperctlError(f"{scn.plant_file} missing: run `make gains`")
    plant_files = {}
    for case in scn.cases:
        p = scn.case_plant_file(case)
        if not p.exists():
            raise DamperctlError(f"{p} missing (case {case['id']}): run `make gains`")
        plant_files[case["id"]] = json.loads(p.read_text())
    plant_file = json.loads(scn.plant_file.read_text())
    name = name or scn.name
    outdir = out_root / name
    try:
        outdir.mkdir(parents=True, exist_ok=True)
        if Path(path).resolve() != (outdir / "scenario.yaml").resolve():  # what ran, with its limits (reports)
            shutil.copyfile(path, outdir / "scenario.yaml")
    except OSError as e:
        raise DamperctlError(f"{outdir}: cannot create: {e.strerror or e}") from None
    lock = lock_out(outdir)
    try:
        return _run_scenario(
            scn,
            outdir,
            name,
            plant_files,
            plant_file,
            progress,
            firmware_cmd,
            extra_sim_args,
            run_extra,
            extra,
            tolerant,
            resume,
            parallel,
        )
    except OSError as e:  # a full disk (ENOSPC) and the like: named; finished cases stay as written
        raise DamperctlError(
            f"{outdir}: {e.strerror or e}"
            f"{' (' + e.filename + ')' if getattr(e, 'filename', None) else ''}: the run stopped; "
            "the cases finished before are kept"
        ) from None
    finally:
        lock.close()


def _run_scenario(
    scn,
    outdir,
    name,
    plant_files,
    plant_file,
    progress,
    firmware_cmd,
    extra_sim_args,
    run_extra,
    extra,
    tolerant,
    resume,
    parallel=1,
):
    fw_cmd = firmware_cmd(outdir) if firmware_cmd else None
    resume = resume and firmware_cmd is None and run_extra is None
    runs, failed, retried, flagged = [], [], [], []
    timing = []  # lockstep re-send figures per run -> lockstep.json
    total = len(scn.roads) * len(scn.cases)
    bar = Progress(total, name, unit="runs", lines=False) if progress else None  # one line per case above it

    def say(msg):  # a line above the bar (or on stderr without one)
        if bar:
            bar.write(msg)
        else:
            print(msg, file=sys.stderr, flush=True)

    def one(k, road, case):
        """One (road, case): {"run", "failed", "retried", "flagged", "timing"} (each optional)."""
        res = {}
        t0 = time.monotonic()
        stem = f"{road['id']}__{case['id']}"
        digest = _digest(case_inputs(scn, road, case, extra_sim_args)) if firmware_cmd is None else None
        kept = _resumable(outdir, stem, digest) if resume else None
        if kept is not None:
            res["run"] = kept
            if progress:
                say(f"[{name} {k}/{total}] {road['id']:<14} {case['id']:<8} unchanged: kept (--resume)")
            if bar:
                bar.update()
            return res
        (outdir / f"{stem}.case.json").unlink(missing_ok=True)
        reason = None
        for attempt in (1, 2):
            try:
                log, summ = run_one(
                    scn, road, case, outdir, _port(k + 100 * attempt), extra_sim_args, firmware_cmd=fw_cmd
                )
                # the run judges itself (sil/verdict.py): its log's check and both sides' counters
                # (behind CAN also the bridge's, which name the CAN channels)
                extra_run = run_extra(outdir, case) if run_extra else {}
                scan = logfile.scan(log)
                judged = verdict.judge(check_log(log, scan=scan), summ, case, can=extra_run.get("can"))
                if judged["verdict"] == "failed":
                    kept = log.with_name(f"{stem}.rejected.lcmlog")
                    log.replace(kept)
                    raise RunFailed(f"{stem}: " + "; ".join(judged["reasons"]) + f" (log kept: {kept.name})")
                _, m = run_metrics(
                    road["type"],
                    lcmio.read_log(scan),
                    plant_files[case["id"]],
                    scn.rate_hz,
                    road["speed_kmh"] / 3.6 if road.get("speed_kmh") else None,
                )
                if m["steps"] != summ["steps"]:
                    # the log must hold every sample the simulator published: never compute
                    # metrics from a partial log
                    raise RunFailed(
                        f"{log.name}: the log holds {m['steps']} of the {summ['steps']} samples "
                        "the simulator published (logger lost messages)"
                    )
                if attempt == 2:  # the first attempt failed: say so in metrics.json, and flag the run
                    res["retried"] = {"road": road["id"], "case": case["id"], "reason": reason}
                    judged = {
                        **judged,
                        "verdict": "flagged",
                        "reasons": [f"attempt 1 failed: {reason}"] + judged["reasons"],
                    }
                reason = None
                break
            except DamperctlError as e:
                reason = str(e)
                if attempt == 1:
                    say(f"warning: {reason}; running it again")
        if reason is not None:
            (outdir / f"{stem}.lcmlog").unlink(missing_ok=True)  # no stale log beside the failure
            if not tolerant:
                raise DamperctlError(f"{stem} failed twice: {reason}")
            res["failed"] = {
                "road": road["id"],
                "case": case["id"],
                "controller": case["controller"],
                "attempts": 2,
                "reason": reason,
            }
            say(f"[{name} {k}/{total}] {road['id']:<14} {case['id']:<8} FAILED twice: {reason}")
            if bar:
                bar.update()
            return res
        (outdir / f"{stem}.partial.lcmlog").unlink(missing_ok=True)  # the retry made it whole
        (outdir / f"{stem}.rejected.lcmlog").unlink(missing_ok=True)
        run = {
            "road": road["id"],
            "case": case["id"],
            "controller": case["controller"],
            "plant": scn.case_plant_file(case).stem,
            "log": log.name,
            "metrics": m,
        }
        hits = past_bump_stop(m, plant_files[case["id"]])
        if hits:  # from the log and its plant file alone: `damperctl report` writes the same
            run["past_bump_stop"] = hits
        if scn.mode == "lockstep":  # the run's timing: not in metrics.json, which the logs reproduce
            res["timing"] = {"road": road["id"], "case": case["id"], **lockstep_stats(summ)}
        if judged["verdict"] == "flagged":  # (an ok run's entry is what `damperctl report` rebuilds from its log)
            run["verdict"], run["flags"] = "flagged", judged["reasons"]
            res["flagged"] = {"road": road["id"], "case": case["id"], "reasons": judged["reasons"]}
        run.update(extra_run)
        res["run"] = run
        if digest is not None:
            write_json_atomic(
                outdir / f"{stem}.case.json",
                {
                    "digest": digest,
                    "inputs": case_inputs(scn, road, case, extra_sim_args),
                    "log_bytes": log.stat().st_size,
                    "log_sha256": file_sha256(log),
                    "run": run,
                },
            )
        if progress:
            # speed factor: simulated time / wall time of this case (its log and metrics included);
            # lockstep re-sends only above 0.1 % of the samples (resent_text)
            wall = time.monotonic() - t0
            say(
                f"[{name} {k}/{total}] {road['id']:<14} {case['id']:<8} {summ['sim_s']:6.1f} s simulated "
                f"in {wall:5.1f} s ({summ['sim_s'] / wall if wall > 0 else 0:.1f}x real time), "
                f"{m['commands_missing']} commands missing"
                + resent_text(summ)
                + (f"; FLAGGED: {'; '.join(judged['reasons'])}" if judged["verdict"] == "flagged" else "")
            )
        if bar:
            bar.update()
        return res

    jobs = [(k, road, case) for k, (road, case) in enumerate(((r, c) for r in scn.roads for c in scn.cases), start=1)]
    if parallel > 1:  # cases side by side (PIL: each waits on its own emulator's round trip)
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(max_workers=parallel) as ex:
            results = list(ex.map(lambda j: one(*j), jobs))
    else:
        results = [one(*j) for j in jobs]
    for r in results:  # in the scenario's order, whatever finished first
        for key, lst in (
            ("run", runs),
            ("failed", failed),
            ("retried", retried),
            ("flagged", flagged),
            ("timing", timing),
        ):
            if key in r:
                lst.append(r[key])
    if bar:
        bar.close()
    result = {
        "scenario": name,
        "plant": scn.plant,
        "plant_sha256": plant_file["input_sha256"],
        "rate_hz": scn.rate_hz,
        "runs": runs,
        "units": units_table(runs),
        **(extra or {}),
    }
    if failed:
        result["failed"] = failed
    if retried:
        result["retried"] = retried
    if flagged:
        result["flagged"] = flagged
    write_json_atomic(outdir / "metrics.json", result)
    if timing:
        write_json_atomic(outdir / LOCKSTEP_JSON, {"scenario": name, "runs": timing})
    else:
        (outdir / LOCKSTEP_JSON).unlink(missing_ok=True)
    return result


def table(result) -> str:
    """The metrics table of a scenario: one row per run, every metric (lists joined by '/')."""
    from ..config.tables import text_table

    keys = []
    for r in result["runs"]:
        keys += [k for k in r["metrics"] if k not in keys]
    rows = [[r["road"], r["case"]] + [r["metrics"].get(k) for k in keys] for r in result["runs"]]
    return f"== {result['scenario']} ==\n" + text_table(["road", "case"] + keys, rows, left=2)


def watch(scenario, road_id, case_id, lcm_url: str, speed: float, out: Path):
    """One lockstep run of a scenario on a given LCM URL (for lcm-spy), capped at speed x real time
    (0: as fast as possible). road_id / case_id None: the scenario's last. Returns (log, summary)."""
    import dataclasses
    import re

    m = re.fullmatch(r"udpm://([0-9.]+):(\d+)\?ttl=0", lcm_url)
    if not m or m.group(1) != lcmio.GROUP:
        raise DamperctlError(f"--lcm-url '{lcm_url}': the runner uses udpm://{lcmio.GROUP}:PORT?ttl=0")
    lcmio.check_multicast_route()
    scn = load_scenario(scenario)
    road = next((r for r in scn.roads if r["id"] == road_id), None) if road_id else scn.roads[-1]
    case = next((c for c in scn.cases if c["id"] == case_id), None) if case_id else scn.cases[-1]
    if road is None or case is None:
        raise DamperctlError(f"{scenario}: no road '{road_id}' or case '{case_id}'")
    scn = dataclasses.replace(scn, mode="lockstep")
    out.mkdir(parents=True, exist_ok=True)
    print(f"watch: {scn.name} {road['id']} {case['id']} on {lcm_url} at {speed:g}x real time", file=sys.stderr)
    return run_one(scn, road, case, out, int(m.group(2)), extra_sim_args=("--max-speed", repr(speed)))
