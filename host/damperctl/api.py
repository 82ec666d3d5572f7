"""The public Python API of damperctl (re-exported by ``damperctl/__init__.py``).

Data path, in the order a user meets it:

    load_car      params/*.yaml            -> Plant (M, C, K, signals)
    design        designs/*.yaml or a dict -> Design (continuous K, discrete Kd, gamma)
    bode, sigma, road_response, margins, robustness, linear_metrics, comfort_bound   (linear analysis)
    simulate      Design + road            -> SimResult   (in-process: firmware core + plant, no LCM)
    run_scenario  scenarios/*.yaml         -> metrics dict (firmware + simulator over LCM)
    try_design    designs/*.yaml           -> Verdict (`damperctl try`: build, run, judge)
    read_log, read_metrics                 -> logs and metrics.json

Units are SI everywhere (m, s, N, kg, Hz for frequencies); arrays are numpy arrays with the
shapes each docstring states.
"""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any, Union

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    import control
    from matplotlib.figure import Figure

    from .models.plant import Plant
    from .synthesis.design import Design

PathLike = Union[str, "os.PathLike[str]"]

__all__ = [
    "FrequencyResponse",
    "LogRun",
    "RoadResponse",
    "Sigma",
    "SimResult",
    "bode",
    "build_controller",
    "comfort_bound",
    "design",
    "export_fmu",
    "linear_metrics",
    "load_car",
    "margins",
    "project_root",
    "read_log",
    "read_metrics",
    "road_response",
    "robustness",
    "run_scenario",
    "sigma",
    "simulate",
    "sweep",
    "try_controller",
    "try_design",
]


def project_root(path: PathLike | None = None) -> Path:
    """The project folder damperctl works in (``params/``, ``designs/``, ``scenarios/``, ``out/``).

    Parameters
    ----------
    path : str or os.PathLike, optional
        Set the project folder to this one (as ``damperctl --root``). Without it, the folder is
        ``$DAMPERCTL_ROOT``, else the working directory or its nearest parent holding
        ``scenarios/`` and ``params/``.

    Returns
    -------
    pathlib.Path
        The project folder.
    """
    from .config.root import root, set_root

    if path is not None:
        set_root(str(path))
    return Path(root())


def _resolve(path: PathLike) -> Path:
    p = Path(path)
    return p if p.is_absolute() or p.exists() else project_root() / p


# --- cars and designs -----------------------------------------------------------------------------


def load_car(
    path: PathLike, parameters: Mapping[str, float] | None = None, variants: Mapping[str, str] | None = None
) -> Plant:
    """Load a plant parameter file (a car, or the building) as a linear mechanical model.

    Parameters
    ----------
    path : str or os.PathLike
        Parameter file, e.g. ``"params/quarter_car.yaml"`` (relative paths: the working directory,
        else the project folder).
    parameters : mapping of str to float, optional
        Values replacing the file's, SI units, e.g. ``{"m": 1100.0, "k": 22000.0}`` (body mass in
        kg, spring rate in N/m). Unknown names or out-of-range values raise ``ConfigError``.
    variants : mapping of str to str, optional
        Variant keys, e.g. ``{"tyre": "soft"}``.

    Returns
    -------
    Plant
        ``plant.model`` has ``M``, ``C``, ``K`` (n, n) [kg, N s/m, N/m], ``Bf`` (n, n_a), ``dof``
        (n names); ``plant.signals`` maps signal names to their rows; ``plant.default_sensors`` are
        the measured signals, ``plant.default_outputs`` the performance outputs.
    """
    from .config.params import load_params
    from .models import build_model

    p = load_params(_resolve(path), overrides=dict(variants) if variants else None)
    if parameters:
        from .synthesis.design import apply_parameters

        apply_parameters(p, dict(parameters), p.path)
    return build_model(p)


def design(source: PathLike | Mapping[str, Any], overrides: Mapping[str, Any] | None = None) -> Design:
    """Synthesize a controller from a design file or a design dict.

    Parameters
    ----------
    source : str, os.PathLike or mapping
        A design file (``designs/quarter_hinf.yaml``; the design is named after the file), or a
        dict with the same keys as a design file plus ``design: NAME`` (its name).
    overrides : mapping, optional
        Top-level keys replacing the file's (e.g. ``{"gamma_factor": 2.0}`` or
        ``{"parameters": {"m": 1100.0}}``).

    Returns
    -------
    Design
        ``K`` continuous controller (python-control ``StateSpace``, measurements [SI] -> forces
        [N], positive feedback ``f = K y``), ``Kd`` the discrete one at the firmware rate (period
        ``dt`` [s]), ``gamma``, ``order``, ``plant``, ``measurements``; ``summary()`` a one-line text.

    Raises
    ------
    ConfigError
        A bad file or key (the message names the file, the key and the value).
    """
    from .synthesis.design import run_design

    if isinstance(source, Mapping):
        d = dict(source)
        name = d.get("design")
        if not isinstance(name, str):
            from .config.errors import ConfigError

            raise ConfigError("<design dict>", "design", name, "a design dict needs its name: design: NAME")
        import yaml

        tmp = Path(tempfile.mkdtemp(prefix="damperctl-design-"))
        path = tmp / f"{name}.yaml"
        path.write_text(yaml.safe_dump(d, sort_keys=False))
        return run_design(path, dict(overrides) if overrides else None)
    made = run_design(_resolve(source), dict(overrides) if overrides else None)
    if overrides:
        made.__dict__["api_overrides"] = True  # not what any header was made from (simulate checks)
    return made


# --- linear analysis ------------------------------------------------------------------------------


def _freqs(f_hz: Sequence[float] | np.ndarray | None, dt: float | None = None) -> np.ndarray:
    if f_hz is not None:
        return np.asarray(f_hz, dtype=float)
    hi = 100.0 if not dt else min(100.0, 0.45 / dt)
    return np.geomspace(0.1, hi, 400)


def _system(system: Any) -> control.StateSpace:
    """A python-control system, or a Design (its continuous controller K)."""
    import control

    if hasattr(system, "K") and hasattr(system, "Kd"):
        return system.K
    if isinstance(system, (control.StateSpace, control.TransferFunction)):
        return control.ss(system)
    raise TypeError(f"expected a python-control system or a Design, got {type(system).__name__}")


def _response(sys: Any, f_hz: np.ndarray) -> np.ndarray:
    w = 2 * np.pi * f_hz
    s = np.exp(1j * w * sys.dt) if sys.isdtime(strict=True) else 1j * w
    H = np.asarray(sys(s))
    return H.reshape(sys.noutputs, sys.ninputs, len(f_hz))


@dataclass(frozen=True)
class FrequencyResponse:
    """A MIMO frequency response.

    Attributes
    ----------
    f_hz : numpy.ndarray
        Frequencies [Hz], shape (n_f,).
    response : numpy.ndarray
        Complex response, shape (n_out, n_in, n_f), in the system's units (e.g. N per m/s^2).
    inputs, outputs : list of str
        Input and output names.
    figure : matplotlib.figure.Figure or None
        The Bode plot when asked for (``plot=True``).
    """

    f_hz: np.ndarray
    response: np.ndarray
    inputs: list[str]
    outputs: list[str]
    figure: Figure | None = None

    @property
    def magnitude_db(self) -> np.ndarray:
        """20 log10 |H|, shape (n_out, n_in, n_f)."""
        return np.asarray(20 * np.log10(np.maximum(np.abs(self.response), 1e-300)))

    @property
    def phase_deg(self) -> np.ndarray:
        """Unwrapped phase [deg], shape (n_out, n_in, n_f)."""
        return np.asarray(np.degrees(np.unwrap(np.angle(self.response), axis=-1)))


def _names(sys: Any, kind: str, n: int) -> list[str]:
    names = getattr(sys, f"{kind}_labels", None)
    return list(names) if names is not None and len(names) == n else [f"{kind[0]}{i}" for i in range(n)]


def bode(system: Any, f_hz: Sequence[float] | np.ndarray | None = None, plot: bool = False) -> FrequencyResponse:
    """Bode data of a linear system (every input to every output).

    Parameters
    ----------
    system : control.StateSpace, control.TransferFunction or Design
        A continuous or discrete system; a ``Design`` stands for its continuous controller ``K``
        (measurements [SI] -> actuator forces [N]).
    f_hz : array_like, optional
        Frequencies [Hz], shape (n_f,); default 400 points from 0.1 to 100 Hz (below Nyquist for
        a discrete system).
    plot : bool, optional
        Also draw magnitude and phase (matplotlib; the figure is in ``.figure``).

    Returns
    -------
    FrequencyResponse
        ``response`` shape (n_out, n_in, n_f).
    """
    sys = _system(system)
    f = _freqs(f_hz, sys.dt if sys.isdtime(strict=True) else None)
    H = _response(sys, f)
    fr = FrequencyResponse(f, H, _names(sys, "input", sys.ninputs), _names(sys, "output", sys.noutputs))
    if not plot:
        return fr
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 6))
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    for i in range(H.shape[0]):
        for j in range(H.shape[1]):
            lbl = f"{fr.inputs[j]} -> {fr.outputs[i]}"
            ax_m.semilogx(f, fr.magnitude_db[i, j], label=lbl)
            ax_p.semilogx(f, fr.phase_deg[i, j], label=lbl)
    ax_m.set_ylabel("magnitude [dB]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz]")
    ax_m.legend(fontsize="small")
    for a in (ax_m, ax_p):
        a.grid(True, which="both", alpha=0.3)
    return FrequencyResponse(f, H, fr.inputs, fr.outputs, fig)


@dataclass(frozen=True)
class Sigma:
    """Singular values of a MIMO frequency response.

    Attributes
    ----------
    f_hz : numpy.ndarray
        Frequencies [Hz], shape (n_f,).
    values : numpy.ndarray
        Singular values, largest first, shape (min(n_out, n_in), n_f) (absolute, not dB).
    figure : matplotlib.figure.Figure or None
        The sigma plot when asked for.
    """

    f_hz: np.ndarray
    values: np.ndarray
    figure: Figure | None = None

    @property
    def db(self) -> np.ndarray:
        """20 log10 of ``values``, shape (min(n_out, n_in), n_f)."""
        return np.asarray(20 * np.log10(np.maximum(self.values, 1e-300)))


def sigma(system: Any, f_hz: Sequence[float] | np.ndarray | None = None, plot: bool = False) -> Sigma:
    """Singular values of a system's frequency response (the MIMO gain envelope).

    Parameters
    ----------
    system : control.StateSpace, control.TransferFunction or Design
        As for :func:`bode`.
    f_hz : array_like, optional
        Frequencies [Hz], shape (n_f,).
    plot : bool, optional
        Also draw the singular values in dB.

    Returns
    -------
    Sigma
        ``values`` shape (min(n_out, n_in), n_f).
    """
    sys = _system(system)
    f = _freqs(f_hz, sys.dt if sys.isdtime(strict=True) else None)
    H = _response(sys, f)
    sv = np.array([np.linalg.svd(H[:, :, k], compute_uv=False) for k in range(len(f))]).T
    out = Sigma(f, sv)
    if not plot:
        return out
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4))
    ax = fig.subplots()
    for i in range(sv.shape[0]):
        ax.semilogx(f, out.db[i], label=f"sigma {i + 1}")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("singular value [dB]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    return Sigma(f, sv, fig)


@dataclass(frozen=True)
class RoadResponse:
    """Road displacement -> outputs, passive car and closed loop (the sampled loop the firmware runs).

    Attributes
    ----------
    f_hz : numpy.ndarray
        Frequencies [Hz], shape (n_f,).
    outputs : list of str
        Output names (``body_acc`` [m/s^2], ``susp_travel`` [m], ``tyre_load`` [N], ...).
    passive, closed_loop : numpy.ndarray
        Complex responses per metre of road, shape (n_out, n_f).
    figure : matplotlib.figure.Figure or None
        Magnitudes, passive vs closed loop, when asked for.
    """

    f_hz: np.ndarray
    outputs: list[str]
    passive: np.ndarray
    closed_loop: np.ndarray
    figure: Figure | None = None


def road_response(
    d: Design,
    outputs: Sequence[str] | None = None,
    f_hz: Sequence[float] | np.ndarray | None = None,
    speed_kmh: float = 72.0,
    plot: bool = False,
) -> RoadResponse:
    """Frequency response from the road to the car's outputs, passive and with the design.

    Parameters
    ----------
    d : Design
        A synthesized design (:func:`design`).
    outputs : sequence of str, optional
        Signal names; default the plant's performance outputs.
    f_hz : array_like, optional
        Frequencies [Hz], shape (n_f,); default 0.1-100 Hz (below the firmware's Nyquist rate).
    speed_kmh : float, optional
        Vehicle speed [km/h]: sets the rear wheel's delay behind the front (half car).
    plot : bool, optional
        Also draw |H| in dB, passive dashed.

    Returns
    -------
    RoadResponse
        ``passive`` and ``closed_loop``, shape (n_out, n_f).
    """
    from .models.statespace import road_frequency_response
    from .synthesis.analysis import closed_loop, road_delays
    from .synthesis.discrete import discrete_closed_loop

    plant: Any = d.plant
    outs = list(outputs or plant.default_outputs)
    f = _freqs(f_hz, d.dt)
    delays = road_delays(plant, speed_kmh / 3.6)
    gains = np.array([np.exp(-2j * np.pi * f * t) for t in delays])
    n_r = len(plant.model.roads)
    cl = discrete_closed_loop(plant, d.Kd, d.measurements, outs, d.dt, actuator=getattr(d, "actuator", None))
    pas = closed_loop(plant, None, [], outs)
    Hc = road_frequency_response(cl, f, n_r, gains)[: len(outs)]
    Hp = road_frequency_response(pas, f, n_r, gains)[: len(outs)]
    rr = RoadResponse(f, outs, Hp, Hc)
    if not plot:
        return rr
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 2.2 * len(outs)))
    axes = np.atleast_1d(fig.subplots(len(outs), 1, sharex=True))
    for ax, name, p, c in zip(axes, outs, Hp, Hc):
        ax.semilogx(f, 20 * np.log10(np.abs(p)), "--", label="passive")
        ax.semilogx(f, 20 * np.log10(np.abs(c)), label=d.name)
        ax.set_ylabel(f"{name} [dB re 1/m]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize="small")
    axes[-1].set_xlabel("frequency [Hz]")
    return RoadResponse(f, outs, Hp, Hc, fig)


def margins(d: Design) -> dict[str, Any]:
    """Balanced disk margins of the sampled loop broken at the plant input.

    Parameters
    ----------
    d : Design
        A synthesized design.

    Returns
    -------
    dict
        ``alpha`` (all loops at once), ``gain`` [lo, hi] (factor), ``phase_deg`` [deg], and
        ``per_loop``: the same per actuator with the other loops closed.
    """
    from .synthesis.robustness import disk_margins, input_loop

    return disk_margins(input_loop(d.plant, d.Kd, d.measurements, d.dt), d.dt)


def robustness(d: Design, n_random: int = 50, seed: int = 0) -> dict[str, Any]:
    """Robustness figures of a vehicle design on the linear model.

    Static stiffness against a body force, payload sag, the stroke an accelerometer bias leaves,
    the slowest closed-loop time constant [s], disk margins, and the parameter box (mass,
    spring, tyre and damping corners plus ``n_random`` seeded random points).

    Parameters
    ----------
    d : Design
        A vehicle design (not the building).
    n_random : int, optional
        Random points of the parameter box beside its 16 corners (``damperctl robustness`` uses 200).
    seed : int, optional
        Seed of those points.

    Returns
    -------
    dict
        The figures of ``out/robustness/<design>.json`` plus ``verdict``: {limit name: bool}.
    """
    from .synthesis.robustness import robustness as _rob
    from .synthesis.robustness import verdict

    r, _rows = _rob(d, n_random=n_random, seed=seed)
    r["verdict"] = verdict(r)
    return r


def linear_metrics(d: Design, road_class: str = "C", speed_kmh: float = 72.0) -> dict[str, dict[str, Any]]:
    """Predicted RMS metrics on an ISO 8608 road from the linear model (sampled loop).

    Parameters
    ----------
    d : Design
        A vehicle design.
    road_class : str, optional
        ISO 8608 class ``"A"`` .. ``"H"``.
    speed_kmh : float, optional
        Speed [km/h].

    Returns
    -------
    dict
        ``{"closed_loop": {...}, "passive": {...}, "ratio": {...}}``, metric names as in
        metrics.json (``body_acc_wk_rms`` [m/s^2], ``susp_travel_rms`` [m],
        ``tyre_load_rms_ratio`` [-], ``force_rms`` [N]; lists per wheel or seat).
    """
    from .synthesis.analysis import linear_metrics as lm
    from .synthesis.analysis import ratios

    V = speed_kmh / 3.6
    p = lm(d.plant, None, [], road_class, V)
    a = lm(d.plant, d.Kd, d.measurements, road_class, V, dt=d.dt, actuator=getattr(d, "actuator", None))
    return {"closed_loop": a, "passive": p, "ratio": ratios(a, p)}


def comfort_bound(
    car: Plant | Design, speed_kmh: float = 72.0, road_class: str = "C", preview_s: float = 0.0
) -> dict[str, float]:
    """The best comfort any controller can reach on a car under the acceptance constraints.

    A full-information LQ controller (every state and the road under the wheel measured, no noise,
    no force limit) with its travel and tyre weights searched so that travel <= passive (ISO and
    long-wave road), tyre load <= 1.1 x passive and static stiffness >= 0.9 x the spring: no real
    controller without road preview beats it. With ``preview_s`` > 0 the road ahead is known over
    that time. Takes tens of seconds (a weight search).

    Parameters
    ----------
    car : Plant or Design
        A vehicle (:func:`load_car`), or a design (its car).
    speed_kmh : float, optional
        Speed [km/h] on the ISO 8608 road.
    road_class : str, optional
        ISO 8608 class ``"A"`` .. ``"H"``.
    preview_s : float, optional
        Road preview [s] (0: none).

    Returns
    -------
    dict
        ``wk_ratio`` (body W_k rms / passive: the bound), ``travel_ratio``, ``travel_lw_ratio``,
        ``tyre_ratio``, ``tyre_lw_ratio``, ``stiffness_ratio`` (all ratios to passive),
        ``q_travel``, ``q_tyre`` (the LQ weights found), ``road_corner_hz`` [Hz].
    """
    from .synthesis.bound import comfort_bound as _cb

    plant = car.plant if hasattr(car, "plant") and hasattr(car, "Kd") else car
    return dict(_cb(plant, speed_kmh / 3.6, road_class, preview_s).as_dict())


# --- in-process simulation ------------------------------------------------------------------------


@dataclass(frozen=True)
class SimResult:
    """One in-process run (plant simulator with the firmware core linked in, no LCM transport).

    Attributes
    ----------
    controller : str
        The firmware controller that ran (``"passive"`` or a design name).
    metrics : dict
        Vehicle metrics of the run, names as in sweeps (one column per wheel / seat:
        ``body_acc_wk_rms`` [m/s^2], ``susp_travel_rms`` [m], ``tyre_load_rms_ratio`` [-],
        ``force_rms`` [N], ``susp_travel_final`` [m], ...).
    steps : int
        Control periods run.
    sim_s : float
        Simulated time [s].
    wall_s : float
        Wall time of the run [s]; ``sim_s / wall_s`` is its speed factor.
    """

    controller: str
    metrics: dict[str, float]
    steps: int
    sim_s: float
    wall_s: float
    raw: dict[str, Any] = field(default_factory=dict, repr=False)


DEFAULT_ROAD: dict[str, Any] = {
    "type": "iso",
    "class": "C",
    "speed_kmh": 72.0,
    "duration_s": 20.0,
    "seed": 8608,
    "fade_in_m": 20.0,
}


def _road(road: Mapping[str, Any] | str | None) -> dict[str, Any]:
    if road is None:
        return dict(DEFAULT_ROAD)
    if isinstance(road, str):  # a road id of the shipped quarter car scenario
        from .sil.scenario import load_scenario

        scn = load_scenario(project_root() / "scenarios" / "quarter_hinf.yaml")
        for r in scn.roads:
            if r["id"] == road:
                return dict(r)
        from .config.errors import DamperctlError

        raise DamperctlError(
            f"road '{road}': not a road of scenarios/quarter_hinf.yaml "
            f"(has: {', '.join(r['id'] for r in scn.roads)}); or give a road dict"
        )
    # checked (and completed with its defaults) as a road of a scenario file
    import yaml

    from .sil.scenario import load_scenario

    spec = {
        "scenario": "api_road",
        "plant": "quarter_car",
        "rate_hz": 1000.0,
        "substeps": 10,
        "mode": "lockstep",
        "roads": [{"id": "road", **dict(road)}],
        "cases": [{"id": "passive", "controller": "passive"}],
    }
    with tempfile.TemporaryDirectory(prefix="damperctl-road-") as tmp:
        f = Path(tmp) / "api_road.yaml"
        f.write_text(yaml.safe_dump(spec))
        return dict(load_scenario(f).roads[0])


def _plant_of(d: Design) -> dict[str, Any]:
    from .codegen.gains import input_hash, plant_file

    return dict(json.loads(plant_file(d.plant, input_hash(d.inputs))))


def _generic_metrics(res: dict[str, Any], plant: dict[str, Any]) -> dict[str, float]:
    """Per-output RMS, peak and final mean, per-actuator force RMS (plants without the vehicle set)."""
    out: dict[str, float] = {}
    for name, st in res.get("outputs", {}).items():
        for k in ("rms", "peak", "final"):
            if st.get(k) is not None:
                out[f"{name}_{k}"] = float(st[k])
    for name, st in res.get("forces", {}).items():
        if st.get("rms") is not None:
            out[f"force_{name}_rms"] = float(st["rms"])
    return out


def simulate(
    d: Design | None,
    road: Mapping[str, Any] | str | None = None,
    controller: str | None = None,
    plant: PathLike | Mapping[str, Any] | None = None,
    rate_hz: float | None = None,
    substeps: int = 10,
    timeout_s: float = 600.0,
) -> SimResult:
    """Run a design (or the passive car) in-process: no root, no network, no LCM.

    The plant simulator and the firmware core run in one process (``damperctl-sil-inproc``);
    the controller must be one the firmware was built with (the shipped designs, or yours after
    ``damperctl try`` or ``damperctl gains`` + ``make build``): the gain header of the design
    must be the one this design generates, else this raises instead of running other gains.

    Parameters
    ----------
    d : Design or None
        The design: its car (parameter file and ``parameters:``) and its controller.
        ``None``: the shipped quarter car, passive.
    road : mapping or str, optional
        A road as in scenario files, e.g. ``{"type": "iso", "class": "C", "speed_kmh": 72,
        "duration_s": 20, "seed": 8608}`` (also ``hump``, ``sine``, ``flat`` with ``payload`` or
        ``accel_bias``, ``earthquake`` with ``record``), or a road id of
        ``scenarios/quarter_hinf.yaml``. Default: ISO class C at 72 km/h for 20 s.
    controller : str, optional
        The firmware controller: ``"passive"``, or a variant such as ``"building_lqg_clipped"``;
        default the design itself.
    plant : str, os.PathLike or mapping, optional
        A plant file (``sim/plants/*.json``) or its dict instead of the design's car.
    rate_hz : float, optional
        Control rate [Hz]; default the design's firmware rate (1 kHz).
    substeps : int, optional
        RK4 sub-steps per control period.
    timeout_s : float, optional
        Wall-time limit of the run [s].

    Returns
    -------
    SimResult
        Metrics of the run (vehicle metrics for cars; ``<output>_rms``, ``_peak``, ``_final`` in
        the output's unit otherwise) and its timing.

    Raises
    ------
    DamperctlError
        The in-process binary is missing (``make build``), the controller is not built into it or
        was built from other gains, or the run failed.
    """
    import time

    from .config.errors import DamperctlError
    from .sil.scenario import sim_road_args
    from .sil.sweep import FINAL_S, STATUS_OK, inproc_binary, result_metrics, wk_sos

    exe = inproc_binary(project_root())
    if not exe.exists():
        raise DamperctlError(f"{exe} missing: run `make build`")
    if plant is not None:
        pf: dict[str, Any] = dict(plant) if isinstance(plant, Mapping) else json.loads(_resolve(plant).read_text())
    elif d is None:
        from .codegen.gains import plant_file
        from .config.params import load_params
        from .models import build_model

        pp = project_root() / "params" / "quarter_car.yaml"
        pf = json.loads(plant_file(build_model(load_params(pp)), "api"))
    else:
        pf = _plant_of(d)
    ctrl = controller or (d.name if d is not None else "passive")
    rate = rate_hz or (1.0 / d.dt if d is not None else 1000.0)
    if ctrl != "passive":
        listed = subprocess.run([str(exe), "--list"], capture_output=True, text=True, timeout=30).stdout.split()
        if ctrl not in listed:
            where = (
                f"`damperctl try {d.path}` (or `damperctl gains` then `make build`)" if d is not None else "make build"
            )
            raise DamperctlError(f"controller '{ctrl}' is not built into {exe.name}: {where}")
        if d is not None and ctrl == d.name:
            _check_built(d)
    r = _road(road)
    outs = [o["name"] for o in pf["outputs"] if o["name"] == "body_acc" or o["name"].startswith("passenger_acc")]
    job = {
        "id": 0,
        "args": [
            *sim_road_args(r),
            "--rate",
            repr(float(rate)),
            "--substeps",
            str(int(substeps)),
            "--controller",
            ctrl,
        ],
        "plant": pf,
        "timeout_s": timeout_s,
        "final_s": FINAL_S,
        "filters": {"wk": {"sos": wk_sos(rate), "outputs": outs}},
    }
    t0 = time.monotonic()
    p = subprocess.run(
        [str(exe), "--batch", "-"], input=json.dumps(job) + "\n", capture_output=True, text=True, timeout=timeout_s + 30
    )
    wall = time.monotonic() - t0
    lines = [ln for ln in p.stdout.splitlines() if ln.strip()]
    if not lines:
        raise DamperctlError(
            f"the in-process run ({exe.name}) gave no result (exit {p.returncode}): {p.stderr.strip()[-400:]}"
        )
    res = json.loads(lines[-1])
    if res.get("status") != STATUS_OK:
        raise DamperctlError(f"in-process run of {ctrl} failed: {res.get('status')}: {res.get('message')}")
    steps = int(res.get("steps") or 0)
    metrics = result_metrics(res, pf) if "body_acc" in res.get("outputs", {}) else _generic_metrics(res, pf)
    return SimResult(ctrl, metrics, steps, steps / float(rate), wall, res)


def _check_built(d: Design) -> None:
    """The firmware's header of ``d.name`` is the one this design generates (else the binary would
    run other gains than the design's)."""
    from .codegen.gains import input_hash
    from .codegen.generate import design_inputs, header_stamp
    from .config.errors import DamperctlError

    h = project_root() / "firmware" / "gen" / f"{d.name}_gains.h"
    if getattr(d, "api_overrides", False) or not h.is_file() or header_stamp(h) != input_hash(design_inputs(d.path)):
        raise DamperctlError(
            f"{h.name} is not the header of this design (another car, weights or overrides): "
            f"build it first, `damperctl try {d.path}`, or give the design a name of its own"
        )


def sweep(path: PathLike, max_points: int | None = 10) -> list[dict[str, Any]]:
    """Run the first points of a robustness sweep in-process, serially (no Dask).

    Parameters
    ----------
    path : str or os.PathLike
        Sweep file (``sweeps/*.yaml``).
    max_points : int or None, optional
        Only the first N points (None: all of them; ``damperctl sweep`` runs a whole sweep on Dask).

    Returns
    -------
    list of dict
        One row per (point, run): the point's axis values, ``status``, the run's metrics and, on
        design rows, ``ratio_<metric>`` and ``wk_ratio`` (controlled / passive on the same car and road).
    """
    from .sil import sweep as sw

    s = sw.load_sweep(_resolve(path))
    return list(sw.run_points(sw.plan(s), sw.points(s, max_points)))


# --- through the firmware over LCM ----------------------------------------------------------------


def run_scenario(path: PathLike, out: PathLike | None = None, resume: bool = False) -> dict[str, Any]:
    """Run every road x case of a scenario file through firmware and simulator over LCM.

    Needs the multicast route (as root: ``scripts/netns-run``; else ``sudo ip route add
    224.0.0.0/4 dev lo``) and a built tree (``make build``).

    Parameters
    ----------
    path : str or os.PathLike
        Scenario file (``scenarios/*.yaml``).
    out : str or os.PathLike, optional
        Output root; the results go to ``<out>/<scenario>/`` (default: ``out/``).
    resume : bool, optional
        Keep cases whose log, metrics and inputs are unchanged.

    Returns
    -------
    dict
        The metrics.json content: ``{"scenario", "plant", "rate_hz", "runs": [{"road", "case",
        "controller", "log", "metrics"}], "failed"?: [...]}``.
    """
    from .sil.runner import run_scenario as _run

    return dict(_run(_resolve(path), out_root=Path(out) if out else None, tolerant=True, resume=resume))


def try_design(path: PathLike, out: PathLike | None = None, build: bool = True, progress: bool = True) -> Any:
    """A design end to end: synthesize, rebuild the firmware, run passive vs the design through
    firmware and simulator over LCM on the ISO and robustness roads, judge against the limits.

    Same as ``damperctl try DESIGN``.

    Parameters
    ----------
    path : str or os.PathLike
        Design file.
    out : str or os.PathLike, optional
        Run folder (default: a new ``out/try/<design>/<run id>/``).
    build : bool, optional
        Regenerate the gain headers and rebuild firmware and simulator (cmake) first.
    progress : bool, optional
        Print one line per step and per case.

    Returns
    -------
    damperctl.workflow.Verdict
        ``passed`` (bool), ``rows`` (one per road and metric: value, limit, ok), ``folder``.
    """
    from .workflow import try_design as _try

    return _try(_resolve(path), out=Path(out) if out else None, build=build, progress=progress)


# --- bring your own controller, take ours out (issue 24) ------------------------------------------


def build_controller(folder: PathLike, out: PathLike | None = None, progress: bool = True) -> Any:
    """Check and build an out-of-tree C controller with the firmware core (docs/CONTROLLERS.md).

    Parameters
    ----------
    folder : str or os.PathLike
        A controller folder: ``controller.yaml`` (name, plant, ...) and its C file implementing
        ``controller_oot_init``, ``controller_oot_test`` and ``controller_oot_update``.
    out : str or os.PathLike, optional
        Build folder (default ``out/controllers/<name>/build``).
    progress : bool
        Print one line per step.

    Returns
    -------
    damperctl.sil.external.Controller
        The checked controller; ``.binary`` is its SIL firmware (over LCM), ``.inproc`` the
        in-process SIL with it (``damperctl suite --controller``), ``.bench`` its measured step cost
        (``median_ns``). A broken controller (compile error, wrong sizes, too slow for the rate)
        raises ``DamperctlError`` naming the file and the reason.
    """
    from .sil.external import build_controller as _build

    return _build(_resolve(folder), Path(out) if out else None, progress)


def try_controller(
    folder: PathLike, roads: Sequence[str] | None = None, out: PathLike | None = None, progress: bool = True
) -> dict[str, Any]:
    """An out-of-tree C controller vs the passive car through firmware and simulator over LCM
    (``damperctl try --controller DIR``).

    Parameters
    ----------
    folder : str or os.PathLike
        The controller folder (see :func:`build_controller`).
    roads : sequence of str, optional
        Road ids of the shipped scenario of the controller's plant (default: all of them).
    out : str or os.PathLike, optional
        Run folder (default ``out/controllers/<name>``).
    progress : bool
        Print progress.

    Returns
    -------
    dict
        ``verdict`` ("PASS" / "FAIL"), ``reasons``, per road the ratios to passive of W_k comfort
        [-], suspension travel [-] and tyre load [-] and the firmware supervisor's final state,
        trips and fault bits, ``bench`` (step cost [ns]).
    """
    from .sil import external, external_run

    c = external.load(_resolve(folder))
    dst = Path(out) if out else project_root() / "out" / "controllers" / c.name
    external.build(c, dst / "build", progress)
    return external_run.run(c, dst, roads=list(roads) if roads else None, progress=progress)


def export_fmu(design: str, out: PathLike | None = None, plant: str | None = None) -> Path:
    """Export a firmware design as an FMI 2.0 co-simulation FMU (docs/FMU.md).

    Parameters
    ----------
    design : str
        A design of the firmware (``firmware/gen/<design>_gains.h``), e.g. ``"quarter_hinf"``.
    out : str or os.PathLike, optional
        The .fmu to write (default ``out/fmu/<design>.fmu``).
    plant : str, optional
        Plant file stem naming the inputs and outputs (default: the plant the scenarios run it on).

    Returns
    -------
    pathlib.Path
        The .fmu: modelDescription.xml, sources/ (gains header + firmware core + FMI wrapper) and
        binaries/linux64/<design>.so.
    """
    from .logs.fmu import export_fmu as _export

    return _export(design, Path(out) if out else None, plant=plant, progress=False)


# --- logs and metrics -----------------------------------------------------------------------------


@dataclass
class LogRun:
    """One run's log, decoded.

    Attributes
    ----------
    path : pathlib.Path
        The ``.lcmlog`` file.
    info : dict
        Its RUN_INFO: scenario, road, case, controller, plant file, rate.
    t : numpy.ndarray
        Time [s], shape (n,).
    outputs : dict of str to numpy.ndarray
        Each plant output (``body_acc`` [m/s^2], ``susp_travel`` [m], ``tyre_load`` [N], ...),
        shape (n,).
    force : numpy.ndarray
        Applied actuator force [N], shape (n, n_a).
    road : numpy.ndarray
        Road displacement under each wheel [m], shape (n, n_r).
    metrics : dict
        The run's metrics (metrics.json names and units).
    """

    path: Path
    info: dict[str, Any]
    t: np.ndarray
    outputs: dict[str, np.ndarray]
    force: np.ndarray
    road: np.ndarray
    metrics: dict[str, Any]


def read_log(path: PathLike) -> LogRun:
    """Read a run's log (``out/<scenario>/<road>__<case>.lcmlog``): time series and metrics.

    Parameters
    ----------
    path : str or os.PathLike
        A log written by ``damperctl run`` (it carries its RUN_INFO).

    Returns
    -------
    LogRun
        Arrays of the logged truth and the metrics computed from them.
    """
    from .reports.report import Run

    r = Run(_resolve(path))
    a = r.arr
    return LogRun(
        r.path,
        dict(r.info),
        np.asarray(a["t"]),
        {k: np.asarray(v) for k, v in a["z"].items()},
        np.asarray(a["force"]),
        np.asarray(a["road"]),
        dict(r.metrics),
    )


def read_metrics(path: PathLike) -> dict[str, Any]:
    """Read a scenario's ``metrics.json`` (checked layout).

    Parameters
    ----------
    path : str or os.PathLike
        ``out/<scenario>/metrics.json``, or its folder.

    Returns
    -------
    dict
        ``{"scenario", "runs": [{"road", "case", "metrics": {...}}], ...}``.
    """
    from .reports.summary import read_metrics as _rm

    p = _resolve(path)
    return dict(_rm(p / "metrics.json" if p.is_dir() else p))
