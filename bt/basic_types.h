#pragma once
/// Basic types of the behavior-tree engine: statuses, node kinds, ports,
/// values and string conversions, following BehaviorTree.CPP v4. Nothing in
/// bt/ knows about robots.

#include <any>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <typeindex>
#include <vector>

namespace trolleybot::bt {

enum class NodeStatus : uint8_t { IDLE = 0, RUNNING = 1, SUCCESS = 2, FAILURE = 3, SKIPPED = 4 };
const char* toStr(NodeStatus s);
inline bool isStatusCompleted(NodeStatus s) { return s == NodeStatus::SUCCESS || s == NodeStatus::FAILURE; }
inline bool isStatusActive(NodeStatus s) { return s != NodeStatus::IDLE && s != NodeStatus::SKIPPED; }

enum class NodeType { UNDEFINED, ACTION, CONDITION, CONTROL, DECORATOR, SUBTREE };
const char* toStr(NodeType t);

enum class PortDirection { INPUT, OUTPUT, INOUT };
const char* toStr(PortDirection d);

/// A programming error in a node or in the engine's use (BT.CPP's LogicError).
class LogicError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};
/// A failure while ticking that a tree cannot recover from (BT.CPP's RuntimeError).
class RuntimeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A value on the blackboard or in a script: bool, integer, real, string or
/// any other type (kept as std::any).
class Any {
 public:
  enum class Kind { kEmpty, kBool, kInt, kDouble, kString, kOther };
  Any() = default;
  Any(bool v) : kind_(Kind::kBool), value_(v) {}
  Any(int v) : kind_(Kind::kInt), value_(static_cast<int64_t>(v)) {}
  Any(int64_t v) : kind_(Kind::kInt), value_(v) {}
  Any(unsigned v) : kind_(Kind::kInt), value_(static_cast<int64_t>(v)) {}
  Any(double v) : kind_(Kind::kDouble), value_(v) {}
  Any(float v) : kind_(Kind::kDouble), value_(static_cast<double>(v)) {}
  Any(const char* v) : kind_(Kind::kString), value_(std::string(v)) {}
  Any(std::string v) : kind_(Kind::kString), value_(std::move(v)) {}
  Any(NodeStatus v) : kind_(Kind::kOther), value_(v) {}
  template <typename T, typename = std::enable_if_t<!std::is_arithmetic_v<T> && !std::is_same_v<T, Any>>>
  Any(T v) : kind_(Kind::kOther), value_(std::move(v)) {}

  Kind kind() const { return kind_; }
  bool empty() const { return kind_ == Kind::kEmpty; }
  bool isNumber() const { return kind_ == Kind::kInt || kind_ == Kind::kDouble || kind_ == Kind::kBool; }
  bool isString() const { return kind_ == Kind::kString; }
  std::type_index type() const { return value_.has_value() ? std::type_index(value_.type()) : typeid(void); }
  const std::any& raw() const { return value_; }

  /// Numbers (bools are 0/1); throws RuntimeError if not a number.
  double toDouble() const;
  int64_t toInt() const;
  /// Scripts' truth: non-zero numbers, non-empty strings, true.
  bool truthy() const;
  /// Strings as they are, numbers in their shortest form, others via their
  /// registered printer (or "<type>").
  std::string toString() const;

 private:
  Kind kind_ = Kind::kEmpty;
  std::any value_;
};

/// String conversions for port values. Built-in types are known; register
/// others with registerConverter<T>() (e.g. a "x;y;yaw" pose).
class Converters {
 public:
  using FromString = std::function<std::any(const std::string&)>;
  using ToString = std::function<std::string(const std::any&)>;
  static void add(std::type_index type, const std::string& name, FromString from, ToString to);
  static const FromString* from(std::type_index type);
  static const ToString* to(std::type_index type);
  static std::string name(std::type_index type);
};

template <typename T>
void registerConverter(const std::string& type_name, std::function<T(const std::string&)> from,
                       std::function<std::string(const T&)> to = {}) {
  Converters::add(
      typeid(T), type_name, [from](const std::string& s) { return std::any(from(s)); },
      to ? Converters::ToString([to](const std::any& a) { return to(std::any_cast<const T&>(a)); })
         : Converters::ToString());
}

/// Parses a port string into T; throws RuntimeError saying what was expected.
template <typename T>
T convertFromString(const std::string& s);
template <>
std::string convertFromString<std::string>(const std::string& s);
template <>
bool convertFromString<bool>(const std::string& s);
template <>
int convertFromString<int>(const std::string& s);
template <>
int64_t convertFromString<int64_t>(const std::string& s);
template <>
unsigned convertFromString<unsigned>(const std::string& s);
template <>
double convertFromString<double>(const std::string& s);
template <>
NodeStatus convertFromString<NodeStatus>(const std::string& s);
template <typename T>
T convertFromString(const std::string& s) {
  const auto* f = Converters::from(typeid(T));
  if (!f) throw RuntimeError("no string converter registered for type " + Converters::name(typeid(T)));
  return std::any_cast<T>((*f)(s));
}

/// Type names as BT.CPP prints them in TreeNodesModel.
template <typename T>
std::string typeName() {
  if constexpr (std::is_same_v<T, std::string>)
    return "std::string";
  else if constexpr (std::is_same_v<T, bool>)
    return "bool";
  else if constexpr (std::is_same_v<T, int>)
    return "int";
  else if constexpr (std::is_same_v<T, int64_t>)
    return "int64_t";
  else if constexpr (std::is_same_v<T, unsigned>)
    return "unsigned int";
  else if constexpr (std::is_same_v<T, double>)
    return "double";
  else if constexpr (std::is_same_v<T, NodeStatus>)
    return "NodeStatus";
  else
    return Converters::name(typeid(T));
}

/// One port of a node type, as providedPorts() declares it.
struct PortInfo {
  PortDirection direction = PortDirection::INPUT;
  std::type_index type = typeid(void);  ///< typeid(void): any type (BT.CPP's AnyTypeAllowed)
  std::string type_name;
  std::optional<std::string> default_value;  ///< as written in XML ("{key}" allowed)
  std::string description;
  /// Checks (and converts) a literal value; empty for strings and any-type ports.
  std::function<Any(const std::string&)> parse;
  /// The values the port accepts (EnumInputPort); empty: any value of its type.
  std::vector<std::string> allowed_values;
  /// The value is a comma-separated list of allowed values (EnumListInputPort).
  bool allowed_list = false;
  /// The value is a script (Script's code): what it assigns with `:=` is
  /// written to the blackboard, for the load-time data-flow check.
  bool is_script = false;
  /// The value names, literally or as "{key}", the entry the node writes
  /// whatever it held before (SetBlackboard's output_key): a write, not a read.
  bool names_written_key = false;
};
using PortsList = std::map<std::string, PortInfo>;

/// "" when `value` is one the port allows (every item of it, for a list
/// port), otherwise what is wrong: "'fronteir' is not one of frontier |
/// proposal | trolley (did you mean 'frontier'?)".
std::string checkAllowedValue(const PortInfo& port, const std::string& value);

template <typename T = void>
std::pair<std::string, PortInfo> makePort(PortDirection dir, const std::string& name, std::optional<std::string> def,
                                          const std::string& description) {
  PortInfo p;
  p.direction = dir;
  p.default_value = std::move(def);
  p.description = description;
  if constexpr (!std::is_same_v<T, void>) {
    p.type = typeid(T);
    p.type_name = typeName<T>();
    if constexpr (!std::is_same_v<T, std::string>) {
      p.parse = [](const std::string& s) { return Any(convertFromString<T>(s)); };
    }
  } else {
    p.type_name = "AnyTypeAllowed";
  }
  return {name, p};
}
template <typename T = void>
std::pair<std::string, PortInfo> InputPort(const std::string& name, const std::string& description = "") {
  return makePort<T>(PortDirection::INPUT, name, std::nullopt, description);
}
template <typename T = void>
std::pair<std::string, PortInfo> InputPort(const std::string& name, const std::string& def,
                                           const std::string& description) {
  return makePort<T>(PortDirection::INPUT, name, def, description);
}
template <typename T = void>
std::pair<std::string, PortInfo> OutputPort(const std::string& name, const std::string& description = "") {
  return makePort<T>(PortDirection::OUTPUT, name, std::nullopt, description);
}
template <typename T = void>
std::pair<std::string, PortInfo> BidirectionalPort(const std::string& name, const std::string& description = "") {
  return makePort<T>(PortDirection::INOUT, name, std::nullopt, description);
}

/// A string input port that accepts only the `allowed` values (a literal
/// elsewhere is a load error; a "{key}" value is checked when read), e.g.
/// EnumInputPort("kind", {"frontier", "proposal", "trolley"}).
std::pair<std::string, PortInfo> EnumInputPort(const std::string& name, std::vector<std::string> allowed,
                                               std::optional<std::string> def = std::nullopt,
                                               const std::string& description = "");
/// As EnumInputPort, for a comma-separated list of allowed values
/// ("frontier,proposal").
std::pair<std::string, PortInfo> EnumListInputPort(const std::string& name, std::vector<std::string> allowed,
                                                   std::optional<std::string> def = std::nullopt,
                                                   const std::string& description = "");

/// "{key}" → key; "{=}" → the port's own name; otherwise nullopt (a literal).
std::optional<std::string> blackboardKey(const std::string& value, const std::string& port_name);

/// Registered scripting enums: name → value.
using ScriptingEnums = std::map<std::string, int64_t>;

}  // namespace trolleybot::bt
