# Scaled three-story building of Dyke, Spencer, Sain & Carlson 1996 (thesis ch. 6), SI units.
# One device between the ground and the first floor. The thesis's own matrices (6.3) are garbled
# by extraction; MODELS.md section 5 gives the benchmark's, from which these story values come.
plant: building
device: mr_damper            # mr_damper | ideal_force | hydraulic | none (uncontrolled)
parameters:
  m1: 98.3                   # [kg] floor masses
  m2: 98.3
  m3: 98.3
  k1: 516000.0               # [N/m] story stiffnesses: K = 1e5 [[12.0, -6.84, 0], [-6.84, 13.7, -6.84], [0, -6.84, 6.84]]
  k2: 684000.0               #   gives k2 = k3 = 6.84e5 (off-diagonals) and k1 = 12.0e5 - k2
  k3: 684000.0
  c1: 125.0                  # [N s/m] story damping: C = [[175, -50, 0], [-50, 100, -50], [0, -50, 50]]
  c2: 50.0
  c3: 50.0
mr_damper:                   # Spencer et al. 1997, published units beside (N, cm, s, V)
  c0a: 2100.0                # [N s/m]       21.0 N s/cm
  c0b: 350.0                 # [N s/(m V)]   3.50 N s/(cm V)
  k0: 4690.0                 # [N/m]         46.9 N/cm
  c1a: 28300.0               # [N s/m]       283 N s/cm
  c1b: 295.0                 # [N s/(m V)]   2.95 N s/(cm V)
  k1: 500.0                  # [N/m]         5.00 N/cm
  x0: 0.143                  # [m]           14.3 cm
  alpha_a: 14000.0           # [N/m]         140 N/cm
  alpha_b: 69500.0           # [N/(m V)]     695 N/(cm V)
  gamma: 3630000.0           # [1/m^2]       363 cm^-2
  beta: 3630000.0            # [1/m^2]       363 cm^-2
  A: 301.0                   # [-]
  n: 2.0                     # [-]
  eta: 190.0                 # [1/s]
  v_max: 2.25                # [V]
hydraulic:                   # thesis eq. 5.3: f_dot = a1 (u - x_a) - a2 x_a_dot - a3 f
  a1: 608000.0               # [N/(m s)] thesis "6.08e5 kN/m*s": taken as N/(m s), see corrections
  a2: 656700.0               # [N/m]     thesis "6.567e5 kN/m*s": taken as N/m
  a3: 29.6                   # [1/s]
  u_max: 0.05                # [m] displacement command limit (servo stroke)
actuator:
  f_max: 3000.0              # [N] ideal actuator limit (ideal_active case)
corrections:
  - key: k2
    thesis: "garbled matrices (6.3); benchmark K[1][1] = 13.7e5"
    used: 684000.0
    why: "assembled as a shear building from the printed off-diagonals, K[1][1] = k2 + k3 = 13.68e5 (the 13.7 is rounded): first mode 5.44 Hz instead of 5.46 Hz (0.3 %)"
  - key: c1
    thesis: "garbled matrices (6.3); benchmark C = [[175, -50, 0], [-50, 100, -50], [0, -50, 50]]"
    used: 125.0
    why: "story dampers c1 = 175 - 50, c2 = c3 = 50 reproduce the benchmark's C exactly"
