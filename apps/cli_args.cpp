#include "apps/cli_args.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "common/yaml_node.h"

namespace trolleybot::apps {

const char* const kWorldForms =
    "WORLD is one of:\n"
    "  gen:office?seed=K&trolleys=N       20 m x 20 m office (rooms, corridor, furniture, pillars)\n"
    "  gen:terminal?seed=K&trolleys=N     40 m x 100 m terminal (halls, side rooms, check-in islands)\n"
    "  FILE.yaml                          a world file (docs/worlds.md) or a ROS map_server map\n"
    "  FILE.png?resolution=0.05           a floor plan image (black walls, grey furniture)\n"
    "  FILE.sdf                           a Gazebo SDF world of <box> geometry\n"
    "  imports take &ceiling=H&trolleys=N&seed=K&furniture_height=H&start=x,y,yaw\n";

std::vector<OptionDoc> parameterOptions() {
  return {{"--params", "FILE", "parameter file (default: the built-in parameters, as in config/params.yaml)"},
          {"--set", "KEY=VALUE", "override one parameter, e.g. --set sim.lidar.range_noise=0 (repeatable)", true}};
}

std::string CommandSpec::usage() const {
  std::string u = "usage: trolleybot " + name;
  if (!arguments.empty()) u += " " + arguments;
  if (!options.empty()) u += " [options]";
  return u;
}

std::string CommandSpec::help() const {
  std::string h = usage() + "\n\n" + summary + "\n";
  if (!details.empty()) h += "\n" + details + (details.back() == '\n' ? "" : "\n");
  h += "\noptions:\n";
  std::vector<OptionDoc> all = options;
  all.push_back({"--help", "", "print this help and exit"});
  for (const auto& o : all) {
    std::string left = "  " + o.name + (o.value.empty() ? "" : " " + o.value);
    if (left.size() < 24)
      left.resize(24, ' ');
    else
      left += "\n" + std::string(24, ' ');
    h += left + o.doc + "\n";
  }
  return h;
}

CliArgs::CliArgs(const CommandSpec& spec, const std::vector<std::string>& args) : command_("trolleybot " + spec.name) {
  std::map<std::string, const OptionDoc*> known;
  std::vector<std::string> names;
  for (const auto& o : spec.options) {
    known[o.name] = &o;
    names.push_back(o.name);
  }
  bool only_positionals = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (only_positionals || a.size() < 2 || a[0] != '-' || a == "-" ||
        (a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      positional_.push_back(a);
      continue;
    }
    if (a == "--") {
      only_positionals = true;
      continue;
    }
    std::string name = a, value;
    bool inline_value = false;
    const size_t eq = a.find('=');
    if (eq != std::string::npos) {
      name = a.substr(0, eq);
      value = a.substr(eq + 1);
      inline_value = true;
    }
    auto it = known.find(name);
    if (it == known.end()) {
      std::string msg = "unknown option";
      const std::string guess = closestMatch(name, names);
      if (!guess.empty()) msg += " (did you mean " + guess + "?)";
      throw InputError(name, msg + "; see " + command_ + " --help");
    }
    const OptionDoc& o = *it->second;
    if (!o.repeatable && (values_.count(name) || flags_.count(name))) throw InputError(name, "given twice");
    if (o.value.empty()) {
      if (inline_value) throw InputError(name, "takes no value");
      flags_.insert(name);
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) throw InputError(name, "expects a value (" + o.value + ")");
      value = args[++i];
    }
    values_.insert({name, value});
  }
  const int n = static_cast<int>(positional_.size());
  if (n < spec.min_positionals)
    throw InputError(command_, "missing " + spec.arguments + "; see " + command_ + " --help");
  if (n > spec.max_positionals) {
    const std::string extra = positional_[static_cast<size_t>(spec.max_positionals)];
    throw InputError(command_, spec.max_positionals == 0
                                   ? "takes no arguments, got '" + extra + "'"
                                   : "unexpected extra argument '" + extra + "' (expects " + spec.arguments + ")");
  }
}

std::string CliArgs::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

std::string CliArgs::require(const std::string& name) const {
  if (!has(name)) throw InputError(name, "is required; see " + command_ + " --help");
  return get(name);
}

std::vector<std::string> CliArgs::all(const std::string& name) const {
  std::vector<std::string> out;
  auto range = values_.equal_range(name);
  for (auto it = range.first; it != range.second; ++it) out.push_back(it->second);
  return out;
}

double CliArgs::getDouble(const std::string& name, double fallback, double lo, double hi) const {
  if (!has(name)) return fallback;
  const std::string v = get(name);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x) || x < lo || x > hi) {
    std::ostringstream os;
    os << "expects a number in [" << lo << ", " << hi << "], got '" << v << "'";
    throw InputError(name, os.str());
  }
  return x;
}

int CliArgs::getInt(const std::string& name, int fallback, int lo, int hi) const {
  if (!has(name)) return fallback;
  const std::string v = get(name);
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || x < lo || x > hi) {
    throw InputError(name,
                     "expects an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + v + "'");
  }
  return static_cast<int>(x);
}

Pose2 CliArgs::getPose(const std::string& name) const {
  const std::string v = get(name);
  std::vector<double> xs;
  std::stringstream ss(v);
  for (std::string part; std::getline(ss, part, ',');) {
    char* end = nullptr;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(x)) throw InputError(name, "expects x,y,yaw, got '" + v + "'");
    xs.push_back(x);
  }
  if (xs.size() != 3) throw InputError(name, "expects x,y,yaw (three numbers), got '" + v + "'");
  return {xs[0], xs[1], xs[2]};
}

bool printHelpIfAsked(const CommandSpec& spec, const std::vector<std::string>& args) {
  for (const auto& a : args) {
    if (a == "--") break;
    if (a == "--help" || a == "-h") {
      std::fputs(spec.help().c_str(), stdout);
      return true;
    }
  }
  return false;
}

std::string CommandGroup::help() const {
  std::string h = "usage: trolleybot " + name + " <command> [options]\n\n" + summary + "\n\ncommands:\n";
  for (const auto& [spec, run] : commands) {
    std::string left =
        "  " + spec.name.substr(spec.name.find(' ') + 1) + (spec.arguments.empty() ? "" : " " + spec.arguments);
    if (left.size() < 30)
      left.resize(30, ' ');
    else
      left += "\n" + std::string(30, ' ');
    h += left + spec.summary + "\n";
  }
  if (!extra_help.empty()) h += "\n" + extra_help;
  h += "\ntrolleybot " + name + " <command> --help lists each command's options and what it writes.\n";
  return h;
}

int CommandGroup::run(const std::vector<std::string>& args) const {
  if (args.empty()) {
    std::fputs(help().c_str(), stderr);
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(help().c_str(), stdout);
    return 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  std::vector<std::string> names;
  for (const auto& [spec, runner] : commands) {
    const std::string sub = spec.name.substr(spec.name.find(' ') + 1);
    names.push_back(sub);
    if (sub != args[0]) continue;
    if (printHelpIfAsked(spec, rest)) return 0;
    return runner(CliArgs(spec, rest));
  }
  const std::string guess = closestMatch(args[0], names);
  throw InputError("", "unknown command '" + args[0] + "'" + (guess.empty() ? "" : " (did you mean '" + guess + "'?)") +
                           "; see trolleybot " + name + " --help");
}

void prepareOutputFile(const std::string& option, const std::string& path, const std::vector<std::string>& extensions) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) throw InputError(option, "expects a file name");
  if (fs::is_directory(path, ec) || path.back() == '/')
    throw InputError(option, "'" + path + "' is a directory; give a file name");
  const std::string ext = fs::path(path).extension().string();
  bool ok = extensions.empty();
  std::string list;
  for (const auto& e : extensions) {
    ok |= ext == e;
    list += (list.empty() ? "" : ", ") + e;
  }
  if (!ok) throw InputError(option, "'" + path + "' must end in " + list);
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec) throw InputError(option, "cannot create the folder '" + parent.string() + "': " + ec.message());
  }
}

}  // namespace trolleybot::apps
