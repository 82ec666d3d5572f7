# One front corner of params/full_car.yaml (fl,fr) as a quarter car, for `damperctl bound` (the
# full-information LQ comfort bound is built for one-road models): a quarter of the 1200 kg
# body, the corner's wheel, spring, damper and tyre, unchanged. docs/DESIGN_NOTES.md, full_car_hinf.
plant: quarter_car
parameters:
  m: 300.0                   # [kg] a quarter of the full car's sprung mass (sldemo Mb 1200 kg)
  m_t: 60.0                  # [kg] wheel (Robust Control Toolbox quarter car)
  k: 28000.0               # [N/m] the corner's spring (sldemo Kf)
  c: 2500.0                # [N s/m] the corner's damper (sldemo Cf)
  k_t: 190000.0              # [N/m] tyre
  c_t: 0.0                   # [N s/m] no tyre damping, as the full car
  travel_stop: 0.15
actuator:
  f_max: 4000.0              # [N]
