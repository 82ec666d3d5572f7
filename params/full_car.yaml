# Full car (7 DOF: heave, pitch, roll, four wheel hops), one actuator per corner. SI.
# Corners fl, fr, rl, rr. Pitch positive nose up, roll positive left side up: the suspension
# deflection at a corner is x + lever theta + lateral phi - x_t (lever +b1 front / -b2 rear,
# lateral +w_l left / -w_r right). The rear wheels see the front road delayed by (b1 + b2) / V.
#
# Which set and why. Body and suspension: the Simulink suspension demo's data set (MathWorks,
# sldemo_suspdat.m, "Automotive Suspension" example: Mb = 1200 kg, Iyy = 2100 kg m^2,
# Ixx = 1500 kg m^2, L = 1.2 m half wheelbase, W = 0.9 m half track, Kf = 28000 N/m,
# Kr = 21000 N/m, Cf = 2500 N s/m, Cr = 2000 N s/m per corner). It is the set the issue names, a
# plausible mid-size saloon (heave 1.3 Hz, body damping ratio 0.3-0.4), and public. The demo
# has a rigid wheel (no wheel hop), so the wheels and tyres come from the quarter car of the
# MathWorks Robust Control Toolbox example "Active Suspension Control Design" (hinfsyn design
# of an active quarter car: body 300 kg = a quarter of this 1200 kg body, wheel 60 kg, tyre
# 190 000 N/m, no tyre damping): wheel hop near 9.6 Hz, sprung:unsprung 5:1. The two sources
# describe the same class of car; nothing else is taken from the quarter-car example (its
# spring 16 000 N/m and damper 1000 N s/m are replaced by the demo's per-corner values).
# Tyre damping: 0 as in that example (no figure is published for it; c_t = 0 also makes the
# invariant points exact, MODELS.md section 1).
plant: full_car
parameters:
  m: 1200.0                  # [kg] chassis (sprung) mass, sldemo Mb
  I_p: 2100.0                # [kg m^2] pitch inertia, sldemo Iyy
  I_r: 1500.0                # [kg m^2] roll inertia, sldemo Ixx
  b1: 1.2                    # [m] centre of gravity to front axle, sldemo L
  b2: 1.2                    # [m] centre of gravity to rear axle, sldemo L
  w_l: 0.9                   # [m] centre of gravity to the left wheels' track, sldemo W
  w_r: 0.9                   # [m] centre of gravity to the right wheels' track, sldemo W
  m_t_fl: 60.0               # [kg] wheel masses (Robust Control Toolbox quarter car, mw)
  m_t_fr: 60.0
  m_t_rl: 60.0
  m_t_rr: 60.0
  k_fl: 28000.0              # [N/m] front suspension stiffness per corner, sldemo Kf
  k_fr: 28000.0
  k_rl: 21000.0              # [N/m] rear suspension stiffness per corner, sldemo Kr
  k_rr: 21000.0
  c_fl: 2500.0               # [N s/m] front damping per corner, sldemo Cf
  c_fr: 2500.0
  c_rl: 2000.0               # [N s/m] rear damping per corner, sldemo Cr
  c_rr: 2000.0
  k_t_fl: 190000.0           # [N/m] tyre stiffness (Robust Control Toolbox quarter car, kt)
  k_t_fr: 190000.0
  k_t_rl: 190000.0
  k_t_rr: 190000.0
  c_t_fl: 0.0                # [N s/m] tyre damping (none in the source)
  c_t_fr: 0.0
  c_t_rl: 0.0
  c_t_rr: 0.0
  # [m] suspension travel from the static position to the bump stops, either way (every corner): a
  # run or sweep point whose peak travel exceeds it is flagged (role bump_stop). Source: not in the
  # sldemo set; the project's, the design's susp_travel sensor range (bump-stop to bump-stop +-0.15 m)
  travel_stop: 0.15
actuator:
  f_max: 4000.0              # [N] per actuator (as the half car's)
  # Realistic actuator for every corner (models/actuators.py; a scenario case picks it with
  # `actuator: realistic`). The half car's figures (params/half_car.yaml, where the sources are
  # discussed): fully active suspension actuators reach roughly 10-30 Hz of force bandwidth
  # (Tseng & Hrovat 2015, Vehicle System Dynamics 53(7):1034-1062; Shen & Peng 2003, IAVSD):
  # 15 Hz first order (above this car's 9.6 Hz wheel hop) and 2 ms of transport delay (one 1 kHz
  # control period of bus frame and queueing + 1 ms of drive current loop). The force-rate limit
  # is an assumption, not a published figure: 133000 N/s, the full force in 30 ms.
  variants:
    realistic:
      model: lagged_force
      order: 1
      bandwidth_hz: 15.0
      delay_s: 0.002
      rate_max: 133000.0
      source: "15 Hz + 2 ms: the 10-30 Hz and few-ms range of fully active suspension actuators (Tseng & Hrovat 2015; Shen & Peng 2003); rate limit assumed"
