"""Vehicle models of the thesis (ch. 2) from their parameter files.

Each builder lists bodies and connections; ``assembly.assemble`` forms M, C, K. Sensor and output
rows say which signals exist for the plant: a row is (q, v, a, r, rd, f) coefficients, the value
being q.q + v.q_dot + a.q_ddot + r.r + rd.r_dot + f.f (see docs/INTERFACES.md).
"""
from __future__ import annotations

import numpy as np

from .assembly import GRAVITY, Actuator, Body, Connection, Point, Road, assemble
from .plant import Plant, Signal, zeros


def acceleration_signal(model, name, dof):
    s = zeros(model)
    s["a"][model.index(dof)] = 1.0
    return Signal(name, "m/s^2", **s)


def position_signal(model, name, dof):
    s = zeros(model)
    s["q"][model.index(dof)] = 1.0
    return Signal(name, "m", **s)


def deflection_signal(model, name, element):
    """Extension of the element [m]: upper minus lower point displacement (> 0 pulls apart)."""
    s = zeros(model)
    aq, ar = model.relative_rows(element)
    s["q"], s["r"] = aq, -ar
    return Signal(name, "m", **s)


def contact_force_signal(model, name, con, static):
    """Dynamic compressive force in a connection to the road [N] (tyre load), static load aside."""
    s = zeros(model)
    aq, ar = model.relative_rows(con)
    # compression force = -(k d + c d_dot), d = aq.q - ar.r
    s["q"], s["v"], s["r"], s["rd"] = -con.k * aq, -con.c * aq, con.k * ar, con.c * ar
    return Signal(name, "N", static=static, **s)


def _add(plant, *signals):
    for s in signals:
        plant.signals[s.name] = s


def quarter_car(p) -> Plant:
    """Quarter car: body (m) on suspension (k, c) on wheel (m_t) on tyre (k_t, c_t); actuator
    in parallel with the suspension. q = [body, wheel] [m]. With ``m_p`` in the parameters, a
    passenger (m_p) sits on the body through the seat (k_p, c_p): q = [body, wheel, passenger]."""
    v = p.values
    bodies = [Body("body", v["m"]), Body("wheel", v["m_t"])]
    road = Road("front")
    susp = Connection("suspension", Point("body"), Point("wheel"), v["k"], v["c"])
    tyre = Connection("tyre", Point("wheel"), road, v["k_t"], v["c_t"])
    cons = [susp, tyre]
    passenger = "m_p" in v
    if passenger:
        bodies.append(Body("passenger", v["m_p"]))
        cons.append(Connection("seat", Point("passenger"), Point("body"), v["k_p"], v["c_p"]))
    device = p.variants.get("device", "ideal_force")
    act = Actuator("suspension", Point("body"), Point("wheel"), p.actuator["f_max"], kind=device)
    model = assemble(p.path.stem, bodies, cons, [act], [road])
    plant = Plant(model, p)
    total = sum(b.mass for b in bodies)
    _add(plant, acceleration_signal(model, "body_acc", "body"),
         position_signal(model, "body_pos", "body"),
         position_signal(model, "wheel_pos", "wheel"),
         deflection_signal(model, "susp_travel", susp),
         deflection_signal(model, "tyre_defl", tyre),
         contact_force_signal(model, "tyre_load", tyre, total * GRAVITY))
    outputs = ["body_acc", "susp_travel", "tyre_load", "body_pos", "wheel_pos"]
    if passenger:
        _add(plant, acceleration_signal(model, "passenger_acc", "passenger"),
             position_signal(model, "passenger_pos", "passenger"))
        plant.default_sensors = ["passenger_acc", "susp_travel"]
        outputs += ["passenger_acc", "passenger_pos"]
    else:
        plant.default_sensors = ["body_acc", "susp_travel"]
    if device == "mr_damper":
        s = zeros(model)
        s["f"][0] = 1.0
        _add(plant, Signal("damper_force", "N", **s))
        plant.default_sensors = plant.default_sensors + ["damper_force"]
        outputs.append("damper_force")
    plant.default_outputs = outputs
    plant.device = device
    return plant


def half_car(p) -> Plant:
    """Half car in the pitch plane: chassis (m, I_p; heave and pitch, nose up positive), front
    axle at +b1 and rear axle at -b2, each on its tyre; one actuator per axle in parallel with the
    suspension. The rear tyre sees the front road delayed by (b1 + b2) / V. With ``m_p1`` in the
    parameters, passengers sit at +d1 (front) and -d2 (rear) through their seats.
    q = [body, body.pitch, wheel_front, wheel_rear(, passenger_1, passenger_2)]."""
    v = p.values
    b1, b2 = v["b1"], v["b2"]
    bodies = [Body("body", v["m"], inertia=v["I_p"]), Body("wheel_front", v["m_t1"]), Body("wheel_rear", v["m_t2"])]
    roads = [Road("front", 0.0), Road("rear", b1 + b2)]
    susp_f = Connection("suspension_front", Point("body", +b1), Point("wheel_front"), v["k1"], v["c1"])
    susp_r = Connection("suspension_rear", Point("body", -b2), Point("wheel_rear"), v["k2"], v["c2"])
    tyre_f = Connection("tyre_front", Point("wheel_front"), roads[0], v["k_t1"], v["c_t1"])
    tyre_r = Connection("tyre_rear", Point("wheel_rear"), roads[1], v["k_t2"], v["c_t2"])
    cons = [susp_f, susp_r, tyre_f, tyre_r]
    passenger = "m_p1" in v
    if passenger:
        bodies += [Body("passenger_1", v["m_p1"]), Body("passenger_2", v["m_p2"])]
        cons += [Connection("seat_1", Point("passenger_1"), Point("body", +v["d1"]), v["k_p1"], v["c_p1"]),
                 Connection("seat_2", Point("passenger_2"), Point("body", -v["d2"]), v["k_p2"], v["c_p2"])]
    acts = [Actuator("front", Point("body", +b1), Point("wheel_front"), p.actuator["f_max"]),
            Actuator("rear", Point("body", -b2), Point("wheel_rear"), p.actuator["f_max"])]
    model = assemble(p.path.stem, bodies, cons, acts, roads)
    plant = Plant(model, p)
    # static axle loads: the chassis (and passengers) weight shared by the lever rule
    sprung = v["m"] + (v["m_p1"] + v["m_p2"] if passenger else 0.0)
    moment = (v["m_p1"] * v["d1"] - v["m_p2"] * v["d2"]) if passenger else 0.0
    load_f = (sprung * b2 + moment) / (b1 + b2) * GRAVITY + v["m_t1"] * GRAVITY
    load_r = (sprung * b1 - moment) / (b1 + b2) * GRAVITY + v["m_t2"] * GRAVITY
    _add(plant, acceleration_signal(model, "body_acc", "body"),
         acceleration_signal(model, "pitch_acc", "body.pitch"),
         position_signal(model, "body_pos", "body"),
         position_signal(model, "pitch", "body.pitch"),
         deflection_signal(model, "susp_travel_front", susp_f),
         deflection_signal(model, "susp_travel_rear", susp_r),
         deflection_signal(model, "tyre_defl_front", tyre_f),
         deflection_signal(model, "tyre_defl_rear", tyre_r),
         contact_force_signal(model, "tyre_load_front", tyre_f, load_f),
         contact_force_signal(model, "tyre_load_rear", tyre_r, load_r))
    plant.signals["pitch_acc"].unit = "rad/s^2"
    plant.signals["pitch"].unit = "rad"
    outputs = ["body_acc", "pitch_acc", "susp_travel_front", "susp_travel_rear", "tyre_load_front",
               "tyre_load_rear", "body_pos", "pitch"]
    if passenger:
        _add(plant, acceleration_signal(model, "passenger_acc_1", "passenger_1"),
             acceleration_signal(model, "passenger_acc_2", "passenger_2"),
             position_signal(model, "passenger_pos_1", "passenger_1"),
             position_signal(model, "passenger_pos_2", "passenger_2"))
        plant.default_sensors = ["passenger_acc_1", "passenger_acc_2", "susp_travel_front", "susp_travel_rear"]
        outputs += ["passenger_acc_1", "passenger_acc_2", "passenger_pos_1", "passenger_pos_2"]
    else:
        plant.default_sensors = ["body_acc", "pitch_acc", "susp_travel_front", "susp_travel_rear"]
    plant.default_outputs = outputs
    return plant
