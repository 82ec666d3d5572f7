"""Bring your own C controller over LCM (issue 24): the example out-of-tree controller
(examples/controllers/skyhook_c) scores with one documented command, through the same
firmware-in-the-loop path as the shipped designs; a controller whose output is NaN is failed by
the firmware's supervisor (FAULT_OUTPUT), named in the verdict, never a traceback."""

import json
import shutil
import subprocess
import sys

from .conftest import ROOT

PY = [sys.executable, "-m", "damperctl"]
EXAMPLE = ROOT / "examples" / "controllers" / "skyhook_c"


def _try(folder, out, road="hump_70kmh"):
    return subprocess.run(
        [*PY, "try", "--controller", str(folder), "--roads", road, "--out", str(out), "--json"],
        capture_output=True,
        text=True,
        timeout=900,
    )


def test_the_example_scores_with_one_command(tmp_path):
    mine = tmp_path / "my_controller"  # written outside the repository, as a user would
    shutil.copytree(EXAMPLE, mine)
    r = _try(mine, tmp_path / "o", road="iso_C_72kmh")
    assert r.returncode == 0, r.stdout + r.stderr
    v = json.loads(r.stdout[r.stdout.index("{") :])
    assert v["verdict"] == "PASS" and v["reasons"] == []
    (row,) = v["roads"]
    assert row["supervisor"]["faults"] == 0 and row["supervisor"]["state"] == "RUN"
    rat = row["ratio_to_passive"]
    # skyhook damping of the body on a random road: less body acceleration and travel than the
    # passive car (measured: W_k 0.914, travel 0.709, tyre load 0.995 of passive)
    assert 0.5 < rat["body_acc_wk_rms"] < 0.95, rat
    assert rat["susp_travel_rms"] < 1.0, rat
    assert (tmp_path / "o" / "verdict.json").is_file()


def test_a_nan_controller_is_failed_by_the_supervisor(tmp_path):
    d = tmp_path / "nan_ctl"
    shutil.copytree(EXAMPLE, d)
    (d / "controller.yaml").write_text((d / "controller.yaml").read_text().replace("name: skyhook_c", "name: nan_ctl"))
    src = (d / "controller.c").read_text()
    (d / "controller.c").write_text(src.replace("force[0] = -C_SKY * v_body;", "force[0] = -C_SKY * v_body * NAN;"))
    r = _try(d, tmp_path / "o")
    assert r.returncode == 1, r.stdout + r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    v = json.loads(r.stdout[r.stdout.index("{") :])
    assert v["verdict"] == "FAIL"
    (row,) = v["roads"]
    assert row["supervisor"]["faults"] > 0
    assert "OUTPUT" in row["supervisor"]["faults_text"]
    assert any("supervisor tripped" in x and "OUTPUT" in x for x in v["reasons"]), v["reasons"]
