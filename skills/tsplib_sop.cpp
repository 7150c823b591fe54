#include "skills/tsplib_sop.h"

#include <cerrno>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/errors.h"

namespace trolleybot::skills {

namespace {
/// The largest instance read: the matrix is held in memory (n² doubles).
constexpr int kMaxDimension = 5000;
/// Tour costs are sums of n - 1 weights held as doubles, exact below 2^53.
constexpr double kExactBelow = 9007199254740992.0;
}  // namespace

SopProblem parseTsplibSop(const std::string& text, const std::string& source) {
  SopProblem p;
  std::istringstream in(text);
  std::string line;
  int line_no = 0, dimension = -1;
  bool in_section = false, saw_type = false;
  std::vector<long long> numbers;
  int section_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!in_section) {
      const size_t colon = line.find(':');
      std::string key = line.substr(0, colon);
      key.erase(0, key.find_first_not_of(" \t"));
      key.erase(key.find_last_not_of(" \t\r") + 1);
      std::string value = colon == std::string::npos ? "" : line.substr(colon + 1);
      value.erase(0, value.find_first_not_of(" \t"));
      value.erase(value.find_last_not_of(" \t\r") + 1);
      if (key.empty()) continue;
      if (key == "EDGE_WEIGHT_SECTION") {
        in_section = true;
        section_line = line_no;
        continue;
      }
      if (key == "EOF") break;
      if (key == "NAME")
        p.name = value;
      else if (key == "TYPE") {
        if (value != "SOP") throw InputError(sourceLocation(source, line_no), "TYPE is '" + value + "', expected SOP");
        saw_type = true;
      } else if (key == "DIMENSION") {
        try {
          dimension = std::stoi(value);
        } catch (...) {
          throw InputError(sourceLocation(source, line_no), "DIMENSION must be an integer, got '" + value + "'");
        }
        if (dimension < 2) throw InputError(sourceLocation(source, line_no), "DIMENSION must be at least 2");
        if (dimension > kMaxDimension)
          throw InputError(sourceLocation(source, line_no), "DIMENSION " + value +
                                                                " is beyond the largest instance read (" +
                                                                std::to_string(kMaxDimension) + " nodes)");
      } else if (key == "EDGE_WEIGHT_TYPE") {
        if (value != "EXPLICIT") throw InputError(sourceLocation(source, line_no), "EDGE_WEIGHT_TYPE must be EXPLICIT");
      } else if (key == "EDGE_WEIGHT_FORMAT") {
        if (value != "FULL_MATRIX")
          throw InputError(sourceLocation(source, line_no), "EDGE_WEIGHT_FORMAT must be FULL_MATRIX");
      } else if (key != "COMMENT") {
        throw InputError(sourceLocation(source, line_no), "unknown TSPLIB keyword '" + key + "'");
      }
      continue;
    }
    if (line.find("EOF") != std::string::npos) break;
    std::istringstream ls(line);
    std::string tok;
    while (ls >> tok) {
      char* end = nullptr;
      errno = 0;
      const long long v = std::strtoll(tok.c_str(), &end, 10);
      if (*end != '\0')
        throw InputError(sourceLocation(source, line_no), "expected an integer weight, got '" + tok + "'");
      if (errno == ERANGE)
        throw InputError(sourceLocation(source, line_no), "the weight " + tok + " does not fit in 64 bits");
      numbers.push_back(v);
    }
  }
  if (!saw_type) throw InputError(source, "missing TYPE: SOP");
  if (dimension < 0) throw InputError(source, "missing DIMENSION");
  if (!in_section) throw InputError(source, "missing EDGE_WEIGHT_SECTION");
  const size_t need = static_cast<size_t>(dimension) * dimension + 1;
  if (numbers.size() != need) {
    throw InputError(sourceLocation(source, section_line), "EDGE_WEIGHT_SECTION has " + std::to_string(numbers.size()) +
                                                               " numbers, expected " + std::to_string(need) +
                                                               " (the dimension, then " + std::to_string(dimension) +
                                                               "x" + std::to_string(dimension) + " weights)");
  }
  if (numbers[0] != dimension) {
    throw InputError(sourceLocation(source, section_line), "EDGE_WEIGHT_SECTION starts with " +
                                                               std::to_string(numbers[0]) +
                                                               ", expected the dimension " + std::to_string(dimension));
  }
  p.n = dimension;
  p.cost.assign(static_cast<size_t>(dimension) * dimension, 0.0);
  p.start = 0;
  p.end = dimension - 1;
  for (int j = 0; j < dimension; ++j)
    for (int i = 0; i < dimension; ++i) {
      const long long w = numbers[1 + static_cast<size_t>(j) * dimension + i];
      if (w == -1) {
        p.cost[static_cast<size_t>(j) * dimension + i] = kNoArc;  // i precedes j: no arc j -> i
        // The start-before-all and all-before-end constraints are the fixed ends.
        if (i != p.start && j != p.end) p.precedences.push_back({i, j});
      } else if (w < 0) {
        throw InputError(source, "weight " + std::to_string(w) + " from node " + std::to_string(j + 1) + " to " +
                                     std::to_string(i + 1) + " is negative (only -1, a precedence, is allowed)");
      } else {
        if (static_cast<double>(w) * (dimension - 1) >= kExactBelow)
          throw InputError(source, "weight " + std::to_string(w) + " from node " + std::to_string(j + 1) + " to " +
                                       std::to_string(i + 1) + " is too large: a tour of " + std::to_string(dimension) +
                                       " nodes could cost more than 2^53, beyond exact arithmetic");
        p.cost[static_cast<size_t>(j) * dimension + i] = static_cast<double>(w);
      }
    }
  try {
    validateSop(p);
  } catch (const InputError& e) {
    // Name the file, not the NAME: field; the problem's nodes count from 0.
    throw InputError(source, e.reason() + " (nodes numbered from 0, the file's from 1)");
  }
  return p;
}

SopProblem readTsplibSop(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not a .sop file");
  std::ifstream f(path);
  if (!f) throw InputError(path, "cannot read file");
  std::stringstream ss;
  ss << f.rdbuf();
  SopProblem p = parseTsplibSop(ss.str(), path);
  return p;
}

}  // namespace trolleybot::skills
