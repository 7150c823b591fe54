#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "common/errors.h"
#include "hw/sim/coverage.h"
#include "hw/sim/floor_grid.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"
#include "tests/support/temp_dir.h"

namespace trolleybot::hw::sim {
namespace {

const std::string kIpa = std::string(TROLLEYBOT_SHARED_DATA) + "/floorplans/ipa/";
const std::string kSdf = std::string(TROLLEYBOT_SHARED_DATA) + "/gazebo/turtlebot3_house.sdf";

#define REQUIRE_DATA(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found: " << (path)

/// Free area of the image itself: white pixels times the pixel area.
double imageFreeArea(const std::string& png, double res) {
  const cv::Mat img = cv::imread(png, cv::IMREAD_GRAYSCALE);
  return cv::countNonZero(img > 250) * res * res;
}

class IpaImport : public ::testing::TestWithParam<std::string> {};

TEST_P(IpaImport, ExtrudesWallsWithTheImagesFreeAreaAndExtent) {
  const std::string png = kIpa + GetParam() + ".png";
  REQUIRE_DATA(png);
  ImportOptions opt;
  opt.resolution = 0.05;
  opt.trolleys = 2;
  const World w = importImage(png, opt);
  const cv::Mat img = cv::imread(png, cv::IMREAD_GRAYSCALE);
  EXPECT_NEAR(w.bounds_max.x() - w.bounds_min.x(), img.cols * 0.05, 1e-6);
  EXPECT_NEAR(w.bounds_max.y() - w.bounds_min.y(), img.rows * 0.05, 1e-6);
  int walls = 0;
  for (const auto& s : w.solids) walls += s.label == PointClass::kWall;
  EXPECT_GT(walls, 20);
  const double image_free = imageFreeArea(png, 0.05);
  const FloorGrid grid(w, 0.05, false);
  EXPECT_NEAR(grid.freeArea(), image_free, 0.03 * image_free);
  EXPECT_EQ(w.trolleys.size(), 2u);
  // Start and dock are on free floor.
  EXPECT_TRUE(grid.isFree(grid.cellIndex(w.start.position())));
  EXPECT_TRUE(grid.isFree(grid.cellIndex(w.dock.pose.position())));
}

INSTANTIATE_TEST_SUITE_P(Buildings, IpaImport,
                         ::testing::Values("lab_a_scan", "lab_ipa", "office_a", "office_e", "Freiburg52_scan"));

TEST(IpaImport, FurnitureGreyBecomesLowObstacles) {
  const std::string png = kIpa + "office_a_furnitures.png";
  REQUIRE_DATA(png);
  ImportOptions opt;
  opt.furniture_height = 0.8;
  const World w = importImage(png, opt);
  int furniture = 0;
  for (const auto& s : w.solids) {
    if (s.label != PointClass::kObstacle) continue;
    ++furniture;
    EXPECT_DOUBLE_EQ(s.z_max, 0.8);
  }
  EXPECT_GT(furniture, 10);
  // The furnished map has less free floor than the bare one.
  const World bare = importImage(kIpa + "office_a.png", opt);
  EXPECT_LT(FloorGrid(w, 0.05, false).freeArea(), FloorGrid(bare, 0.05, false).freeArea());
}

TEST(IpaImport, GroundTruthRoomsComeFromTheSegmentationNextToThePlan) {
  const std::string png = kIpa + "office_d_furnitures.png";
  REQUIRE_DATA(png);
  const World w = importImage(png, ImportOptions{});
  ASSERT_EQ(w.rooms.size(), 25u);  // the regions of at least 0.5 m² in office_d_gt_segmentation.png
  // Each room is a polygon inside the plan.
  double total = 0.0;
  for (const auto& r : w.rooms) {
    ASSERT_GE(r.polygon.size(), 3u);
    const double area = std::abs(signedArea(r.polygon));
    EXPECT_GT(area, 0.5);
    total += area;
    for (const Vec2& v : r.polygon) {
      EXPECT_GE(v.x(), w.bounds_min.x() - 1e-9);
      EXPECT_LE(v.y(), w.bounds_max.y() + 1e-9);
    }
  }
  // The rooms cover most of the plan's floor (separator lines and doorways excepted).
  EXPECT_GT(total, 0.8 * FloorGrid(importImage(kIpa + "office_d.png", ImportOptions{}), 0.05, false).freeArea());
  // The bare plan takes the same ground truth.
  EXPECT_EQ(importImage(kIpa + "office_d.png", ImportOptions{}).rooms.size(), 25u);
}

TEST(RosMapImport, ReadsMapServerYamlWithOrigin) {
  const std::string png = kIpa + "lab_ipa.png";
  REQUIRE_DATA(png);
  const testsupport::TempDir tmp;
  const auto& dir = tmp.path();
  const auto yaml = dir / "map.yaml";
  std::ofstream(yaml) << "image: " << png << "\nresolution: 0.05\norigin: [-10.0, -5.0, 0.0]\n"
                      << "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const World w = loadWorld(yaml.string() + "?ceiling=2.8");
  EXPECT_NEAR(w.bounds_min.x(), -10.0, 1e-9);
  EXPECT_NEAR(w.bounds_min.y(), -5.0, 1e-9);
  EXPECT_DOUBLE_EQ(w.default_ceiling, 2.8);
  const double image_free = imageFreeArea(png, 0.05);
  EXPECT_NEAR(FloorGrid(w, 0.05, false).freeArea(), image_free, 0.03 * image_free);

  std::ofstream(yaml) << "image: missing.png\nresolution: 0.05\norigin: [0, 0, 0]\n";
  EXPECT_THROW(loadWorld(yaml.string()), InputError);
  std::ofstream(yaml) << "image: " << png << "\nresolution: 0.05\norigin: [0, 0, 0]\nnegat: 1\n";
  try {
    loadWorld(yaml.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("negat"), std::string::npos) << e.what();
  }
}

TEST(ImageImport, UnreadableImageIsAnInputError) {
  const testsupport::TempDir tmp;
  const auto path = tmp.path() / "trolleybot_not_an_image.png";
  std::ofstream(path) << "this is not a png";
  try {
    loadWorld(path.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not a PNG or PGM image"), std::string::npos) << e.what();
  }
}

TEST(SdfImport, TurtlebotHouseBoxesWithComposedPoses) {
  REQUIRE_DATA(kSdf);
  int skipped = 0;
  ImportOptions opt;
  opt.ceiling = 0.0;  // auto: the tallest wall
  const World w = importSdf(kSdf, opt, &skipped);
  int walls = 0;
  for (const auto& s : w.solids) walls += s.label == PointClass::kWall;
  EXPECT_GT(walls, 30);
  EXPECT_GT(skipped, 0);  // the furniture meshes
  EXPECT_NEAR(w.default_ceiling, 2.5, 1e-6);
  // Wall_101 is a 4.5 m x 0.15 m box at (-0.05, 3.1) turned by -90°: it runs along y.
  bool found = false;
  for (const auto& s : w.solids) {
    if ((s.center - Vec2(-0.05, 3.1)).norm() < 1e-6 && std::abs(2 * s.half_extent.x() - 4.5) < 1e-6) {
      found = true;
      const Polygon2 fp = s.footprint();
      double ymin = 1e9, ymax = -1e9;
      for (const auto& v : fp) {
        ymin = std::min(ymin, v.y());
        ymax = std::max(ymax, v.y());
      }
      EXPECT_NEAR(ymax - ymin, 4.5, 1e-3);
    }
  }
  EXPECT_TRUE(found);
  // The house spans roughly 15 m x 10 m.
  const Vec2 ext = w.bounds_max - w.bounds_min;
  EXPECT_GT(ext.x(), 10.0);
  EXPECT_LT(ext.x(), 25.0);
  EXPECT_GT(ext.y(), 7.0);
  EXPECT_LT(ext.y(), 20.0);
  // The importer's start pose is free for the robot's whole body (a table
  // top 1 m up once made it collide) and inside the building.
  EXPECT_TRUE(worldProblems(w).empty()) << worldProblems(w).front().what;
  EXPECT_EQ(poseProblem(w, w.start, BaseOptions{}), "");
  EXPECT_NO_THROW(Simulator(w, SimOptions{}, 1));
}

TEST(SdfImport, AStartCanBeGivenAndIsChecked) {
  REQUIRE_DATA(kSdf);
  const World chosen = loadWorld(kSdf);
  char spec[256];
  std::snprintf(spec, sizeof spec, "%s?start=%.17g,%.17g,1.0", kSdf.c_str(), chosen.start.x, chosen.start.y);
  const World given = loadWorld(spec);
  EXPECT_EQ(given.start.x, chosen.start.x);
  EXPECT_EQ(given.start.yaw, 1.0);
  EXPECT_TRUE(worldProblems(given).empty());
  for (const char* bad : {"?start=-30,1,0", "?start=1,2", "?start=a,b,c"}) {
    try {
      loadWorld(kSdf + bad);
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("start"), std::string::npos) << e.what();
    }
  }
}

TEST(IpaImport, TheStartIsInsideTheBuilding) {
  // The plans' white surroundings are floor too; the start must not be there.
  for (const char* name : {"lab_ipa_furnitures", "office_a_furnitures", "office_e", "Freiburg79_scan"}) {
    const std::string png = kIpa + std::string(name) + ".png";
    REQUIRE_DATA(png);
    ImportOptions opt;
    const World w = importImage(png, opt);
    EXPECT_TRUE(worldProblems(w).empty()) << name << ": " << worldProblems(w).front().what;
    // Reachable floor from the start is a building's, not the page around it.
    const CoverageTracker cov(w, 0.1);
    const double page = (w.bounds_max - w.bounds_min).prod();
    EXPECT_LT(cov.reachableArea(), 0.8 * page) << name;
    EXPECT_GT(cov.reachableArea(), 50.0) << name;
  }
}

TEST(IpaImport, TheStartIsNotInsideARingOfChairs) {
  // A 10 m x 8 m room whose middle is a 5 m square of open floor ringed by
  // chair legs (two-pixel dots 0.7 m apart): the most open spot is inside
  // the ring, but the robot could never drive out of it. The start must be
  // outside, where the rest of the room is.
  const testsupport::TempDir tmp;
  const auto& dir = tmp.path();
  const double res = 0.05;
  cv::Mat bare(static_cast<int>(8.0 / res), static_cast<int>(10.0 / res), CV_8UC1, cv::Scalar(255));
  for (int r = 0; r < bare.rows; ++r)
    for (int c = 0; c < bare.cols; ++c)
      if (std::min({r, c, bare.rows - 1 - r, bare.cols - 1 - c}) < 4) bare.at<uint8_t>(r, c) = 0;
  cv::Mat furnished = bare.clone();
  const Vec2 lo(2.5, 1.5), hi(7.5, 6.5);
  auto dot = [&](const Vec2& p) {
    const int c = static_cast<int>(p.x() / res), r = furnished.rows - 1 - static_cast<int>(p.y() / res);
    furnished(cv::Rect(c, r - 1, 2, 2)).setTo(128);
  };
  for (double t = 0.0; t <= 5.0 + 1e-9; t += 0.7) {
    dot({lo.x() + t, lo.y()});
    dot({lo.x() + t, hi.y()});
    dot({lo.x(), lo.y() + t});
    dot({hi.x(), lo.y() + t});
  }
  const std::string base = (dir / "ring").string();
  ASSERT_TRUE(cv::imwrite(base + ".png", bare));
  ASSERT_TRUE(cv::imwrite(base + "_furnitures.png", furnished));
  ImportOptions opt;
  opt.resolution = res;
  const World w = importImage(base + "_furnitures.png", opt);
  auto inside_ring = [&](const Vec2& p) {
    return p.x() > lo.x() && p.x() < hi.x() && p.y() > lo.y() && p.y() < hi.y();
  };
  EXPECT_FALSE(inside_ring(w.start.position())) << w.start.x << ", " << w.start.y;
  EXPECT_FALSE(inside_ring(w.dock.pose.position())) << w.dock.pose.x << ", " << w.dock.pose.y;
  const auto problems = worldProblems(w);
  EXPECT_TRUE(problems.empty()) << problems.front().what;
}

TEST(SdfImport, NoBoxesAndBrokenXmlAreInputErrors) {
  const testsupport::TempDir tmp;
  const auto& dir = tmp.path();
  const auto none = dir / "trolleybot_nobox.sdf";
  std::ofstream(none) << "<?xml version='1.0'?>\n<sdf version='1.6'><world name='w'><model name='m'><link name='l'>"
                         "<collision name='c'><geometry><sphere><radius>1</radius></sphere></geometry></collision>"
                         "</link></model></world></sdf>\n";
  try {
    importSdf(none.string(), ImportOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no <box>"), std::string::npos) << e.what();
  }
  const auto broken = dir / "trolleybot_broken.sdf";
  std::ofstream(broken) << "<?xml version='1.0'?>\n<sdf>\n<world>\n<model>\n</world>\n</sdf>\n";
  try {
    importSdf(broken.string(), ImportOptions{});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trolleybot_broken.sdf:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace trolleybot::hw::sim
