"""Acceptance limits live in the files: every shipped scenario's `limits:` loads, and a bad entry
is a ConfigError naming the file, the key and the value."""

import pytest

from damperctl.config.errors import ConfigError
from damperctl.reports import acceptance

ROOT_SCENARIOS = (
    "quarter_hinf",
    "quarter_passenger_hinf",
    "half_hinf",
    "half_passenger_hinf",
    "full_car_hinf",
    "quarter_mr",
    "building_el_centro",
)


def test_every_shipped_scenario_states_its_limits():
    for name in ROOT_SCENARIOS:
        lims = acceptance.scenario_limits(name)
        assert lims, f"scenarios/{name}.yaml has no limits"
        assert all(lim.scenario == name and lim.op in ("<=", "<") for lim in lims)
    q = {(x.road, x.metric): x for x in acceptance.scenario_limits("quarter_hinf")}
    assert (
        q[("iso_C_72kmh", "body_acc_wk_rms")].value == 0.70 and q[("iso_C_72kmh", "body_acc_wk_rms")].ref == "passive"
    )
    assert q[("accel_bias", "force_final")].ref is None  # absolute [N]
    mr = acceptance.limits_for("quarter_mr", "iso_C_72kmh", "body_acc_wk_rms", "active")
    assert [x.value for x in mr] == ["case:clipped"]
    assert acceptance.limits_for("quarter_hinf", "iso_C_72kmh", "body_acc_wk_rms", "passive") == []  # the reference


@pytest.mark.parametrize(
    "entry, key",
    [
        ({"road": "r", "metric": "m", "op": ">", "value": 1.0}, "limits[0].op"),
        ({"road": "r", "metric": "m", "op": "<=", "value": "one"}, "limits[0].value"),
        ({"road": "r", "metric": "m", "op": "<=", "value": 1.0, "index": -1}, "limits[0].index"),
        ({"road": "r", "metric": "m", "op": "<=", "value": 1.0, "cases": "hinf"}, "limits[0].cases"),
        ({"road": "r", "metric": "m", "op": "<=", "value": 1.0, "limt": 2}, "limits[0].limt"),
        ({"metric": "m", "op": "<=", "value": 1.0}, "limits[0].road"),
    ],
)
def test_a_bad_limit_names_file_key_and_value(tmp_path, entry, key):
    import yaml

    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump({"scenario": "s", "limits": [entry]}))
    with pytest.raises(ConfigError) as e:
        acceptance.load_limits(p)
    assert e.value.key == key and str(p) in str(e.value)


SCN = """scenario: {name}
plant: quarter_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {{id: iso_C_72kmh, type: iso, class: C, speed_kmh: 72.0, duration_s: 5.0, seed: 1}}
cases:
  - {{id: passive, controller: passive}}
  - {{id: hinf, controller: quarter_hinf}}
limits:
  - {{road: iso_C_72kmh, metric: susp_travel_rms, op: "<=", value: 1.0, source: no more travel than passive}}
  - {limit}
"""


@pytest.mark.parametrize(
    "source, tail",
    [
        # the word after the comma is a limit key: YAML gives ref null, an absolute limit of 1.1 N
        ("road holding, ref", "ref"),
        ("issue 23, see the bound", "see the bound"),
        ("robustness (N), index", "index"),
    ],
)
def test_an_unquoted_comma_in_a_limit_source_is_refused_at_load(tmp_path, source, tail):
    from damperctl.sil.scenario import load_scenario

    limit = f'{{road: iso_C_72kmh, metric: tyre_load_rms_ratio, op: "<=", value: 1.1, source: {source}}}'
    p = tmp_path / "commas.yaml"
    p.write_text(SCN.format(name="commas", limit=limit))
    head = source.split(",")[0]
    with pytest.raises(ConfigError) as e:
        load_scenario(p)  # the scenario loader, before any run
    err = e.value
    assert err.path == str(p) and err.key == "limits[1].source" and err.value == source
    assert f"key {tail!r} without a value" in err.problem and f'source: "{head}, {tail}"' in err.problem
    assert "line 13" in err.problem
    with pytest.raises(ConfigError, match=r"limits\[1\]\.source"):
        acceptance.load_limits(p)  # and every reader of limits (design files of `damperctl try` too)
    # quoted, the same text is one value and the scenario loads with the limit as written
    p.write_text(SCN.format(name="commas", limit=limit.replace(f"source: {source}", f'source: "{source}"')))
    load_scenario(p)
    lim = acceptance.load_limits(p)[1]
    assert lim.source == source and lim.ref == "passive" and lim.index is None
    # block style: a plain value holds commas
    p.write_text(
        SCN.format(name="commas", limit="").rstrip().removesuffix("-")
        + f"""
  - road: iso_C_72kmh
    metric: tyre_load_rms_ratio
    op: "<="
    value: 1.1
    source: {source}
"""
    )
    assert acceptance.load_limits(p)[1].source == source


def test_an_empty_value_in_a_limit_is_the_limit_checks_error(tmp_path):
    from damperctl.sil.scenario import load_scenario

    p = tmp_path / "empty.yaml"
    p.write_text(SCN.format(name="empty", limit='{road: iso_C_72kmh, metric: m, op: "<=", value: }'))
    with pytest.raises(ConfigError, match=r"limits\[1\]\.value: expected a number"):
        load_scenario(p)
