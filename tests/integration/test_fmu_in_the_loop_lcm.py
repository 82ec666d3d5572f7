"""An FMU as the controller in the loop (issue 24): the FMU `damperctl fmu` exports, stepped at the
firmware rate by a bridge in the firmware's place over LCM (sil/fmu_bridge.py), gives the same
lockstep run as the firmware: every command identical. The comparison fails for an FMU of
another controller on the same car."""

from damperctl.logs.fmu import export_fmu
from damperctl.sil.fmu_bridge import in_the_loop

from .conftest import ROOT


def test_the_exported_fmu_reproduces_the_firmware_run(tmp_path):
    fmu = export_fmu("quarter_hinf", tmp_path / "q.fmu", progress=False)
    res = in_the_loop(
        fmu, ROOT / "scenarios" / "quarter_hinf.yaml", "hinf", tmp_path / "o", ["hump_70kmh"], progress=False
    )
    (r,) = res["roads"]
    assert res["ok"], r
    assert r["samples"] == 5000 and r["identical"] == 5000 and r["max_abs_diff"] == 0.0
    assert r["wk_fw"] == r["wk_fmu"] > 0


def test_an_fmu_of_another_controller_does_not(tmp_path):
    fmu = export_fmu("quarter_hinf_act", tmp_path / "a.fmu", plant="quarter_car", progress=False)
    res = in_the_loop(
        fmu, ROOT / "scenarios" / "quarter_hinf.yaml", "hinf", tmp_path / "o", ["hump_70kmh"], progress=False
    )
    (r,) = res["roads"]
    assert not res["ok"] and r["identical"] < r["samples"] and r["max_abs_diff"] > 1.0
