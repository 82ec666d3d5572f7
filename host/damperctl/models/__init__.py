"""Plant models assembled from bodies and connections (see ``assembly``)."""
from .assembly import Actuator, Body, Connection, MechanicalModel, Point, Road, assemble  # noqa: F401
from .vehicles import build_model  # noqa: F401
