"""The measured figures quoted in design-file headers and in docs/DESIGN_NOTES.md's quarter_mr
table are those of the last `damperctl run` (out/<scenario>/metrics.json): a changed controller
that is not re-measured, or a quote copied from an old run, fails here.

Header lines: ``# SIL <scenario> <road> <case>: W_k 0.834, travel 0.964, tyre 1.067 x passive``
(ratios to the scenario's passive case on that road, rounded to 3 decimals; W_k of the case's
comfort role, the worst seat when the car has seats, else the body: models.roles.comfort_role;
a per-wheel or per-seat figure its worst entry, as the acceptance limits count it). Without a run
of the scenario under out/ (a fresh checkout) the comparison is skipped, and says so."""

import json
import re

import pytest

from damperctl.config.root import root

LINE = re.compile(r"^# SIL (\w+) (\w+) (\w+): W_k ([0-9.]+), travel ([0-9.]+), tyre ([0-9.]+) x passive", re.M)
ROW = re.compile(r"^\| `?(\w+)`? \| ([0-9.]+) \| ([0-9.]+) \| ([0-9.]+) \| (-?[0-9.]+) % \|", re.M)
TOL = 0.002  # quoted to 3 decimals; a regenerated header may move the last digit
KEYS = ("comfort W_k", "susp_travel_rms", "tyre_load_rms_ratio")


def _comfort_key(scenario, case):
    """The metric key of the comfort figure of a scenario's case (its plant file's comfort role)."""
    from damperctl.models import metric_table as T
    from damperctl.models import roles as R
    from damperctl.sil.scenario import load_scenario

    scn = load_scenario(root() / "scenarios" / f"{scenario}.yaml")
    c = next(c for c in scn.cases if c["id"] == case)
    pf = json.loads(scn.case_plant_file(c).read_text())
    role = R.comfort_role(R.tagged_outputs(pf))
    return next(
        m.key
        for m in T.metrics_for(T.plant_kind(pf), "log")
        if m.role == role and m.stat == "rms" and m.weighting == "wk"
    )


def _worst_ratio(a, p):
    a, p = (a if isinstance(a, list) else [a]), (p if isinstance(p, list) else [p])
    return max(x / y for x, y in zip(a, p))


def _ratios(scenario, road, case):
    p = root() / "out" / scenario / "metrics.json"
    if not p.exists():
        pytest.skip(f"{p.relative_to(root())} missing: run `damperctl run scenarios/{scenario}.yaml` first")
    m = json.loads(p.read_text())
    runs = {(r["road"], r["case"]): r["metrics"] for r in m["runs"]}
    assert (road, case) in runs, f"{p}: no run {road}/{case}"
    keys = (_comfort_key(scenario, case),) + KEYS[1:]
    return [_worst_ratio(runs[(road, case)][k], runs[(road, "passive")][k]) for k in keys], m


def _quotes():
    out = []
    for p in sorted((root() / "designs").glob("*.yaml")):
        for mt in LINE.finditer(p.read_text()):
            out.append((p.name, mt.group(1), mt.group(2), mt.group(3), [float(v) for v in mt.groups()[3:]]))
    return out


def test_every_semiactive_design_quotes_its_figures():
    quoted = {q[0] for q in _quotes()}
    semi = [p.name for p in (root() / "designs").glob("*.yaml") if "method: semiactive" in p.read_text()]
    assert semi, "no semi-active design files"
    assert set(semi) <= quoted, f"design files without a `# SIL ...` line: {sorted(set(semi) - quoted)}"


@pytest.mark.parametrize("quote", _quotes(), ids=lambda q: f"{q[0]}:{q[3]}")
def test_design_header_figures_match_last_run(quote):
    name, scenario, road, case, vals = quote
    measured, _ = _ratios(scenario, road, case)
    for k, q, v in zip(KEYS, vals, measured):
        assert abs(q - v) <= TOL, f"designs/{name}: {k} quoted {q}, last run {v:.4f}"


def test_design_notes_table_matches_last_run():
    """docs/DESIGN_NOTES.md, section quarter_mr: | case | W_k | travel | tyre | % of bound |."""
    text = (root() / "docs" / "DESIGN_NOTES.md").read_text()
    sec = text[text.index("## quarter_mr") :]
    sec = sec[: sec.find("\n## ", 4)]
    rows = ROW.findall(sec)
    assert len(rows) >= 6, "quarter_mr table missing from docs/DESIGN_NOTES.md"
    for case, *vals in rows:
        measured, m = _ratios("quarter_mr", "iso_C_72kmh", case)
        for k, q, v in zip(KEYS, vals[:3], measured):
            assert abs(float(q) - v) <= TOL, f"DESIGN_NOTES {case}: {k} quoted {q}, last run {v:.4f}"
        b = m.get("semiactive_bound")
        assert b is not None, "out/quarter_mr/metrics.json has no semiactive_bound entry"
        if case in b["cases"]:
            assert abs(float(vals[3]) - b["cases"][case]["pct_of_bound"]) <= 1.0, case
