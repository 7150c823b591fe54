#include "common/errors.h"

#include <cstdio>
#include <cstdlib>

namespace trolleybot {

std::string sourceLocation(const std::string& file, int line) {
  if (line <= 0) return file;
  return file + ":" + std::to_string(line);
}

void demandFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "trolleybot internal error: %s failed at %s:%d\n", condition, file, line);
  std::abort();
}

}  // namespace trolleybot
