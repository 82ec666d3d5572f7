#include "mr_characterize.hpp"

#include <cmath>
#include <stdexcept>

namespace damperctl::sim {

MrCharacterization characterize_mr(const MrDamper& damper, const MrDrive& d) {
  if (!(d.amplitude_m > 0.0) || !(d.frequency_hz > 0.0) || !(d.dt_s > 0.0) || !(d.sample_s > 0.0) ||
      d.cycles < 1)
    throw std::invalid_argument("MR drive: amplitude, frequency, dt, sample interval and cycles must be > 0");
  const double period = 1.0 / d.frequency_hz;
  const long long per_cycle = std::llround(period / d.sample_s);
  if (per_cycle < 1 || std::fabs(static_cast<double>(per_cycle) * d.sample_s - period) > 1e-9 * period)
    throw std::invalid_argument("MR drive: a cycle (1 / frequency) must be a whole number of sample intervals");
  const long long n_samples = per_cycle * d.cycles;
  if (n_samples > 10000000) throw std::invalid_argument("MR drive: more than 1e7 samples");
  const int per_sample = static_cast<int>(std::ceil(d.sample_s / d.dt_s * (1.0 - 1e-9)));
  const double h = d.sample_s / per_sample;
  const double w = 2.0 * M_PI * d.frequency_hz, a = d.amplitude_m;
  ActuatorCommand cmd;
  cmd.voltage = d.voltage;
  double s[3] = {0.0, 0.0, d.settled_voltage ? damper.clamp_voltage(d.voltage) : 0.0};
  double k1[3], k2[3], k3[3], k4[3], st[3];
  auto force_at = [&](double t, const double* state, double* ds) {
    return damper.damper_force(state, a * std::sin(w * t), a * w * std::cos(w * t), cmd.voltage, ds);
  };

  MrCharacterization out;
  out.steps_per_sample = per_sample;
  const long long last_cycle_start = per_cycle * (d.cycles - 1);
  double scratch[3];
  double f_prev = force_at(0.0, s, scratch);
  out.samples.push_back({0.0, 0.0, a * w, f_prev, 0});
  out.last_cycle_first = static_cast<std::size_t>(last_cycle_start);
  bool tracking = false;
  for (long long k = 0; k < n_samples; ++k) {
    const double t0 = static_cast<double>(k) * d.sample_s;
    for (int i = 0; i < per_sample; ++i) {
      const double t = t0 + i * h;
      force_at(t, s, k1);
      for (int j = 0; j < 3; ++j) st[j] = s[j] + 0.5 * h * k1[j];
      force_at(t + 0.5 * h, st, k2);
      for (int j = 0; j < 3; ++j) st[j] = s[j] + 0.5 * h * k2[j];
      force_at(t + 0.5 * h, st, k3);
      for (int j = 0; j < 3; ++j) st[j] = s[j] + h * k3[j];
      force_at(t + h, st, k4);
      for (int j = 0; j < 3; ++j) s[j] += (h / 6.0) * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
      const double f = force_at(t + h, s, scratch);
      if (k >= last_cycle_start) {
        if (!tracking) out.force_min = out.force_max = f_prev, tracking = true;
        // Trapezoid on F x_dot over the fine step: the dissipated energy of the last cycle.
        const double v0 = a * w * std::cos(w * t), v1 = a * w * std::cos(w * (t + h));
        out.energy_j += 0.5 * h * (f_prev * v0 + f * v1);
        out.force_min = std::fmin(out.force_min, f);
        out.force_max = std::fmax(out.force_max, f);
      }
      f_prev = f;
    }
    const long long kk = k + 1;
    const double t = static_cast<double>(kk) * d.sample_s;
    int cycle = static_cast<int>((kk - 1) / per_cycle);
    if (cycle >= d.cycles) cycle = d.cycles - 1;
    out.samples.push_back({t, a * std::sin(w * t), a * w * std::cos(w * t), f_prev, cycle});
  }
  return out;
}

}  // namespace damperctl::sim
