// A bag recorded by trolleybot_sim_node during an explore-only mission over
// ROS, mapped again offline with `trolleybot map --bag`: the same rooms, and
// the band layer agrees on at least 99 % of the cells both maps call known.

#include <gtest/gtest.h>

#include <fstream>

#include "apps/params.h"
#include "tests/hw/ros/ros_support.h"
#include "tests/support/temp_dir.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot {
namespace {

using testsupport::Process;

TEST(RosBag, TheMapRebuiltFromARecordedBagIsTheOnlineMap) {
  testsupport::TempDir dir;
  const std::string bag = (dir.path() / "sweep.bag").string();
  const std::string online = (dir.path() / "online").string();
  const std::string offline = (dir.path() / "offline").string();
  Process sim({TROLLEYBOT_SIM_NODE_BIN, "_world:=" + std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml",
               "_pace:=lockstep", "_cmd_angle_instead_rotvel:=true", "_record_bag:=" + bag},
              dir.path() / "sim.log");
  Process node({TROLLEYBOT_NODE_BIN, "_pace:=lockstep", "_cmd_angle_instead_rotvel:=true",
                "_topics/joint_states:=/joint_states", "_autostart:=true", "_progress:=0",
                "_tree:=" + std::string(TROLLEYBOT_SOURCE_DIR) + "/trees/explore_only.xml", "_out:=" + online},
               dir.path() / "node.log");
  ASSERT_EQ(node.wait(240.0), 0) << node.output();
  sim.stop();  // closes the bag
  Process offline_map({TROLLEYBOT_BIN, "map", "--bag", bag, "-o", offline, "--quiet"}, dir.path() / "map.log");
  ASSERT_EQ(offline_map.wait(240.0), 0) << offline_map.output();
  EXPECT_NE(offline_map.output().find("cloud layout: organized 64 x 1024"), std::string::npos) << offline_map.output();

  const apps::Params p = apps::loadParams("");
  const world_model::HybridMapper a = world_model::HybridMapper::load(online + "/map", p.world_model, p.robot);
  const world_model::HybridMapper b = world_model::HybridMapper::load(offline + "/map", p.world_model, p.robot);
  const world_model::HybridMap& ma = a.map();
  const world_model::HybridMap& mb = b.map();
  EXPECT_GT(ma.scans, 50);
  EXPECT_GE(mb.scans, ma.scans);  // the bag holds every cloud, the mission mapped those before it ended
  // The same rooms: as many, of the same kinds, in the same places.
  ASSERT_EQ(ma.rooms.size(), mb.rooms.size());
  EXPECT_GE(ma.rooms.size(), 2u);
  for (const world_model::MapRoom& r : ma.rooms) {
    const int other = mb.roomAt(r.centroid);
    ASSERT_NE(other, 0) << "room " << r.id << " at (" << r.centroid.x() << ", " << r.centroid.y() << ")";
    EXPECT_EQ(mb.room(other)->corridor, r.corridor);
    EXPECT_LT((mb.room(other)->centroid - r.centroid).norm(), 0.5);
  }
  // The band layer, cell by cell where both know it.
  int both = 0, agree = 0;
  for (int y = 0; y < ma.band.height; ++y)
    for (int x = 0; x < ma.band.width; ++x) {
      const Vec2 c = ma.band.center(x, y);
      const Cell ca = ma.band.cells[static_cast<size_t>(y) * ma.band.width + x], cb = mb.band.at(c);
      if (ca == Cell::kUnknown || cb == Cell::kUnknown) continue;
      ++both;
      agree += ca == cb;
    }
  std::printf("band agreement: %d of %d cells both know (%.4f); rooms %zu and %zu; scans online %d, offline %d\n",
              agree, both, both ? static_cast<double>(agree) / both : 0.0, ma.rooms.size(), mb.rooms.size(), ma.scans,
              mb.scans);
  ASSERT_GT(both, 5000);
  EXPECT_GE(agree, 0.99 * both) << agree << " of " << both;
}

TEST(RosBag, ABadBagIsRefusedWithWhatIsWrong) {
  testsupport::TempDir dir;
  const std::string junk = (dir.path() / "junk.bag").string();
  std::ofstream(junk) << "not a bag\n";
  struct Case {
    std::vector<std::string> args;
    std::string expected;
  };
  for (const Case& c : {Case{{"--bag", (dir.path() / "missing.bag").string()}, "is not a file"},
                        Case{{"--bag", junk}, "is not a readable bag"},
                        Case{{"--bag", junk, "gen:office"}, "give a WORLD or --bag FILE.bag, not both"}}) {
    std::vector<std::string> argv{TROLLEYBOT_BIN, "map"};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    argv.push_back("-o");
    argv.push_back((dir.path() / "out").string());
    Process p(argv, dir.path() / "map.log");
    EXPECT_EQ(p.wait(60.0), 2) << p.output();
    EXPECT_NE(p.output().find(c.expected), std::string::npos) << p.output();
  }
}

}  // namespace
}  // namespace trolleybot
