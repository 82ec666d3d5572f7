"""Vehicle models of the thesis (ch. 2) from their parameter files.

Each builder lists bodies and connections; ``assembly.assemble`` forms M, C, K. Sensor and output
rows say which signals exist for the plant: a row is (q, v, a, r, rd, f) coefficients, the value
being q.q + v.q_dot + a.q_ddot + r.r + rd.r_dot + f.f (see docs/INTERFACES.md).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .assembly import GRAVITY, Actuator, Body, Connection, MechanicalModel, Point, Road, assemble


@dataclass
class Signal:
    """A linear signal of the plant: value = q.q + v.q_dot + a.q_ddot + r.r + rd.r_dot + f.f."""
    name: str
    unit: str
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    r: np.ndarray
    rd: np.ndarray
    f: np.ndarray
    static: float = 0.0    # value at static equilibrium (e.g. static tyre load) [SI]


@dataclass
class Plant:
    """A mechanical model plus its named signals (for sensors, outputs and design)."""
    model: MechanicalModel
    params: object
    signals: dict = field(default_factory=dict)   # name -> Signal
    default_sensors: list = field(default_factory=list)
    default_outputs: list = field(default_factory=list)

    def signal(self, name: str) -> Signal:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"plant {self.model.name} has no signal {name!r} (has: {', '.join(self.signals)})") from None


def _zeros(model):
    return dict(q=np.zeros(model.n), v=np.zeros(model.n), a=np.zeros(model.n),
                r=np.zeros(len(model.roads)), rd=np.zeros(len(model.roads)), f=np.zeros(len(model.actuators)))


def acceleration_signal(model, name, dof):
    s = _zeros(model)
    s["a"][model.index(dof)] = 1.0
    return Signal(name, "m/s^2", **s)


def position_signal(model, name, dof):
    s = _zeros(model)
    s["q"][model.index(dof)] = 1.0
    return Signal(name, "m", **s)


def deflection_signal(model, name, element):
    """Extension of the element [m]: upper minus lower point displacement (> 0 pulls apart)."""
    s = _zeros(model)
    aq, ar = model.relative_rows(element)
    s["q"], s["r"] = aq, -ar
    return Signal(name, "m", **s)


def contact_force_signal(model, name, con, static):
    """Dynamic compressive force in a connection to the road [N] (tyre load), static load aside."""
    s = _zeros(model)
    aq, ar = model.relative_rows(con)
    # compression force = -(k d + c d_dot), d = aq.q - ar.r
    s["q"], s["v"], s["r"], s["rd"] = -con.k * aq, -con.c * aq, con.k * ar, con.c * ar
    return Signal(name, "N", static=static, **s)


def quarter_car(p) -> Plant:
    """Quarter car: body (m) on suspension (k, c) on wheel (m_t) on tyre (k_t, c_t); actuator
    in parallel with the suspension. q = [body, wheel] [m]."""
    v = p.values
    body, wheel = Body("body", v["m"]), Body("wheel", v["m_t"])
    road = Road("front")
    susp = Connection("suspension", Point("body"), Point("wheel"), v["k"], v["c"])
    tyre = Connection("tyre", Point("wheel"), road, v["k_t"], v["c_t"])
    act = Actuator("suspension", Point("body"), Point("wheel"), p.actuator["f_max"])
    model = assemble("quarter_car", [body, wheel], [susp, tyre], [act], [road])
    plant = Plant(model, p)
    static_tyre = (v["m"] + v["m_t"]) * GRAVITY
    for s in (acceleration_signal(model, "body_acc", "body"),
              position_signal(model, "body_pos", "body"),
              position_signal(model, "wheel_pos", "wheel"),
              deflection_signal(model, "susp_travel", susp),
              deflection_signal(model, "tyre_defl", tyre),
              contact_force_signal(model, "tyre_load", tyre, static_tyre)):
        plant.signals[s.name] = s
    plant.default_sensors = ["body_acc", "susp_travel"]
    plant.default_outputs = ["body_acc", "susp_travel", "tyre_load", "body_pos", "wheel_pos"]
    return plant


BUILDERS = {"quarter_car": quarter_car}


def build_model(params) -> Plant:
    return BUILDERS[params.plant](params)
