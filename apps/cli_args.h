#pragma once
/// Command-line parsing for the trolleybot subcommands. Each leaf command
/// declares itself once in a CommandSpec (its arguments, options, what it
/// prints and writes): its --help text, the parsing and the errors for
/// unknown, repeated or missing options and extra arguments follow from it.

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/errors.h"
#include "common/geometry.h"

namespace trolleybot::apps {

struct OptionDoc {
  std::string name;   ///< "--out", "-o"
  std::string value;  ///< "DIR"; empty for a flag
  std::string doc;
  bool repeatable = false;
};

struct CommandSpec {
  std::string name;       ///< "sim render"
  std::string arguments;  ///< "WORLD", "FILE.sop"
  std::string summary;    ///< one line
  std::string details;    ///< what it does, prints and writes (wrapped text)
  int min_positionals = 0;
  int max_positionals = 0;
  std::vector<OptionDoc> options;
  std::string usage() const;
  std::string help() const;
};

/// --params FILE and --set KEY=VALUE, for every command that reads parameters.
std::vector<OptionDoc> parameterOptions();
/// The WORLD forms every simulating command accepts (for help texts).
extern const char* const kWorldForms;

class CliArgs {
 public:
  /// Parses `args` against `spec`: unknown options (with a suggestion), a
  /// value missing or given to a flag, an option given twice that is not
  /// repeatable, and too few or too many positional arguments are InputErrors.
  CliArgs(const CommandSpec& spec, const std::vector<std::string>& args);

  const std::vector<std::string>& positional() const { return positional_; }
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  bool flag(const std::string& name) const { return flags_.count(name) > 0; }
  std::string get(const std::string& name, const std::string& fallback = "") const;
  std::vector<std::string> all(const std::string& name) const;
  double getDouble(const std::string& name, double fallback, double lo, double hi) const;
  int getInt(const std::string& name, int fallback, int lo, int hi) const;
  /// "x,y,yaw".
  Pose2 getPose(const std::string& name) const;
  /// The value of a required option.
  std::string require(const std::string& name) const;

 private:
  std::string command_;
  std::vector<std::string> positional_;
  std::multimap<std::string, std::string> values_;
  std::set<std::string> flags_;
};

/// True when `args` ask for help (--help or -h anywhere); the help is printed.
bool printHelpIfAsked(const CommandSpec& spec, const std::vector<std::string>& args);

/// A command group (sim, bt, tsp, eval): its subcommands' specs and runners.
struct CommandGroup {
  std::string name;
  std::string summary;
  std::vector<std::pair<CommandSpec, int (*)(const CliArgs&)>> commands;
  std::string extra_help;  ///< after the command list (e.g. the WORLD forms)
  std::string help() const;
  /// Dispatches `args` (the subcommand first): help for the group or the
  /// leaf, unknown subcommands with a suggestion, then the leaf's runner.
  int run(const std::vector<std::string>& args) const;
};

/// Checks that `path` can be written as an output file of one of `extensions`
/// (e.g. {".png"}): not a directory, the right ending; creates its folder.
void prepareOutputFile(const std::string& option, const std::string& path, const std::vector<std::string>& extensions);

}  // namespace trolleybot::apps
