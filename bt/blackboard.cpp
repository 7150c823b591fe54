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

std::pair<const Blackboard*, std::string> Blackboard::resolve(const std::string& key) const {
  if (!key.empty() && key[0] == '@') {
    const Blackboard* b = this;
    while (b->parent_) b = b->parent_.get();
    return {b, key.substr(1)};
  }
  if (storage_.count(key)) return {this, key};
  auto it = remap_.find(key);
  if (it != remap_.end() && parent_) return parent_->resolve(it->second);
  if (autoremap_ && parent_ && !(key.size() > 0 && key[0] == '_')) return parent_->resolve(key);
  return {this, key};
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
