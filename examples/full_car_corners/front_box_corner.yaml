# The front corner of examples/full_car_corners/front.yaml at the parameter-box corner where the
# session-7 full_car_hinf was worst (synthesis/robustness.py BOX: sprung mass x1.4, tyre stiffness
# x0.8, spring x0.9, damping x0.7), for `damperctl bound`: the best a full-information LQ controller
# designed for this car could do (docs/DESIGN_NOTES.md, full_car_hinf "Parameter box").
plant: quarter_car
parameters:
  m: 420.0                   # [kg] 1.4 x a quarter of the full car's 1200 kg
  m_t: 60.0                  # [kg] wheel (Robust Control Toolbox quarter car)
  k: 25200.0               # [N/m] 0.9 x the corner's spring
  c: 1750.0                # [N s/m] 0.7 x the corner's damper
  k_t: 152000.0              # [N/m] 0.8 x the tyre
  c_t: 0.0                   # [N s/m] no tyre damping, as the full car
  travel_stop: 0.15
actuator:
  f_max: 4000.0              # [N]
