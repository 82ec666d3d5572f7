"""Bad parameter, design and scenario files: errors name file, key and value; nothing written."""
import re
import subprocess
import sys

import pytest

from damperctl.config.errors import ConfigError
from damperctl.config.params import load_params
from damperctl.sil.scenario import load_scenario


@pytest.mark.parametrize("old, new, key, value", [
    ("  m: 900.0 ", "  mass_typo: 900.0 ", "parameters.mass_typo", "900.0"),     # unknown
    ("  c_t: 1100.0 ", "  # c_t removed ", "parameters.c_t", "None"),            # missing
    ("  m_t: 90.0 ", "  m_t: -90.0 ", "parameters.m_t", "-90.0"),                # out of range
    ("  k: 18615.0 ", "  k: stiff ", "parameters.k", "'stiff'"),                 # wrong type
    ("tyre: stiff ", "tyre: bouncy ", "tyre", "'bouncy'"),                       # bad variant
    ("    used: 18615.0", "    used: 18000.0", "corrections[0].used", "18000.0"),  # stale correction
])
def test_param_errors_name_file_key_value(edited_params, old, new, key, value):
    p = edited_params(old, new)
    with pytest.raises(ConfigError) as e:
        load_params(p)
    msg = str(e.value)
    assert str(p) in msg and key in msg and value in msg, msg


def test_scenario_errors(tmp_path, root):
    text = (root / "scenarios" / "quarter_hinf.yaml").read_text()
    p = tmp_path / "quarter_hinf.yaml"
    p.write_text(text.replace("class: C", "class: Z"))
    with pytest.raises(ConfigError, match=r"roads\[1\]\.class.*'Z'"):
        load_scenario(p)
    p.write_text(text.replace("speed_kmh: 72.0", "speed_kmh: -72.0"))
    with pytest.raises(ConfigError, match=r"roads\[1\]\.speed_kmh.*-72.0"):
        load_scenario(p)
    p.write_text(text.replace("substeps: 10", "substeps: 10\nsubstep: 3"))
    with pytest.raises(ConfigError, match=r"substep: unknown key"):
        load_scenario(p)


def test_gains_with_bad_design_writes_nothing(tmp_path, root):
    bad = tmp_path / "quarter_hinf.yaml"
    text = (root / "designs" / "quarter_hinf.yaml").read_text()
    bad.write_text(re.sub(r"\ngamma_factor: [0-9.]+", "\ngamma_factor: 0.5", text))
    assert bad.read_text() != text
    fw, plants = tmp_path / "fw", tmp_path / "plants"
    r = subprocess.run([sys.executable, "-m", "damperctl", "gains", str(bad), "--firmware-out", str(fw),
                        "--plants-out", str(plants)], capture_output=True, text=True, cwd=root)
    assert r.returncode == 2
    assert "gamma_factor" in r.stderr and "0.5" in r.stderr and str(bad) in r.stderr
    assert not fw.exists() and not plants.exists()
