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

}  // namespace
}  // namespace trolleybot::nodes
