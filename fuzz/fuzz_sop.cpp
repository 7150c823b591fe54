// libFuzzer target: the TSPLIB SOP reader (skills/tsplib_sop.h).
#include <cstdint>
#include <string>

#include "common/errors.h"
#include "skills/tsplib_sop.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    trolleybot::skills::parseTsplibSop(text, "fuzz.sop");
  } catch (const trolleybot::InputError&) {
  }
  return 0;
}
