// libFuzzer target: the world YAML loader (hw/sim/world_yaml.cpp) and the
// world check behind it. Any input is a world file or is refused with an
// InputError; nothing else may happen (no crash, no other exception).
#include <cstdint>
#include <string>

#include "common/errors.h"
#include "hw/sim/world_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const trolleybot::hw::sim::World w = trolleybot::hw::sim::parseWorldYaml(text, "fuzz.yaml");
    trolleybot::hw::sim::validateWorld(w, "fuzz.yaml");
  } catch (const trolleybot::InputError&) {
  }
  return 0;
}
