#include "actuator.hpp"

#include <cmath>
#include <stdexcept>

namespace damperctl::sim {

MrDamper::MrDamper(const MrParams& p) : p_(p) {
  if (!(p.c0a > 0.0) || !(p.c1a > 0.0) || p.c0b < 0.0 || p.c1b < 0.0 || !(p.eta > 0.0) ||
      !(p.v_max > 0.0) || !(p.n >= 1.0) || !(p.substep_s > 0.0))
    throw std::invalid_argument("mr_damper: parameters out of range");
  n_kind_ = p.n == 2.0 ? 2 : (p.n == 1.0 ? 1 : 0);
}

double MrDamper::damper_force(const double* s, double x, double xd, double voltage, double* ds) const {
  const double y = s[0], z = s[1], u = s[2];
  const double alpha = p_.alpha_a + p_.alpha_b * u;
  const double c1 = p_.c1a + p_.c1b * u;
  const double c0 = p_.c0a + p_.c0b * u;
  const double yd = (alpha * z + c0 * xd + p_.k0 * (x - y)) / (c0 + c1);
  const double w = xd - yd;  // [m/s] rate across the Bouc-Wen element
  const double az = std::fabs(z);
  double zn, zn1;  // |z|^n and z |z|^(n-1)
  if (n_kind_ == 2) {
    zn1 = z * az;
    zn = az * az;
  } else if (n_kind_ == 1) {
    zn1 = z;
    zn = az;
  } else {
    zn = std::pow(az, p_.n);
    zn1 = std::copysign(zn, z);
  }
  ds[0] = yd;
  ds[1] = -p_.gamma * std::fabs(w) * zn1 - p_.beta * w * zn + p_.A * w;
  ds[2] = -p_.eta * (u - clamp_voltage(voltage));
  return c1 * yd + p_.k1 * x;
}

double MrDamper::evaluate(const double* xa, double stroke, double rate, const ActuatorCommand& cmd,
                          double* xa_dot) const {
  return -damper_force(xa, stroke, rate, cmd.voltage, xa_dot);
}

double MrDamper::force(const double* xa, double stroke, double rate, const ActuatorCommand& cmd) const {
  double unused[3];
  return -damper_force(xa, stroke, rate, cmd.voltage, unused);
}

void MrDamper::state_derivative(const double* xa, double stroke, double rate, const ActuatorCommand& cmd,
                                double* xa_dot) const {
  damper_force(xa, stroke, rate, cmd.voltage, xa_dot);
}

namespace {
double param(const ActuatorSpec& spec, const char* key) {
  const auto it = spec.params.find(key);
  if (it == spec.params.end())
    throw std::invalid_argument("actuator \"" + spec.name + "\" (" + spec.type + "): parameter " + key + " missing");
  return it->second;
}
}  // namespace

MrParams mr_params(const ActuatorSpec& s) {
  MrParams p;
  p.c0a = param(s, "c0a");
  p.c0b = param(s, "c0b");
  p.k0 = param(s, "k0");
  p.c1a = param(s, "c1a");
  p.c1b = param(s, "c1b");
  p.k1 = param(s, "k1");
  p.x0 = param(s, "x0");
  p.alpha_a = param(s, "alpha_a");
  p.alpha_b = param(s, "alpha_b");
  p.gamma = param(s, "gamma");
  p.beta = param(s, "beta");
  p.A = param(s, "A");
  p.n = param(s, "n");
  p.eta = param(s, "eta");
  p.v_max = param(s, "v_max");
  p.substep_s = s.substep_s > 0.0 ? s.substep_s : 1e-5;
  return p;
}

HydraulicParams hydraulic_params(const ActuatorSpec& s) {
  HydraulicParams p;
  p.a1 = param(s, "a1");
  p.a2 = param(s, "a2");
  p.a3 = param(s, "a3");
  p.substep_s = s.substep_s;
  return p;
}

std::unique_ptr<Actuator> make_actuator(const ActuatorSpec& spec) {
  if (spec.type == "ideal_force") return std::make_unique<IdealForceActuator>(spec.f_max);
  if (spec.type == "mr_damper") return std::make_unique<MrDamper>(mr_params(spec));
  if (spec.type == "hydraulic") return std::make_unique<HydraulicActuator>(hydraulic_params(spec));
  // The plant file reader rejects unknown types first; this guards direct API use.
  throw std::invalid_argument("actuator \"" + spec.name + "\": unknown type \"" + spec.type + "\"");
}

}  // namespace damperctl::sim
