// libFuzzer target: the parameter file and `--set`. The input is a
// parameter file; its leading lines "--set KEY=VALUE" (if any) are the
// overrides. Parameters load or are refused with an InputError.
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "apps/params.h"
#include "common/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::istringstream is(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<std::string> sets;
  std::string line, rest;
  std::streampos body = 0;
  while (std::getline(is, line) && line.rfind("--set ", 0) == 0) {
    sets.push_back(line.substr(6));
    body = is.tellg();
  }
  const std::string all(reinterpret_cast<const char*>(data), size);
  const std::string file = body > 0 ? all.substr(static_cast<size_t>(body)) : all;
  try {
    trolleybot::apps::parseParamsText(file, "fuzz.yaml", sets);
  } catch (const trolleybot::InputError&) {
  }
  return 0;
}
