#pragma once
/// Strict YAML reading for every user-facing file (parameters, worlds, robot
/// descriptions): each value knows its file, line and key path, so that a bad
/// value or an unknown key is reported where it is. yaml-cpp stays behind a pimpl.

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/errors.h"
#include "common/geometry.h"

namespace trolleybot {

/// One node of a parsed YAML document, with its source location.
class YamlNode {
 public:
  /// Parses a file; a syntax error or an unreadable file throws InputError naming it.
  static YamlNode loadFile(const std::string& path);
  /// Parses text; `source` names it in errors.
  static YamlNode loadString(const std::string& text, const std::string& source);

  YamlNode();
  ~YamlNode();
  YamlNode(const YamlNode&);
  YamlNode& operator=(const YamlNode&);

  bool isMap() const;
  bool isSequence() const;
  bool isScalar() const;
  bool isNull() const;

  /// "file:line: key.path" — where this node is.
  std::string where() const;
  const std::string& file() const;
  const std::string& keyPath() const;
  int line() const;  ///< 1-based, 0 when unknown
  [[noreturn]] void fail(const std::string& what) const;

  // Maps.
  bool has(const std::string& key) const;
  /// Required key (throws "missing key").
  YamlNode operator[](const std::string& key) const;
  std::optional<YamlNode> find(const std::string& key) const;
  std::vector<std::string> keys() const;
  /// Rejects keys not listed, with a "did you mean" suggestion.
  void allowOnly(std::initializer_list<const char*> allowed) const;
  void allowOnly(const std::vector<std::string>& allowed) const;

  // Sequences.
  size_t size() const;
  YamlNode at(size_t i) const;

  // Scalars (each throws InputError naming the node when the value does not convert).
  double asDouble() const;
  int asInt() const;
  bool asBool() const;
  std::string asString() const;
  std::vector<double> asDoubles() const;
  Vec2 asVec2() const;
  /// "[x, y, yaw]" with yaw in radians.
  Pose2 asPose2() const;
  Polygon2 asPolygon() const;

  /// Replaces the value at a dotted key path ("segmentation.theta_thresh") with
  /// `value` parsed as YAML. The key must already exist: overrides never add keys.
  void setPath(const std::string& dotted_key, const std::string& value, const std::string& source);
  /// The node as YAML text (a value setPath() takes back).
  std::string dump() const;

 private:
  struct Impl;
  explicit YamlNode(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Option readers: leave `out` as is when the key is absent, otherwise convert
// and check the closed range [lo, hi] and throw InputError naming the key.
void readDouble(const YamlNode& map, const std::string& key, double& out, double lo, double hi);
void readInt(const YamlNode& map, const std::string& key, int& out, int lo, int hi);
void readBool(const YamlNode& map, const std::string& key, bool& out);
void readString(const YamlNode& map, const std::string& key, std::string& out);
/// An open interval "[lower, upper]" with lo <= lower < upper <= hi.
void readInterval(const YamlNode& map, const std::string& key, double& lower, double& upper, double lo, double hi);
/// An angle given in degrees in the file, stored in radians.
void readDegrees(const YamlNode& map, const std::string& key, double& out_rad, double lo_deg, double hi_deg);

/// The closest candidate by edit distance (for "did you mean"), or "".
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace trolleybot
