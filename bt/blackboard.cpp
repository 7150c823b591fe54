#include "bt/blackboard.h"

#include <cmath>
#include <sstream>

namespace trolleybot::bt {

Blackboard::Ptr Blackboard::create(Ptr parent) { return Ptr(new Blackboard(std::move(parent))); }

Blackboard* Blackboard::root() {
  Blackboard* b = this;
  while (b->parent_) b = b->parent_.get();
  return b;
}

const Blackboard* Blackboard::next(const std::string& key, std::string* next_key, bool* terminal) const {
  *terminal = false;
  if (!key.empty() && key[0] == '@') {
    const Blackboard* b = this;
    while (b->parent_) b = b->parent_.get();
    *next_key = key.substr(1);
    *terminal = true;
    return b;
  }
  if (storage_.count(key) || !parent_) return nullptr;
  auto it = remap_.find(key);
  if (it != remap_.end()) {
    *next_key = it->second;
    return parent_.get();
  }
  if (autoremap_ && !(key.size() > 0 && key[0] == '_')) {
    *next_key = key;
    return parent_.get();
  }
  return nullptr;
}

std::pair<const Blackboard*, std::string> Blackboard::resolve(const std::string& key) const {
  const Blackboard* b = this;
  std::string k = key, next_key;
  bool terminal = false;
  while (const Blackboard* n = b->next(k, &next_key, &terminal)) {
    b = n;
    k = std::move(next_key);
    if (terminal) break;
  }
  return {b, k};
}

std::vector<std::pair<const Blackboard*, std::string>> Blackboard::resolutionPath(const std::string& key) const {
  std::vector<std::pair<const Blackboard*, std::string>> path{{this, key}};
  std::string next_key;
  bool terminal = false;
  while (const Blackboard* n = path.back().first->next(path.back().second, &next_key, &terminal)) {
    path.emplace_back(n, std::move(next_key));
    if (terminal) break;
  }
  return path;
}

std::optional<Any> Blackboard::get(const std::string& key) const {
  const auto [bb, k] = resolve(key);
  auto it = bb->storage_.find(k);
  if (it == bb->storage_.end()) return std::nullopt;
  return it->second;
}

void Blackboard::set(const std::string& key, Any value) {
  const auto [bb, k] = resolve(key);
  const_cast<Blackboard*>(bb)->storage_[k] = std::move(value);
}

void Blackboard::unset(const std::string& key) {
  const auto [bb, k] = resolve(key);
  const_cast<Blackboard*>(bb)->storage_.erase(k);
}

void Blackboard::addSubtreeRemapping(const std::string& internal, const std::string& external) {
  remap_[internal] = external;
}

std::vector<std::string> Blackboard::localKeys() const {
  std::vector<std::string> out;
  for (const auto& kv : storage_) out.push_back(kv.first);
  return out;
}

namespace {
std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}
}  // namespace

std::string toJson(const Any& v) {
  switch (v.kind()) {
    case Any::Kind::kBool: return v.truthy() ? "true" : "false";
    case Any::Kind::kInt: return v.toString();
    case Any::Kind::kDouble: {
      const double d = v.toDouble();
      if (!std::isfinite(d)) return quote(v.toString());
      return v.toString();
    }
    case Any::Kind::kEmpty: return "null";
    default: return quote(v.toString());
  }
}

std::string Blackboard::toJson() const {
  std::string out = "{";
  bool first = true;
  for (const auto& [k, v] : storage_) {
    if (!first) out += ", ";
    first = false;
    out += quote(k) + ": " + bt::toJson(v);
  }
  return out + "}";
}

}  // namespace trolleybot::bt
