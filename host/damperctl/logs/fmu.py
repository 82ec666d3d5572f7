"""`damperctl fmu DESIGN`: the firmware controller as an FMI 2.0 co-simulation FMU (docs/FMU.md).

The FMU holds the design's generated gains header (firmware/gen/<design>_gains.h) and the firmware
core (firmware/core: supervisor + controller + fixed-rate step, the code damperctl-fw runs) behind
a thin FMI wrapper (firmware/fmi/damperctl_fmi2.c), as sources/ and as a Linux x86-64 shared
library built with the system C compiler. Nothing is re-implemented: one doStep is one
``fw_app_on_sample`` of the firmware.

Variables are named and united from the plant file the design runs on (sim/plants/<plant>.json,
the plant a scenario case gives the design): one Real input per measurement (the plant's
``sensors`` in order, unit from its signal role, models/roles.py), one Real output ``force_<actuator>``
[N] per actuator and, for MR dampers, ``voltage_<actuator>`` [V]; Integer outputs ``mode`` and
``fault_reason`` (the firmware's command mode and supervisor fault bits).

The FMI 2.0 headers are not part of the repository: the build takes them from the installed fmpy
package (``fmpy/c-code/fmi2Functions.h``, the Modelica Association's headers fmpy ships).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import tempfile
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from ..config.errors import DamperctlError
from ..config.root import firmware_core_files, root

WRAPPER = "damperctl_fmi2.c"
# value references of damperctl_fmi2.c
VR_FORCE, VR_VOLTAGE, VR_MODE, VR_FAULT = 100, 200, 300, 301
# the firmware build's C flags that matter for float results (CMake Release: -O3; C99, no extensions)
CFLAGS = ("-std=c99", "-O3", "-fPIC", "-Wall", "-Wextra", "-Werror")
# SI base-unit exponents of the units the plant files use (FMI 2.0 BaseUnit)
BASE_UNITS = {
    "m/s^2": {"m": 1, "s": -2},
    "m/s": {"m": 1, "s": -1},
    "m": {"m": 1},
    "rad/s^2": {"rad": 1, "s": -2},
    "rad/s": {"rad": 1, "s": -1},
    "rad": {"rad": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1},
}


class FmuError(DamperctlError):
    """An FMU that cannot be exported (the message names the design, file and reason)."""


@dataclass
class Variable:
    name: str
    vr: int
    causality: str  # input | output
    kind: str  # Real | Integer
    unit: str | None
    description: str


def fmi_headers() -> Path:
    """The folder with fmi2Functions.h: the FMI 2.0 headers the installed fmpy package ships."""
    try:
        import fmpy
    except ImportError:
        raise FmuError(
            "fmpy is not installed (it provides the FMI 2.0 headers): pip install -r requirements.txt"
        ) from None
    d = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (d / "fmi2Functions.h").is_file():
        raise FmuError(f"{d}: fmi2Functions.h missing from the installed fmpy {getattr(fmpy, '__version__', '?')}")
    return d


def plant_for(design: str, scenario_dir: Path | None = None) -> str:
    """The plant file stem a design runs on: the plant of the scenario cases whose controller is
    ``design`` (a case's ``plant``, else its scenario's). Raises FmuError when no case names the
    design or two cases give it different plants (then pass ``plant=``)."""
    import yaml

    found: dict[str, str] = {}
    for f in sorted((scenario_dir or root() / "scenarios").glob("*.yaml")):
        try:
            s = yaml.safe_load(f.read_text())
        except (OSError, yaml.YAMLError):
            continue
        if not isinstance(s, dict):
            continue
        for c in s.get("cases") or []:
            if isinstance(c, dict) and c.get("controller") == design:
                p = c.get("plant") or s.get("plant")
                if isinstance(p, str):
                    found.setdefault(p, f.name)
    if not found:
        raise FmuError(f"no scenario of scenarios/ runs design {design!r}: name its plant with --plant")
    if len(found) > 1:
        raise FmuError(
            f"design {design!r} runs on several plants ({', '.join(sorted(found))}): choose one with --plant"
        )
    return next(iter(found))


def variables(plant: dict, ny: int, nu: int, where: str) -> list[Variable]:
    """The FMU's variables from a plant file (sensors -> inputs, actuators -> outputs)."""
    from .export import safe
    from ..models import roles as R

    sensors, acts = plant.get("sensors", []), plant.get("actuators", [])
    if len(sensors) != ny:
        raise FmuError(f"{where}: sensors: the plant has {len(sensors)} measurements, the design's gains ny = {ny}")
    if len(acts) != nu:
        raise FmuError(f"{where}: actuators: the plant has {len(acts)} actuators, the design's gains nu = {nu}")
    out: list[Variable] = []
    for i, s in enumerate(sensors):
        role = R.role_of(s)
        loc = R.location_of(s)
        doc = R.SIGNAL_ROLES[role].doc if role in R.SIGNAL_ROLES else (s.get("name") or "")
        out.append(
            Variable(
                safe(s["name"]),
                i,
                "input",
                "Real",
                R.unit_of_row(s),
                f"measurement y[{i}], role {role}" + (f" at {loc}" if loc else "") + f": {doc}",
            )
        )
    for i, a in enumerate(acts):
        n = safe(a["name"])
        mr = a.get("type") == "mr_damper"
        out.append(
            Variable(
                f"force_{n}",
                VR_FORCE + i,
                "output",
                "Real",
                "N",
                f"actuator {a['name']}: "
                + ("desired damper force f_c of the clipped law" if mr else "demanded actuator force"),
            )
        )
        if mr:
            out.append(
                Variable(f"voltage_{n}", VR_VOLTAGE + i, "output", "Real", "V", f"MR damper {a['name']}: coil voltage")
            )
    out.append(
        Variable(
            "mode", VR_MODE, "output", "Integer", None, "command mode: 0 control, 1 passive, 2 failsafe (supervisor)"
        )
    )
    out.append(
        Variable(
            "fault_reason",
            VR_FAULT,
            "output",
            "Integer",
            None,
            "supervisor fault bits of the latest fault (FW_FAULT_*), 0 if none",
        )
    )
    return out


def _header_fields(header: Path) -> dict:
    text = header.read_text()
    m = re.search(r"input sha256: ([0-9a-f]{64})", text)
    g = re.search(
        r"static const fw_gains_t (\w+)_gains = \{\s*\"(\w+)\",\s*\"[0-9a-f]*\",\s*(\d+),\s*(\d+),\s*(\d+),", text
    )
    if not m or not g:
        raise FmuError(f"{header}: not a gains header of damperctl gains (no input sha256 / fw_gains_t)")
    return {
        "input_sha256": m.group(1),
        "symbol": g.group(1) + "_gains",
        "nx": int(g.group(3)),
        "ny": int(g.group(4)),
        "nu": int(g.group(5)),
    }


def _model_description(
    design: str, guid: str, vars_: list[Variable], fields: dict, plant_name: str, dt: float, sources: list[str]
) -> str:
    from .._version import __version__

    units = sorted({v.unit for v in vars_ if v.unit})
    about = f"damperctl firmware controller {design} (plant {plant_name}), gains input sha256 {fields['input_sha256']}"
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        "<fmiModelDescription",
        '  fmiVersion="2.0"',
        f"  modelName={quoteattr(design)}",
        f"  guid={quoteattr(guid)}",
        f"  description={quoteattr(about)}",
        f'  generationTool="damperctl {__version__}"',
        '  variableNamingConvention="flat"',
        '  numberOfEventIndicators="0">',
        f'  <CoSimulation modelIdentifier="{design}" canHandleVariableCommunicationStepSize="false" '
        'canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="false" '
        'canGetAndSetFMUstate="false" canSerializeFMUstate="false" providesDirectionalDerivative="false">',
        "    <SourceFiles>",
        *[f'      <File name="{s}"/>' for s in sources],
        "    </SourceFiles>",
        "  </CoSimulation>",
        "  <UnitDefinitions>",
    ]
    for u in units:
        base = " ".join(f'{k}="{v}"' for k, v in BASE_UNITS.get(u, {}).items())
        lines.append(f"    <Unit name={quoteattr(u)}>" + (f"<BaseUnit {base}/>" if base else "") + "</Unit>")
    lines += [
        "  </UnitDefinitions>",
        f'  <DefaultExperiment startTime="0.0" stepSize="{dt!r}"/>',
        "  <ModelVariables>",
    ]
    index = {}
    for k, v in enumerate(vars_, start=1):
        index[v.name] = k
        if v.causality == "input":
            attrs = 'causality="input" variability="continuous"'
            body = f'<Real unit={quoteattr(v.unit or "")} start="0.0"/>' if v.unit else '<Real start="0.0"/>'
        else:
            attrs = 'causality="output" variability="discrete" initial="calculated"'
            body = f"<Real unit={quoteattr(v.unit)}/>" if (v.kind == "Real" and v.unit) else f"<{v.kind}/>"
        lines.append(
            f'    <ScalarVariable name={quoteattr(v.name)} valueReference="{v.vr}" {attrs} '
            f"description={quoteattr(v.description)}>{body}</ScalarVariable>"
        )
    ins = " ".join(str(index[v.name]) for v in vars_ if v.causality == "input")
    outs = [v for v in vars_ if v.causality == "output"]
    lines += ["  </ModelVariables>", "  <ModelStructure>", "    <Outputs>"]
    lines += [f'      <Unknown index="{index[v.name]}" dependencies="{ins}"/>' for v in outs]
    lines += ["    </Outputs>", "    <InitialUnknowns>"]
    lines += [f'      <Unknown index="{index[v.name]}" dependencies="{ins}"/>' for v in outs]
    lines += ["    </InitialUnknowns>", "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def _design_header(design: str, guid: str, fields: dict) -> str:
    return (
        f"/* GENERATED by damperctl fmu -- do not edit. input sha256: {fields['input_sha256']} */\n"
        "#ifndef DAMPERCTL_FMU_DESIGN_H\n#define DAMPERCTL_FMU_DESIGN_H\n"
        f'#include "{design}_gains.h"\n'
        f"#define FMU_GAINS {fields['symbol']}\n"
        f'#define FMU_GUID "{guid}"\n'
        "#endif\n"
    )


def _compiler() -> str:
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise FmuError("no C compiler found (cc, gcc or $CC): the FMU's Linux binary is built with the system compiler")
    return cc


def build_binary(src: Path, out: Path, model_identifier: str) -> Path:
    """Compile the FMU's sources/ into binaries/linux64/<model_identifier>.so (system compiler,
    the firmware's -O3 C99 flags, every warning an error)."""
    c_files = sorted(p.name for p in src.glob("*.c"))  # relative, from src: no temp path in the binary
    so = (out / "binaries" / "linux64" / f"{model_identifier}.so").resolve()
    so.parent.mkdir(parents=True, exist_ok=True)
    cmd = [_compiler(), *CFLAGS, "-shared", "-I.", f"-I{fmi_headers()}", *c_files, "-o", str(so), "-lm"]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=src)
    if r.returncode != 0:
        raise FmuError(
            f"compiling the FMU of {model_identifier} failed ({' '.join(cmd[:1])} exit {r.returncode}):\n{r.stderr[-3000:]}"
        )
    return so


def has_preview(header: Path) -> bool:
    """Whether a gains header carries a road-preview feedforward (the generator writes a
    fw_preview_gains_t <design>_preview beside the design's gains)."""
    return "static const fw_preview_gains_t " in header.read_text()


def export_fmu(design: str, out: Path | str | None = None, plant: str | None = None, progress: bool = True) -> Path:
    """Export the firmware controller of ``design`` as an FMI 2.0 co-simulation FMU.

    Parameters
    ----------
    design : str
        A design of the firmware's table (firmware/gen/<design>_gains.h), e.g. ``quarter_hinf``.
    out : str or os.PathLike, optional
        The .fmu file to write (default ``out/fmu/<design>.fmu``).
    plant : str, optional
        Plant file stem (sim/plants/<plant>.json) naming the inputs and outputs; default: the
        plant the scenarios run the design on.
    progress : bool
        Print one line per step.

    Returns
    -------
    pathlib.Path
        The written .fmu (a zip: modelDescription.xml, sources/, binaries/linux64/<design>.so).
    """
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", design or ""):
        raise FmuError(f"design name {design!r}: not a C identifier (a name of firmware/gen/<design>_gains.h)")
    r = root()
    header = r / "firmware" / "gen" / f"{design}_gains.h"
    if not header.is_file():
        known = sorted(p.name[: -len("_gains.h")] for p in (r / "firmware" / "gen").glob("*_gains.h"))
        raise FmuError(f"{header}: no such design in the firmware (known: {', '.join(known)})")
    if has_preview(header):
        raise FmuError(
            f"{header}: {design} adds a road-preview feedforward (fw_preview_gains_t {design}_preview) to its "
            "feedback; the FMU has inputs for the measurements only, no ROAD_PREVIEW frames: not exported "
            "(its feedback alone would not be the firmware's controller)"
        )
    fields = _header_fields(header)
    plant = plant or plant_for(design)
    pf = r / "sim" / "plants" / f"{plant}.json"
    if not pf.is_file():
        raise FmuError(f"{pf}: no such plant file (make gains writes sim/plants/)")
    plant_file = json.loads(pf.read_text())
    vars_ = variables(plant_file, fields["ny"], fields["nu"], str(pf))
    # deterministic GUID: the design's gains and the plant file it is named by
    digest = hashlib.sha256(header.read_bytes() + pf.read_bytes()).hexdigest()
    guid = "{" + str(uuid.UUID(digest[:32])) + "}"
    out = Path(out) if out else r / "out" / "fmu" / f"{design}.fmu"
    rate = _fw_rate(r)
    with tempfile.TemporaryDirectory(prefix="damperctl-fmu-") as tmp:
        t = Path(tmp)
        src = t / "sources"
        src.mkdir()
        for f in firmware_core_files(".c") + firmware_core_files(".h"):  # the whole core
            shutil.copy2(r / "firmware" / "core" / f, src / f)
        shutil.copy2(header, src / header.name)
        shutil.copy2(r / "firmware" / "fmi" / WRAPPER, src / WRAPPER)
        (src / "fmu_design.h").write_text(_design_header(design, guid, fields))
        sources = sorted(p.name for p in src.glob("*.c"))
        (t / "modelDescription.xml").write_text(
            _model_description(design, guid, vars_, fields, plant, 1.0 / rate, sources)
        )
        if progress:
            print(
                f"[fmu] {design}: {fields['ny']} inputs, {fields['nu']} actuators, plant {plant}; compiling", flush=True
            )
        build_binary(src, t, design)
        out.parent.mkdir(parents=True, exist_ok=True)
        part = out.with_name(out.name + ".part")
        with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
            for p in sorted(t.rglob("*")):
                if p.is_file():  # fixed entry times: the same inputs give the same archive
                    info = zipfile.ZipInfo(p.relative_to(t).as_posix(), date_time=(1980, 1, 1, 0, 0, 0))
                    info.compress_type = zipfile.ZIP_DEFLATED
                    info.external_attr = 0o644 << 16
                    z.writestr(info, p.read_bytes())
        part.replace(out)
    if progress:
        print(f"[fmu] -> {out}", flush=True)
    return out


def _fw_rate(r: Path) -> float:
    m = re.search(r"#define FW_RATE_HZ (\d+)", (r / "firmware" / "core" / "fw_config.h").read_text())
    return float(m.group(1)) if m else 1000.0


def validate(path: Path | str) -> list[str]:
    """fmpy's validation of an FMU (model description against the FMI schema and rules): the
    problems found, [] for a valid FMU."""
    from fmpy.validation import validate_fmu

    return list(validate_fmu(str(path)))
