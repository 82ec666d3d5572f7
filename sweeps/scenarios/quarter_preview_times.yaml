# The quarter car's preview designs side by side, for sweeps/quarter_preview_sweep.yaml (preview
# time x sensor noise): passive, the robust feedback alone (quarter_hinf: no preview, T = 0) and
# the same feedback with the H2 preview feedforward over 0.02, 0.05, 0.1 and 0.2 s
# (designs/quarter_preview*.yaml). Each preview case has the camera-like sensor of
# scenarios/quarter_preview.yaml (100 frames a second, 3 mm rms height noise, which the sweep's
# preview_noise_m axis replaces), 3 m ahead every 5 cm; for 0.2 s 5 m ahead every 10 cm (4 m of
# road at 72 km/h plus a frame's travel; 64 points at most per frame) at 50 frames a second: the
# firmware resamples a frame FW_PREVIEW_CHUNK = 16 samples per step (bounded work) until the next
# frame replaces it, so at 100 frames a second it fills 10 x 16 = 160 samples (0.16 s) ahead and
# the 0.2 s feedforward never sees its whole horizon (it stays faded out: measured, W_k equal to
# the feedback's). Not a `make run` scenario (scenarios/ holds those): `damperctl run` runs it.
scenario: quarter_preview_times
description: quarter car, passive / feedback / feedback + preview over 0.02-0.2 s, ISO C 72 km/h
plant: quarter_car
rate_hz: 1000.0
substeps: 10
mode: lockstep
roads:
  - {id: iso_C_72kmh, type: iso, class: C, speed_kmh: 72.0, duration_s: 60.0, seed: 8608, fade_in_m: 20.0}
cases:
  - {id: passive, controller: passive}
  - {id: hinf, controller: quarter_hinf}
  - id: preview_t002
    controller: quarter_preview_t002
    preview_s: 0.02
    preview: {lookahead_m: 3.0, spacing_m: 0.05, noise_m: 0.003, rate_hz: 100.0}
  - id: preview_t005
    controller: quarter_preview_t005
    preview_s: 0.05
    preview: {lookahead_m: 3.0, spacing_m: 0.05, noise_m: 0.003, rate_hz: 100.0}
  - id: preview_t010
    controller: quarter_preview
    preview_s: 0.1
    preview: {lookahead_m: 3.0, spacing_m: 0.05, noise_m: 0.003, rate_hz: 100.0}
  - id: preview_t020
    controller: quarter_preview_t020
    preview_s: 0.2
    preview: {lookahead_m: 5.0, spacing_m: 0.1, noise_m: 0.003, rate_hz: 50.0}
