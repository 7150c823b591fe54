#include "common/archive.h"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace trolleybot {

namespace {
constexpr char kMagic[4] = {'T', 'B', 'J', 'R'};

/// The CRC-32 tables for slicing by eight (Kounavis and Berry, "A
/// systematic approach to building high performance software-based CRC
/// generators", 2005): t[0] is the bytewise table of the reflected
/// polynomial 0xEDB88320; t[k][i] is the CRC of byte i followed by k zero
/// bytes, so that eight bytes are folded in with eight lookups.
using CrcTables = std::array<std::array<uint32_t, 256>, 8>;
CrcTables crcTables() {
  CrcTables t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (int k = 1; k < 8; ++k)
    for (uint32_t i = 0; i < 256; ++i) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFF];
  return t;
}

bool littleEndian() {
  const uint32_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}
}  // namespace

uint32_t crc32(const void* data, size_t size, uint32_t crc) {
  static const CrcTables t = crcTables();
  static const bool sliced = littleEndian();  // the eight-byte step reads words as little-endian
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  if (sliced)
    for (; size >= 8; size -= 8, p += 8) {
      uint32_t lo = 0, hi = 0;
      std::memcpy(&lo, p, 4);
      std::memcpy(&hi, p + 4, 4);
      lo ^= crc;
      crc = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^ t[3][hi & 0xFF] ^
            t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
    }
  for (; size > 0; --size, ++p) crc = t[0][(crc ^ *p) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

ArchiveWriter::ArchiveWriter(const std::string& kind, uint32_t version) {
  raw(kMagic, 4);
  u32(version);
  str(kind);
}

void ArchiveWriter::raw(const void* p, size_t n) { buf_.append(static_cast<const char*>(p), n); }

void ArchiveWriter::str(const std::string& s) {
  u64(s.size());
  raw(s.data(), s.size());
}

void ArchiveWriter::polygon(const Polygon2& p) {
  u64(p.size());
  for (const Vec2& v : p) vec2(v);
}

std::string ArchiveWriter::finish() {
  const uint32_t c = crc32(buf_.data(), buf_.size());
  std::string out = std::move(buf_);
  out.append(reinterpret_cast<const char*>(&c), sizeof c);
  buf_.clear();
  return out;
}

ArchiveReader::ArchiveReader(std::string data, const std::string& file, const std::string& kind, uint32_t max_version)
    : data_(std::move(data)), file_(file) {
  if (data_.size() < 4 + 4 + 8 + 4 || std::memcmp(data_.data(), kMagic, 4) != 0)
    throw InputError(file_,
                     "not a trolleybot journal record (no 'TBJR' header; " + std::to_string(data_.size()) + " bytes)");
  uint32_t stored = 0;
  std::memcpy(&stored, data_.data() + data_.size() - 4, 4);
  end_ = data_.size() - 4;
  if (crc32(data_.data(), end_) != stored)
    throw InputError(
        file_, "checksum mismatch: the record is truncated or corrupt (" + std::to_string(data_.size()) + " bytes)");
  pos_ = 4;
  version_ = u32("version");
  if (version_ == 0 || version_ > max_version)
    fail("version " + std::to_string(version_) + " (this build reads up to " + std::to_string(max_version) + ")");
  const std::string k = str("kind");
  if (k != kind) fail("a '" + k + "' record where a '" + kind + "' record belongs");
}

void ArchiveReader::fail(const std::string& what) const {
  throw InputError(file_ + " (byte " + std::to_string(pos_) + (section_.empty() ? "" : ", section " + section_) + ")",
                   what);
}

void ArchiveReader::raw(void* p, size_t n, const char* what) {
  if (n > end_ - pos_) fail(std::string("truncated reading ") + what);
  if (n) std::memcpy(p, data_.data() + pos_, n);
  pos_ += n;
}

uint8_t ArchiveReader::u8(const char* what) {
  uint8_t v = 0;
  raw(&v, 1, what);
  return v;
}
bool ArchiveReader::boolean(const char* what) {
  const uint8_t v = u8(what);
  if (v > 1) fail(std::string(what) + ": " + std::to_string(v) + " is not a boolean");
  return v == 1;
}
int32_t ArchiveReader::i32(const char* what) {
  int32_t v = 0;
  raw(&v, sizeof v, what);
  return v;
}
uint32_t ArchiveReader::u32(const char* what) {
  uint32_t v = 0;
  raw(&v, sizeof v, what);
  return v;
}
int64_t ArchiveReader::i64(const char* what) {
  int64_t v = 0;
  raw(&v, sizeof v, what);
  return v;
}
uint64_t ArchiveReader::u64(const char* what) {
  uint64_t v = 0;
  raw(&v, sizeof v, what);
  return v;
}
double ArchiveReader::f64(const char* what) {
  double v = 0;
  raw(&v, sizeof v, what);
  return v;
}
double ArchiveReader::finite(const char* what) {
  const double v = f64(what);
  if (!std::isfinite(v)) fail(std::string(what) + " is not finite");
  return v;
}
int64_t ArchiveReader::range(const char* what, int64_t lo, int64_t hi) {
  const int64_t v = i64(what);
  if (v < lo || v > hi)
    fail(std::string(what) + " = " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
         std::to_string(hi) + "]");
  return v;
}
uint64_t ArchiveReader::count(const char* what, size_t min_bytes) {
  const uint64_t n = u64(what);
  if (min_bytes > 0 && n > (end_ - pos_) / min_bytes)
    fail(std::string(what) + ": a length of " + std::to_string(n) + " runs past the end of the record");
  return n;
}
std::string ArchiveReader::str(const char* what) {
  const uint64_t n = count(what, 1);
  std::string s(n, '\0');
  raw(s.data(), n, what);
  return s;
}
Vec2 ArchiveReader::vec2(const char* what) {
  const double x = finite(what), y = finite(what);
  return {x, y};
}
Pose2 ArchiveReader::pose(const char* what) {
  const double x = finite(what), y = finite(what), yaw = finite(what);
  return {x, y, yaw};
}
Polygon2 ArchiveReader::polygon(const char* what) {
  const uint64_t n = count(what, 16);
  Polygon2 p;
  p.reserve(n);
  for (uint64_t i = 0; i < n; ++i) p.push_back(vec2(what));
  return p;
}
void ArchiveReader::section(const std::string& name) {
  const std::string s = str("section name");
  if (s != name) fail("section '" + s + "' where '" + name + "' belongs");
  section_ = name;
}
void ArchiveReader::end() {
  if (pos_ != end_) fail(std::to_string(end_ - pos_) + " bytes after the last field");
}

namespace {
[[noreturn]] void ioFail(const std::string& path, const std::string& what) {
  throw InputError(path, what + ": " + std::strerror(errno));
}
}  // namespace

void syncDirectory(const std::string& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) ioFail(dir, "cannot open the directory to sync it");
  ::fsync(fd);
  ::close(fd);
}

void writeFileAtomically(const std::string& path, const std::string& data) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) ioFail(tmp, "cannot create");
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ::close(fd);
      ioFail(tmp, "cannot write");
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    ioFail(tmp, "cannot fsync");
  }
  ::close(fd);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) ioFail(path, "cannot rename " + tmp + " to it");
  syncDirectory(std::filesystem::path(path).parent_path().string());
}

std::string readFile(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw InputError(path, "cannot open");
  std::ostringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

}  // namespace trolleybot
