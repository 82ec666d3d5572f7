"""The leaderboard of a benchmark suite (issue 24): out/suite/<suite>/index.html from scores.json
(sil/suite.py), through the package's one page builder (reports/html.py).

One row per controller: comfort, travel and tyre scores (ratios to passive, mean over the road
seeds with the 95 % interval), the share of the way from passive to the comfort bound where
``damperctl bound`` wrote one, the robustness verdict (out/robustness/<design>.json) and the
firmware cost (out/bench/target_cost.json) where those files exist. A design whose upper 95 %
bound of travel exceeds passive is flagged (row in red, "TRAVEL > passive")."""

from __future__ import annotations

from pathlib import Path

from .html import write_page


def interval_text(ti: dict, digits: int = 3) -> str:
    """'0.683 [0.581, 0.786]' (mean [lo, hi]); one sample: the value and '(n = 1)'; none: '-'."""
    if not ti or not ti.get("n"):
        return "-"
    if ti["n"] == 1:
        return f"{ti['mean']:.{digits}f} (n = 1)"
    return f"{ti['mean']:.{digits}f} [{ti['lo']:.{digits}f}, {ti['hi']:.{digits}f}]"


def leaderboard_rows(scores: dict) -> tuple:
    """(head, rows, row classes) of the leaderboard table."""
    head = [
        "model",
        "case",
        "controller",
        "actuator",
        "comfort",
        "travel",
        "tyre",
        "% of bound",
        "travel flag",
        "robustness",
        "firmware cost",
        "supervisor",
        "runs failed",
    ]
    rows, cls = [], []
    for c in scores["controllers"]:
        if c["role"] == "baseline":
            rows.append(
                [
                    c["model"],
                    {"text": c["case"], "cls": "l"},
                    "passive",
                    "-",
                    "1 (reference)",
                    "1 (reference)",
                    "1 (reference)",
                    "-",
                    "-",
                    "-",
                    "-",
                    "-",
                    c["runs_failed"],
                ]
            )
            cls.append("ref")
            continue
        h = c.get("headline", {})
        b = c.get("bound")
        bound = (
            f"{interval_text(b['pct_of_bound'], 1)} ({b['condition']})" if b and b["pct_of_bound"] else "no bound file"
        )
        rob = c.get("robustness")
        rob_cell = (
            {"text": "PASS" if rob["pass"] else "FAIL", "cls": "pass" if rob["pass"] else "fail"}
            if rob
            else "no robustness file"
        )
        fc = c.get("firmware_cost")
        cost = (
            f"{fc['controller_instructions']} instr, {fc['app_us_at_168mhz_lower_bound']:.2f} us app @168 MHz"
            if fc and fc.get("controller_instructions") is not None
            else "no cost file entry"
        )
        ext = c.get("external")
        if ext and ext.get("bench", {}).get("median_ns") is not None:
            cost = f"median step {ext['bench']['median_ns'] / 1e3:.2f} us (host bench, out of tree)"
        sup = supervisor_cell(c.get("supervisor"))
        flag = {"text": "TRAVEL > passive", "cls": "fail"} if c.get("travel_flag") else {"text": "ok", "cls": "pass"}
        n_flag = len(c.get("travel_flag_conditions", []))
        n_cond = len(c.get("conditions", []))
        rows.append(
            [
                c["model"],
                {"text": c["case"], "cls": "l"},
                {"text": c["controller"] + (f" (out of tree: {ext['dir']})" if ext else ""), "cls": "l"},
                c["actuator"],
                interval_text(h.get("comfort", {})),
                interval_text(h.get("travel", {})),
                interval_text(h.get("tyre", {})),
                bound,
                {"text": f"{flag['text']}; above passive on {n_flag} of {n_cond} conditions", "cls": flag["cls"]},
                rob_cell,
                cost,
                sup,
                c["runs_failed"],
            ]
        )
        cls.append("fail" if c.get("travel_flag") or c.get("verdict") == "FAIL" else "")
    return head, rows, cls


def supervisor_cell(sup) -> dict | str:
    """The leaderboard's supervisor cell: 'no trips', or the runs it tripped on and the fault."""
    if not sup or not sup.get("reported"):
        return "not reported"
    if not sup["runs_tripped"]:
        return {"text": f"no trips in {sup['reported']} runs", "cls": "pass"}
    return {
        "text": f"tripped on {sup['runs_tripped']} of {sup['reported']} runs ({sup['trips']} trips, "
        f"fault {sup['faults_text']}; at the end {', '.join(sup['states_at_end'])})",
        "cls": "fail",
    }


def suite_page(scores: dict, out: Path) -> Path:
    """Write out/index.html (the leaderboard, the acceptance on the ensemble means, every
    condition's figures) and return its path."""
    out = Path(out)
    run = scores.get("run", {})
    blocks = [
        {
            "p": [
                "Suite ",
                scores["suite"],
                f" version {scores['version']} (",
                scores["file"],
                ", sha256 ",
                scores["suite_sha256"][:12],
                f"): {scores['description']}",
            ]
        },
        {
            "p": f"Every figure is a ratio to the passive car of the model's scenario on the same car, road and "
            f"seed; scores are the mean over the {len(scores['seeds'])} road seeds "
            f"({', '.join(map(str, scores['seeds']))}) with the {100 * scores['confidence']:.0f} % interval "
            f"in brackets ({scores['interval']}). The headline averages, per seed, the roads "
            f"{', '.join(scores['score_roads'])} over their conditions and the parameter-box points. "
            "Lower is better for all three; a design whose upper 95 % bound of travel exceeds passive (1) "
            "is flagged. Deterministic roads (hump, payload, bias) run once: n = 1, no interval."
        },
        {"ul": [f"{k}: {v}" for k, v in scores["scores"].items()]},
        {"h2": "Leaderboard", "id": "leaderboard"},
    ]
    head, rows, cls = leaderboard_rows(scores)
    blocks.append({"table": (head, rows), "cls": cls, "id": "leaderboard-table"})
    for c in scores["controllers"]:
        if "verdict" in c:
            blocks.append(
                {
                    "p": f"Out-of-tree controller {c['case']} ({c['external']['dir']}) on model {c['model']}: "
                    f"{c['verdict']}" + ("" if not c["reasons"] else ":")
                }
            )
            if c["reasons"]:
                blocks.append({"ul": c["reasons"]})
    if run:
        blocks.append(
            {
                "p": f"{run['runs']} runs in {run['wall_s']:.0f} s ({run['runs_per_s']:.1f} runs/s on "
                f"{run['workers']} workers, {run['cluster']}; load average {run.get('loadavg_1min') or 0:.1f}); "
                f"{scores['runs_failed']} failed."
            }
        )
    acc = scores.get("acceptance", [])
    blocks.append({"h2": "Acceptance on the ensemble means", "id": "acceptance"})
    if acc:
        arows, acls = [], []
        for a in acc:
            ok = a["pass"]
            arows.append(
                [
                    a["model"],
                    {"text": a["case"], "cls": "l"},
                    a["road"],
                    {"text": a["metric"], "cls": "l"},
                    f"{a['op']} {a['limit']:g}" + (" x passive" if a["ref"] else " (absolute)"),
                    interval_text(a, 4),
                    {"text": "PASS" if ok else "FAIL", "cls": "pass" if ok else "fail"},
                    "yes" if a["upper_passes"] else "no",
                    {"text": a["source"], "cls": "l"},
                ]
            )
            acls.append("" if ok else "fail")
        blocks.append(
            {
                "p": "Each model scenario's limits whose road is a condition of the suite, at the nominal "
                "car: the mean over the seeds of the figure (worst corner / seat), its interval, PASS "
                "when the mean meets the limit; 'upper bound passes' says whether the whole interval "
                "does. Limits the batch path cannot figure (frf_check_db, log_mb, sa_bound_pct) are "
                "judged by `make run` only."
            }
        )
        blocks.append(
            {
                "table": (
                    [
                        "model",
                        "case",
                        "road",
                        "metric",
                        "limit",
                        "mean [95 % interval]",
                        "verdict",
                        "upper bound passes",
                        "source",
                    ],
                    arows,
                ),
                "cls": acls,
            }
        )
    else:
        blocks.append({"p": "no limits judged (suite file: limits: none)"})
    blocks.append({"h2": "Every condition", "id": "conditions"})
    crow, ccls = [], []
    for c in scores["controllers"]:
        for x in c.get("conditions", []):
            fl = x.get("travel", {}).get("hi", 0.0) > 1.0
            crow.append(
                [
                    c["model"],
                    {"text": c["case"], "cls": "l"},
                    x["condition"],
                    {"text": x["box_point"], "cls": "l"},
                    interval_text(x["comfort"]),
                    interval_text(x["travel"]),
                    interval_text(x["tyre"]),
                ]
            )
            ccls.append("fail" if fl else "")
    blocks.append(
        {"table": (["model", "case", "condition", "box point", "comfort", "travel", "tyre"], crow), "cls": ccls}
    )
    blocks.append({"h2": "Passive (absolute, nominal car)", "id": "passive"})
    prow = []
    for c in scores["controllers"]:
        if c["role"] != "baseline":
            continue
        for x in c.get("absolute", []):
            for k, ti in x.items():
                if k in ("road", "condition"):
                    continue
                prow.append([c["model"], x["condition"], {"text": k, "cls": "l"}, interval_text(ti, 5)])
    blocks.append({"table": (["model", "condition", "metric (SI)", "mean [95 % interval]"], prow)})
    return write_page(
        out / "index.html", f"damperctl suite {scores['suite']} v{scores['version']}: leaderboard", blocks
    )
