"""Scenario files (scenarios/*.yaml): which plant, which roads, which controller cases."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..config.errors import ConfigError
from ..config.files import ID, Field, check, check_value, load_yaml, project_path, read_config_bytes
from ..config.root import root


SCENARIO_SPEC = {
    "scenario": ID,  # the output folder's name
    "description": Field(str, required=False, default=""),
    "plant": ID,  # plant file stem in sim/plants/
    "rate_hz": Field(float, lo=100.0, hi=20000.0),
    "substeps": Field(int, lo=1, hi=1000),
    "mode": Field(str, choices=("lockstep", "realtime")),
    "roads": Field(list),
    "cases": Field(list),
    "frequency_response": Field(dict, required=False, default=None),
    # acceptance limits (reports/acceptance.py reads and checks them): ratios to passive unless ref: null
    "limits": Field(list, required=False, default=[]),
    # log the full plant state (TRUTH) every N-th period; outputs, forces, samples and commands are
    # logged every period regardless (PERIODS blocks, docs/LCM_TOOLS.md "Run logs")
    "truth_decimation": Field(int, required=False, default=None, lo=1, hi=1000000),
    # semi-active bound after the runs (reports/semiactive.py): {road, passive, params, v_max, maxiter, seconds}
    "semiactive_bound": Field(dict, required=False, default=None),
}
# keys the loader adds to a road (absolute paths of its files on this machine): not part of what
# identifies a run (the runner hashes the files instead)
LOADER_KEYS = ("record_path", "profile_path", "crg_path")
TRUTH_DECIMATION = 50  # default: the state at 20 Hz of a 1 kHz run; a 60 s run's log ~4 MB
ROAD_SPECS = {
    "hump": {
        "height_m": Field(float, positive=True, hi=0.5),
        "length_m": Field(float, positive=True, hi=50.0),
        "start_s": Field(float, lo=0.0, hi=100.0),
    },
    "sine": {"amplitude_m": Field(float, positive=True, hi=0.5), "frequency_hz": Field(float, positive=True, hi=100.0)},
    # fade_in_m: raised-cosine fade over the first metres, so the road's slope does not jump at s = 0
    # n_min/n_max [cycles/m]: the synthesized band (ISO 8608's lowest frequency is 0.001 cycles/m)
    "iso": {
        "class": Field(str, choices=tuple("ABCDEFGH")),
        "seed": Field(int, lo=0),
        "fade_in_m": Field(float, required=False, default=0.0, lo=0.0, hi=1000.0),
        "n_min": Field(float, required=False, default=0.01, lo=0.001, hi=1.0),
        "n_max": Field(float, required=False, default=10.0, lo=0.1, hi=100.0),
        # two tracks this far apart [m] (left: wheels with lateral_m > 0, right: < 0), isotropic
        # coherence (docs/MODELS.md section 2); absent: one track under every wheel
        "track_m": Field(float, required=False, default=None, positive=True, hi=10.0),
    },
    # a measured road: `file` relative to the project root, a CSV (x_m,z_m or x_m,z_left_m,z_right_m;
    # docs/INTERFACES.md "Road profiles"), reached after start_s of driving on the flat
    "profile": {
        "file": Field(str),
        "start_s": Field(float, required=False, default=0.0, lo=0.0, hi=100.0),
    },
    # an OpenCRG surface (`file` relative to the project root, data/roads/*.crg), sampled at the
    # plant's wheel tracks (road_inputs[].lateral_m) into a profile file at load (sil/roads.py)
    "crg": {
        "file": Field(str),
        "start_s": Field(float, required=False, default=0.0, lo=0.0, hi=100.0),
    },
    "flat": {},  # a smooth road (r = 0), for the scenario events below
    # ground acceleration record; `record` relative to the project root (data/ground_motion/...)
    "earthquake": {
        "record": Field(str),
        "record_dt": Field(float, positive=True),
        "time_scale": Field(float, positive=True, hi=10.0),
        "units": Field(str, choices=("m/s2", "g")),
    },
}
COMMON_ROAD = {
    "id": ID,
    "type": Field(str, choices=tuple(ROAD_SPECS)),
    "speed_kmh": Field(float, positive=True, hi=300.0),
    "duration_s": Field(float, positive=True, hi=3600.0),
}
# Scenario events on any vehicle road (docs/INTERFACES.md, "Scenario events and overrides").
EVENT_SPECS = {
    # payload step: mass_kg on the heave dof `dof` (x_m forward of it, on its pitch lever) from t0_s
    "payload": {
        "mass_kg": Field(float, positive=True, hi=10000.0),
        "t0_s": Field(float, lo=0.0, hi=3600.0),
        "dof": Field(str, required=False, default="body"),
        "x_m": Field(float, required=False, default=0.0, lo=-20.0, hi=20.0),
    },
    # bias step on every accelerometer (sensor unit m/s^2) from t0_s
    "accel_bias": {"bias_mps2": Field(float, lo=-100.0, hi=100.0), "t0_s": Field(float, lo=0.0, hi=3600.0)},
}
CASE_SPEC = {
    "id": ID,
    "controller": ID,
    "plant": Field(str, required=False, default=None, pattern=ID.pattern),  # per-case plant file stem (device variants)
    # a plant file path relative to the scenario file (a sweep point's car: sil/sweep_point.py)
    "plant_file": Field(str, required=False, default=None),
    # named simulator options of this case (issue 21: no free-form simulator arguments)
    "sensor_noise": Field((float, list), required=False, default=None),  # sigma, one or per sensor
    "sensor_bias": Field((float, list), required=False, default=None),  # bias, one or per sensor
    "f_max": Field(float, required=False, default=None, positive=True, hi=1e7),
    "mr_force_scale": Field(float, required=False, default=None, positive=True, hi=100.0),
    # the actuator variant of the plant file's actuators (models/actuators.py; "ideal": as the
    # file's device; e.g. "realistic": bandwidth, delay, rate limit)
    "actuator": Field(str, required=False, default=None, pattern=ID.pattern),
    # supervisor trips the case expects (e.g. a sensor fault on purpose): more fail the run,
    # these flag it (sil/verdict.py)
    "faults_expected": Field(int, required=False, default=None, lo=0, hi=1000000),
    # the run log's layout for this case (docs/LCM_TOOLS.md "Run logs"): periods per PERIODS
    # block (0: one event per message) and the TRUTH decimation
    "log_block_periods": Field(int, required=False, default=None, lo=0, hi=10000),
    "truth_decimation": Field(int, required=False, default=None, lo=1, hi=1000000),
    # an out-of-tree C controller folder (controller.yaml + its C file; relative to the scenario
    # file): the case's firmware is built from it with the firmware core (sil/external.py,
    # docs/CONTROLLERS.md); `controller` is the manifest's name
    "controller_dir": Field(str, required=False, default=None),
    # the road preview sensor of this case (ROAD_PREVIEW, sim/preview.hpp; docs/INTERFACES.md
    # "Road preview"): PREVIEW_SPEC
    "preview": Field(dict, required=False, default=None),
    # [s] the preview time of the case's controller (its design's preview.time_s): the summary
    # measures the case's comfort against the bound of that preview time (reports/summary.py)
    "preview_s": Field(float, required=False, default=None, positive=True, hi=2.0),
}
# The road preview sensor's model (a case's `preview:`), each key one damperctl-sim option.
PREVIEW_SPEC = {
    "lookahead_m": Field(float, positive=True, hi=100.0),  # [m] farthest point ahead of the front wheel
    "start_m": Field(float, required=False, default=0.0, lo=0.0, hi=100.0),  # [m] nearest point
    "spacing_m": Field(float, required=False, default=0.05, positive=True, hi=100.0),  # [m] between points
    "noise_m": Field(float, required=False, default=0.0, lo=0.0, hi=1.0),  # [m] height noise, one sigma
    "latency_s": Field(float, required=False, default=0.0, lo=0.0, hi=1.0),  # [s] measurement to publication
    "rate_hz": Field(float, required=False, default=100.0, positive=True, hi=20000.0),  # [Hz] frame rate
    "loss": Field(float, required=False, default=0.0, lo=0.0, hi=0.99),  # [-] probability a frame is lost
    "dropouts": Field(list, required=False, default=[]),  # [{t0_s, duration_s}]: frames say valid = 0
}
DROPOUT_SPEC = {"t0_s": Field(float, lo=0.0, hi=3600.0), "duration_s": Field(float, positive=True, hi=3600.0)}
PREVIEW_OPTIONS = {
    "lookahead_m": "--preview-lookahead-m",
    "start_m": "--preview-start-m",
    "spacing_m": "--preview-spacing-m",
    "noise_m": "--preview-noise-m",
    "latency_s": "--preview-latency-s",
    "rate_hz": "--preview-rate-hz",
    "loss": "--preview-loss",
}
MAX_PREVIEW_POINTS = 64  # road_preview_t.height[2][64]


def _check_preview(path, where, raw, rate_hz):
    p = check(path, where, raw, PREVIEW_SPEC)
    if p["start_m"] >= p["lookahead_m"]:
        raise ConfigError(path, f"{where}.start_m", p["start_m"], f"must be < lookahead_m ({p['lookahead_m']})")
    n = int((p["lookahead_m"] - p["start_m"]) / p["spacing_m"] * (1 + 1e-12) + 1e-9) + 1
    if n > MAX_PREVIEW_POINTS:
        raise ConfigError(
            path,
            f"{where}.spacing_m",
            p["spacing_m"],
            f"gives {n} points over lookahead_m {p['lookahead_m']}: at most {MAX_PREVIEW_POINTS} (road_preview_t)",
        )
    if p["rate_hz"] > rate_hz:
        raise ConfigError(path, f"{where}.rate_hz", p["rate_hz"], f"must be <= the scenario's rate_hz ({rate_hz})")
    p["dropouts"] = [check(path, f"{where}.dropouts[{j}]", d, DROPOUT_SPEC) for j, d in enumerate(p["dropouts"])]
    return p


@dataclass
class Scenario:
    name: str
    path: Path
    plant: str
    rate_hz: float
    substeps: int
    mode: str
    roads: list
    cases: list
    frequency_response: dict | None
    truth_decimation: int = TRUTH_DECIMATION
    semiactive_bound: dict | None = None

    @property
    def plant_file(self) -> Path:
        return root() / "sim" / "plants" / f"{self.plant}.json"

    def case_plant_file(self, case) -> Path:
        if case.get("plant_file_path"):
            return Path(case["plant_file_path"])
        if case.get("plant_file"):
            return (self.path.parent / case["plant_file"]).resolve()
        return root() / "sim" / "plants" / f"{case.get('plant') or self.plant}.json"


BOUND_SPEC = {
    "road": ID,
    "passive": ID,
    "params": Field(str),
    "v_max": Field(float, positive=True, hi=1000.0),
    "maxiter": Field(int, required=False, default=300, lo=1, hi=100000),
    # [s] of the record after its first 2 s (settling) the bound is computed on (default: all of it)
    "seconds": Field(float, required=False, default=None, positive=True, hi=3600.0),
}


def _check_bound(path, raw, roads, cases):
    if raw is None:
        return None
    b = check(path, "semiactive_bound", raw, BOUND_SPEC)
    if b["road"] not in [r["id"] for r in roads]:
        raise ConfigError(path, "semiactive_bound.road", b["road"], "not a road of this scenario")
    if b["passive"] not in [c["id"] for c in cases]:
        raise ConfigError(path, "semiactive_bound.passive", b["passive"], "not a case of this scenario")
    if not (root() / b["params"]).is_file():
        raise ConfigError(path, "semiactive_bound.params", b["params"], "no such parameter file in the project")
    return b


def load_scenario(path) -> Scenario:
    path = Path(path)
    d = check(path, "", load_yaml(path), SCENARIO_SPEC)
    if path.stem != d["scenario"]:
        raise ConfigError(path, "scenario", d["scenario"], f"must equal the file name {path.stem!r}")
    roads = []
    for i, r in enumerate(d["roads"]):
        if not isinstance(r, dict) or not isinstance(r.get("type"), str) or r["type"] not in ROAD_SPECS:
            raise ConfigError(
                path,
                f"roads[{i}].type",
                r.get("type") if isinstance(r, dict) else r,
                f"must be one of {', '.join(ROAD_SPECS)}",
            )
        common = dict(COMMON_ROAD)
        if r["type"] == "earthquake":
            common.pop("speed_kmh")
            common["duration_s"] = Field(float, positive=True, hi=3600.0)
        else:
            common.update({k: Field(dict, required=False, default=None) for k in EVENT_SPECS})
        road = check(path, f"roads[{i}]", r, {**common, **ROAD_SPECS[r["type"]]})
        if road["type"] == "iso" and not road["n_min"] < road["n_max"]:
            raise ConfigError(path, f"roads[{i}].n_min", road["n_min"], f"must be < n_max ({road['n_max']})")
        for k, spec in EVENT_SPECS.items():
            if k in road and road[k] is None:
                del road[k]  # absent stays absent (the road's RUN_INFO is unchanged)
            elif road.get(k) is not None:
                road[k] = check(path, f"roads[{i}].{k}", road[k], spec)
                t0 = road[k]["t0_s"]
                if t0 >= road["duration_s"]:
                    raise ConfigError(path, f"roads[{i}].{k}.t0_s", t0, f"must be < duration_s ({road['duration_s']})")
        if road["type"] == "earthquake":
            rec = project_path(path, f"roads[{i}].record", road["record"], [root()], "record file")
            road["record_path"] = str(rec)
        if road["type"] in ("profile", "crg"):
            from .roads import check_road_file

            road["_source"] = check_road_file(path, f"roads[{i}].file", road["file"], road["type"])
        roads.append(road)
    cases = []
    for i, c in enumerate(d["cases"]):
        if isinstance(c, dict) and "sim_args" in c:
            raise ConfigError(
                path,
                f"cases[{i}].sim_args",
                c["sim_args"],
                "free-form simulator arguments are not "
                "accepted: use the named options sensor_noise, sensor_bias, f_max, mr_force_scale, actuator, "
                "log_block_periods, truth_decimation",
            )
        case = check(path, f"cases[{i}]", c, CASE_SPEC)
        if case["preview"] is not None:
            case["preview"] = _check_preview(path, f"cases[{i}].preview", case["preview"], d["rate_hz"])
        for k, lo in (("sensor_noise", 0.0), ("sensor_bias", -1e6)):
            v = case[k]
            vals = v if isinstance(v, list) else [v] if v is not None else []
            if isinstance(v, list) and not 1 <= len(v) <= 8:
                raise ConfigError(path, f"cases[{i}].{k}", v, "expected 1..8 values (one, or one per sensor)")
            for j, x in enumerate(vals):
                check_value(
                    path,
                    f"cases[{i}].{k}[{j}]" if isinstance(v, list) else f"cases[{i}].{k}",
                    x,
                    Field(float, lo=lo, hi=1e6),
                )
            if v is not None:
                case[k] = [float(x) for x in vals] if isinstance(v, list) else float(v)
        if case["plant_file"] is not None:
            # inside the scenario file's folder or the project (a sweep point's plant files sit beside it)
            case["plant_file_path"] = str(
                project_path(path, f"cases[{i}].plant_file", case["plant_file"], [path.parent, root()], "plant file")
            )
        cases.append(case)
    for key, items in (("roads", roads), ("cases", cases)):
        ids = [x["id"] for x in items]
        dup = sorted({x for x in ids if ids.count(x) > 1})
        if dup:
            raise ConfigError(path, key, dup[0], "duplicate id")
    fr = d["frequency_response"]
    if fr is not None:
        fr = check(
            path,
            "frequency_response",
            fr,
            {
                "road": Field(str),
                "output": Field(str),
                "f_lo": Field(float, positive=True),
                "f_hi": Field(float, positive=True),
            },
        )
        if fr["road"] not in [r["id"] for r in roads]:
            raise ConfigError(path, "frequency_response.road", fr["road"], "names no road of this scenario")
    scn = Scenario(
        d["scenario"],
        path,
        d["plant"],
        d["rate_hz"],
        d["substeps"],
        d["mode"],
        roads,
        cases,
        fr,
        d["truth_decimation"] or TRUTH_DECIMATION,
        _check_bound(path, d["semiactive_bound"], roads, cases),
    )
    from .limits import load_limits

    load_limits(path, scn.name)  # at load, not after the runs: a bad limit names file, limit, value
    _check_names(path, scn)
    _check_events_against_plants(path, scn)
    from .roads import prepare_roads

    prepare_roads(path, scn)
    return scn


def _check_names(path, scn):
    """At load, not at run time: every plant and controller a scenario names exists (once `make gains`
    made sim/plants/ and firmware/gen/), every plant file it reads is a plant file, and
    frequency_response.output is an output of the scenario's plant. ConfigError naming the key."""
    import json

    plants = root() / "sim" / "plants"
    gen = root() / "firmware" / "gen"
    have_plants = plants.is_dir() and any(plants.glob("*.json"))
    have_gen = (gen / "fw_designs.c").exists()
    if have_plants and not scn.plant_file.exists():
        raise ConfigError(
            path,
            "plant",
            scn.plant,
            f"no plant file {scn.plant_file.name} in {plants} "
            f"(plants: {', '.join(sorted(p.stem for p in plants.glob('*.json')))})",
        )
    for i, case in enumerate(scn.cases):
        if case["plant"] is not None and have_plants and not scn.case_plant_file(case).exists():
            raise ConfigError(
                path, f"cases[{i}].plant", case["plant"], f"no plant file {case['plant']}.json in {plants}"
            )
        c = case["controller"]
        if case.get("controller_dir"):
            from .external import ControllerError, load as load_controller

            try:
                m = load_controller(scn.path.parent / case["controller_dir"])
            except ControllerError as e:
                raise ConfigError(path, f"cases[{i}].controller_dir", case["controller_dir"], str(e)) from None
            if m.name != c:
                raise ConfigError(path, f"cases[{i}].controller", c, f"must be the controller's name {m.name!r}")
        elif c != "passive" and have_gen and not (gen / f"{c}_gains.h").exists():
            designs = sorted(p.name.removesuffix("_gains.h") for p in gen.glob("*_gains.h"))
            raise ConfigError(
                path,
                f"cases[{i}].controller",
                c,
                f"no such design in the firmware build (firmware/gen: passive, {', '.join(designs)})",
            )
        pf = scn.case_plant_file(case)
        if pf.exists():
            key = (
                f"cases[{i}].plant_file"
                if case.get("plant_file")
                else f"cases[{i}].plant"
                if case["plant"]
                else "plant"
            )
            try:
                plant = json.loads(read_config_bytes(pf, key=f"{key} of {path}"))
            except ValueError as e:
                raise ConfigError(path, key, str(pf), f"not a plant file (JSON: {str(e)[:120]})") from None
            if not (
                isinstance(plant, dict)
                and isinstance(plant.get("outputs"), list)
                and isinstance(plant.get("sensors"), list)
                and isinstance(plant.get("dof"), list)
                and all(isinstance(x, dict) for x in plant["outputs"] + plant["sensors"])
            ):
                raise ConfigError(path, key, str(pf), "not a plant file (no outputs / sensors / dof lists)")
            if case.get("actuator") not in (None, "ideal"):
                for a in plant.get("actuators") or []:
                    known = sorted((a.get("variants") or {}) if isinstance(a, dict) else {})
                    if case["actuator"] not in known:
                        raise ConfigError(
                            path,
                            f"cases[{i}].actuator",
                            case["actuator"],
                            f"actuator {a.get('name') if isinstance(a, dict) else a!r} of {pf.name} has no such "
                            f"variant (known: ideal{''.join(', ' + k for k in known)})",
                        )
            case["_plant"] = plant
    fr = scn.frequency_response
    if fr is not None and scn.plant_file.exists():
        outs = [o.get("name") for o in json.loads(scn.plant_file.read_text()).get("outputs", [])]
        if fr["output"] not in outs:
            raise ConfigError(
                path,
                "frequency_response.output",
                fr["output"],
                f"no output of plant {scn.plant} (outputs: {', '.join(map(str, outs))})",
            )


def case_sim_args(case) -> list:
    """damperctl-sim options of a case's named options (sensor_noise, sensor_bias, f_max, mr_force_scale,
    actuator)."""
    a = []
    for k, opt in (("sensor_noise", "--sensor-noise"), ("sensor_bias", "--sensor-bias")):
        v = case.get(k)
        if v is not None:
            a += [opt, ",".join(repr(float(x)) for x in (v if isinstance(v, list) else [v]))]
    if case.get("f_max") is not None:
        a += ["--f-max", repr(float(case["f_max"]))]
    if case.get("mr_force_scale") is not None:
        a += ["--mr-force-scale", repr(float(case["mr_force_scale"]))]
    if case.get("actuator") not in (None, "ideal"):
        a += ["--actuator", case["actuator"]]
    if case.get("log_block_periods") is not None:
        a += ["--log-block-periods", str(int(case["log_block_periods"]))]
    if case.get("truth_decimation") is not None:  # after the scenario's (the simulator takes the last)
        a += ["--truth-decimation", str(int(case["truth_decimation"]))]
    return a + preview_args(case.get("preview"))


def preview_args(p: dict | None, noise_m: float | None = None) -> list:
    """damperctl-sim options of a checked ``preview:`` (PREVIEW_SPEC; None: none). ``noise_m``
    replaces its height noise (a sweep's preview_noise_m axis)."""
    if p is None:
        return []
    if noise_m is not None:
        p = dict(p, noise_m=float(noise_m))
    a = []
    for k, opt in PREVIEW_OPTIONS.items():
        a += [opt, repr(float(p[k]))]
    for dr in p["dropouts"]:
        a += ["--preview-dropout", f"{float(dr['t0_s'])!r}:{float(dr['duration_s'])!r}"]
    return a


def _check_events_against_plants(path, scn):
    """Payload dofs and accelerometers against each case's plant file, where it exists yet
    (`make gains` writes them; the simulator checks again and names the option)."""
    import json

    for case in scn.cases:
        pf = scn.case_plant_file(case)
        if not pf.exists():
            continue
        plant = case.get("_plant") or json.loads(pf.read_text())
        for i, road in enumerate(scn.roads):
            p = road.get("payload")
            if p is not None:
                kinds, owners = dof_kinds(plant)
                heave = [d for d, k in zip(plant["dof"], kinds) if k == "heave"]
                if p["dof"] not in heave:
                    raise ConfigError(
                        path,
                        f"roads[{i}].payload.dof",
                        p["dof"],
                        f"no heave dof of plant {pf.stem} (has: {', '.join(heave)})",
                    )
                body = owners[plant["dof"].index(p["dof"])]
                if p["x_m"] != 0.0 and not any(k == "pitch" and o == body for k, o in zip(kinds, owners)):
                    raise ConfigError(
                        path,
                        f"roads[{i}].payload.x_m",
                        p["x_m"],
                        f"plant {pf.stem} has no pitch dof of {body} for a lever arm",
                    )
            if road.get("accel_bias") is not None and not any(s.get("unit") == "m/s^2" for s in plant["sensors"]):
                raise ConfigError(
                    path,
                    f"roads[{i}].accel_bias",
                    road["accel_bias"],
                    f"plant {pf.stem} has no accelerometer (sensor in m/s^2)",
                )
        case.pop("_plant", None)


def dof_kinds(plant: dict):
    """(kind per dof, body per dof) of a plant file: its ``dof_kinds`` / ``dof_bodies`` tags
    (models.roles.DOF_KINDS); files written before the tags: the assembly's naming (NAME, NAME.pitch)."""
    if "dof_kinds" in plant and "dof_bodies" in plant:
        return list(plant["dof_kinds"]), list(plant["dof_bodies"])
    kinds = ["pitch" if d.endswith(".pitch") else "heave" for d in plant["dof"]]
    return kinds, [d[: -len(".pitch")] if k == "pitch" else d for d, k in zip(plant["dof"], kinds)]


def sim_road_args(road) -> list:
    """damperctl-sim options for one road entry."""
    if road["type"] == "earthquake":
        return [
            "--road",
            "earthquake",
            "--record",
            road["record_path"],
            "--record-dt",
            repr(road["record_dt"]),
            "--time-scale",
            repr(road["time_scale"]),
            "--record-units",
            road["units"],
            "--duration",
            repr(road["duration_s"]),
        ]
    kind = "profile" if road["type"] == "crg" else road["type"]
    a = ["--road", kind, "--speed-kmh", repr(road["speed_kmh"]), "--duration", repr(road["duration_s"])]
    if road["type"] == "hump":
        a += [
            "--hump-height",
            repr(road["height_m"]),
            "--hump-length",
            repr(road["length_m"]),
            "--hump-start",
            repr(road["start_s"]),
        ]
    elif road["type"] == "sine":
        a += ["--sine-amplitude", repr(road["amplitude_m"]), "--sine-frequency", repr(road["frequency_hz"])]
    elif road["type"] == "iso":
        a += ["--iso-class", road["class"], "--seed", str(road["seed"]), "--iso-fade-in", repr(road["fade_in_m"])]
        # the band only when it is not the simulator's default (so older runs' arguments stay as they were)
        if road.get("n_min", 0.01) != 0.01:
            a += ["--iso-n-min", repr(road["n_min"])]
        if road.get("n_max", 10.0) != 10.0:
            a += ["--iso-n-max", repr(road["n_max"])]
        if road.get("track_m") is not None:
            a += ["--iso-track-m", repr(road["track_m"])]
    elif road["type"] in ("profile", "crg"):
        if not road.get("profile_path"):
            raise ConfigError(
                road.get("_scenario", "<scenario>"),
                "file",
                road["file"],
                "no profile file prepared (its plant file is missing: run `make gains`)",
            )
        a += ["--profile", road["profile_path"], "--profile-start", repr(road["start_s"])]
    p = road.get("payload")
    if p is not None:
        a += ["--payload-mass", repr(p["mass_kg"]), "--payload-time", repr(p["t0_s"]), "--payload-dof", p["dof"]]
        if p["x_m"] != 0.0:
            a += ["--payload-x", repr(p["x_m"])]
    b = road.get("accel_bias")
    if b is not None:
        a += ["--accel-bias", repr(b["bias_mps2"]), "--accel-bias-time", repr(b["t0_s"])]
    return a
