#include "common/option_table.h"

#include <cstdio>
#include <cstdlib>

#include "common/yaml_node.h"

namespace trolleybot {

std::string formatExact(double x) {
  if (!std::isfinite(x)) return std::isnan(x) ? ".nan" : (x > 0 ? ".inf" : "-.inf");
  char buf[64];
  // Plain decimals for the magnitudes parameters and worlds have, the
  // shortest that reads back exactly; exponent notation otherwise.
  if (x == 0.0 || (std::abs(x) >= 1e-4 && std::abs(x) < 1e15)) {
    for (int decimals = 1; decimals <= 20; ++decimals) {
      std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
      if (std::strtod(buf, nullptr) == x) return buf;
    }
  }
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

namespace option_table_detail {

bool hasKey(const YamlNode& map, const char* key) { return map.has(key); }
YamlNode child(const YamlNode& map, const char* key) { return map[key]; }
void allowOnly(const YamlNode& map, const std::vector<std::string>& keys) { map.allowOnly(keys); }
void failAt(const YamlNode& map, const char* key, const std::string& what) { map[key].fail(what); }
void failNode(const YamlNode& node, const std::string& what) { node.fail(what); }

double readNumber(const YamlNode& map, const char* key) { return map[key].asDouble(); }
int readInteger(const YamlNode& map, const char* key) { return map[key].asInt(); }
bool readFlag(const YamlNode& map, const char* key) { return map[key].asBool(); }
std::string readString(const YamlNode& map, const char* key) { return map[key].asString(); }
std::vector<double> readPair(const YamlNode& map, const char* key) {
  const YamlNode n = map[key];
  const std::vector<double> v = n.asDoubles();
  if (v.size() != 2) n.fail("expected [lower, upper], got " + std::to_string(v.size()) + " numbers");
  return v;
}

void readChild(const YamlNode& map, const char* key, const std::function<void(const YamlNode&)>& read) {
  read(child(map, key));
}

std::string rangeText(double lo, double hi) { return "[" + formatExact(lo) + ", " + formatExact(hi) + "]"; }

void writeLine(std::ostream& os, int indent, const std::string& key, const std::string& value, const std::string& unit,
               const std::string& doc) {
  std::string line(static_cast<size_t>(indent), ' ');
  line += key + ":";
  if (!value.empty()) line += " " + value;
  std::string comment = unit.empty() ? doc : doc.empty() ? "[" + unit + "]" : "[" + unit + "] " + doc;
  if (!comment.empty()) {
    if (line.size() < 31)
      line.resize(31, ' ');
    else
      line += " ";
    line += "# " + comment;
  }
  os << line << "\n";
}

}  // namespace option_table_detail
}  // namespace trolleybot
