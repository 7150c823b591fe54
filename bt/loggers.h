#pragma once
/// Observers of a tree's status transitions: a console logger (one line per
/// transition) and BehaviorTree.CPP's FileLogger2 `.btlog` format, which
/// Groot2 replays.

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "bt/factory.h"

namespace trolleybot::bt {

/// Prints "[time] path: OLD -> NEW" for every transition to `out`.
class ConsoleLogger {
 public:
  ConsoleLogger(Tree& tree, std::FILE* out = stdout);
};

/// Writes a `.btlog`: the ASCII header "BTCPP4-FileLogger2", a protocol byte
/// (1), an int32 XML length and the tree XML (with _uid / _fullpath and the
/// TreeNodesModel), an int64 first timestamp in µs since the epoch, then one
/// 9-byte record per transition (6-byte µs offset, uint16 uid, uint8 status),
/// little-endian. Offsets come from the tree's clock, so simulated missions
/// replay in simulated time.
class FileLogger2 {
 public:
  /// Throws std::runtime_error when the file cannot be opened.
  FileLogger2(Tree& tree, const std::string& path);
  ~FileLogger2();
  void flush();

 private:
  std::shared_ptr<std::ofstream> file_;
};

/// A parsed `.btlog` (for tests and tools).
struct BtLog {
  std::string xml;
  int64_t first_timestamp_us = 0;
  struct Transition {
    uint64_t offset_us;
    uint16_t uid;
    NodeStatus status;
  };
  std::vector<Transition> transitions;
};
/// Throws std::runtime_error on a malformed file.
BtLog readBtLog(const std::string& path);

}  // namespace trolleybot::bt
