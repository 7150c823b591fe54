#include "apps/cli_args.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "common/yaml_node.h"

namespace trolleybot::apps {

CliArgs::CliArgs(const std::vector<std::string>& args, const std::set<std::string>& with_value,
                 const std::set<std::string>& flags) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() < 2 || a[0] != '-' || a == "-") {
      positional_.push_back(a);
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
    if (flags.count(name)) {
      if (inline_value) throw InputError(name, "takes no value");
      flags_.insert(name);
      continue;
    }
    if (!with_value.count(name)) {
      std::vector<std::string> known(with_value.begin(), with_value.end());
      known.insert(known.end(), flags.begin(), flags.end());
      std::string msg = "unknown option";
      const std::string guess = closestMatch(name, known);
      if (!guess.empty()) msg += " (did you mean " + guess + "?)";
      throw InputError(name, msg);
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) throw InputError(name, "expects a value");
      value = args[++i];
    }
    values_.insert({name, value});
  }
}

std::string CliArgs::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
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
    throw InputError(name, "expects an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
                               v + "'");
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

std::optional<int> helpRequested(const std::vector<std::string>& args, const char* help) {
  if (!args.empty() && args[0] != "--help" && args[0] != "-h") return std::nullopt;
  std::fputs(help, args.empty() ? stderr : stdout);
  return args.empty() ? 2 : 0;
}

}  // namespace trolleybot::apps
