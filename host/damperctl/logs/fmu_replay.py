"""Drive an FMU with the logged SENSORS of a SIL run and compare its outputs with the logged COMMANDS.

The reference is the firmware's own answer as it went over LCM (a golden log of tests/golden or a
run's log): each SENSORS message, in seq order (a re-sent sample once), is one FMU step; the
COMMANDS message answering it (same ``sample_seq``) is what the FMU must output. Tolerance
(issue 24): float32, 1e-6 relative, with the golden replay's 1e-6 absolute floor for values at 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..config.errors import DamperctlError

REL_TOL = 1e-6
ABS_FLOOR = 1e-6  # [N], [V]: as the golden replay (tests/golden/README.md)


@dataclass
class LoggedRun:
    """A log's sensor samples and the firmware's commands for them (one row per sample).

    Attributes
    ----------
    controller, plant : str
        RUN_INFO's firmware controller and plant file stem.
    plant_json : dict
        The plant file the simulator ran (RUN_INFO).
    seq : numpy.ndarray
        Sample seq, shape (n,), increasing.
    t : numpy.ndarray
        Sample time [s] (utime / 1e6), shape (n,).
    y : numpy.ndarray
        Measurements (float32, SI, plant sensor order), shape (n, ny).
    force, voltage : numpy.ndarray
        Logged command [N], [V] for each sample (float32), shape (n, nu).
    mode : numpy.ndarray
        Logged command mode, shape (n,).
    """

    controller: str
    plant: str
    plant_json: dict
    seq: np.ndarray
    t: np.ndarray
    y: np.ndarray
    force: np.ndarray
    voltage: np.ndarray
    mode: np.ndarray


def read_run(log: Path | str) -> LoggedRun:
    """The SENSORS and answering COMMANDS of a log (see the module doc)."""
    from ..sil import lcmio, runinfo

    log = Path(log)
    info = runinfo.read(log)
    if info is None:
        raise DamperctlError(f"{log}: no RUN_INFO")
    msgs = lcmio.read_log(log)
    sensors: dict[int, object] = {}
    for s in msgs["SENSORS"]:
        sensors.setdefault(int(s.seq), s)
    cmds: dict[int, object] = {}
    for c in msgs["COMMANDS"]:
        cmds.setdefault(int(c.sample_seq), c)
    seqs = sorted(sensors)
    missing = [q for q in seqs if q not in cmds]
    if not seqs or missing:
        raise DamperctlError(f"{log}: {len(missing)} of {len(seqs)} samples have no COMMANDS answer")
    ny = int(sensors[seqs[0]].n_y)
    nu = int(cmds[seqs[0]].n_u)
    y = np.array([list(sensors[q].y)[:ny] for q in seqs], dtype=np.float32)
    force = np.array([list(cmds[q].force)[:nu] for q in seqs], dtype=np.float32)
    voltage = np.array([list(cmds[q].voltage)[:nu] for q in seqs], dtype=np.float32)
    mode = np.array([int(cmds[q].mode) for q in seqs])
    t = np.array([int(sensors[q].utime) for q in seqs], dtype=np.int64) / 1e6
    return LoggedRun(
        str(info["controller"]),
        str(info["plant"]),
        dict(info["plant_file"]),
        np.array(seqs),
        t,
        y,
        force,
        voltage,
        mode,
    )


@dataclass
class Comparison:
    """FMU outputs against the logged commands."""

    samples: int
    compared: int  # values compared (force and voltage entries of every sample)
    bit_identical: int
    max_rel_err: float
    mismatches: list = field(default_factory=list)  # (sample index, name, fmu value, logged value)
    mode_mismatches: int = 0

    @property
    def ok(self) -> bool:
        return not self.mismatches and self.mode_mismatches == 0


def compare(out: dict[str, np.ndarray], run: LoggedRun, names: dict[str, tuple[str, int]]) -> Comparison:
    """out: {FMU output name: values per sample}; names: {output name: ("force"|"voltage", i)}."""
    mism, ident, n, worst = [], 0, 0, 0.0
    for name, (what, i) in names.items():
        ref = getattr(run, what)[:, i].astype(np.float64)
        got = np.asarray(out[name], dtype=np.float64)
        err = np.abs(got - ref)
        bad = err > np.maximum(REL_TOL * np.abs(ref), ABS_FLOOR)
        n += len(ref)
        ident += int(np.sum(got.astype(np.float32) == ref.astype(np.float32)))
        rel = err / np.maximum(np.abs(ref), ABS_FLOOR)
        worst = max(worst, float(rel.max()) if len(rel) else 0.0)
        for k in np.flatnonzero(bad)[:5]:
            mism.append((int(k), name, float(got[k]), float(ref[k])))
    mode_bad = int(np.sum(np.asarray(out["mode"]) != run.mode)) if "mode" in out else 0
    return Comparison(len(run.seq), n, ident, worst, mism, mode_bad)


def output_map(model_description) -> dict[str, tuple[str, int]]:
    """{FMU output name: ("force"|"voltage", actuator index)} from its value references."""
    from .fmu import VR_FORCE, VR_VOLTAGE

    m = {}
    for v in model_description.modelVariables:
        if v.causality != "output" or v.type != "Real":
            continue
        vr = int(v.valueReference)
        if VR_FORCE <= vr < VR_VOLTAGE:
            m[v.name] = ("force", vr - VR_FORCE)
        elif VR_VOLTAGE <= vr < VR_VOLTAGE + 100:
            m[v.name] = ("voltage", vr - VR_VOLTAGE)
    return m


def step_fmu(fmu_path: Path | str, y: np.ndarray, dt: float) -> dict[str, np.ndarray]:
    """Step an FMU once per row of y (set the inputs, read the outputs, doStep), with fmpy's
    FMU2Slave: {output name: value per row}, the command answering each row."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu_path))
    ins = [v for v in md.modelVariables if v.causality == "input"]
    outs = [v for v in md.modelVariables if v.causality == "output"]
    if len(ins) != y.shape[1]:
        raise DamperctlError(f"{fmu_path}: {len(ins)} inputs, the log has {y.shape[1]} measurements")
    unzipdir = extract(str(fmu_path))
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipdir,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="damperctl_replay",
    )
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    in_vr = [v.valueReference for v in ins]
    real_out = [v for v in outs if v.type == "Real"]
    int_out = [v for v in outs if v.type == "Integer"]
    res = {v.name: np.empty(len(y)) for v in outs}
    t = 0.0
    try:
        for k in range(len(y)):
            fmu.setReal(in_vr, [float(x) for x in y[k]])
            rv = fmu.getReal([v.valueReference for v in real_out])
            iv = fmu.getInteger([v.valueReference for v in int_out]) if int_out else []
            for v, x in zip(real_out, rv):
                res[v.name][k] = x
            for v, x in zip(int_out, iv):
                res[v.name][k] = x
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=dt)
            t = (k + 1) * dt
        fmu.terminate()
    finally:
        fmu.freeInstance()
    return res


def check_fmu_against_log(fmu_path: Path | str, log: Path | str) -> Comparison:
    """Drive the FMU with the log's SENSORS and compare with its COMMANDS (module doc)."""
    from fmpy import read_model_description

    run = read_run(log)
    md = read_model_description(str(fmu_path))
    dt = float(md.defaultExperiment.stepSize)
    out = step_fmu(fmu_path, run.y, dt)
    return compare(out, run, output_map(md))
