#include "bt/loggers.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace trolleybot::bt {

ConsoleLogger::ConsoleLogger(Tree& tree, std::FILE* out) {
  tree.subscribe([out](double t, const TreeNode& node, NodeStatus prev, NodeStatus next) {
    std::fprintf(out, "[%.3f] %s: %s -> %s\n", t, node.fullPath().c_str(), toStr(prev), toStr(next));
  });
}

namespace {
void putLE(std::ofstream& f, uint64_t v, int bytes) {
  char buf[8];
  for (int i = 0; i < bytes; ++i) buf[i] = static_cast<char>((v >> (8 * i)) & 0xff);
  f.write(buf, bytes);
}
uint64_t getLE(const std::string& s, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<unsigned char>(s[at + i])) << (8 * i);
  return v;
}
constexpr const char* kHeader = "BTCPP4-FileLogger2";
}  // namespace

FileLogger2::FileLogger2(Tree& tree, const std::string& path)
    : file_(std::make_shared<std::ofstream>(path, std::ios::binary | std::ios::out | std::ios::trunc)) {
  if (!*file_) throw std::runtime_error(path + ": cannot open for writing");
  auto& f = *file_;
  f.write(kHeader, static_cast<std::streamsize>(std::strlen(kHeader)));
  putLE(f, 1, 1);  // protocol
  const std::string xml = tree.toXml(true);
  putLE(f, static_cast<uint32_t>(xml.size()), 4);
  f.write(xml.data(), static_cast<std::streamsize>(xml.size()));
  const int64_t first_us =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count();
  putLE(f, static_cast<uint64_t>(first_us), 8);
  const double t0 = tree.context().now();
  auto file = file_;
  tree.subscribe([file, t0](double t, const TreeNode& node, NodeStatus, NodeStatus next) {
    const uint64_t offset = static_cast<uint64_t>(std::llround(std::max(0.0, t - t0) * 1e6));
    putLE(*file, offset & 0xffffffffffffULL, 6);
    putLE(*file, node.UID(), 2);
    putLE(*file, static_cast<uint8_t>(next), 1);
  });
}

FileLogger2::~FileLogger2() { flush(); }
void FileLogger2::flush() { file_->flush(); }

BtLog readBtLog(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot read");
  const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const size_t hl = std::strlen(kHeader);
  if (data.size() < hl + 1 + 4 || data.compare(0, hl, kHeader) != 0)
    throw std::runtime_error(path + ": not a BTCPP4-FileLogger2 file");
  if (static_cast<unsigned char>(data[hl]) != 1) throw std::runtime_error(path + ": unknown protocol version");
  size_t at = hl + 1;
  const uint64_t len = getLE(data, at, 4);
  at += 4;
  if (data.size() < at + len + 8) throw std::runtime_error(path + ": truncated header");
  BtLog log;
  log.xml = data.substr(at, len);
  at += len;
  log.first_timestamp_us = static_cast<int64_t>(getLE(data, at, 8));
  at += 8;
  if ((data.size() - at) % 9 != 0) throw std::runtime_error(path + ": truncated transition record");
  for (; at + 9 <= data.size(); at += 9) {
    const uint64_t status = getLE(data, at + 8, 1);
    if (status > 4) throw std::runtime_error(path + ": bad status byte");
    log.transitions.push_back(
        {getLE(data, at, 6), static_cast<uint16_t>(getLE(data, at + 6, 2)), static_cast<NodeStatus>(status)});
  }
  return log;
}

}  // namespace trolleybot::bt
