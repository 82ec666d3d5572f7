"""Controller synthesis: H-infinity mixed sensitivity (hinf), discretization (discrete)."""
