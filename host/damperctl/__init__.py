"""damperctl: H-infinity / LQG control of active and MR dampers."""
__version__ = "0.1.0"
