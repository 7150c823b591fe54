// The journal's records: what is written is read back field by field, and a
// record that is truncated, corrupt, of another kind or too new is refused
// where it is read, naming the file, the byte and the section.

#include "common/archive.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "tests/support/temp_dir.h"

namespace trolleybot {
namespace {

std::string sample() {
  ArchiveWriter w("sample", 2);
  w.section("numbers");
  w.i32(-7);
  w.u64(1ULL << 40);
  w.f64(0.1);
  w.boolean(true);
  w.section("shapes");
  w.pose({1.0, 2.0, -0.5});
  w.polygon({{0, 0}, {1, 0}, {1, 1}});
  w.str("a reason, with spaces");
  w.pods(std::vector<uint8_t>{1, 0, 1, 1});
  return w.finish();
}

std::string errorOf(const std::string& data, const std::string& kind = "sample", uint32_t max_version = 2) {
  try {
    ArchiveReader r(data, "x/state.bin", kind, max_version);
    r.section("numbers");
    r.i32("a");
    r.u64("b");
    r.f64("c");
    r.boolean("d");
    r.section("shapes");
    r.pose("pose");
    r.polygon("polygon");
    r.str("reason");
    r.pods<uint8_t>("mask");
    r.end();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Archive, WhatIsWrittenIsReadBack) {
  ArchiveReader r(sample(), "x/state.bin", "sample", 2);
  EXPECT_EQ(r.version(), 2u);
  r.section("numbers");
  EXPECT_EQ(r.i32("a"), -7);
  EXPECT_EQ(r.u64("b"), 1ULL << 40);
  EXPECT_EQ(r.f64("c"), 0.1);
  EXPECT_TRUE(r.boolean("d"));
  r.section("shapes");
  const Pose2 p = r.pose("pose");
  EXPECT_EQ(p.x, 1.0);
  EXPECT_EQ(p.yaw, -0.5);
  EXPECT_EQ(r.polygon("polygon").size(), 3u);
  EXPECT_EQ(r.str("reason"), "a reason, with spaces");
  EXPECT_EQ(r.pods<uint8_t>("mask"), (std::vector<uint8_t>{1, 0, 1, 1}));
  r.end();
}

TEST(Archive, ATruncatedOrCorruptRecordIsRefusedWithItsFile) {
  const std::string good = sample();
  EXPECT_EQ(errorOf(good), "");
  // Cut anywhere: the checksum no longer matches (or there is no header).
  for (size_t cut : {size_t{3}, size_t{20}, good.size() / 2, good.size() - 1}) {
    const std::string e = errorOf(good.substr(0, cut));
    EXPECT_NE(e.find("x/state.bin"), std::string::npos) << cut << ": " << e;
    EXPECT_TRUE(e.find("truncated") != std::string::npos || e.find("TBJR") != std::string::npos) << e;
  }
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  EXPECT_NE(errorOf(flipped).find("checksum mismatch"), std::string::npos) << errorOf(flipped);
  EXPECT_NE(errorOf(good, "other").find("a 'sample' record where a 'other' record belongs"), std::string::npos);
  EXPECT_NE(errorOf(good, "sample", 1).find("version 2"), std::string::npos);
}

TEST(Archive, AReaderAskingForMoreThanWasWrittenNamesTheField) {
  ArchiveWriter w("sample", 1);
  w.section("numbers");
  w.i32(3);
  ArchiveReader r(w.finish(), "y.bin", "sample", 1);
  r.section("numbers");
  r.i32("first");
  try {
    r.f64("the missing one");
    FAIL() << "read past the end";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated reading the missing one"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("section numbers"), std::string::npos) << e.what();
  }
  // A length that runs past the record is refused before anything is allocated.
  ArchiveWriter v("sample", 1);
  v.u64(1ULL << 60);
  ArchiveReader rv(v.finish(), "z.bin", "sample", 1);
  EXPECT_THROW(rv.pods<double>("huge"), InputError);
}

TEST(Archive, AnAtomicWriteReplacesTheFileWhole) {
  testsupport::TempDir dir;
  const std::string f = dir.file("state.bin");
  writeFileAtomically(f, "first");
  writeFileAtomically(f, "second, longer");
  EXPECT_EQ(readFile(f), "second, longer");
  EXPECT_FALSE(std::filesystem::exists(f + ".tmp"));
  EXPECT_THROW(writeFileAtomically(dir.file("no/such/dir/x"), "x"), InputError);
  EXPECT_THROW(readFile(dir.file("missing")), InputError);
}

TEST(Archive, Crc32IsTheStandardOne) {
  // The check value of CRC-32/ISO-HDLC.
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  // Eight bytes at a time gives the bytewise CRC at every length, offset
  // and continuation (a CRC carried on over two calls).
  auto bytewise = [](const unsigned char* p, size_t n, uint32_t crc) {
    crc = ~crc;
    for (size_t i = 0; i < n; ++i) {
      crc ^= p[i];
      for (int k = 0; k < 8; ++k) crc = (crc & 1) ? 0xEDB88320u ^ (crc >> 1) : crc >> 1;
    }
    return ~crc;
  };
  std::vector<unsigned char> data(300);
  uint32_t seed = 11;
  for (unsigned char& c : data) c = static_cast<unsigned char>((seed = seed * 1664525u + 1013904223u) >> 24);
  for (size_t offset = 0; offset < 9; ++offset)
    for (size_t n = 0; n + offset <= data.size(); n += 7) {
      const uint32_t whole = crc32(data.data() + offset, n);
      ASSERT_EQ(whole, bytewise(data.data() + offset, n, 0)) << "offset " << offset << ", " << n << " bytes";
      const size_t half = n / 3;
      ASSERT_EQ(crc32(data.data() + offset + half, n - half, crc32(data.data() + offset, half)), whole);
    }
}

}  // namespace
}  // namespace trolleybot
