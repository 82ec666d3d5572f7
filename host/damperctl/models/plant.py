"""A plant: a mechanical model plus its named linear signals (sensors, outputs, design)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .assembly import MechanicalModel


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
    ag: float = 0.0        # coefficient of the ground acceleration (absolute accelerations) [-]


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


def zeros(model):
    """Zero coefficient arrays (q, v, a, r, rd, f) of a Signal of model."""
    return dict(q=np.zeros(model.n), v=np.zeros(model.n), a=np.zeros(model.n),
                r=np.zeros(len(model.roads)), rd=np.zeros(len(model.roads)), f=np.zeros(len(model.actuators)))
