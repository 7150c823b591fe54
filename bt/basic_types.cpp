#include "bt/basic_types.h"

#include <cmath>
#include <cstdlib>
#include <mutex>
#include <sstream>

#include "common/yaml_node.h"  // closestMatch

namespace trolleybot::bt {

const char* toStr(NodeStatus s) {
  switch (s) {
    case NodeStatus::IDLE: return "IDLE";
    case NodeStatus::RUNNING: return "RUNNING";
    case NodeStatus::SUCCESS: return "SUCCESS";
    case NodeStatus::FAILURE: return "FAILURE";
    case NodeStatus::SKIPPED: return "SKIPPED";
  }
  return "?";
}

const char* toStr(NodeType t) {
  switch (t) {
    case NodeType::ACTION: return "Action";
    case NodeType::CONDITION: return "Condition";
    case NodeType::CONTROL: return "Control";
    case NodeType::DECORATOR: return "Decorator";
    case NodeType::SUBTREE: return "SubTree";
    default: return "Undefined";
  }
}

const char* toStr(PortDirection d) {
  switch (d) {
    case PortDirection::INPUT: return "input_port";
    case PortDirection::OUTPUT: return "output_port";
    default: return "inout_port";
  }
}

double Any::toDouble() const {
  switch (kind_) {
    case Kind::kBool: return std::any_cast<bool>(value_) ? 1.0 : 0.0;
    case Kind::kInt: return static_cast<double>(std::any_cast<int64_t>(value_));
    case Kind::kDouble: return std::any_cast<double>(value_);
    case Kind::kString: {
      const std::string& s = std::any_cast<const std::string&>(value_);
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0') throw RuntimeError("'" + s + "' is not a number");
      return v;
    }
    default: throw RuntimeError("value of type " + Converters::name(type()) + " is not a number");
  }
}

int64_t Any::toInt() const {
  if (kind_ == Kind::kInt) return std::any_cast<int64_t>(value_);
  const double d = toDouble();
  if (d != std::floor(d)) throw RuntimeError(toString() + " is not an integer");
  // Found by fuzz_script: 21.5e33 (or inf) cast to int64_t is undefined.
  if (!(d >= -9.2e18 && d <= 9.2e18)) throw RuntimeError(toString() + " is outside the integer range");
  return static_cast<int64_t>(d);
}

bool Any::truthy() const {
  switch (kind_) {
    case Kind::kBool: return std::any_cast<bool>(value_);
    case Kind::kInt: return std::any_cast<int64_t>(value_) != 0;
    case Kind::kDouble: return std::any_cast<double>(value_) != 0.0;
    case Kind::kString: {
      const std::string& s = std::any_cast<const std::string&>(value_);
      if (s == "true") return true;
      if (s == "false" || s.empty()) return false;
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (*end == '\0') return v != 0.0;
      return true;
    }
    case Kind::kEmpty: return false;
    default:
      if (value_.type() == typeid(NodeStatus)) return std::any_cast<NodeStatus>(value_) == NodeStatus::SUCCESS;
      return true;
  }
}

std::string Any::toString() const {
  switch (kind_) {
    case Kind::kEmpty: return "";
    case Kind::kBool: return std::any_cast<bool>(value_) ? "true" : "false";
    case Kind::kInt: return std::to_string(std::any_cast<int64_t>(value_));
    case Kind::kDouble: {
      std::ostringstream os;
      os.precision(15);
      os << std::any_cast<double>(value_);
      return os.str();
    }
    case Kind::kString: return std::any_cast<const std::string&>(value_);
    default:
      if (value_.type() == typeid(NodeStatus)) return toStr(std::any_cast<NodeStatus>(value_));
      if (const auto* to = Converters::to(type())) return (*to)(value_);
      return "<" + Converters::name(type()) + ">";
  }
}

namespace {
struct Registry {
  std::mutex mutex;
  std::map<std::type_index, Converters::FromString> from;
  std::map<std::type_index, Converters::ToString> to;
  std::map<std::type_index, std::string> names;
};
Registry& registry() {
  static Registry r;
  return r;
}
}  // namespace

void Converters::add(std::type_index type, const std::string& name, FromString from, ToString to) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.from[type] = std::move(from);
  if (to) r.to[type] = std::move(to);
  r.names[type] = name;
}

const Converters::FromString* Converters::from(std::type_index type) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.from.find(type);
  return it == r.from.end() ? nullptr : &it->second;
}

const Converters::ToString* Converters::to(std::type_index type) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.to.find(type);
  return it == r.to.end() ? nullptr : &it->second;
}

std::string Converters::name(std::type_index type) {
  Registry& r = registry();
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.names.find(type);
    if (it != r.names.end()) return it->second;
  }
  if (type == typeid(std::string)) return "std::string";
  if (type == typeid(double)) return "double";
  if (type == typeid(int64_t)) return "int64_t";
  if (type == typeid(bool)) return "bool";
  return type.name();
}

template <>
std::string convertFromString<std::string>(const std::string& s) {
  return s;
}

template <>
bool convertFromString<bool>(const std::string& s) {
  if (s == "true" || s == "True" || s == "TRUE" || s == "1") return true;
  if (s == "false" || s == "False" || s == "FALSE" || s == "0") return false;
  throw RuntimeError("'" + s + "' is not a bool (expected true or false)");
}

template <>
int64_t convertFromString<int64_t>(const std::string& s) {
  char* end = nullptr;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0') throw RuntimeError("'" + s + "' is not an integer");
  return v;
}

template <>
int convertFromString<int>(const std::string& s) {
  const int64_t v = convertFromString<int64_t>(s);
  if (v < INT32_MIN || v > INT32_MAX) throw RuntimeError("'" + s + "' is out of range for int");
  return static_cast<int>(v);
}

template <>
unsigned convertFromString<unsigned>(const std::string& s) {
  const int64_t v = convertFromString<int64_t>(s);
  if (v < 0 || v > UINT32_MAX) throw RuntimeError("'" + s + "' is not a non-negative integer");
  return static_cast<unsigned>(v);
}

template <>
double convertFromString<double>(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0') throw RuntimeError("'" + s + "' is not a number");
  return v;
}

template <>
NodeStatus convertFromString<NodeStatus>(const std::string& s) {
  for (NodeStatus st :
       {NodeStatus::IDLE, NodeStatus::RUNNING, NodeStatus::SUCCESS, NodeStatus::FAILURE, NodeStatus::SKIPPED})
    if (s == toStr(st)) return st;
  throw RuntimeError("'" + s + "' is not a NodeStatus (expected SUCCESS, FAILURE, RUNNING, SKIPPED or IDLE)");
}

std::string checkAllowedValue(const PortInfo& port, const std::string& value) {
  if (port.allowed_values.empty()) return "";
  auto check = [&](const std::string& item) -> std::string {
    for (const auto& a : port.allowed_values)
      if (item == a) return "";
    std::string all;
    for (const auto& a : port.allowed_values) all += (all.empty() ? "" : " | ") + a;
    const std::string guess = closestMatch(item, port.allowed_values);
    return "'" + item + "' is not one of " + all + (guess.empty() ? "" : " (did you mean '" + guess + "'?)");
  };
  if (!port.allowed_list) return check(value);
  size_t begin = 0;
  for (;;) {
    const size_t comma = value.find(',', begin);
    const std::string why = check(value.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
    if (!why.empty()) return why;
    if (comma == std::string::npos) return "";
    begin = comma + 1;
  }
}

namespace {
std::pair<std::string, PortInfo> enumPort(const std::string& name, std::vector<std::string> allowed, bool list,
                                          std::optional<std::string> def, const std::string& description) {
  auto port = makePort<std::string>(PortDirection::INPUT, name, std::move(def), description);
  if (allowed.empty()) throw LogicError("enumerated port '" + name + "' allows no value");
  port.second.allowed_values = std::move(allowed);
  port.second.allowed_list = list;
  const auto& d = port.second.default_value;
  if (d && !blackboardKey(*d, name)) {
    const std::string why = checkAllowedValue(port.second, *d);
    if (!why.empty()) throw LogicError("the default of port '" + name + "': " + why);
  }
  return port;
}
}  // namespace

std::pair<std::string, PortInfo> EnumInputPort(const std::string& name, std::vector<std::string> allowed,
                                               std::optional<std::string> def, const std::string& description) {
  return enumPort(name, std::move(allowed), false, std::move(def), description);
}

std::pair<std::string, PortInfo> EnumListInputPort(const std::string& name, std::vector<std::string> allowed,
                                                   std::optional<std::string> def, const std::string& description) {
  return enumPort(name, std::move(allowed), true, std::move(def), description);
}

std::optional<std::string> blackboardKey(const std::string& value, const std::string& port_name) {
  if (value.size() < 3 || value.front() != '{' || value.back() != '}') return std::nullopt;
  const std::string inner = value.substr(1, value.size() - 2);
  if (inner == "=") return port_name;
  return inner;
}

}  // namespace trolleybot::bt
