"""`damperctl try`'s scenario (workflow.write_try_scenario): the design runs on the car it was made
for, its actuator variant included (a design for the realistic actuator judged on the ideal one
would be judged on another car)."""

import yaml

from damperctl.synthesis.design import run_design
from damperctl.workflow import write_try_scenario


def _cases(root, tmp_path, name):
    d = run_design(root / "designs" / f"{name}.yaml")
    scn = yaml.safe_load(write_try_scenario(d, tmp_path).read_text())
    return {c["id"]: c for c in scn["cases"]}


def test_a_design_for_the_realistic_actuator_runs_on_it(root, tmp_path):
    cases = _cases(root, tmp_path, "quarter_hinf_act")
    assert cases["quarter_hinf_act"]["actuator"] == "realistic"
    assert "actuator" not in cases["passive"]


def test_an_ideal_actuator_design_names_no_variant(root, tmp_path):
    cases = _cases(root, tmp_path, "quarter_hinf")
    assert "actuator" not in cases["quarter_hinf"]
