#pragma once
/// The BehaviorTree.CPP v4 scripting language (the subset used in trees):
/// assignments `:=` (create) `=` `+=` `-=` `*=` `/=`; arithmetic `+ - * /`;
/// string concatenation `..`; comparisons `== != < <= > >=`; logic `&& || !`;
/// bitwise `& | ^ ~`; the ternary `c ? a : b`; single-quoted strings, numbers,
/// true/false, blackboard keys (`@key` for the root blackboard) and registered
/// enums; statements separated by `;`. Scripts are parsed once, at load time.

#include <memory>
#include <string>
#include <vector>

#include "bt/basic_types.h"
#include "bt/blackboard.h"

namespace trolleybot::bt {

/// A script syntax error; `column` is 1-based.
class ScriptError : public std::runtime_error {
 public:
  ScriptError(const std::string& what, int at_column) : std::runtime_error(what), column(at_column) {}
  int column;
};

/// How deep a script may nest (parentheses, unary operators, operator chains):
/// parsing and evaluation recurse, so deeper input is rejected at load time.
inline constexpr int kMaxScriptDepth = 256;

class Script {
 public:
  struct Node;
  /// Throws ScriptError with the column of the problem.
  static Script parse(const std::string& source);
  /// Runs every statement; returns the value of the last one. Throws
  /// RuntimeError for a missing variable, a type mismatch, division by zero.
  Any evaluate(Blackboard& bb, const ScriptingEnums* enums) const;
  const std::string& source() const { return source_; }
  /// The keys its `key := ...` statements create, in order (for the
  /// load-time data-flow check; `=` and `+=` need an existing entry).
  std::vector<std::string> createdKeys() const;
  /// Every name it reads or assigns (keys, and enums if it names any).
  std::vector<std::string> names() const;
  bool empty() const { return statements_.empty(); }

 private:
  std::string source_;
  std::vector<std::shared_ptr<const Node>> statements_;
};

}  // namespace trolleybot::bt
