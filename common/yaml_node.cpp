#include "common/yaml_node.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

namespace trolleybot {

struct YamlNode::Impl {
  YAML::Node node;
  std::string file;
  std::string path;
  int line = 0;
  /// Key paths replaced by setPath() and the override that did it ("--set
  /// k=v"), shared by every node of the document: errors in them name the
  /// override, not the file.
  std::shared_ptr<std::map<std::string, std::string>> overridden =
      std::make_shared<std::map<std::string, std::string>>();
};

YamlNode::YamlNode() : impl_(std::make_unique<Impl>()) {}
YamlNode::~YamlNode() = default;
YamlNode::YamlNode(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
YamlNode::YamlNode(const YamlNode& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
YamlNode& YamlNode::operator=(const YamlNode& other) {
  if (this != &other) *impl_ = *other.impl_;
  return *this;
}

namespace {
int lineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

/// yaml-cpp keeps both entries of a key given twice; we reject it.
void rejectDuplicateKeys(const YAML::Node& n, const std::string& file, const std::string& path, int depth = 0) {
  if (depth > 64) throw InputError(sourceLocation(file, lineOf(n)), "the document nests deeper than 64 levels");
  if (n.IsMap()) {
    std::map<std::string, int> seen;
    for (const auto& kv : n) {
      // Found by fuzz_world_yaml: `{ [12, 0], to: ... }` has a sequence
      // for a key, which every later key lookup would throw on (yaml-cpp's
      // bad conversion, not ours).
      if (!kv.first.IsScalar())
        throw InputError(sourceLocation(file, lineOf(kv.first)) + (path.empty() ? "" : ": in '" + path + "'"),
                         "a key must be a plain word, not a sequence or a mapping (a missing 'key:' before it?)");
      const std::string key = kv.first.Scalar();
      const std::string child = path.empty() ? key : path + "." + key;
      auto [it, fresh] = seen.insert({key, lineOf(kv.first)});
      if (!fresh)
        throw InputError(sourceLocation(file, lineOf(kv.first)) + ": key '" + child + "'",
                         "given twice (first at line " + std::to_string(it->second) + ")");
      rejectDuplicateKeys(kv.second, file, child, depth + 1);
    }
  } else if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i)
      rejectDuplicateKeys(n[i], file, path + "[" + std::to_string(i) + "]", depth + 1);
  }
}
}  // namespace

YamlNode YamlNode::loadString(const std::string& text, const std::string& source) {
  auto impl = std::make_unique<Impl>();
  try {
    impl->node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(sourceLocation(source, e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  rejectDuplicateKeys(impl->node, source, "");
  impl->file = source;
  impl->line = lineOf(impl->node);
  return YamlNode(std::move(impl));
}

YamlNode YamlNode::loadFile(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a file");
  try {
    impl->node = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, "cannot read file");
  } catch (const YAML::Exception& e) {
    throw InputError(sourceLocation(path, e.mark.line + 1), "YAML syntax error: " + e.msg);
  }
  rejectDuplicateKeys(impl->node, path, "");
  impl->file = path;
  impl->line = lineOf(impl->node);
  return YamlNode(std::move(impl));
}

bool YamlNode::isMap() const { return impl_->node.IsMap(); }
bool YamlNode::isSequence() const { return impl_->node.IsSequence(); }
bool YamlNode::isScalar() const { return impl_->node.IsScalar(); }
bool YamlNode::isNull() const { return !impl_->node || impl_->node.IsNull(); }
const std::string& YamlNode::file() const { return impl_->file; }
const std::string& YamlNode::keyPath() const { return impl_->path; }
int YamlNode::line() const { return impl_->line; }

std::string YamlNode::where() const {
  // A value replaced by an override (or inside one) is the override's fault.
  for (const auto& [key, source] : *impl_->overridden)
    if (impl_->path == key || impl_->path.rfind(key + ".", 0) == 0 || impl_->path.rfind(key + "[", 0) == 0)
      return source + ": key '" + impl_->path + "'";
  std::string w = sourceLocation(impl_->file, impl_->line);
  if (!impl_->path.empty()) w += ": key '" + impl_->path + "'";
  return w;
}

void YamlNode::fail(const std::string& what) const { throw InputError(where(), what); }

bool YamlNode::has(const std::string& key) const { return impl_->node.IsMap() && impl_->node[key]; }

std::optional<YamlNode> YamlNode::find(const std::string& key) const {
  if (!impl_->node.IsMap()) fail("expected a mapping");
  YAML::Node child = impl_->node[key];
  if (!child) return std::nullopt;
  auto impl = std::make_unique<Impl>();
  impl->node = child;
  impl->file = impl_->file;
  impl->overridden = impl_->overridden;
  impl->path = impl_->path.empty() ? key : impl_->path + "." + key;
  impl->line = lineOf(child) > 0 ? lineOf(child) : impl_->line;
  return YamlNode(std::move(impl));
}

YamlNode YamlNode::operator[](const std::string& key) const {
  auto child = find(key);
  if (!child) fail("missing required key '" + key + "'");
  return *child;
}

std::string YamlNode::dump() const { return YAML::Dump(impl_->node); }

std::vector<std::string> YamlNode::keys() const {
  std::vector<std::string> out;
  if (!impl_->node.IsMap()) return out;
  for (const auto& kv : impl_->node) out.push_back(kv.first.as<std::string>());
  return out;
}

void YamlNode::allowOnly(std::initializer_list<const char*> allowed) const {
  allowOnly(std::vector<std::string>(allowed.begin(), allowed.end()));
}

void YamlNode::allowOnly(const std::vector<std::string>& allowed) const {
  if (!impl_->node.IsMap()) fail("expected a mapping");
  for (const auto& kv : impl_->node) {
    const std::string key = kv.first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string msg = "unknown key '" + key + "'";
    const std::string guess = closestMatch(key, allowed);
    if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
    std::string all;
    for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + a;
    msg += "; expected one of: " + all;
    const std::string path = impl_->path.empty() ? key : impl_->path + "." + key;
    throw InputError(sourceLocation(impl_->file, lineOf(kv.first)) + ": key '" + path + "'", msg);
  }
}

size_t YamlNode::size() const {
  if (!impl_->node.IsSequence()) fail("expected a list");
  return impl_->node.size();
}

YamlNode YamlNode::at(size_t i) const {
  if (!impl_->node.IsSequence()) fail("expected a list");
  auto impl = std::make_unique<Impl>();
  impl->node = impl_->node[i];
  impl->file = impl_->file;
  impl->overridden = impl_->overridden;
  impl->path = impl_->path + "[" + std::to_string(i) + "]";
  impl->line = lineOf(impl->node) > 0 ? lineOf(impl->node) : impl_->line;
  return YamlNode(std::move(impl));
}

double YamlNode::asDouble() const {
  if (!impl_->node.IsScalar()) fail("expected a number");
  const std::string s = impl_->node.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0') fail("expected a number, got '" + s + "'");
  if (!std::isfinite(v)) fail("expected a finite number, got '" + s + "'");
  return v;
}

int YamlNode::asInt() const {
  if (!impl_->node.IsScalar()) fail("expected an integer");
  const std::string s = impl_->node.Scalar();
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || v < -2147483647L || v > 2147483647L) fail("expected an integer, got '" + s + "'");
  return static_cast<int>(v);
}

bool YamlNode::asBool() const {
  if (!impl_->node.IsScalar()) fail("expected true or false");
  const std::string s = impl_->node.Scalar();
  if (s == "true" || s == "True" || s == "yes") return true;
  if (s == "false" || s == "False" || s == "no") return false;
  fail("expected true or false, got '" + s + "'");
}

std::string YamlNode::asString() const {
  if (!impl_->node.IsScalar()) fail("expected a string");
  return impl_->node.Scalar();
}

std::vector<double> YamlNode::asDoubles() const {
  if (!impl_->node.IsSequence()) fail("expected a list of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < impl_->node.size(); ++i) out.push_back(at(i).asDouble());
  return out;
}

Vec2 YamlNode::asVec2() const {
  const auto v = asDoubles();
  if (v.size() != 2) fail("expected [x, y], got " + std::to_string(v.size()) + " numbers");
  return {v[0], v[1]};
}

Pose2 YamlNode::asPose2() const {
  const auto v = asDoubles();
  if (v.size() != 3) fail("expected [x, y, yaw], got " + std::to_string(v.size()) + " numbers");
  return {v[0], v[1], v[2]};
}

Polygon2 YamlNode::asPolygon() const {
  if (!impl_->node.IsSequence()) fail("expected a list of [x, y] vertices");
  Polygon2 out;
  for (size_t i = 0; i < impl_->node.size(); ++i) out.push_back(at(i).asVec2());
  if (out.size() < 3) fail("a polygon needs at least 3 vertices");
  if (std::abs(signedArea(out)) < 1e-9) fail("polygon has zero area");
  return out;
}

void YamlNode::setPath(const std::string& dotted_key, const std::string& value, const std::string& source) {
  std::vector<std::string> parts;
  std::stringstream ss(dotted_key);
  for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
  if (parts.empty()) throw InputError(source, "empty key");
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw InputError(source, "value '" + value + "' is not valid YAML: " + e.msg);
  }
  // yaml-cpp's operator[] on a non-const node would insert missing keys, so walk
  // with a const view to check that every level exists first.
  YAML::Node cur = impl_->node;
  std::vector<std::string> known;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    const YAML::Node& ccur = cur;
    if (!ccur.IsMap() || !ccur[parts[i]]) throw InputError(source, "unknown key '" + dotted_key + "'");
    cur.reset(ccur[parts[i]]);
  }
  const YAML::Node& leaf_parent = cur;
  if (!leaf_parent.IsMap() || !leaf_parent[parts.back()]) {
    std::vector<std::string> cands;
    if (leaf_parent.IsMap())
      for (const auto& kv : leaf_parent) cands.push_back(kv.first.as<std::string>());
    std::string msg = "unknown key '" + dotted_key + "'";
    const std::string g = closestMatch(parts.back(), cands);
    if (!g.empty()) msg += " (did you mean '" + g + "'?)";
    throw InputError(source, msg);
  }
  cur[parts.back()] = parsed;
  const std::string full = impl_->path.empty() ? dotted_key : impl_->path + "." + dotted_key;
  (*impl_->overridden)[full] = source;
}

namespace {
void checkRange(const YamlNode& n, double v, double lo, double hi) {
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << "value " << v << " out of range [" << lo << ", " << hi << "]";
    n.fail(os.str());
  }
}
}  // namespace

void readDouble(const YamlNode& map, const std::string& key, double& out, double lo, double hi) {
  auto n = map.find(key);
  if (!n) return;
  const double v = n->asDouble();
  checkRange(*n, v, lo, hi);
  out = v;
}

void readInt(const YamlNode& map, const std::string& key, int& out, int lo, int hi) {
  auto n = map.find(key);
  if (!n) return;
  const int v = n->asInt();
  checkRange(*n, v, lo, hi);
  out = v;
}

void readBool(const YamlNode& map, const std::string& key, bool& out) {
  if (auto n = map.find(key)) out = n->asBool();
}

void readString(const YamlNode& map, const std::string& key, std::string& out) {
  if (auto n = map.find(key)) out = n->asString();
}

void readInterval(const YamlNode& map, const std::string& key, double& lower, double& upper, double lo, double hi) {
  auto n = map.find(key);
  if (!n) return;
  const auto v = n->asDoubles();
  if (v.size() != 2) n->fail("expected [lower, upper]");
  checkRange(*n, v[0], lo, hi);
  checkRange(*n, v[1], lo, hi);
  if (!(v[0] < v[1])) n->fail("expected lower < upper");
  lower = v[0];
  upper = v[1];
}

void readDegrees(const YamlNode& map, const std::string& key, double& out_rad, double lo_deg, double hi_deg) {
  double deg = out_rad * 180.0 / M_PI;
  readDouble(map, key, deg, lo_deg, hi_deg);
  out_rad = deg * M_PI / 180.0;
}

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    std::vector<size_t> prev(c.size() + 1), cur(c.size() + 1);
    for (size_t j = 0; j <= c.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= word.size(); ++i) {
      cur[0] = i;
      for (size_t j = 1; j <= c.size(); ++j) {
        const size_t sub = prev[j - 1] + (std::tolower(word[i - 1]) == std::tolower(c[j - 1]) ? 0 : 1);
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
      }
      std::swap(prev, cur);
    }
    if (prev[c.size()] < best_d) {
      best_d = prev[c.size()];
      best = c;
    }
  }
  return best;
}

}  // namespace trolleybot
