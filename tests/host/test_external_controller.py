"""Bring your own C controller (issue 24): a broken out-of-tree controller is refused before any run
with a reason that names the file (compile error, wrong sizes, missing function, too slow for the
rate), through the command line too (no traceback). The runs over LCM (the example scores, a NaN
controller is failed by the firmware's supervisor): tests/integration/test_external_controller_lcm.py."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from damperctl.sil import external as X

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "controllers" / "skyhook_c"

GOOD_TAIL = """
void controller_oot_init(void) {}
const char *controller_oot_test(uint8_t ny, uint8_t nu) { (void)ny; (void)nu; return NULL; }
"""


def folder(tmp_path: Path, c_text: str | None = None, pre: str = "", **manifest) -> Path:
    d = tmp_path / "ctl"
    d.mkdir()
    m = yaml.safe_load((EXAMPLE / "controller.yaml").read_text())
    m.update(manifest)
    m["name"] = manifest.get("name", "my_ctl")
    (d / "controller.yaml").write_text(yaml.safe_dump(m))
    if c_text is None:
        shutil.copy(EXAMPLE / "controller.c", d / "controller.c")
    else:
        (d / "controller.c").write_text(pre + '#include <stddef.h>\n#include "controller.h"\n' + c_text)
    return d


def test_the_example_builds_and_is_cheap(tmp_path):
    c = X.build_controller(EXAMPLE, tmp_path / "build", progress=False)
    assert c.binary is not None and c.binary.is_file()
    assert c.bench["steps"] == X.BENCH_STEPS
    assert c.bench["median_ns"] < 0.05 * 1e6  # a few multiply-adds: far below 5 % of 1 ms
    out = subprocess.run([str(c.binary), "--list"], capture_output=True, text=True, check=True).stdout
    assert "skyhook_c" in out and "out_of_tree" in out


def test_a_compile_error_names_the_file_and_line(tmp_path):
    d = folder(
        tmp_path,
        GOOD_TAIL
        + "void controller_oot_update(const float *y, uint8_t ny, float *f, float *v, uint8_t nu)\n{ f[0] = y[0] +; }\n",
    )
    with pytest.raises(X.ControllerError, match=r"compiling failed(.|\n)*controller\.c:\d+"):
        X.build_controller(d, tmp_path / "b", progress=False)


def test_a_missing_function_is_named(tmp_path):
    d = folder(tmp_path, GOOD_TAIL)  # no controller_oot_update
    with pytest.raises(X.ControllerError, match=r"linking the bench(.|\n)*controller_oot_update"):
        X.build_controller(d, tmp_path / "b", progress=False)


def test_wrong_sizes_in_the_manifest(tmp_path):
    d = folder(tmp_path, ny=3)
    with pytest.raises(
        X.ControllerError,
        match=r"ny: the controller is written for 3 measurements, plant quarter_car has 2 .*wrong sizes",
    ):
        X.load(d)


def test_wrong_sizes_found_by_the_controllers_own_test(tmp_path):
    # the example is written for the quarter car (ny 2); on the half car (ny 4, nu 2) its test refuses
    d = folder(tmp_path, plant="half_car", u_max=[3000.0, 3000.0])
    m = yaml.safe_load((d / "controller.yaml").read_text())
    m.pop("ny"), m.pop("nu")
    (d / "controller.yaml").write_text(yaml.safe_dump(m))
    with pytest.raises(
        X.ControllerError, match=r"controller_oot_test\(4, 2\) refused plant half_car: skyhook_c needs ny = 2"
    ):
        X.build_controller(d, tmp_path / "b", progress=False)


def test_too_slow_for_the_rate(tmp_path):
    slow = GOOD_TAIL + (
        "#include <time.h>\n"
        "void controller_oot_update(const float *y, uint8_t ny, float *f, float *v, uint8_t nu)\n"
        "{ struct timespec a, b; (void)ny; (void)nu; (void)v; clock_gettime(CLOCK_MONOTONIC, &a);\n"
        "  do { clock_gettime(CLOCK_MONOTONIC, &b); } while ((b.tv_sec - a.tv_sec) * 1000000000L + (b.tv_nsec - a.tv_nsec) < 700000L);\n"
        "  f[0] = y[0]; }\n"
    )
    d = folder(tmp_path, slow, pre="#define _POSIX_C_SOURCE 200809L\n")
    X.BENCH_STEPS, steps = 200, X.BENCH_STEPS
    try:
        with pytest.raises(
            X.ControllerError, match=r"too slow for the rate: median step (7\d\d|[89]\d\d|\d{4,}) us .* budget 500 us"
        ):
            X.build_controller(d, tmp_path / "b", progress=False)
    finally:
        X.BENCH_STEPS = steps


def test_bad_manifest_and_cli_say_why_without_a_traceback(tmp_path):
    d = folder(tmp_path, plant="no_such_car")
    with pytest.raises(X.ControllerError, match=r"plant: no such plant file sim/plants/no_such_car.json"):
        X.load(d)
    r = subprocess.run(
        [sys.executable, "-m", "damperctl", "try", "--no-netns", "--controller", str(d)], capture_output=True, text=True
    )
    assert r.returncode == 2
    assert "no_such_car" in r.stderr and "Traceback" not in r.stderr
    d2 = tmp_path / "x"
    shutil.copytree(d, d2)
    m = yaml.safe_load((d2 / "controller.yaml").read_text())
    m["plant"] = "quarter_car"
    (d2 / "controller.yaml").write_text(yaml.safe_dump(m))
    (d2 / "controller.c").write_text("this is not C\n")
    r = subprocess.run(
        [sys.executable, "-m", "damperctl", "try", "--no-netns", "--controller", str(d2), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 1, r.stderr
    assert "FAIL (not built)" in r.stdout and "controller.c:1" in r.stdout and "Traceback" not in r.stderr + r.stdout


def test_a_scenario_case_names_an_external_controller(tmp_path):
    from damperctl.config.errors import ConfigError
    from damperctl.sil import external_run
    from damperctl.sil.scenario import load_scenario

    c = X.load(EXAMPLE)
    p = external_run.write_scenario(c, tmp_path, roads=["hump_70kmh"])
    scn = load_scenario(p)
    (case,) = [k for k in scn.cases if k["id"] == "skyhook_c"]
    assert Path(case["controller_dir"]) == EXAMPLE
    # the case's controller must be the folder's name, and the folder a controller folder
    bad = yaml.safe_load(p.read_text())
    bad["cases"][1]["controller"] = "other_name"
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match=r"cases\[1\]\.controller: must be the controller's name 'skyhook_c'"):
        load_scenario(p)
    bad["cases"][1]["controller_dir"] = str(tmp_path / "nowhere")
    p.write_text(yaml.safe_dump(bad))
    with pytest.raises(ConfigError, match=r"cases\[1\]\.controller_dir: .*controller.yaml: no such file"):
        load_scenario(p)
