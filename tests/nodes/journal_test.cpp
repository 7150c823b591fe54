// The mission journal: a mission's state round-trips (trolleys, memory,
// events, the map), the writer keeps only the newest whole snapshot, and a
// kill at any step of a write leaves a journal that reads — while a
// truncated or corrupt one is refused naming the file (and CURRENT's line).

#include "nodes/journal.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/mission_fixture.h"
#include "tests/support/temp_dir.h"

namespace trolleybot::nodes {
namespace {

namespace fs = std::filesystem;
using testsupport::MissionFixture;
using testsupport::oneRoom;
using testsupport::TempDir;

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Journal, TheMissionsStateRoundTrips) {
  MissionFixture f(oneRoom({{6.0, 3.0, 0.0}}));
  f.look(1.0);
  f.see({{6.0, 3.0, 0.0}});
  ASSERT_EQ(f.ctx.trolleys.trolleys().size(), 1u);
  f.ctx.trolleys.setState(0, skills::KnownTrolley::State::kFailed, 2.0, "three grasps failed");
  f.ctx.trolleys.find(0)->lidar_seen = true;
  f.ctx.trolleys.find(0)->lidar_looked = true;
  f.ctx.trolleys.find(0)->arrival = skills::KnownTrolley::Arrival::kPut;
  f.ctx.trolleys.find(0)->gone_at = 7.25;  // round-trips as it is (version 8)
  f.ctx.memory.giveUpFrontier({4.0, 1.0}, true);
  f.ctx.memory.putOffProposal(3, 1.0, 2, 30.0);
  f.ctx.log("something happened");
  f.ctx.held_load = {1.38, 0.01, -0.005};  // where the last grasp put its load
  f.ctx.search.planned_for = 1;            // a search for one moved trolley, half done
  f.ctx.search.planned_at = 412.5;
  f.ctx.search.missing = 1;
  f.ctx.search.viewpoints = {{2.0, 3.0}, {7.5, 3.0}, {12.0, 4.5}};
  f.ctx.search.looked = {1, 0, 1};
  MissionTally tally;
  tally.distance = 12.5;
  tally.ticks = 40;
  tally.node_counts["Grasp"].failed = 3;
  ArchiveWriter w("mission", kMissionStateVersion);
  saveMissionState(f.ctx, tally, w);
  std::ostringstream text, bin;
  f.ctx.mapper.finishLayout();
  f.ctx.mapper.write(text, bin);
  const std::string saved = w.finish();

  MissionFixture g(oneRoom({{6.0, 3.0, 0.0}}));
  ArchiveReader r(saved, "mission.bin", "mission", kMissionStateVersion);
  const ResumedState s = loadMissionState(g.ctx, r);
  EXPECT_EQ(s.tally.distance, 12.5);
  EXPECT_EQ(s.tally.ticks, 40);
  EXPECT_EQ(s.tally.node_counts.at("Grasp").failed, 3);
  ASSERT_EQ(g.ctx.trolleys.trolleys().size(), 1u);
  const skills::KnownTrolley& k = g.ctx.trolleys.trolleys()[0];
  EXPECT_EQ(k.state, skills::KnownTrolley::State::kFailed);
  EXPECT_EQ(k.reason, "three grasps failed");
  EXPECT_TRUE(k.lidar_seen);
  EXPECT_TRUE(k.lidar_looked);
  EXPECT_EQ(k.arrival, skills::KnownTrolley::Arrival::kPut);
  EXPECT_EQ(k.gone_at, 7.25);
  EXPECT_NEAR(k.pose.x, 6.0, 0.3);
  EXPECT_TRUE(g.ctx.memory.frontierGivenUp({4.0, 1.0}));
  EXPECT_EQ(g.ctx.memory.failedFrontiers().size(), 1u);
  EXPECT_TRUE(g.ctx.memory.proposalPutOff(3, 10.0));
  EXPECT_EQ(g.ctx.events.back().what, "something happened");
  EXPECT_EQ(g.ctx.held_load.x, 1.38);
  EXPECT_EQ(g.ctx.held_load.y, 0.01);
  EXPECT_EQ(g.ctx.held_load.yaw, -0.005);
  EXPECT_EQ(g.ctx.search.planned_for, 1);
  EXPECT_EQ(g.ctx.search.planned_at, 412.5);
  EXPECT_EQ(g.ctx.search.missing, 1);
  ASSERT_EQ(g.ctx.search.viewpoints.size(), 3u);
  EXPECT_EQ(g.ctx.search.viewpoints[1].x(), 7.5);
  EXPECT_EQ(g.ctx.search.looked, (std::vector<char>{1, 0, 1}));
  // The map: what the mission saw, read back as it was written.
  std::istringstream t2(text.str()), b2(bin.str());
  const world_model::HybridMapper m =
      world_model::HybridMapper::read(t2, "hybrid_map.txt", b2, "layers.bin", f.ctx.mapper.options(), f.ctx.model);
  EXPECT_EQ(m.map().scans, f.ctx.mapper.map().scans);
  EXPECT_TRUE(m.map().band.cells == f.ctx.mapper.map().band.cells);
  EXPECT_EQ(m.map().proposals.size(), f.ctx.mapper.map().proposals.size());
  // A new trolley after the load gets a new id (the registry's next id came along).
  g.see({{3.0, 1.5, 0.0}});
  ASSERT_EQ(g.ctx.trolleys.trolleys().size(), 2u);
  EXPECT_EQ(g.ctx.trolleys.trolleys()[1].id, 1);
}

SnapshotFiles files(const std::string& tag) {
  return {{"mission.bin", "mission " + tag}, {"layers.bin", std::string(1000, 'x') + tag}};
}

TEST(Journal, TheWriterKeepsTheNewestWholeSnapshot) {
  TempDir dir;
  const std::string j = dir.file("journal");
  {
    JournalWriter w(j);
    for (int i = 0; i < 3; ++i) {
      w.submit(files(std::to_string(i)), i * 10.0);
      w.flush();
    }
    EXPECT_EQ(w.stats().written, 3);
  }
  std::optional<JournalSnapshot> s = readNewestSnapshot(j);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->sequence, 3);
  EXPECT_EQ(s->stamp, 20.0);
  EXPECT_EQ(s->file("mission.bin"), "mission 2");
  int snapshots = 0;
  for (const auto& e : fs::directory_iterator(j)) snapshots += e.path().filename().string().rfind("snap-", 0) == 0;
  EXPECT_EQ(snapshots, 1) << "older snapshots are removed once CURRENT names the new one";
  // A writer on the same journal (a resumed mission) numbers on.
  {
    JournalWriter w(j);
    w.submit(files("resumed"), 30.0);
  }  // the destructor writes what is waiting
  EXPECT_EQ(readNewestSnapshot(j)->sequence, 4);
  EXPECT_FALSE(readNewestSnapshot(dir.file("empty")).has_value()) << "no CURRENT: no snapshot yet";
}

TEST(Journal, AKillInTheMiddleOfAWriteLeavesTheOldSnapshot) {
  TempDir dir;
  const std::string j = dir.file("journal");
  {
    JournalWriter w(j);
    w.submit(files("old"), 5.0);
  }
  // Killed while the next snapshot was being written: its directory is
  // half there (a temporary with one file, a file's own temporary), or
  // renamed into place before CURRENT was replaced.
  fs::create_directories(j + "/snap-000002.tmp");
  std::ofstream(j + "/snap-000002.tmp/mission.bin") << "half";
  std::ofstream(j + "/CURRENT.tmp") << "trolleybot-journal-current 1\nsnap";
  fs::create_directories(j + "/snap-000003");
  std::ofstream(j + "/snap-000003/mission.bin") << "mission new";
  std::optional<JournalSnapshot> s = readNewestSnapshot(j);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->sequence, 1);
  EXPECT_EQ(s->file("mission.bin"), "mission old");
  // The next write clears the leftovers.
  {
    JournalWriter w(j);
    w.submit(files("next"), 15.0);
  }
  EXPECT_EQ(readNewestSnapshot(j)->file("mission.bin"), "mission next");
  EXPECT_FALSE(fs::exists(j + "/snap-000002.tmp"));
}

TEST(Journal, ATruncatedOrCorruptJournalIsRefusedWhereItIsWrong) {
  TempDir dir;
  const std::string j = dir.file("journal");
  {
    JournalWriter w(j);
    w.submit(files("a"), 5.0);
  }
  const std::string snap = j + "/snap-000001";
  const std::string layers = readFile(snap + "/layers.bin");
  std::ofstream(snap + "/layers.bin", std::ios::binary) << layers.substr(0, 500);
  std::string e = errorOf([&] { readNewestSnapshot(j); });
  EXPECT_NE(e.find("snap-000001/layers.bin"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  std::string flipped = layers;
  flipped[10] = 'y';
  std::ofstream(snap + "/layers.bin", std::ios::binary) << flipped;
  e = errorOf([&] { readNewestSnapshot(j); });
  EXPECT_NE(e.find("corrupt"), std::string::npos) << e;
  fs::remove(snap + "/layers.bin");
  e = errorOf([&] { readNewestSnapshot(j); });
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
  // CURRENT cut short: its line is named.
  const std::string current = readFile(j + "/CURRENT");
  std::ofstream(j + "/CURRENT") << current.substr(0, current.find("file"));
  e = errorOf([&] { readNewestSnapshot(j); });
  EXPECT_NE(e.find("CURRENT:4"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
}

// ---------------------------------------------------------------- deltas

/// A map-like file: `size` bytes of a fixed pseudo-random pattern.
std::string patterned(size_t size, uint32_t seed) {
  std::string s(size, '\0');
  for (char& c : s) {
    seed = seed * 1664525u + 1013904223u;
    c = static_cast<char>(seed >> 24);
  }
  return s;
}

JournalOptions smallDeltas() {
  JournalOptions o;
  o.chunk = 512;
  o.min_delta_file = 4096;
  o.max_chain = 4;
  return o;
}

int snapshotsIn(const std::string& j) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(j)) n += e.path().filename().string().rfind("snap-", 0) == 0;
  return n;
}

TEST(Journal, ALargeFileIsWrittenAsItsChangesAndReadBackWhole) {
  TempDir dir;
  const std::string j = dir.file("journal");
  std::string layers = patterned(64 * 1024, 7);
  std::vector<std::string> versions;
  JournalWriter w(j, smallDeltas());
  for (int i = 0; i < 4; ++i) {
    // A few cells change (a scan's worth), and once the grid grows and once
    // it shrinks (the map's bounds).
    layers[1000 + 3000 * i] ^= 0x5a;
    layers[40000 + 77 * i] ^= 0x11;
    if (i == 2) layers += patterned(700, 9);
    if (i == 3) layers.resize(layers.size() - 300);
    versions.push_back(layers);
    w.submit({{"mission.bin", "mission " + std::to_string(i)}, {"layers.bin", layers}}, i * 10.0);
    w.flush();
    std::optional<JournalSnapshot> s = readNewestSnapshot(j);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->file("layers.bin"), layers) << "snapshot " << i << " reads back as it was handed over";
    EXPECT_EQ(s->file("mission.bin"), "mission " + std::to_string(i));
  }
  const JournalWriter::Stats st = w.stats();
  ASSERT_EQ(st.written_bytes.size(), 4u);
  EXPECT_GT(st.written_bytes[0], 64 * 1024) << "the first snapshot is whole";
  for (size_t i = 1; i < 4; ++i)
    EXPECT_LT(st.written_bytes[i], 4 * 1024) << "snapshot " << i << ": two or three changed chunks of 512 bytes";
  EXPECT_EQ(st.deltas, 3);
  EXPECT_TRUE(fs::exists(j + "/snap-000004/layers.bin.delta"));
  EXPECT_FALSE(fs::exists(j + "/snap-000004/layers.bin"));
  EXPECT_TRUE(fs::exists(j + "/snap-000001/layers.bin")) << "the chain's base stays";
  EXPECT_FALSE(fs::exists(j + "/snap-000001/mission.bin")) << "what no chain reads goes";
  EXPECT_EQ(snapshotsIn(j), 4);
}

TEST(Journal, AChainIsCutWhenItIsLongOrADeltaIsLarge) {
  TempDir dir;
  const std::string j = dir.file("journal");
  std::string layers = patterned(16 * 1024, 3);
  JournalWriter w(j, smallDeltas());  // max_chain 4
  for (int i = 0; i < 6; ++i) {
    layers[100 * i] ^= 1;
    w.submit({{"layers.bin", layers}}, i);
    w.flush();
  }
  // Whole, four deltas, whole again: the older chain is gone.
  EXPECT_TRUE(fs::exists(j + "/snap-000006/layers.bin"));
  EXPECT_EQ(snapshotsIn(j), 1);
  EXPECT_EQ(w.stats().deltas, 4);
  // More than half the file changed: whole, though the chain is short.
  layers = patterned(16 * 1024, 4);
  w.submit({{"layers.bin", layers}}, 7);
  w.flush();
  EXPECT_TRUE(fs::exists(j + "/snap-000007/layers.bin"));
  EXPECT_EQ(readNewestSnapshot(j)->file("layers.bin"), layers);
  // A small file is always whole.
  w.submit({{"layers.bin", layers}, {"small.bin", std::string(100, 's')}}, 8);
  w.flush();
  EXPECT_TRUE(fs::exists(j + "/snap-000008/small.bin"));
  EXPECT_TRUE(fs::exists(j + "/snap-000008/layers.bin.delta")) << "nothing changed: an empty delta";
  // A writer on the journal again (a resumed mission) starts its chain whole.
  JournalWriter again(j, smallDeltas());
  again.submit({{"layers.bin", layers}}, 9);
  again.flush();
  EXPECT_TRUE(fs::exists(j + "/snap-000009/layers.bin"));
  EXPECT_EQ(snapshotsIn(j), 1);
}

TEST(Journal, ABrokenChainOfDeltasIsRefusedNamingTheFile) {
  TempDir dir;
  const std::string j = dir.file("journal");
  std::string layers = patterned(16 * 1024, 5);
  {
    JournalWriter w(j, smallDeltas());
    for (int i = 0; i < 3; ++i) {
      layers[5000 + i] ^= 1;
      w.submit({{"layers.bin", layers}}, i);
      w.flush();
    }
  }
  ASSERT_EQ(readNewestSnapshot(j)->file("layers.bin"), layers);
  const std::string base = j + "/snap-000001/layers.bin";
  const std::string original = readFile(base);
  // The base changed under the chain: named, with what the delta expected.
  std::string flipped = original;
  flipped[9] ^= 1;
  std::ofstream(base, std::ios::binary) << flipped;
  std::string e = errorOf([&] { readNewestSnapshot(j); });
  EXPECT_NE(e.find("snap-000001/layers.bin"), std::string::npos) << e;
  EXPECT_NE(e.find("is not the file its delta was made from"), std::string::npos) << e;
  // The base gone.
  fs::remove(base);
  e = errorOf([&] { readNewestSnapshot(j); });
  EXPECT_NE(e.find("snap-000001/layers.bin"), std::string::npos) << e;
  EXPECT_NE(e.find("missing"), std::string::npos) << e;
  EXPECT_NE(e.find("snap-000002/layers.bin.delta"), std::string::npos) << "who needs it: " << e;
  std::ofstream(base, std::ios::binary) << original;
  // A delta in the middle of the chain corrupt: its record's checksum.
  const std::string middle = j + "/snap-000002/layers.bin.delta";
  std::string d = readFile(middle);
  d[d.size() / 2] ^= 1;
  std::ofstream(middle, std::ios::binary) << d;
  e = errorOf([&] { readNewestSnapshot(j); });
  EXPECT_NE(e.find("snap-000002/layers.bin.delta"), std::string::npos) << e;
}

TEST(Journal, AJournalOfTheFirstFormatIsStillRead) {
  // Written before snapshots were incremental: every file whole, and no
  // "delta" lines allowed in it.
  TempDir dir;
  const std::string j = dir.file("journal");
  fs::create_directories(j + "/snap-000007");
  const std::string data = "mission v1";
  std::ofstream(j + "/snap-000007/mission.bin", std::ios::binary) << data;
  std::ofstream(j + "/CURRENT")
      << "trolleybot-journal-current 1\nsnapshot snap-000007\nstamp 0x1.4p+3\nfile mission.bin " << data.size() << ' '
      << crc32(data.data(), data.size()) << "\nend\n";
  std::optional<JournalSnapshot> s = readNewestSnapshot(j);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->sequence, 7);
  EXPECT_EQ(s->stamp, 10.0);
  EXPECT_EQ(s->file("mission.bin"), data);
  std::ofstream(j + "/CURRENT")
      << "trolleybot-journal-current 1\nsnapshot snap-000007\nstamp 0x1.4p+3\ndelta mission.bin " << data.size() << ' '
      << crc32(data.data(), data.size()) << " 1 1\nend\n";
  const std::string e = errorOf([&] { readNewestSnapshot(j); });
  EXPECT_NE(e.find("CURRENT:4"), std::string::npos) << e;
  EXPECT_NE(e.find("expected 'file NAME SIZE CRC32'"), std::string::npos) << e;
}

TEST(Journal, ADeltaRecordWhoseChunksDoNotTileItsFileIsRefused) {
  const std::string base = patterned(2000, 1);
  std::string next = base;
  next[600] ^= 1;
  next += "tail";
  const JournalDelta good = makeJournalDelta("snap-000001", base, crc32(base.data(), base.size()), next, 512);
  ASSERT_EQ(good.chunks.size(), 2u) << "chunk 1 changed, chunk 3 reaches past the base's end";
  EXPECT_EQ(applyJournalDelta(readJournalDelta(writeJournalDelta(good), "d"), base, "b"), next);
  auto refused = [](JournalDelta d) { return errorOf([&] { readJournalDelta(writeJournalDelta(d), "x.delta"); }); };
  JournalDelta d = good;
  std::swap(d.chunks[0], d.chunks[1]);
  EXPECT_NE(refused(d).find("out of order"), std::string::npos) << refused(d);
  d = good;
  d.chunks.pop_back();
  EXPECT_NE(refused(d).find("chunk 3 reaches past the base's end and is missing"), std::string::npos) << refused(d);
  d = good;
  d.chunks[0].second.pop_back();
  EXPECT_NE(refused(d).find("has 511 bytes, expected 512"), std::string::npos) << refused(d);
  d = good;
  d.chunks[1].first = 9;
  EXPECT_NE(refused(d).find("past the file's 4 chunks"), std::string::npos) << refused(d);
  d = good;
  d.base = "layers";
  EXPECT_NE(refused(d).find("not a snapshot's name"), std::string::npos) << refused(d);
  d = good;
  d.chunk = 0;
  EXPECT_NE(refused(d).find("chunk size 0"), std::string::npos) << refused(d);
  // Applied to another base: refused naming it.
  const std::string e = errorOf([&] { applyJournalDelta(good, base + "x", "snap-000001/layers.bin"); });
  EXPECT_NE(e.find("snap-000001/layers.bin"), std::string::npos) << e;
}

}  // namespace
}  // namespace trolleybot::nodes
