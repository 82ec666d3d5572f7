// libFuzzer: the simulator's plant-file reader (sim/plant_file.cpp) on any text. It must return a
// model or throw PlantFileError (a named error); any other exception, a crash or a sanitizer
// finding is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "plant_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const damperctl::sim::PlantModel m = damperctl::sim::parse_plant_json(text, "fuzz.json");
    (void)m;
  } catch (const damperctl::sim::PlantFileError&) {
  }
  return 0;
}
