"""A small sweep over preview sensor noise and road seed (the axes of sweeps/quarter_preview_sweep.yaml)
through the in-process SIL's preview path, run as a Dask task runs it (sil.sweep.run_points): the
feedback alone is untouched by the preview noise (no sensor), the preview design beats it with a
clean sensor and loses some of that with 10 mm of height noise; the bound figures are the mean and
Student-t interval over the seeds of 100 (1 - ratio) / (1 - bound) against the bound of the
design's own preview time, and none where there is no bound."""

import json
import math

import pytest
from scipy import stats

from damperctl.config.errors import ConfigError
from damperctl.reports.sweep_bound import bound_figures, bound_table
from damperctl.sil import sweep as sw

SWEEP = """
sweep: {name}
designs:
  - {{scenario: sweeps/scenarios/quarter_preview_times.yaml, case: hinf, id: T0}}
  - {{scenario: sweeps/scenarios/quarter_preview_times.yaml, case: preview_t010, id: T010}}
baseline: passive
road: iso_C_72kmh
duration_s: 15.0
sampling: grid
axes:
  preview_noise_m: [0.0, 0.01]
  road_seed: [11, 12]
"""


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    d = tmp_path_factory.mktemp("psweep")
    p = d / "psweep.yaml"
    p.write_text(SWEEP.format(name="psweep"))
    sweep = sw.load_sweep(p)
    rows = sw.run_points(sw.plan(sweep), sw.points(sweep))
    return sweep, rows


def by(rows, run, noise, seed):
    (r,) = [x for x in rows if x["run"] == run and x["preview_noise_m"] == noise and x["road_seed"] == seed]
    assert r["status"] == "ok", r.get("message")
    return r


def test_preview_noise_axis_reaches_the_preview_runs_only(small):
    sweep, rows = small
    assert len(rows) == 4 * 3  # 4 points x (passive, T0, T010)
    for seed in (11, 12):
        # no preview sensor on the feedback alone: the noise axis changes nothing, bit for bit
        assert by(rows, "T0", 0.0, seed)["wk_ratio"] == by(rows, "T0", 0.01, seed)["wk_ratio"]
        clean, noisy = (by(rows, "T010", n, seed)["wk_ratio"] for n in (0.0, 0.01))
        fb = by(rows, "T0", 0.0, seed)["wk_ratio"]
        assert clean < fb - 0.08  # 0.1 s of preview: ~0.53 against the feedback's ~0.67
        assert noisy > clean + 0.02  # 10 mm of height noise costs comfort (measured ~0.04)


def test_bound_figures_over_seeds(small, tmp_path):
    sweep, rows = small
    (tmp_path / "bounds").mkdir()
    bound = {
        "road": "ISO C",
        "speed_kmh": 72.0,
        "no_preview": {"wk_ratio": 0.6},
        "preview": [{"t_s": 0.1, "wk_ratio": 0.45}],
    }
    (tmp_path / "bounds" / "quarter_car.json").write_text(json.dumps(bound))
    fig = bound_figures(rows, sweep, out_root=tmp_path)
    assert fig["conditions"] == ["preview_noise_m"]
    d = {x["design"]: x for x in fig["designs"]}
    assert d["T0"]["preview_s"] == 0.0 and d["T010"]["preview_s"] == pytest.approx(0.1)
    for name, b in (("T0", 0.6), ("T010", 0.45)):
        for e in d[name]["rows"]:
            noise = e["condition"]["preview_noise_m"]
            wk = [by(rows, name, noise, s)["wk_ratio"] for s in (11, 12)]
            pct = [100 * (1 - w) / (1 - b) for w in wk]
            assert e["bound"] == b and e["seeds"] == [11, 12]
            m, s = sum(pct) / 2, abs(pct[0] - pct[1]) / math.sqrt(2)
            h = stats.t.ppf(0.975, 1) * s / math.sqrt(2)
            assert e["pct_of_bound"]["mean"] == pytest.approx(m)
            assert e["pct_of_bound"]["lo"] == pytest.approx(m - h) and e["pct_of_bound"]["hi"] == pytest.approx(m + h)
            assert e["wk_ratio"]["mean"] == pytest.approx(sum(wk) / 2)
    md, html = bound_table(fig)
    assert md.count("\n") == 2 + 4 and "% of the way to the bound" in md and "<table>" in html
    # no bound of that preview time (only 0.05 s in the file), or no file: no percentage, never a guess
    bound["preview"] = [{"t_s": 0.05, "wk_ratio": 0.5}]
    (tmp_path / "bounds" / "quarter_car.json").write_text(json.dumps(bound))
    fig = bound_figures(rows, sweep, out_root=tmp_path)
    t010 = next(x for x in fig["designs"] if x["design"] == "T010")
    assert all(e["bound"] is None and e["pct_of_bound"] is None for e in t010["rows"])
    fig = bound_figures(rows, sweep, out_root=tmp_path / "nowhere")
    assert all(e["bound"] is None for x in fig["designs"] for e in x["rows"])


def test_preview_noise_axis_needs_a_preview_design(tmp_path):
    p = tmp_path / "nopreview.yaml"
    p.write_text(
        SWEEP.format(name="nopreview").replace(
            "  - {scenario: sweeps/scenarios/quarter_preview_times.yaml, case: preview_t010, id: T010}\n", ""
        )
    )
    with pytest.raises(ConfigError, match=r"axes\.preview_noise_m.*no design case of this sweep has a road preview"):
        sw.load_sweep(p)
