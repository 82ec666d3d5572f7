"""The scaled three-story building of Dyke et al. 1996 (thesis ch. 6, MODELS.md section 5).

Floors are bodies, stories are spring-damper connections (ground - 1 - 2 - 3), coordinates are
floor displacements relative to the ground, and the earthquake enters as the inertial load
-M 1 a_g (``MechanicalModel.Bg``). One device between the ground and the first floor, so its
extension is x1: an MR damper, an ideal force actuator, a hydraulic actuator, or none.
"""
from __future__ import annotations

import numpy as np

from .assembly import Actuator, Body, Connection, Point, Road, assemble
from .vehicles import Plant, Signal, _zeros

FLOORS = ("floor1", "floor2", "floor3")


def building(p) -> Plant:
    v = p.values
    ground = Road("ground")
    bodies = [Body(f, v[f"m{i + 1}"]) for i, f in enumerate(FLOORS)]
    lower = [ground, Point("floor1"), Point("floor2")]
    cons = [Connection(f"story{i + 1}", Point(f), lower[i], v[f"k{i + 1}"], v[f"c{i + 1}"]) for i, f in enumerate(FLOORS)]
    device = p.variants.get("device", "mr_damper")
    acts = [] if device == "none" else [Actuator("damper", Point("floor1"), ground, p.actuator["f_max"], kind=device)]
    model = assemble(f"{p.plant}_{device}", bodies, cons, acts, [ground])
    # relative coordinates: the ground moves, the springs see only relative displacements
    model.Bg = -model.M @ np.ones(model.n)
    plant = Plant(model, p)
    plant.device = device
    for i, f in enumerate(FLOORS):
        s = _zeros(model)
        s["q"][i] = 1.0
        plant.signals[f"disp{i + 1}"] = Signal(f"disp{i + 1}", "m", **s)
        s = _zeros(model)
        s["a"][i] = 1.0
        plant.signals[f"abs_acc{i + 1}"] = Signal(f"abs_acc{i + 1}", "m/s^2", ag=1.0, **s)
        s = _zeros(model)
        s["q"][i] = 1.0
        if i:
            s["q"][i - 1] = -1.0
        plant.signals[f"drift{i + 1}"] = Signal(f"drift{i + 1}", "m", **s)
    outputs = [f"disp{i}" for i in (1, 2, 3)] + [f"drift{i}" for i in (1, 2, 3)] + [f"abs_acc{i}" for i in (1, 2, 3)]
    if acts:
        s = _zeros(model)
        s["f"][0] = 1.0
        plant.signals["damper_force"] = Signal("damper_force", "N", **s)
        outputs.append("damper_force")
    plant.default_sensors = ["abs_acc1", "abs_acc2", "abs_acc3", "disp1"] + (["damper_force"] if acts else [])
    plant.default_outputs = outputs
    return plant
