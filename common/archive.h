#pragma once
/// Binary records for the mission journal (docs/RELIABILITY.md "Restart
/// without loss"): a writer that appends little-endian values and a reader
/// that checks every one of them. A record is
///   "TBJR" · u32 version · kind (string) · payload · u32 CRC-32 of all before it,
/// so that a truncated or corrupt file is refused where it is read, with the
/// file, the byte offset and the field that was being read (InputError),
/// never read as a different state. Strings and vectors carry their length,
/// bounded by what is left of the record. writeFileAtomically() is how a
/// record reaches the disk: to a temporary, fsync'ed, renamed over the old
/// one, the directory fsync'ed — a kill at any moment leaves the old file or
/// the new one, never half of one.

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "common/errors.h"
#include "common/geometry.h"

namespace trolleybot {

/// CRC-32 (IEEE 802.3, reflected, as zlib's crc32()).
uint32_t crc32(const void* data, size_t size, uint32_t crc = 0);

class ArchiveWriter {
 public:
  /// A record of `kind` ("simulator", "mission") in format `version`.
  ArchiveWriter(const std::string& kind, uint32_t version);
  void u8(uint8_t v) { raw(&v, 1); }
  void boolean(bool v) { u8(v ? 1 : 0); }
  void i32(int32_t v) { raw(&v, sizeof v); }
  void u32(uint32_t v) { raw(&v, sizeof v); }
  void i64(int64_t v) { raw(&v, sizeof v); }
  void u64(uint64_t v) { raw(&v, sizeof v); }
  void f64(double v) { raw(&v, sizeof v); }
  void str(const std::string& s);
  void vec2(const Vec2& v) {
    f64(v.x());
    f64(v.y());
  }
  void pose(const Pose2& p) {
    f64(p.x);
    f64(p.y);
    f64(p.yaw);
  }
  void polygon(const Polygon2& p);
  /// A vector of trivially copyable values, length first.
  template <typename T>
  void pods(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    u64(v.size());
    raw(v.data(), v.size() * sizeof(T));
  }
  /// A section name: the reader checks it, and names it in its errors.
  void section(const std::string& name) { str(name); }
  /// The record, its checksum appended.
  std::string finish();

 private:
  void raw(const void* p, size_t n);
  std::string buf_;
};

class ArchiveReader {
 public:
  /// Checks the magic, the kind, the version (at most `max_version`) and the
  /// checksum of `data` read from `file`; throws InputError naming it.
  ArchiveReader(std::string data, const std::string& file, const std::string& kind, uint32_t max_version);
  uint32_t version() const { return version_; }
  uint8_t u8(const char* what);
  bool boolean(const char* what);
  int32_t i32(const char* what);
  uint32_t u32(const char* what);
  int64_t i64(const char* what);
  uint64_t u64(const char* what);
  double f64(const char* what);
  /// A finite double (a pose, a time): anything else is refused.
  double finite(const char* what);
  /// An integer in [lo, hi].
  int64_t range(const char* what, int64_t lo, int64_t hi);
  std::string str(const char* what);
  Vec2 vec2(const char* what);
  Pose2 pose(const char* what);
  Polygon2 polygon(const char* what);
  template <typename T>
  std::vector<T> pods(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    const uint64_t n = count(what, sizeof(T));
    std::vector<T> v(n);
    raw(v.data(), n * sizeof(T), what);
    return v;
  }
  /// A length for `what` whose elements take at least `min_bytes` each:
  /// refused when the record has not that much left.
  uint64_t count(const char* what, size_t min_bytes);
  /// Expects the section `name`.
  void section(const std::string& name);
  /// Expects the end of the payload.
  void end();
  [[noreturn]] void fail(const std::string& what) const;

 private:
  void raw(void* p, size_t n, const char* what);
  std::string data_;
  std::string file_;
  std::string section_;
  size_t pos_ = 0, end_ = 0;
  uint32_t version_ = 0;
};

/// Writes `data` to `path` atomically and durably (temporary, fsync,
/// rename, fsync of the directory). Throws InputError when it cannot.
void writeFileAtomically(const std::string& path, const std::string& data);
/// The whole file; throws InputError naming it when it cannot be read.
std::string readFile(const std::string& path);
/// fsync of a directory (after a rename into it).
void syncDirectory(const std::string& dir);

}  // namespace trolleybot
