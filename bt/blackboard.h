#pragma once
/// The blackboard: typed key/value storage shared by the nodes of a tree.
/// Each SubTree has its own, linked to its parent's by explicit remapping
/// ("internal" -> "external" keys) or by _autoremap; "@key" always means the
/// root blackboard; keys starting with "_" are private and never remapped
/// (BehaviorTree.CPP v4 semantics).

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bt/basic_types.h"

namespace trolleybot::bt {

class Blackboard {
 public:
  using Ptr = std::shared_ptr<Blackboard>;
  static Ptr create(Ptr parent = nullptr);

  std::optional<Any> get(const std::string& key) const;
  /// Sets (creating where the key resolves to: local, remapped parent or root).
  void set(const std::string& key, Any value);
  bool exists(const std::string& key) const { return get(key).has_value(); }
  void unset(const std::string& key);

  void addSubtreeRemapping(const std::string& internal, const std::string& external);
  void enableAutoRemapping(bool on) { autoremap_ = on; }
  bool autoRemapping() const { return autoremap_; }
  /// Every (blackboard, key) `key` passes through on its way to where it
  /// lives, this one first, that one last (a remapped key: here, then the
  /// parent under its outer name...). For load-time checks.
  std::vector<std::pair<const Blackboard*, std::string>> resolutionPath(const std::string& key) const;
  Blackboard* root();
  Ptr parent() const { return parent_; }

  /// Keys stored in this blackboard (not the parent's), sorted.
  std::vector<std::string> localKeys() const;
  /// This blackboard's own entries as one JSON object (keys sorted).
  std::string toJson() const;

 private:
  explicit Blackboard(Ptr parent) : parent_(std::move(parent)) {}
  /// Where `key` lives: this blackboard or an ancestor, and the key there.
  std::pair<const Blackboard*, std::string> resolve(const std::string& key) const;
  /// One step of resolve(): where `key` goes from here (the root for
  /// "@key", the parent when remapped or autoremapped), or nullptr when it
  /// lives here. `terminal`: the step ends the resolution ("@key").
  const Blackboard* next(const std::string& key, std::string* next_key, bool* terminal) const;

  Ptr parent_;
  bool autoremap_ = false;
  std::map<std::string, Any> storage_;
  std::map<std::string, std::string> remap_;
};

/// JSON for one value: numbers and bools bare, everything else a string.
std::string toJson(const Any& value);

}  // namespace trolleybot::bt
