# LQ designed for the semi-active constraint on the MR-damper quarter car: the law of
# quarter_mr_lq (synthesis/semiactive.py, law lq), its weights searched with the clipping in the
# loop (synthesis/sa_lq.tune_lq with eta 190: the sampled linear car through the damper's
# dissipative band under the clipped-optimal switching and the damper's voltage filter; ISO C
# records, seeds 11 and 12, 20 s; W_k minimised with travel <= 1.0 and tyre load <= 1.08 x
# passive; from q_travel 1e3, q_tyre 1e3, r 3e-6, 80 evaluations: W_k 0.804, travel 0.893, tyre
# 1.064 on those records). MR voltage by the clipped-optimal law.
# Through the firmware (damperctl run scenarios/quarter_mr.yaml, ISO C 72 km/h, 60 s; ratios to passive):
# SIL quarter_mr iso_C_72kmh lq_sa: W_k 0.834, travel 0.921, tyre 1.062 x passive
# (60.8 % of the semi-active bound). Over the ISO C seeds 8608, 1, 2, 3 (damperctl-sil-inproc, 60 s
# each): W_k 0.839 (0.834-0.843), travel 0.915 (max 0.933), tyre load 1.059 (max 1.062) x passive;
# skyhook on the same seeds 0.837 (0.833-0.841): the same comfort within the spread, less travel
# and tyre load.
design: quarter_mr_lq_sa
description: quarter car, MR damper, LQ designed against the clipping
plant: params/quarter_car_mr.yaml
method: semiactive
measurements: [body_acc, susp_travel, damper_force]
sensor_ranges:
  body_acc: [-50.0, 50.0]          # [m/s^2] ~5 g
  susp_travel: [-0.15, 0.15]       # [m] bump-stop to bump-stop
  damper_force: [-5000.0, 5000.0]  # [N]
law: {type: lq, q_travel: 75.91, q_tyre: 1742.0, r: 1.132e-06}
estimator: {integrator_hz: 0.05, derivative_hz: 40.0}
voltage_law: clipped_optimal
v_max: 2.25
discretization: {rate_hz: 1000.0, method: tustin}
