#include "actuator.hpp"

#include <stdexcept>

namespace damperctl::sim {

std::unique_ptr<Actuator> make_actuator(const ActuatorSpec& spec) {
  if (spec.type == "ideal_force") return std::make_unique<IdealForceActuator>(spec.f_max);
  // The plant file reader rejects unknown types first; this guards direct API use.
  throw std::invalid_argument("actuator \"" + spec.name + "\": unknown type \"" + spec.type + "\"");
}

}  // namespace damperctl::sim
