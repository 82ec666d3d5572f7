// Linear plant M q_dd + C q_d + K q = Bf f_dev + Kr r + Cr r_d + Bg a_g, state x = [q; q_dot],
// driven by a road (or a ground acceleration) and by actuator devices, integrated by fixed-step
// RK4; device states join the RK4 state, and a device's max_step_s() splits the sub-steps.
//
// Eigen stays inside plant_sim.cpp (PIMPL): the loop is specialised there for fixed sizes of the
// project's plants, so a 4-state quarter car step is a few dozen unrolled multiply-adds.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "actuator.hpp"
#include "plant_model.hpp"
#include "road.hpp"

namespace damperctl::sim {

// Everything the plant shows at one instant (no sensor noise).
struct PlantSample {
  double t = 0.0;                       // [s]
  std::size_t n_x = 0, n_r = 0, n_a = 0, n_y = 0, n_z = 0;
  double x[kMaxStates] = {};            // [q; q_dot], deviation from static equilibrium
  double q_ddot[kMaxDof] = {};
  double road[kMaxRoadInputs] = {};     // [m] under each input point
  double road_rate[kMaxRoadInputs] = {};  // [m/s]
  double ground_acc = 0.0;              // [m/s^2] a_g (earthquake roads)
  double force[kMaxActuators] = {};     // [N] f_dev applied at this instant
  double y[kMaxSensors] = {};           // sensors, deviation (no "static")
  double z[kMaxOutputs] = {};           // outputs, deviation (no "static")
};

namespace detail {
class PlantCore;
}

class PlantSimulator {
 public:
  // Actuators built from the plant file's specs. `road` must outlive the simulator.
  PlantSimulator(const PlantModel& plant, const Road& road);
  PlantSimulator(const PlantModel& plant, const Road& road,
                 std::vector<std::unique_ptr<Actuator>> actuators);
  ~PlantSimulator();
  PlantSimulator(const PlantSimulator&) = delete;
  PlantSimulator& operator=(const PlantSimulator&) = delete;

  void reset();                                  // x = 0, device states initial, zero command
  // From now on integrates `plant` (same dof, inputs, devices and rows as the simulator's; the
  // payload step passes its plant with M changed) with a constant generalized force f_q [n]
  // (N or N m) on the right-hand side of M q_dd + C q_d + K q = ... (docs/INTERFACES.md,
  // "Scenario events"). State, device states and command are kept; the devices are not rebuilt.
  // Throws std::invalid_argument if M is not positive definite.
  void change_plant(const PlantModel& plant, const std::vector<double>& f_q);
  void set_state(const double* x, std::size_t n_x);
  // Held from now on, until the next call.
  void set_command(const ActuatorCommand* cmd, std::size_t n);
  // Integrates [t0, t0 + period] with `substeps` RK4 steps, road sampled at every stage time.
  // With devices that limit the step (MR damper), each sub-step is split into
  // fine_steps(period_s / substeps) equal RK4 steps.
  void advance(double t0, double period_s, int substeps);
  int fine_steps(double substep_s) const;
  // Sensors and outputs at time t from the current state and the command held.
  void evaluate(double t, PlantSample& out) const;

  const double* state() const;
  // Over the last advance(): mean applied force [N] and mean power into the structure
  // f_dev . (Bf^T q_dot) [W], per actuator.
  const double* mean_force() const;
  const double* mean_power() const;

  std::size_t n_x() const;
  std::size_t n_a() const;
  // True when every device's force depends on its command alone, so the force is held
  // constant over a period.
  bool force_held_per_period() const;

 private:
  std::unique_ptr<detail::PlantCore> core_;
};

}  // namespace damperctl::sim
