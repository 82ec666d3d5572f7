// The MR damper alone under an imposed sinusoidal stroke (the Spencer et al. 1997 test, thesis
// figs. 5.7-5.8): x = amplitude sin(2 pi f t) at a constant voltage. Used by damperctl-mr-char
// and the tests.
#pragma once

#include <cstddef>
#include <vector>

#include "actuator.hpp"

namespace damperctl::sim {

struct MrDrive {
  double amplitude_m = 0.015;
  double frequency_hz = 2.5;
  double voltage = 0.0;       // [V] constant (clamped to [0, v_max])
  int cycles = 3;
  double dt_s = 1e-5;         // [s] largest RK4 step
  double sample_s = 1e-3;     // [s] output interval
  bool settled_voltage = true;  // the filter state u starts at v (voltage applied long before)
};

struct MrSample {
  double t, x, x_dot, force;  // [s], [m], [m/s], [N] Spencer F (damper convention, no preload)
  int cycle;                  // 0-based; the closing sample of a cycle belongs to it
};

struct MrCharacterization {
  std::vector<MrSample> samples;  // every sample_s over all cycles, t = 0 .. cycles / f
  std::size_t last_cycle_first = 0;  // samples[last_cycle_first ..] span the last cycle
  // Over the last cycle (from the fine steps):
  double force_min = 0.0, force_max = 0.0;  // [N]
  double energy_j = 0.0;                    // [J] dissipated: integral of F dx (> 0 for a damper)
  int steps_per_sample = 0;
};

// Throws std::invalid_argument on a bad drive (non-positive amplitude, frequency, dt, ...).
MrCharacterization characterize_mr(const MrDamper& damper, const MrDrive& drive);

}  // namespace damperctl::sim
