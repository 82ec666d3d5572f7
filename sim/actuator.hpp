// Actuator devices between the controller's command and the force on the structure.
//
// A device may carry internal states (an MR damper's Bouc-Wen z and filtered voltage, a
// hydraulic actuator's pressure force); the integrator appends them to the plant state and
// integrates them with the same RK4 stages. A device whose force is a function of the command
// alone (ideal_force) lets the integrator hold the force constant over the period.
#pragma once

#include <memory>
#include <string>

#include "plant_model.hpp"

namespace damperctl::sim {

constexpr int kMaxActuatorStates = 4;  // per device

struct ActuatorCommand {
  double force = 0.0;    // [N] demanded (active) or desired (semi-active) force
  double voltage = 0.0;  // [V] MR damper command voltage
};

class Actuator {
 public:
  virtual ~Actuator() = default;
  virtual const char* type() const = 0;
  virtual int state_size() const { return 0; }  // <= kMaxActuatorStates
  virtual void initial_state(double* /*xa*/) const {}
  // True when force() depends on the command only, not on state or motion.
  virtual bool force_depends_on_command_only() const { return false; }
  // Force [N] along the actuator direction (its column of Bf); stroke [m] = (Bf^T q)_i,
  // stroke_rate [m/s] = (Bf^T q_dot)_i.
  virtual double force(const double* xa, double stroke, double stroke_rate,
                       const ActuatorCommand& cmd) const = 0;
  virtual void state_derivative(const double* /*xa*/, double /*stroke*/, double /*stroke_rate*/,
                                const ActuatorCommand& /*cmd*/, double* /*xa_dot*/) const {}
};

// Applies the commanded force exactly, limited to +/- f_max.
class IdealForceActuator final : public Actuator {
 public:
  explicit IdealForceActuator(double f_max) : f_max_(f_max) {}
  const char* type() const override { return "ideal_force"; }
  bool force_depends_on_command_only() const override { return true; }
  double force(const double*, double, double, const ActuatorCommand& cmd) const override {
    return cmd.force > f_max_ ? f_max_ : (cmd.force < -f_max_ ? -f_max_ : cmd.force);
  }
  double f_max() const { return f_max_; }

 private:
  double f_max_;
};

std::unique_ptr<Actuator> make_actuator(const ActuatorSpec& spec);

}  // namespace damperctl::sim
