# Quarter car, passive vs H-infinity, through firmware and simulator over LCM (issue 2).
scenario: quarter_hinf
description: quarter car on the thesis hump and an ISO 8608 class C road
plant: quarter_car              # sim/plants/quarter_car.json, from params/quarter_car.yaml
rate_hz: 1000.0                 # firmware and sensor rate
substeps: 10                    # RK4 sub-steps per control period
mode: lockstep
roads:
  - {id: hump_70kmh, type: hump, speed_kmh: 70.0, duration_s: 5.0, height_m: 0.01, length_m: 0.10, start_s: 1.0}
  - {id: iso_C_72kmh, type: iso, class: C, speed_kmh: 72.0, duration_s: 60.0, seed: 8608, fade_in_m: 20.0}
cases:
  - {id: passive, controller: passive}
  - {id: hinf, controller: quarter_hinf}
frequency_response: {road: iso_C_72kmh, output: body_acc, f_lo: 0.3, f_hi: 30.0}
