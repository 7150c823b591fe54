#pragma once
/// Error types shared by every module: user-input errors (thrown where input
/// enters) and programmer-bug checks (TROLLEYBOT_DEMAND), as Drake separates
/// DRAKE_THROW_UNLESS from DRAKE_DEMAND.

#include <stdexcept>
#include <string>

namespace trolleybot {

/// Bad input from a user: a world file, a tree XML, a parameter, a CLI flag or
/// a message. `where()` names the file and line (or the key) that is wrong.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what), where_(where), what_(what) {}
  const std::string& where() const { return where_; }
  const std::string& reason() const { return what_; }

 private:
  std::string where_;
  std::string what_;
};

/// Formats "file:line" (line <= 0 omits it).
std::string sourceLocation(const std::string& file, int line);

[[noreturn]] void demandFailed(const char* condition, const char* file, int line);

}  // namespace trolleybot

/// Aborts on a broken internal invariant (a bug in trolleybot, never user input).
#define TROLLEYBOT_DEMAND(condition)                                              \
  do {                                                                            \
    if (!(condition)) ::trolleybot::demandFailed(#condition, __FILE__, __LINE__); \
  } while (0)
