#pragma once
/// Command-line parsing for the trolleybot subcommands: positionals, options
/// with values and flags, each command declaring what it accepts so that an
/// unknown or malformed flag is an InputError naming it.

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/errors.h"
#include "common/geometry.h"

namespace trolleybot::apps {

class CliArgs {
 public:
  /// `with_value`: options that take a value (--out DIR or --out=DIR);
  /// `flags`: options without one. Repeated options keep every value.
  CliArgs(const std::vector<std::string>& args, const std::set<std::string>& with_value,
          const std::set<std::string>& flags);

  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const;
  std::vector<std::string> all(const std::string& name) const;
  double getDouble(const std::string& name, double fallback, double lo, double hi) const;
  int getInt(const std::string& name, int fallback, int lo, int hi) const;
  /// "x,y,yaw".
  Pose2 getPose(const std::string& name) const;

 private:
  std::vector<std::string> positional_;
  std::multimap<std::string, std::string> values_;
  std::set<std::string> flags_;
};

/// The subcommand preamble every `trolleybot X ...` shares: with no
/// arguments prints `help` to stderr (exit 2), with --help/-h to stdout
/// (exit 0); nullopt when there is a command to run.
std::optional<int> helpRequested(const std::vector<std::string>& args, const char* help);

}  // namespace trolleybot::apps
