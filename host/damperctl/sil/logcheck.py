"""Log integrity (damperctl check-log): sequence gaps, duplicates, out-of-order messages, per-channel
rate and jitter of the receive timestamps, and the cross-checks a complete SIL log must pass.

Every damperctl message starts with ``int64 utime, int64 seq`` after the 8-byte fingerprint
(actuator_command_t then ``int64 sample_seq``), so sequence numbers are read straight from the
bytes; fixed-size types are checked for fingerprint and exact length (every valid encoding has
the same length), the others (CONTROLLER_STATUS, RUN_INFO) are fully decoded.

Fails (``ok`` false) on: undecodable messages, gaps / duplicates / out-of-order seq in SENSORS,
TRUTH, COMMANDS (also by sample_seq), duplicates / out-of-order CONTROLLER_STATUS (its gaps are
warnings: statuses are telemetry, not re-sent), a log event number sequence
with holes, a missing RUN_INFO (unless allowed) or more than one, RUN_INFO after the first
sample, fewer/more samples than RUN_INFO's expected_samples, samples without their TRUTH or
their command, commands for unknown samples, a firmware that counted duplicate / out-of-order /
malformed input, receive timestamps stepping back by more than 1 s (smaller steps are wall-clock
adjustments: a warning), and optional rate / jitter limits.
Rates and jitter are reported, not judged, unless limits are given: in lockstep the loop runs
as fast as the machine lets it, so its receive rate is no property of the log.
"""

from __future__ import annotations

import math
import struct

import numpy as np

from ..config.errors import DamperctlError
from ..config import logrules as rules
from . import lcmio

SEQ_CHANNELS = ("SENSORS", "TRUTH", "COMMANDS", "CONTROLLER_STATUS", "ROAD_PREVIEW")
# channels whose seq gaps are warnings: telemetry never sent again (a lost status), a preview
# sensor's lost frames (its model's `loss`: the firmware falls back to feedback alone)
GAPPY_CHANNELS = ("CONTROLLER_STATUS", "ROAD_PREVIEW")
_Q1 = struct.Struct(">q")
# real-time runs (see check_log): unanswered samples allowed, as a fraction and as a stretch in a row
RT_MAX_UNANSWERED = 0.5  # two 1 kHz clocks beat: 10-20 % superseded is normal (measured 14 %)
RT_MAX_STRETCH_S = 0.1  # [s]
RT_MIN_STRETCH = 5  # [samples] FW_STALE_PERIODS


def _types():
    m = lcmio.msgs()
    return {
        "SENSORS": m.sensor_sample_t,
        "COMMANDS": m.actuator_command_t,
        "TRUTH": m.plant_truth_t,
        "CONTROLLER_STATUS": m.controller_status_t,
        "RUN_INFO": m.run_info_t,
        "PERIODS": m.period_block_t,
        "ROAD_PREVIEW": m.road_preview_t,
    }


def _fixed_len(t):
    """Length of every encoding of a type without strings or variable arrays, else None."""
    if "string" in t.__typenames__ or any(d and any(not isinstance(x, int) for x in d) for d in t.__dimensions__):
        return None
    return len(t().encode())


def _seq_stats(seqs, first_expected=0):
    """Gaps, duplicates, out-of-order of a sequence (in log order)."""
    seqs = np.asarray(seqs, dtype=np.int64)
    if seqs.size == 0:
        return {
            "first": None,
            "last": None,
            "gaps": 0,
            "missing": 0,
            "gap_ranges": [],
            "duplicates": 0,
            "out_of_order": 0,
        }
    out_of_order = int(np.sum(seqs[1:] < np.maximum.accumulate(seqs)[:-1])) if seqs.size > 1 else 0
    u = np.unique(seqs)
    duplicates = int(seqs.size - u.size)
    ranges = []
    lo = int(u[0])
    if first_expected is not None and lo > first_expected:
        ranges.append([first_expected, lo - 1])
    d = np.diff(u)
    for k in np.nonzero(d > 1)[0]:
        ranges.append([int(u[k]) + 1, int(u[k + 1]) - 1])
    return {
        "first": int(seqs[0]),
        "last": int(u[-1]),
        "gaps": len(ranges),
        "missing": int(sum(b - a + 1 for a, b in ranges)),
        "gap_ranges": ranges[:10],
        "duplicates": duplicates,
        "out_of_order": out_of_order,
    }


def _longest_run(mask) -> int:
    """Length of the longest run of True in a boolean array."""
    best = cur = 0
    for v in mask.tolist():
        cur = cur + 1 if v else 0
        best = max(best, cur)
    return best


def _timing(ts_us):
    """Receive rate and jitter of one channel from its log timestamps [us]."""
    t = np.asarray(ts_us, dtype=np.float64)
    if t.size < 2:
        return {
            "rate_hz": None,
            "interval_mean_ms": None,
            "jitter_std_ms": None,
            "interval_max_ms": None,
            "interval_p99_ms": None,
        }
    dt = np.diff(t) * 1e-3
    span = (t[-1] - t[0]) * 1e-6
    return {
        "rate_hz": float((t.size - 1) / span) if span > 0 else None,
        "interval_mean_ms": float(np.mean(dt)),
        "jitter_std_ms": float(np.std(dt)),
        "interval_max_ms": float(np.max(dt)),
        "interval_p99_ms": float(np.percentile(dt, 99)),
    }


def check_log(
    path,
    require_run_info=True,
    expect_rate=None,
    max_jitter_ms=None,
    max_clock_step_ms=rules.RULES["max_clock_step_ms"],
    require_truth=True,
    scan=None,
) -> dict:
    """Integrity report of one log: {"log", "ok", "problems": [...], "warnings": [...], "channels": {...}}.

    expect_rate {channel: Hz} (receive rate within 5 %), max_jitter_ms {channel: ms} (std of the
    receive intervals): optional limits, for real-time runs. Receive timestamps stepping back by at
    most max_clock_step_ms are a warning (wall-clock adjustments), larger steps a problem.
    require_truth False: a log without TRUTH (golden logs drop it) is no problem.
    A file that is no LCM log at all raises a named DamperctlError (logfile.LogError).
    scan: the log's logfile.scan when the caller has it (expanded)."""
    from . import logfile

    types = _types()
    fixed = {c: _fixed_len(t) for c, t in types.items()}
    fps = {c: t._get_packed_fingerprint() for c, t in types.items()}
    ch = {}
    problems, warnings = [], []
    run_infos, statuses = [], []
    eventnums, last_ts, backwards, back_max = [], None, 0, 0
    first_sample_event = None
    scan = logfile.scan(path) if scan is None else scan
    # the file itself: garbage, a cut last event, bad channel names (logfile.scan names them)
    problems += scan.defects
    # file order: event numbers and timestamps as written (PERIODS blocks are expanded in scan.events)
    for eventnum, ts in scan.file_events:
        eventnums.append(eventnum)
        if last_ts is not None and ts < last_ts:
            backwards += 1
            back_max = max(back_max, last_ts - ts)
        last_ts = ts
    for k, ev in enumerate(scan.events):
        c = ch.setdefault(ev.channel, {"n": 0, "bad": 0, "ts": [], "seq": [], "utime": [], "sample_seq": []})
        c["n"] += 1
        c["ts"].append(ev.timestamp)
        data = ev.data
        if ev.channel not in types:
            continue
        if data[:8] != fps[ev.channel] or (fixed[ev.channel] is not None and len(data) != fixed[ev.channel]):
            c["bad"] += 1
            continue
        if ev.channel in ("RUN_INFO", "CONTROLLER_STATUS", "PERIODS"):
            m = logfile.decode(types[ev.channel], data)
            if m is None or (ev.channel != "PERIODS" and m.encode() != data):
                # not the canonical encoding (bytes after the fields, a string without its NUL or
                # not UTF-8): what damperctl-fw-replay refuses too (tools/logfmt/logread.c)
                c["bad"] += 1
                continue
            if ev.channel == "RUN_INFO":
                run_infos.append((k, m))
                continue
            if ev.channel == "PERIODS":  # a block left unexpanded: scan.defects says why
                c["bad"] += 1
                continue
            statuses.append(m)
        utime, seq = logfile.SEQ_HEADER.unpack_from(data, 8)
        c["utime"].append(utime)
        c["seq"].append(seq)
        if ev.channel == "COMMANDS":
            c["sample_seq"].append(_Q1.unpack_from(data, 24)[0])
        if ev.channel == "SENSORS" and first_sample_event is None:
            first_sample_event = k

    report = {"log": str(path), "events": len(eventnums), "period_blocks": scan.blocks, "channels": {}}
    for name, c in sorted(ch.items()):
        r = {"count": c["n"], "undecodable": c["bad"], **_timing(c["ts"])}
        if c["bad"]:
            problems.append(f"{name}: {c['bad']} undecodable messages (bad fingerprint or length)")
        if name in SEQ_CHANNELS:
            # CONTROLLER_STATUS is telemetry beside the lockstep exchange (docs/INTERFACES.md): the
            # firmware announces itself before the run's recorder (the simulator) listens, and a
            # status lost on the wire is not sent again, so its gaps are warnings
            status = name in GAPPY_CHANNELS
            s = _seq_stats(c["seq"], first_expected=None if status else 0)
            r["seq"] = s
            for key, what in (
                ("missing", "missing (gaps)"),
                ("duplicates", "duplicated"),
                ("out_of_order", "out of order"),
            ):
                if s[key]:
                    extra = f", first gaps {s['gap_ranges'][:3]}" if key == "missing" else ""
                    (warnings if status and key == "missing" else problems).append(
                        f"{name}: {s[key]} seq {what}{extra}"
                    )
            if name in ("SENSORS", "TRUTH", "COMMANDS") and len(c["utime"]) > 1:
                u = np.diff(np.asarray(c["utime"], dtype=np.int64))
                r["utime_step_us"] = {"min": int(u.min()), "max": int(u.max())}
        report["channels"][name] = r
        if expect_rate and name in expect_rate:
            want = expect_rate[name]
            if r["rate_hz"] is None or abs(r["rate_hz"] - want) > 0.05 * want:
                problems.append(f"{name}: receive rate {r['rate_hz']} Hz, expected {want:g} Hz +- 5 %")
        if max_jitter_ms and name in max_jitter_ms and r["jitter_std_ms"] is not None:
            if r["jitter_std_ms"] > max_jitter_ms[name]:
                problems.append(f"{name}: jitter {r['jitter_std_ms']:.3f} ms > {max_jitter_ms[name]:g} ms")
    if max_jitter_ms or expect_rate:
        for name in set(max_jitter_ms or {}) | set(expect_rate or {}):
            if name not in ch:
                problems.append(f"{name}: no messages (a rate / jitter limit was given)")

    report["timestamp_steps_back"] = {"count": backwards, "max_ms": back_max * 1e-3}
    if backwards:
        # receive timestamps are wall time (CLOCK_REALTIME): on this VM the clock is stepped back by
        # a few ms now and then (measured: 1-6 ms, about once per 100 s of runs); the order of the
        # events is the receive order, and the seq checks judge that
        msg = f"receive timestamps go backwards {backwards} times, by up to {back_max * 1e-3:.3f} ms"
        if back_max * 1e-3 > max_clock_step_ms:
            problems.append(msg + f" (more than {max_clock_step_ms:g} ms: not a clock adjustment)")
        else:
            warnings.append(msg + " (a wall-clock adjustment)")
    en = np.asarray(eventnums, dtype=np.int64)
    if en.size and (np.any(np.diff(en) != 1)):
        problems.append(f"log event numbers are not consecutive ({int(np.sum(np.diff(en) != 1))} breaks)")

    # RUN_INFO: one, before the samples; the expected number of samples
    info = run_infos[0][1] if run_infos else None
    if not run_infos:
        (problems if require_run_info else warnings).append("no RUN_INFO: the log does not say what the run is")
    elif len(run_infos) > 1:
        problems.append(f"{len(run_infos)} RUN_INFO messages (one per run)")
    if run_infos and first_sample_event is not None and run_infos[0][0] > first_sample_event:
        problems.append("RUN_INFO after the first SENSORS message (published too late)")
    if info is not None:
        problems += rules.run_info_problems(info)
        report["run_info"] = {
            "scenario": info.scenario,
            "road": info.road_id,
            "case": info.case_id,
            "controller": info.controller,
            "mode": info.mode,
            "rate_hz": info.rate_hz,
            "expected_samples": info.expected_samples,
        }

    sensors = set(ch.get("SENSORS", {}).get("seq", []))
    truth = set(ch.get("TRUTH", {}).get("seq", []))
    answered = set(ch.get("COMMANDS", {}).get("sample_seq", []))
    n = len(sensors)
    # real time: the firmware steps on its own clock on the newest sample of each period (firmware/
    # main_sil.c), so samples superseded within a period are never answered and a period without a
    # sample repeats the last sample_seq; lockstep answers every sample exactly once
    realtime = info is not None and info.mode == "realtime"
    if info is not None and n != info.expected_samples:
        problems.append(
            f"SENSORS: {n} samples, RUN_INFO expects {info.expected_samples}"
            + (" (the end of the run is missing)" if n < info.expected_samples else "")
        )
    if not sensors:
        problems.append("no SENSORS messages: the log holds no run")
    if sensors and sensors != truth and (require_truth or truth):
        problems.append(
            f"TRUTH: {len(sensors - truth)} samples without truth, {len(truth - sensors)} truth without sample"
        )
    unanswered = sensors - answered
    if unanswered and realtime:
        seqs = np.array(sorted(sensors), dtype=np.int64)
        miss = np.array([q in unanswered for q in seqs.tolist()])
        longest = _longest_run(miss)
        limit = (
            max(RT_MIN_STRETCH, int(RT_MAX_STRETCH_S * info.rate_hz)) if math.isfinite(info.rate_hz) else RT_MIN_STRETCH
        )
        frac = len(unanswered) / n
        msg = f"COMMANDS: {len(unanswered)} of {n} samples unanswered ({100 * frac:.2f} %), at most {longest} in a row"
        if frac > RT_MAX_UNANSWERED or longest > limit:
            problems.append(
                msg + f" (real time allows {100 * RT_MAX_UNANSWERED:g} % and {limit} in a row: the "
                "firmware stopped or fell behind)"
            )
        else:
            warnings.append(msg + " (real time: samples superseded within a firmware period)")
    elif unanswered:
        problems.append(f"COMMANDS: {len(unanswered)} samples unanswered (first {sorted(unanswered)[:3]})")
    orphans = answered - sensors
    if realtime:
        orphans.discard(-1)  # commands of missed periods before the first sample
    if orphans:
        problems.append(
            f"COMMANDS: {len(orphans)} commands answer samples not in the log (first {sorted(orphans)[:3]})"
        )
    ss = _seq_stats(ch.get("COMMANDS", {}).get("sample_seq", []), first_expected=None)
    if ss["out_of_order"] or (ss["duplicates"] and not realtime):
        problems.append(f"COMMANDS: sample_seq {ss['duplicates']} duplicated, {ss['out_of_order']} out of order")
    elif ss["duplicates"]:
        warnings.append(
            f"COMMANDS: {ss['duplicates']} commands repeat a sample_seq (real time: periods without a new sample)"
        )
    if (
        info is not None
        and info.mode == "lockstep"
        and sensors
        and (not statuses or statuses[-1].last_sample_seq != max(sensors))
    ):
        # the firmware publishes a final status when it stops (firmware/main_sil.c), after its last command
        got = statuses[-1].last_sample_seq if statuses else None
        problems.append(
            f"CONTROLLER_STATUS: no final status after the last sample {max(sensors)} (last status "
            f"names sample {got}): the end of the log is missing"
        )
    if statuses:
        last = statuses[-1]
        report["firmware_status"] = {
            "steps": last.steps,
            "rx_duplicate": last.rx_duplicate,
            "rx_out_of_order": last.rx_out_of_order,
            "rx_malformed": last.rx_malformed,
            "faults": last.faults,
            "deadline_overruns": last.deadline_overruns,
            "rx_forged": last.rx_forged,
        }
        if last.rx_duplicate or last.rx_out_of_order or last.rx_malformed or last.rx_oversized or last.rx_forged:
            problems.append(
                f"firmware received bad input: rx_duplicate {last.rx_duplicate}, rx_out_of_order "
                f"{last.rx_out_of_order}, rx_malformed {last.rx_malformed}, rx_oversized {last.rx_oversized}, "
                f"rx_forged {last.rx_forged}"
            )
    report["ok"] = not problems
    report["problems"] = problems
    report["warnings"] = warnings
    return report


def assert_log_ok(path, **kw) -> dict:
    """For the runner, after each run: raises DamperctlError naming every problem of the log."""
    r = check_log(path, **kw)
    if not r["ok"]:
        raise DamperctlError(f"{path}: log integrity check failed:\n  " + "\n  ".join(r["problems"]))
    return r


def format_report(r) -> str:
    blocks = f", {r['period_blocks']} PERIODS blocks expanded" if r.get("period_blocks") else ""
    lines = [f"{r['log']}: {'OK' if r['ok'] else 'FAIL'} ({r['events']} events in the file{blocks})"]
    if "run_info" in r:
        i = r["run_info"]
        lines.append(
            f"  run: {i['scenario']} / {i['road']} / {i['case']} ({i['controller']}, {i['mode']}, "
            f"{i['rate_hz']:g} Hz, {i['expected_samples']} samples expected)"
        )
    head = (
        f"  {'channel':<18} {'count':>7} {'bad':>4} {'rate Hz':>9} {'mean ms':>8} {'jitter ms':>9} {'max ms':>8}"
        f"  {'seq first..last':>16} {'missing':>7} {'dup':>4} {'ooo':>4}"
    )
    lines.append(head)
    f = lambda v, p=3: "-" if v is None else f"{v:.{p}f}"  # noqa: E731
    for name, c in r["channels"].items():
        s = c.get("seq")
        seq = f"{s['first']}..{s['last']}" if s and s["first"] is not None else "-"
        lines.append(
            f"  {name:<18} {c['count']:>7} {c['undecodable']:>4} {f(c['rate_hz'], 1):>9} "
            f"{f(c['interval_mean_ms']):>8} {f(c['jitter_std_ms']):>9} {f(c['interval_max_ms']):>8}  "
            f"{seq:>16} {s['missing'] if s else '-':>7} {s['duplicates'] if s else '-':>4} "
            f"{s['out_of_order'] if s else '-':>4}"
        )
    lines += [f"  problem: {p}" for p in r["problems"]]
    lines += [f"  warning: {w}" for w in r["warnings"]]
    return "\n".join(lines)
