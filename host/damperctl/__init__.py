"""damperctl: H-infinity / LQG control of active and MR dampers."""
