#pragma once
/// One declaration per option: an OptionTable lists the fields of an options
/// struct (Ceres' Solver::Options style) with their YAML key, range, unit and
/// description, and everything else follows from it — reading a YAML section
/// (unknown keys and out-of-range values rejected with file, line and key),
/// the struct's isValid(), the error messages, and the documented defaults in
/// config/params.yaml (`trolleybot params` writes them; a test checks that
/// the shipped file is what the tables say).

#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace trolleybot {

class YamlNode;

/// Formats a double so that it reads back exactly, and as short as possible.
std::string formatExact(double x);

namespace option_table_detail {
/// The YAML value `node[key]` as a double/int/bool (InputError naming it).
double readNumber(const YamlNode& map, const char* key);
int readInteger(const YamlNode& map, const char* key);
bool readFlag(const YamlNode& map, const char* key);
std::string readString(const YamlNode& map, const char* key);
std::vector<double> readPair(const YamlNode& map, const char* key);
bool hasKey(const YamlNode& map, const char* key);
YamlNode child(const YamlNode& map, const char* key);
/// `read` on `map[key]` (a call through the complete type: this header only declares YamlNode).
void readChild(const YamlNode& map, const char* key, const std::function<void(const YamlNode&)>& read);
void allowOnly(const YamlNode& map, const std::vector<std::string>& keys);
[[noreturn]] void failAt(const YamlNode& map, const char* key, const std::string& what);
[[noreturn]] void failNode(const YamlNode& node, const std::string& what);
std::string rangeText(double lo, double hi);
/// "key: value" padded so that comments line up, then "# [unit] doc".
void writeLine(std::ostream& os, int indent, const std::string& key, const std::string& value, const std::string& unit,
               const std::string& doc);
}  // namespace option_table_detail

template <typename S>
class OptionTable {
 public:
  /// Options as they are written and read.
  OptionTable& number(const char* key, double S::*member, double lo, double hi, const char* unit, const char* doc) {
    return add(
        key, unit, doc,
        [=](const YamlNode& m, S& s) { s.*member = checked(m, key, option_table_detail::readNumber(m, key), lo, hi); },
        [=](const S& s) { return outside(s.*member, lo, hi) ? message(key, s.*member, lo, hi) : std::string(); },
        [=](const S& s) { return formatExact(s.*member); });
  }
  OptionTable& integer(const char* key, int S::*member, int lo, int hi, const char* doc) {
    return add(
        key, "", doc,
        [=](const YamlNode& m, S& s) {
          s.*member = static_cast<int>(checked(m, key, option_table_detail::readInteger(m, key), lo, hi));
        },
        [=](const S& s) { return outside(s.*member, lo, hi) ? message(key, s.*member, lo, hi) : std::string(); },
        [=](const S& s) { return std::to_string(s.*member); });
  }
  OptionTable& integer(const char* key, int64_t S::*member, int64_t lo, int64_t hi, const char* doc) {
    return add(
        key, "", doc,
        [=](const YamlNode& m, S& s) {
          s.*member = static_cast<int64_t>(checked(m, key, option_table_detail::readInteger(m, key), lo, hi));
        },
        [=](const S& s) { return outside(s.*member, lo, hi) ? message(key, s.*member, lo, hi) : std::string(); },
        [=](const S& s) { return std::to_string(s.*member); });
  }
  OptionTable& flag(const char* key, bool S::*member, const char* doc) {
    return add(
        key, "", doc, [=](const YamlNode& m, S& s) { s.*member = option_table_detail::readFlag(m, key); },
        [](const S&) { return std::string(); }, [=](const S& s) { return std::string(s.*member ? "true" : "false"); });
  }
  /// One of a fixed set of names (an enum written as its name).
  OptionTable& choice(const char* key, std::string S::*member, std::vector<std::string> names, const char* doc) {
    auto known = [names](const std::string& v) {
      for (const std::string& n : names)
        if (n == v) return true;
      return false;
    };
    auto listed = [names] {
      std::string t;
      for (const std::string& n : names) t += (t.empty() ? "" : " | ") + n;
      return t;
    };
    return add(
        key, "", doc,
        [=](const YamlNode& m, S& s) {
          const std::string v = option_table_detail::readString(m, key);
          if (!known(v)) option_table_detail::failAt(m, key, "'" + v + "' is not one of " + listed());
          s.*member = v;
        },
        [=](const S& s) {
          return known(s.*member) ? std::string()
                                  : std::string(key) + " must be one of " + listed() + ", got '" + s.*member + "'";
        },
        [=](const S& s) { return s.*member; });
  }
  /// An angle written in degrees (the key ends in _deg), held in radians.
  OptionTable& degrees(const char* key, double S::*member, double lo_deg, double hi_deg, const char* doc) {
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    return add(
        key, "", doc,
        [=](const YamlNode& m, S& s) {
          s.*member = checked(m, key, option_table_detail::readNumber(m, key), lo_deg, hi_deg) * kDeg;
        },
        [=](const S& s) {
          const double d = s.*member / kDeg;
          return outside(d, lo_deg - 1e-9, hi_deg + 1e-9) ? message(key, d, lo_deg, hi_deg) : std::string();
        },
        [=](const S& s) { return formatExact(std::round(s.*member / kDeg * 1e9) / 1e9); });
  }
  /// "[lower, upper]" with lo <= lower < upper <= hi.
  OptionTable& interval(const char* key, double S::*lower, double S::*upper, double lo, double hi, const char* unit,
                        const char* doc) {
    return add(
        key, unit, doc,
        [=](const YamlNode& m, S& s) {
          const std::vector<double> v = option_table_detail::readPair(m, key);
          if (!(v[0] >= lo && v[0] < v[1] && v[1] <= hi))
            option_table_detail::failAt(
                m, key, "expected [lower, upper] with " + formatExact(lo) + " <= lower < upper <= " + formatExact(hi));
          s.*lower = v[0];
          s.*upper = v[1];
        },
        [=](const S& s) {
          return s.*lower >= lo && s.*lower < s.*upper && s.*upper <= hi
                     ? std::string()
                     : std::string(key) + " must be [lower, upper] with " + formatExact(lo) +
                           " <= lower < upper <= " + formatExact(hi);
        },
        [=](const S& s) { return "[" + formatExact(s.*lower) + ", " + formatExact(s.*upper) + "]"; });
  }
  /// A nested section with its own table; `get` reaches it inside S.
  template <typename Sub>
  OptionTable& section(const char* key, std::function<Sub&(S&)> get, const OptionTable<Sub>& table, const char* doc) {
    auto sub = std::make_shared<OptionTable<Sub>>(table);
    Entry e;
    e.key = key;
    e.doc = doc;
    e.read = [=](const YamlNode& m, S& s) {
      option_table_detail::readChild(m, key, [&](const YamlNode& c) { sub->read(c, &get(s)); });
    };
    e.check = [=](const S& s) {
      std::string why;
      return sub->check(get(const_cast<S&>(s)), &why) ? std::string() : std::string(key) + "." + why;
    };
    e.write_section = [=](const S& s, std::ostream& os, int indent) { sub->write(get(const_cast<S&>(s)), os, indent); };
    entries_.push_back(std::move(e));
    return *this;
  }
  /// A constraint between fields, checked after every field is read.
  OptionTable& require(std::function<bool(const S&)> holds, const char* what) {
    requirements_.push_back({std::move(holds), what});
    return *this;
  }

  /// Reads the keys present in `map` into *out (others keep their values).
  void read(const YamlNode& map, S* out) const {
    std::vector<std::string> keys;
    for (const auto& e : entries_) keys.push_back(e.key);
    option_table_detail::allowOnly(map, keys);
    for (const auto& e : entries_)
      if (option_table_detail::hasKey(map, e.key.c_str())) e.read(map, *out);
    for (const auto& r : requirements_)
      if (!r.holds(*out)) option_table_detail::failNode(map, r.what);
  }
  /// isValid(): every value in its range and every constraint holding.
  bool check(const S& s, std::string* why) const {
    for (const auto& e : entries_) {
      const std::string w = e.check(s);
      if (!w.empty()) return explain(why, w);
    }
    for (const auto& r : requirements_)
      if (!r.holds(s)) return explain(why, r.what);
    return true;
  }
  /// Calls `fn` with each option's key and its value as written, sections
  /// left out (a report's record of the settings).
  void forEachValue(const S& s, const std::function<void(const std::string&, const std::string&)>& fn) const {
    for (const auto& e : entries_)
      if (!e.write_section) fn(e.key, e.value(s));
  }
  /// `s` as YAML at `indent`, each key with its unit and description.
  void write(const S& s, std::ostream& os, int indent) const {
    for (const auto& e : entries_) {
      if (e.write_section) {
        option_table_detail::writeLine(os, indent, e.key, "", "", e.doc);
        e.write_section(s, os, indent + 2);
      } else {
        option_table_detail::writeLine(os, indent, e.key, e.value(s), e.unit, e.doc);
      }
    }
  }

 private:
  struct Entry {
    std::string key, unit, doc;
    std::function<void(const YamlNode&, S&)> read;
    std::function<std::string(const S&)> check;
    std::function<std::string(const S&)> value;
    std::function<void(const S&, std::ostream&, int)> write_section;
  };
  struct Requirement {
    std::function<bool(const S&)> holds;
    std::string what;
  };
  template <typename Read, typename Check, typename Value>
  OptionTable& add(const char* key, const char* unit, const char* doc, Read read, Check check, Value value) {
    Entry e;
    e.key = key;
    e.unit = unit;
    e.doc = doc;
    e.read = read;
    e.check = check;
    e.value = value;
    entries_.push_back(std::move(e));
    return *this;
  }
  static bool outside(double v, double lo, double hi) { return !(v >= lo && v <= hi); }
  static std::string message(const char* key, double v, double lo, double hi) {
    return std::string(key) + " must be in " + option_table_detail::rangeText(lo, hi) + ", got " + formatExact(v);
  }
  static double checked(const YamlNode& m, const char* key, double v, double lo, double hi) {
    if (outside(v, lo, hi))
      option_table_detail::failAt(
          m, key, "value " + formatExact(v) + " out of range " + option_table_detail::rangeText(lo, hi));
    return v;
  }
  static bool explain(std::string* why, const std::string& w) {
    if (why) *why = w;
    return false;
  }

  std::vector<Entry> entries_;
  std::vector<Requirement> requirements_;
};

}  // namespace trolleybot
