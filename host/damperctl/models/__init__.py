"""Plant models assembled from bodies and connections (see ``assembly``)."""
from . import building, vehicles
from .assembly import Actuator, Body, Connection, MechanicalModel, Point, Road, assemble  # noqa: F401
from .plant import Plant, Signal  # noqa: F401

BUILDERS = {"quarter_car": vehicles.quarter_car, "quarter_car_passenger": vehicles.quarter_car,
            "half_car": vehicles.half_car, "half_car_passenger": vehicles.half_car, "building": building.building}


def build_model(params) -> Plant:
    """The plant of a parameter file (config.params.load_params), by its `plant` key."""
    return BUILDERS[params.plant](params)
