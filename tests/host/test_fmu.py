"""damperctl fmu (issue 24): the firmware controller as an FMI 2.0 co-simulation FMU.

Every design of the golden logs (tests/golden, one per firmware design) is exported, checked with
fmpy's validate_fmu, and driven by its golden log's SENSORS: it must answer each sample with the
logged COMMANDS within 1e-6 relative (float32; measured: bit-identical). The comparison is shown to
fail on a perturbed input and on a one-sample shift; a wrong step size and a mismatched plant are
refused with a named reason."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

from damperctl.logs import fmu as F  # noqa: E402
from damperctl.logs import fmu_replay as R  # noqa: E402
from damperctl.logs.export import safe  # noqa: E402
from damperctl.models import roles  # noqa: E402

pytestmark = pytest.mark.slow  # an FMU built and simulated per design (not in make test-fast)

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"
ALL = json.loads((GOLDEN / "MANIFEST.json").read_text())
# a design with a road-preview feedforward is refused (its FMU would lack the ROAD_PREVIEW input):
# test_preview_design_is_refused; every other golden log's design is exported and replayed
PREVIEW = sorted(
    {m["controller"] for m in ALL if F.has_preview(ROOT / "firmware" / "gen" / f"{m['controller']}_gains.h")}
)
MANIFEST = [m for m in ALL if m["controller"] not in PREVIEW]
DESIGNS = sorted({m["controller"] for m in MANIFEST})


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    d = tmp_path_factory.mktemp("fmu")
    cache: dict[str, Path] = {}

    def get(design: str) -> Path:
        if design not in cache:
            cache[design] = F.export_fmu(design, d / f"{design}.fmu", progress=False)
        return cache[design]

    return get


@pytest.mark.parametrize("entry", MANIFEST, ids=[m["log"] for m in MANIFEST])
def test_fmu_is_valid_and_reproduces_the_golden_commands(fmus, entry):
    path = fmus(entry["controller"])
    assert F.validate(path) == []
    log = GOLDEN / entry["log"]
    run = R.read_run(log)
    md = fmpy.read_model_description(str(path))
    ins = [v for v in md.modelVariables if v.causality == "input"]
    # inputs named and united from the plant the log ran (its sensors, by role)
    sensors = run.plant_json["sensors"]
    assert [v.name for v in ins] == [safe(s["name"]) for s in sensors]
    assert [v.unit for v in ins] == [roles.unit_of_row(s) for s in sensors]
    outs = R.output_map(md)
    acts = run.plant_json["actuators"]
    assert sorted(outs) == sorted(
        [f"force_{safe(a['name'])}" for a in acts]
        + [f"voltage_{safe(a['name'])}" for a in acts if a["type"] == "mr_damper"]
    )
    # force actuators: the firmware commands 0 V, so no voltage output is left out that carried one
    for i, a in enumerate(acts):
        if a["type"] != "mr_damper":
            assert np.all(run.voltage[:, i] == 0.0)
    c = R.check_fmu_against_log(path, log)
    assert c.samples == entry["samples"]
    assert c.compared == c.samples * len(outs)
    assert c.ok, (c.max_rel_err, c.mismatches[:5], c.mode_mismatches)
    assert c.max_rel_err <= R.REL_TOL
    # the run exercises the controller: commands are not all zero
    assert np.abs(run.force).max() > 0 or np.abs(run.voltage).max() > 0


def test_fmpy_simulate_fmu_gives_the_logged_commands(fmus):
    """fmpy's own co-simulation master (set inputs at t_k, doStep, record at t_k + dt): the output
    recorded at t_{k+1} is the command the firmware sent for the sample of t_k."""
    log = GOLDEN / "quarter_mr__clipped.lcmlog"
    run = R.read_run(log)
    path = fmus("quarter_hinf_clipped")
    md = fmpy.read_model_description(str(path))
    names = [v.name for v in md.modelVariables if v.causality == "input"]
    dt = 1e-3
    n = len(run.seq)
    sig = np.zeros(n, dtype=[("time", np.float64)] + [(nm, np.float64) for nm in names])
    sig["time"] = np.arange(n) * dt
    for i, nm in enumerate(names):
        sig[nm] = run.y[:, i]
    res = fmpy.simulate_fmu(
        str(path),
        step_size=dt,
        output_interval=dt,
        stop_time=(n - 1) * dt,
        input=sig,
        output=["force_suspension", "voltage_suspension", "mode"],
    )
    assert len(res) == n
    got_f = res["force_suspension"][1:]
    got_v = res["voltage_suspension"][1:]
    np.testing.assert_array_equal(got_f.astype(np.float32), run.force[: n - 1, 0])
    np.testing.assert_array_equal(got_v.astype(np.float32), run.voltage[: n - 1, 0])
    assert np.count_nonzero(run.voltage[:, 0]) > 10  # the clipped law switches in this run


def test_the_comparison_fails_on_a_perturbed_or_shifted_input(fmus):
    log = GOLDEN / "quarter_hinf__hinf.lcmlog"
    run = R.read_run(log)
    path = fmus("quarter_hinf")
    md = fmpy.read_model_description(str(path))
    names = R.output_map(md)
    # measurements 1e-4 relative off: the commands move by more than 1e-6
    out = R.step_fmu(path, (run.y * np.float32(1 + 1e-4)).astype(np.float32), 1e-3)
    c = R.compare(out, run, names)
    assert not c.ok and c.max_rel_err > 1e-5
    # one sample late (the delay a wrong co-simulation timing would add)
    y = np.vstack([np.zeros((1, run.y.shape[1]), np.float32), run.y[:-1]])
    c = R.compare(R.step_fmu(path, y, 1e-3), run, names)
    assert not c.ok


def test_a_step_other_than_the_firmware_period_is_refused(fmus):
    from fmpy.fmi2 import FMU2Slave

    path = fmus("quarter_hinf")
    md = fmpy.read_model_description(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=fmpy.extract(str(path)), modelIdentifier="quarter_hinf")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(0.0, 1e-3)
    with pytest.raises(Exception):  # noqa: B017 (fmpy's FMICallException: fmi2DoStep returned fmi2Error)
        fmu.doStep(1e-3, 2e-3)
    fmu.freeInstance()


def test_export_errors_name_the_file_and_the_reason(tmp_path):
    with pytest.raises(F.FmuError, match=r"nosuch_gains\.h: no such design"):
        F.export_fmu("nosuch", tmp_path / "x.fmu", progress=False)
    # the clipped design measures the damper force: the ideal-force car has no such sensor
    with pytest.raises(F.FmuError, match=r"quarter_car.json: sensors: the plant has 2 measurements, .* ny = 3"):
        F.export_fmu("quarter_hinf_clipped", tmp_path / "x.fmu", plant="quarter_car", progress=False)
    assert not (tmp_path / "x.fmu").exists()


def test_export_is_reproducible(fmus, tmp_path):
    a = fmus("quarter_hinf")
    b = F.export_fmu("quarter_hinf", tmp_path / "b.fmu", progress=False)
    assert a.read_bytes() == b.read_bytes()


@pytest.mark.parametrize("design", PREVIEW)
def test_preview_design_is_refused(tmp_path, design):
    with pytest.raises(F.FmuError, match="road-preview feedforward"):
        F.export_fmu(design, tmp_path / "x.fmu", progress=False)
    assert not (tmp_path / "x.fmu").exists()


def test_the_golden_logs_hold_a_preview_design():
    assert PREVIEW, "no golden log of a preview design: test_preview_design_is_refused tests nothing"
