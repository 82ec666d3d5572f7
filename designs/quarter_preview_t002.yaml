# quarter_preview (designs/quarter_preview.yaml: the same H-infinity feedback, the same H2 preview
# synthesis and weights) with a preview horizon of 0.02 s instead of 0.1 s:
# one of the preview times of sweeps/quarter_preview_sweep.yaml (comfort against the preview bound
# over preview time and sensor noise).
design: quarter_preview_t002
description: quarter car, H-infinity feedback (quarter_hinf) + H2 road preview feedforward over 0.02 s, one actuator
plant: params/quarter_car.yaml
method: hinf
# Measured: body acceleration [m/s^2] and suspension deflection [m] (MODELS.md section 3).
measurements: [body_acc, susp_travel]
# Supervisor plausibility limits; outside them the firmware falls back to passive.
sensor_ranges:
  body_acc: [-50.0, 50.0]     # [m/s^2] ~5 g
  susp_travel: [-0.15, 0.15]  # [m] bump-stop to bump-stop
# Signals scaled to order one before synthesis: force in kN, deflections in cm.
scaling: {force: 1000.0, body_acc: 1.0, susp_travel: 100.0, tyre_defl: 100.0, body_pos: 100.0}
# ISO roads are integrated white noise: r = gain / (s + 2 pi corner) w.
road_filter: {corner_hz: 0.1, gain: 1.0}
# Robustness additions (docs/DESIGN_NOTES.md "Robust designs"): a body force per corner (payload, load
# transfer) through W_F = g / (s/w + 1) [kN] whose weighted stroke forbids cancelling the spring, and a
# washout s / (s + w) on every accelerometer inside the design (zero DC gain from accelerometers).
body_force: {f_c: 0.4286, gain: 4.899}
accel_highpass: {f_c: 0.714}
# Weighted outputs z. The thesis weights body and wheel displacement; here the displacements are
# taken relative (suspension stroke, tyre deflection) because those are what the travel and tyre
# load constraints measure, and the absolute body position must follow the road below 1 Hz.
performance:
  - {signal: susp_travel, weight: W_zs}   # stroke, weighted at low frequency (body-resonance band)
  - {signal: tyre_defl, weight: W_zu}     # wheel hop band 8-14 Hz (road holding)
  - {signal: body_acc, weight: W_zs2}     # comfort
weights:
  W_zs: {type: lowpass2, f_c: 0.6381, gain: 0.2215}
  W_zu: {type: bandpass2, f_hi: 7.347, f_lo: 7.197, gain: 2.835}
  W_zs2: {type: bandpass2, f_hi: 1.65, f_lo: 0.119, gain: 4.774}
  W_u: {type: highpass1, f_c: 466.3, gain: 0.7925}
  W_n: {type: constant, gain: 0.2017}
gamma_factor: 3.46
discretization: {rate_hz: 1000.0, method: tustin}
# Preview: taps every 5 ms over 0.02 s (0.4 m at 72 km/h) of the road ahead, designed for ISO C at
# 72 km/h and the sensor's 3 mm rms height noise (points 5 cm apart, fused over frames with weight
# 0.3), zero static gain (the long-wave road's stroke); the weights on travel and tyre load keep
# both within the acceptance (tuned on the linear sampled loop: tyre load binds; the header
# states the predicted ratios).
preview:
  time_s: 0.02
  tap_s: 0.005
  speed_kmh: 72.0
  road_class: C
  q_travel: 0.1
  q_tyre: 0.3
  noise_m: 0.003
  spacing_m: 0.05
  blend: 0.3
  fade_s: 0.05
