// Plant file reader (JSON, docs/INTERFACES.md "Plant file").
#pragma once

#include <stdexcept>
#include <string>

#include "plant_model.hpp"

namespace damperctl::sim {

// Every message names the file, the key and, where there is one, the offending value.
class PlantFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

PlantModel read_plant_file(const std::string& path);
// `source` names the text in messages (a path, or a test's label).
PlantModel parse_plant_json(const std::string& text, const std::string& source);

}  // namespace damperctl::sim
