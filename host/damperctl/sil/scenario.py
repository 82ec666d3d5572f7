"""Scenario files (scenarios/*.yaml): which plant, which roads, which controller cases."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..config.errors import ConfigError
from ..config.files import Field, check, load_yaml
from ..config.root import root


SCENARIO_SPEC = {
    "scenario": Field(str),
    "description": Field(str, required=False, default=""),
    "plant": Field(str),                         # plant file stem in sim/plants/
    "rate_hz": Field(float, lo=100.0, hi=20000.0),
    "substeps": Field(int, lo=1, hi=1000),
    "mode": Field(str, choices=("lockstep", "realtime")),
    "roads": Field(list),
    "cases": Field(list),
    "frequency_response": Field(dict, required=False, default=None),
}
ROAD_SPECS = {
    "hump": {"height_m": Field(float, positive=True, hi=0.5), "length_m": Field(float, positive=True, hi=50.0),
             "start_s": Field(float, lo=0.0, hi=100.0)},
    "sine": {"amplitude_m": Field(float, positive=True, hi=0.5), "frequency_hz": Field(float, positive=True, hi=100.0)},
    # fade_in_m: raised-cosine fade over the first metres, so the road's slope does not jump at s = 0
    "iso": {"class": Field(str, choices=tuple("ABCDEFGH")), "seed": Field(int, lo=0),
            "fade_in_m": Field(float, required=False, default=0.0, lo=0.0, hi=1000.0)},
    # ground acceleration record; `record` relative to the project root (data/ground_motion/...)
    "earthquake": {"record": Field(str), "record_dt": Field(float, positive=True),
                   "time_scale": Field(float, positive=True, hi=10.0), "units": Field(str, choices=("m/s2", "g"))},
}
COMMON_ROAD = {"id": Field(str), "type": Field(str, choices=tuple(ROAD_SPECS)),
               "speed_kmh": Field(float, positive=True, hi=300.0), "duration_s": Field(float, positive=True, hi=3600.0)}
CASE_SPEC = {"id": Field(str), "controller": Field(str),
             "plant": Field(str, required=False, default=None),   # per-case plant file stem (device variants)
             # a plant file path relative to the scenario file (a sweep point's car: sil/sweep_point.py)
             "plant_file": Field(str, required=False, default=None),
             "sim_args": Field(list, required=False, default=[])}  # extra simulator options of this case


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

    @property
    def plant_file(self) -> Path:
        return root() / "sim" / "plants" / f"{self.plant}.json"

    def case_plant_file(self, case) -> Path:
        if case.get("plant_file"):
            return (self.path.parent / case["plant_file"]).resolve()
        return root() / "sim" / "plants" / f"{case.get('plant') or self.plant}.json"


def load_scenario(path) -> Scenario:
    path = Path(path)
    d = check(path, "", load_yaml(path), SCENARIO_SPEC)
    if path.stem != d["scenario"]:
        raise ConfigError(path, "scenario", d["scenario"], f"must equal the file name {path.stem!r}")
    roads = []
    for i, r in enumerate(d["roads"]):
        if not isinstance(r, dict) or r.get("type") not in ROAD_SPECS:
            raise ConfigError(path, f"roads[{i}].type", r.get("type") if isinstance(r, dict) else r,
                              f"must be one of {', '.join(ROAD_SPECS)}")
        common = dict(COMMON_ROAD)
        if r["type"] == "earthquake":
            common.pop("speed_kmh")
            common["duration_s"] = Field(float, positive=True, hi=3600.0)
        road = check(path, f"roads[{i}]", r, {**common, **ROAD_SPECS[r["type"]]})
        if road["type"] == "earthquake":
            rec = (root() / road["record"]).resolve()
            if not rec.exists():
                raise ConfigError(path, f"roads[{i}].record", road["record"], f"no such file ({rec})")
            road["record_path"] = str(rec)
        roads.append(road)
    cases = [check(path, f"cases[{i}]", c, CASE_SPEC) for i, c in enumerate(d["cases"])]
    for key, items in (("roads", roads), ("cases", cases)):
        ids = [x["id"] for x in items]
        dup = sorted({x for x in ids if ids.count(x) > 1})
        if dup:
            raise ConfigError(path, key, dup[0], "duplicate id")
    fr = d["frequency_response"]
    if fr is not None:
        fr = check(path, "frequency_response", fr, {"road": Field(str), "output": Field(str),
                                                    "f_lo": Field(float, positive=True), "f_hi": Field(float, positive=True)})
        if fr["road"] not in [r["id"] for r in roads]:
            raise ConfigError(path, "frequency_response.road", fr["road"], "names no road of this scenario")
    return Scenario(d["scenario"], path, d["plant"], d["rate_hz"], d["substeps"], d["mode"], roads, cases, fr)


def sim_road_args(road) -> list:
    """damperctl-sim options for one road entry."""
    if road["type"] == "earthquake":
        return ["--road", "earthquake", "--record", road["record_path"], "--record-dt", repr(road["record_dt"]),
                "--time-scale", repr(road["time_scale"]), "--record-units", road["units"],
                "--duration", repr(road["duration_s"])]
    a = ["--road", road["type"], "--speed-kmh", repr(road["speed_kmh"]), "--duration", repr(road["duration_s"])]
    if road["type"] == "hump":
        a += ["--hump-height", repr(road["height_m"]), "--hump-length", repr(road["length_m"]),
              "--hump-start", repr(road["start_s"])]
    elif road["type"] == "sine":
        a += ["--sine-amplitude", repr(road["amplitude_m"]), "--sine-frequency", repr(road["frequency_hz"])]
    else:
        a += ["--iso-class", road["class"], "--seed", str(road["seed"]), "--iso-fade-in", repr(road["fade_in_m"])]
    return a
