"""Same controller on every machine (docs/DESIGN_NOTES.md, "Shipped controllers"):

- the structural decisions of synthesis and realization have margin: the same realized order and
  closed-loop response (within 0.01 dB) under other OpenBLAS kernels and thread counts, run in
  subprocesses (only this test's children get OPENBLAS_*; a kernel is tried only where the CPU
  has its instructions, and a value the machine already set is respected);
- the order decision itself: a clean gap cuts, an HSV inside the band keeps every state;
- the shipped headers are the ones the current inputs stamp (no source change landed without
  `make gains`), and `damperctl gains --check` tells a changed header apart (exit 1, with the
  design and the difference).
"""

import json
import os
import platform
import subprocess
import sys

import numpy as np

from damperctl.codegen import generate
from damperctl.codegen.realize import HSV_KEEP, HSV_ZERO, numerical_order, realize

DESIGNS = ["quarter_hinf", "half_passenger_hinf"]  # modal; block (a repeated pole pair)
FRF_TOL_DB = 0.01

_PROBE = r"""
import json, sys, warnings
warnings.filterwarnings("ignore")
import numpy as np
from damperctl.codegen.gains import firmware_controller
from damperctl.codegen.generate import loop_figures
from damperctl.synthesis.design import run_design
out = {}
for name in sys.argv[1:]:
    d = run_design(f"designs/{name}.yaml")
    Kd, _, _, _, real = firmware_controller(d, "force")
    rho, sig, f = loop_figures(d, real.original_form())
    out[name] = {"order": real.order, "form": real.form, "groups": [list(g) for g in real.groups],
                 "gamma": d.gamma, "sigma_db": sig.tolist(), "notes": real.notes}
json.dump(out, sys.stdout)
"""


def _cpu_flags():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def _variants():
    """(label, env) of the kernels x thread counts this machine can run."""
    preset = os.environ.get("OPENBLAS_CORETYPE")
    if preset:  # the machine chose its kernel (older ones misbehave there): threads only
        kernels = [preset]
    elif platform.machine() in ("x86_64", "AMD64"):
        flags = _cpu_flags()
        kernels = [k for k, need in (("Sandybridge", "avx"), ("Haswell", "avx2")) if need in flags]
    else:
        kernels = [None]  # arm64 and others: the default kernel, thread counts only
    out = []
    for k in kernels:
        for t in ("1", "2"):
            env = {key: v for key, v in os.environ.items() if not key.startswith("OPENBLAS_")}
            if k:
                env["OPENBLAS_CORETYPE"] = k
            env["OPENBLAS_NUM_THREADS"] = t
            out.append((f"{k or 'default'}/{t} thread(s)", env))
    return out


def test_synthesis_and_realization_do_not_flip_with_blas(root):
    variants = _variants()
    assert len(variants) >= 2
    res = {}
    for label, env in variants:
        p = subprocess.run(
            [sys.executable, "-c", _PROBE, *DESIGNS], cwd=root, env=env, capture_output=True, text=True, timeout=600
        )
        assert p.returncode == 0, f"{label}: {p.stderr[-2000:]}"
        res[label] = json.loads(p.stdout)
    ref_label = next(iter(res))
    ref = res[ref_label]
    for label, r in res.items():
        for name in DESIGNS:
            a, b = ref[name], r[name]
            assert b["order"] == a["order"], f"{name}: order {b['order']} under {label}, {a['order']} under {ref_label}"
            assert b["form"] == a["form"] and b["groups"] == a["groups"], f"{name}: structure differs under {label}"
            assert b["notes"] == [], f"{name} under {label}: {b['notes']}"
            db = float(np.max(np.abs(np.array(b["sigma_db"]) - np.array(a["sigma_db"]))))
            assert db <= FRF_TOL_DB, f"{name}: closed loop differs by {db:.3g} dB under {label} vs {ref_label}"
            assert abs(b["gamma"] / a["gamma"] - 1) < 1e-4, f"{name}: gamma {b['gamma']} vs {a['gamma']} ({label})"


def test_order_decision_needs_a_clean_gap():
    s0 = np.array([1.0, 0.3, 1e-5])
    cut = numerical_order(np.r_[s0, 1e-16, 3e-17])
    assert cut.order == 3 and cut.clean
    inside = numerical_order(np.r_[s0, np.sqrt(HSV_ZERO * HSV_KEEP), 1e-16])
    # the band's state stays, the one at the noise floor goes (balancing it scales it by 1e8)
    assert inside.order == 4 and not inside.clean and "no clean gap" in inside.note
    assert numerical_order(np.r_[s0, 10 * HSV_KEEP]).order == 4


def test_realize_drops_an_exactly_non_minimal_state():
    """A controller with a state the output cannot see (structurally zero HSV): dropped; the same
    controller with that state weakly coupled inside the band: kept, with a note."""
    A = np.diag([0.9, 0.5, 0.7])
    B = np.array([[1.0], [0.5], [1.0]])
    C = np.array([[1.0, 1.0, 0.0]])
    D = np.zeros((1, 1))
    r = realize(A, B, C, D)
    assert r.order == 2 and not r.notes
    C2 = C.copy()
    C2[0, 2] = 3e-10  # HSV of the third state ~1e-10 x the largest: inside [HSV_ZERO, HSV_KEEP]
    r2 = realize(A, B, C2, D)
    assert r2.order == 3 and r2.notes and "no clean gap" in r2.notes[0]


def test_realize_with_a_band_state_and_a_structural_zero_keeps_the_poles():
    """HSVs in the band AND at the noise floor (the full car's W_u 7 Hz trial: its realization came
    out with eigenvalues 1.2-2.7): the band state is kept, the unobservable one dropped, and the
    realized controller has the minimal controller's poles."""
    A = np.diag([0.9, 0.5, 0.7, 0.8])
    B = np.array([[1.0], [0.5], [1.0], [1.0]])
    C = np.array([[1.0, 1.0, 3e-10, 0.0]])  # state 3: inside the band; state 4: unobservable
    D = np.zeros((1, 1))
    r = realize(A, B, C, D, anti_windup=False)
    assert r.order == 3 and r.notes and "3 of 4 states kept" in r.notes[0]
    assert np.allclose(np.sort(np.linalg.eigvals(r.A).real), [0.5, 0.7, 0.9], atol=1e-9)


def test_shipped_headers_are_stamped_by_the_current_inputs(root):
    """Every design's committed header carries the input stamp of today's files and generator:
    a change of a parameter or design file or of any generator module without `make gains` (and a
    commit of the regenerated header) fails here."""
    fw = root / "firmware" / "gen"
    for p in sorted((root / "designs").glob("*.yaml")):
        digest = generate.input_hash(generate.design_inputs(p))
        for name, _ in generate.variant_names(p):
            f = fw / f"{name}_gains.h"
            assert f.is_file(), f"{f} not shipped: run make gains and commit it"
            assert generate.header_stamp(f) == digest, (
                f"{f.name}: stamped {generate.header_stamp(f)[:12]}, inputs now {digest[:12]}: run `make gains`, "
                "commit firmware/gen and sim/plants, then `make golden`"
            )


def test_gains_check_tells_a_changed_header(tmp_path, root):
    fw = tmp_path / "fw"
    fw.mkdir()
    for f in ("quarter_hinf_gains.h", "quarter_hinf_clipped_gains.h"):
        (fw / f).write_text((root / "firmware" / "gen" / f).read_text())
    cmd = [
        sys.executable,
        "-m",
        "damperctl",
        "gains",
        "--check",
        "designs/quarter_hinf.yaml",
        "--firmware-out",
        str(fw),
        "--json",
        str(tmp_path / "check.json"),
    ]
    ok = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    row = json.loads((tmp_path / "check.json").read_text())["designs"]["quarter_hinf"]
    assert set(row) >= {"identical", "order", "shipped_order", "max_frf_db", "rho", "shipped_rho"}
    assert row["order"] == row["shipped_order"] and row["max_frf_db"] <= FRF_TOL_DB
    # every entry of the shipped C 2 % larger (the controller's gain): another controller, named
    # with its difference
    h = fw / "quarter_hinf_gains.h"
    text = h.read_text()
    i = text.index("quarter_hinf_C[")
    j, k = text.index("{", i) + 1, text.index("}", i)
    vals = [float(v.strip().rstrip("f")) for v in text[j:k].split(",")]
    h.write_text(text[:j] + ", ".join(f"{v * 1.02:.9g}f" for v in vals) + text[k:])
    bad = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    assert bad.returncode == 1, bad.stderr
    assert "quarter_hinf:" in bad.stderr and " dB" in bad.stderr
    row = json.loads((tmp_path / "check.json").read_text())["designs"]["quarter_hinf"]
    assert not row["identical"] and row["max_frf_db"] > FRF_TOL_DB
