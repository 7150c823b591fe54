// libFuzzer target: the Gazebo SDF importer (hw/sim/world_import.cpp),
// through a file as `trolleybot` reads one.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "common/errors.h"
#include "hw/sim/world_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/trolleybot_fuzz_" + std::to_string(getpid()) + ".sdf";
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    trolleybot::hw::sim::ImportOptions o;
    trolleybot::hw::sim::importSdf(path, o);
  } catch (const trolleybot::InputError&) {
  }
  return 0;
}
