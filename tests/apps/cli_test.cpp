// End-to-end checks of the trolleybot executable: outputs, exit codes, messages.

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <sstream>
#include <string>

#include <unistd.h>

#include <regex>

#include "tests/support/temp_dir.h"

namespace {

using trolleybot::testsupport::TempDir;

struct CmdResult {
  int code;
  std::string out;
};

CmdResult run(const std::string& args) {
  const std::string cmd = std::string(TROLLEYBOT_BIN) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe.get())) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe.release());
  return {WEXITSTATUS(status), out};
}

/// Per test and process, so that tests run in parallel, or two checkouts
/// testing at once, never share an output.
std::string tmp(const std::string& name) {
  // A static owner: the last test's directory goes when the process ends.
  static std::unique_ptr<TempDir> dir;
  static std::string owner;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "";
  if (!dir || owner != test) {
    dir.reset();
    dir = std::make_unique<TempDir>();
    owner = test;
  }
  return dir->file(name);
}

/// Width and height of a PNG file (0, 0 when it is not one).
std::pair<int, int> pngSize(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  unsigned char h[24] = {0};
  f.read(reinterpret_cast<char*>(h), 24);
  if (!f || h[1] != 'P' || h[2] != 'N' || h[3] != 'G') return {0, 0};
  auto be = [&](int o) { return (h[o] << 24) | (h[o + 1] << 16) | (h[o + 2] << 8) | h[o + 3]; };
  return {be(16), be(20)};
}

/// One line, "trolleybot <command>: error: ...", and nothing else.
void expectOneErrorLine(const CmdResult& r, const std::string& command, const std::string& fragment) {
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(r.out.rfind(command + ": error: ", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find(fragment), std::string::npos) << "'" << fragment << "' not in: " << r.out;
}

TEST(Cli, HelpExitsZeroAndListsCommands) {
  const CmdResult r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("sim"), std::string::npos);
  const CmdResult s = run("sim --help");
  EXPECT_EQ(s.code, 0);
  EXPECT_NE(s.out.find("render WORLD"), std::string::npos);
  EXPECT_NE(s.out.find("gen:terminal"), std::string::npos);
}

TEST(Cli, RenderWritesAPng) {
  const std::string out = tmp("trolleybot_cli_world.png");
  std::filesystem::remove(out);
  const CmdResult r = run("sim render 'gen:terminal?seed=3&trolleys=8' -o " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(std::filesystem::exists(out));
  EXPECT_GT(std::filesystem::file_size(out), 5000u);
}

TEST(Cli, ScanWritesAnOrganizedLabelledPcd) {
  const std::string out = tmp("trolleybot_cli_scan.pcd");
  const CmdResult r = run("sim scan 'gen:office?seed=1&trolleys=4' --pose 3,10,0 -o " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  pcl::PointCloud<pcl::PointXYZL> cloud;
  ASSERT_EQ(pcl::io::loadPCDFile(out, cloud), 0);
  EXPECT_EQ(cloud.width, 1024u);
  EXPECT_EQ(cloud.height, 64u);
  int floor = 0, walls = 0, valid = 0;
  for (const auto& p : cloud.points) {
    if (!std::isfinite(p.x)) continue;
    ++valid;
    floor += p.label == 1;
    walls += p.label == 3;
  }
  EXPECT_GT(valid, 30000);
  EXPECT_GT(floor, 1000);
  EXPECT_GT(walls, 1000);
}

TEST(Cli, EvalObjectsScoresProposalsAndTheObstacleLayer) {
  const std::string png = tmp("objects") + "/map.png";
  const CmdResult r = run("eval objects 'gen:office?seed=2&trolleys=4' --sweep --seconds 90 --png " + png);
  ASSERT_EQ(r.code, 0) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("obstacle precision: ([0-9.]+)"))) << r.out;
  EXPECT_GT(std::stod(m[1]), 0.7) << r.out;  // the layer lies on the furniture
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("obstacle recall: ([0-9.]+)"))) << r.out;
  EXPECT_GT(std::stod(m[1]), 0.5) << r.out;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("layer polygons: ([0-9]+)"))) << r.out;
  EXPECT_GT(std::stoi(m[1]), 3);
  EXPECT_TRUE(std::regex_search(r.out, std::regex("proposal recall: [0-9.]+ \\([0-9]+/[0-9]+ trolleys"))) << r.out;
  const auto [w, h] = pngSize(png);
  EXPECT_GE(w, 400);
  // A world that does not parse: one line, exit 2.
  const CmdResult bad = run("eval objects 'gen:nowhere' --sweep");
  EXPECT_EQ(bad.code, 2) << bad.out;
}

TEST(Cli, DemoRunsTheHybridMapAlongTheSweepAndWritesItsReport) {
  const std::string out = tmp("demo");
  const CmdResult r = run("demo --world 'gen:office?seed=2&trolleys=2' --seconds 20 --quiet --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  // One scan a second of simulated time: 20 or 21 scans in 20 s.
  const std::regex scans("hybrid map: ([0-9]+) scans, median ([0-9.]+) ms segmentation");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, scans)) << r.out;
  EXPECT_GE(std::stoi(m[1]), 20);
  EXPECT_LE(std::stoi(m[1]), 21);
  EXPECT_GT(std::stod(m[2]), 0.0);
  // Every picture decodes as a PNG of a sensible size.
  for (const char* f :
       {"world.png", "scan.png", "segmentation.png", "hybrid_map.png", "occupancy.png", "sweep.png", "coverage.png"}) {
    const auto [w, h] = pngSize(out + "/" + f);
    EXPECT_GE(w, 400) << f;
    EXPECT_GE(h, 300) << f;
  }
  std::ifstream report(out + "/report.md");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("- hybrid map, one scan a second: " + std::string(m[1]) + " scans"), std::string::npos) << text;
  EXPECT_TRUE(std::regex_search(text, std::regex("coverage: [0-9]+\\.[0-9] % after 2[01] s simulated"))) << text;
  EXPECT_TRUE(std::regex_search(text, std::regex("[0-9]+ frontier clusters? left"))) << text;
  // A bad override stops it before the sweep with the key named.
  const CmdResult bad = run("demo --quiet --out " + out + " --set world_model.occupancy.band=[1.5,0.1]");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("world_model.occupancy.band"), std::string::npos) << bad.out;
}

TEST(CliEval, SegmentationPrintsTheTableAndStageTimes) {
  const CmdResult r = run("eval segmentation --worlds office --scans 3 --every 4");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("| ground + ceiling removed |"), std::string::npos);
  EXPECT_NE(r.out.find("3 scans"), std::string::npos);
  EXPECT_NE(r.out.find("median ms per scan"), std::string::npos);
  const CmdResult bad = run("eval segmentation --worlds moon");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("unknown world 'moon'"), std::string::npos) << bad.out;
}

TEST(Cli, BadInputGivesOneClearMessageAndExitTwo) {
  const CmdResult world = run("sim render gen:airport -o " + tmp("x.png"));
  EXPECT_EQ(world.code, 2);
  EXPECT_NE(world.out.find("unknown generator 'airport'"), std::string::npos) << world.out;
  const CmdResult pose = run("sim scan 'gen:office' --pose 1,2 -o " + tmp("x.pcd"));
  EXPECT_EQ(pose.code, 2);
  EXPECT_NE(pose.out.find("--pose"), std::string::npos) << pose.out;
  const CmdResult opt = run("sim render gen:office --out x.png");
  EXPECT_EQ(opt.code, 2);
  EXPECT_NE(opt.out.find("unknown option"), std::string::npos) << opt.out;
  const CmdResult missing = run("sim render /nonexistent/world.yaml -o " + tmp("x.png"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("/nonexistent/world.yaml"), std::string::npos) << missing.out;
  const CmdResult inside = run("sim scan 'gen:office?seed=1' --pose 0,0,0 -o " + tmp("x.pcd"));
  EXPECT_EQ(inside.code, 2);
  EXPECT_NE(inside.out.find("--pose: the pose lies inside a wall or an obstacle"), std::string::npos) << inside.out;
  const CmdResult scan_param = run("sim scan gen:office --pose 2,10,0 -o " + tmp("x.pcd") + " --set sim.lidar.rowz=3");
  EXPECT_EQ(scan_param.code, 2);
  EXPECT_NE(scan_param.out.find("rowz"), std::string::npos) << scan_param.out;
}

}  // namespace

namespace {

const std::string kSopDir = std::string(TROLLEYBOT_SHARED_DATA) + "/tsplib-sop";

TEST(CliTsp, SolvePrintsCostStatusAndTour) {
  if (!std::filesystem::exists(kSopDir)) GTEST_SKIP() << "no shared TSPLIB data";
  const CmdResult r = run("tsp solve " + kSopDir + "/ESC07.sop --time 0.1");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("cost: 2125\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("status: optimal"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tour: 1 "), std::string::npos) << r.out;
}

TEST(CliTsp, BenchPrintsOneRowPerInstanceAndTheMeanGap) {
  if (!std::filesystem::exists(kSopDir)) GTEST_SKIP() << "no shared TSPLIB data";
  const TempDir tmp_dir;
  const auto dir = tmp_dir.path();
  for (const char* f : {"ESC07.sop", "ESC11.sop", "best_known.tsv"})
    std::filesystem::create_symlink(kSopDir + "/" + f, dir / f);
  const CmdResult r = run("tsp bench " + dir.string() + " --time 0.1");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ESC07"), std::string::npos);
  EXPECT_NE(r.out.find("ESC11"), std::string::npos);
  EXPECT_NE(r.out.find("mean gap: 0.00 % over 2 instances (2 at best known)"), std::string::npos) << r.out;
}

TEST(CliTsp, BadFileExitsTwoWithTheLine) {
  const std::string f = tmp("bad.sop");
  std::FILE* out = std::fopen(f.c_str(), "w");
  std::fputs("NAME: x\nTYPE: TSP\n", out);
  std::fclose(out);
  const CmdResult r = run("tsp solve " + f);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("bad.sop:2"), std::string::npos) << r.out;
  EXPECT_EQ(run("tsp solve " + f + " --time abc").code, 2);
}

}  // namespace

namespace {

std::string writeTree(const std::string& name, const std::string& xml) {
  const std::string path = tmp(name);
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs(xml.c_str(), f);
  std::fclose(f);
  return path;
}

TEST(CliBt, RunPrintsStatusTicksAndTheBlackboard) {
  const std::string tree = writeTree("trolleybot_cli_tree.xml", R"(<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <Sequence>
      <Script code="n := 0; name := 'trolley'; ok := true; ratio := 0.5"/>
      <Repeat num_cycles="3"><Script code="n += 1"/></Repeat>
      <Sleep msec="30"/>
    </Sequence>
  </BehaviorTree>
</root>)");
  const CmdResult r = run("bt run " + tree + " --tick-ms 10");
  EXPECT_EQ(r.code, 0) << r.out;
  // Repeat hands back the flow after each instant success (2 ticks), then the
  // Sleep needs ticks at 0, 10, 20 and 30 ms.
  EXPECT_NE(
      r.out.find(
          "status: SUCCESS\nticks: 6\nblackboard: {\"n\": 3, \"name\": \"trolley\", \"ok\": true, \"ratio\": 0.5}\n"),
      std::string::npos)
      << r.out;
  const CmdResult traced = run("bt run " + tree + " --trace");
  EXPECT_NE(traced.out.find("[0.000] Main/Sequence: IDLE -> RUNNING"), std::string::npos) << traced.out;
  EXPECT_NE(traced.out.find("Main/Sequence/Sleep: RUNNING -> SUCCESS"), std::string::npos) << traced.out;
}

TEST(CliBt, ExitCodesForFailureRunningAndLoadErrors) {
  const std::string fail =
      writeTree("trolleybot_cli_fail.xml",
                R"(<root BTCPP_format="4"><BehaviorTree ID="M"><AlwaysFailure/></BehaviorTree></root>)");
  const CmdResult f = run("bt run " + fail);
  EXPECT_EQ(f.code, 1);
  EXPECT_NE(f.out.find("status: FAILURE\nticks: 1\nblackboard: {}"), std::string::npos) << f.out;
  const std::string slow =
      writeTree("trolleybot_cli_slow.xml",
                R"(<root BTCPP_format="4"><BehaviorTree ID="M"><Sleep msec="1000"/></BehaviorTree></root>)");
  const CmdResult s = run("bt run " + slow + " --max-ticks 5");
  EXPECT_EQ(s.code, 1);
  EXPECT_NE(s.out.find("status: RUNNING\nticks: 5\n"), std::string::npos) << s.out;
  const std::string bad =
      writeTree("trolleybot_cli_bad.xml",
                "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"M\">\n<Sequense/>\n</BehaviorTree></root>");
  const CmdResult b = run("bt run " + bad);
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.out.find("cli_bad.xml:3"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("did you mean 'Sequence'"), std::string::npos) << b.out;
  EXPECT_EQ(run("bt run " + fail + " --max-ticks zero").code, 2);
  const std::string two = writeTree("trolleybot_cli_two.xml", R"(<root BTCPP_format="4">
    <BehaviorTree ID="A"><AlwaysFailure/></BehaviorTree><BehaviorTree ID="B"><AlwaysSuccess/></BehaviorTree></root>)");
  EXPECT_EQ(run("bt run " + two).code, 2);
  EXPECT_EQ(run("bt run " + two + " --tree B").code, 0);
}

TEST(CliBt, ModelsPrintsThePalette) {
  const CmdResult r = run("bt models");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("<TreeNodesModel>"), std::string::npos);
  EXPECT_NE(r.out.find("<Decorator ID=\"RetryUntilSuccessful\">"), std::string::npos) << r.out.substr(0, 400);
}

}  // namespace

namespace {

TEST(Cli, EveryCommandExplainsItselfAndVersionExists) {
  for (const char* cmd :
       {"run", "demo", "params", "sim render", "sim scan", "sim export", "sim sweep", "bt run", "bt models", "bt check",
        "tsp solve", "tsp bench", "eval segmentation", "eval rooms", "eval layout", "eval objects", "map"}) {
    const CmdResult r = run(std::string(cmd) + " --help");
    EXPECT_EQ(r.code, 0) << cmd << ": " << r.out;
    EXPECT_EQ(r.out.rfind(std::string("usage: trolleybot ") + cmd, 0), 0u) << r.out;
    EXPECT_NE(r.out.find("--help"), std::string::npos) << cmd;
  }
  for (const char* group : {"sim", "bt", "tsp", "eval"}) {
    const CmdResult r = run(std::string(group) + " --help");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("commands:"), std::string::npos) << r.out;
  }
  // Help names every file a command writes.
  const CmdResult demo = run("demo --help");
  for (const char* f : {"world.png", "scan.png", "scan.pcd", "segmentation.png", "hybrid_map.png", "occupancy.png",
                        "sweep.png", "coverage.png", "report.md", "--seed"})
    EXPECT_NE(demo.out.find(f), std::string::npos) << f;
  const CmdResult mission = run("run --help");
  for (const char* f : {"summary.json", "coverage.csv", "coverage.png", "map.png", "mission.btlog", "map/", "--tree",
                        "--world", "--seed", "--max-sim-time", "--set"})
    EXPECT_NE(mission.out.find(f), std::string::npos) << f;
  const CmdResult v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_TRUE(std::regex_match(v.out, std::regex("trolleybot [0-9]+\\.[0-9]+\\.[0-9]+\n"))) << v.out;
}

TEST(Cli, MalformedCommandLinesAreOneErrorLine) {
  const std::string png = tmp("x.png");
  expectOneErrorLine(run("sim render gen:office -o " + png + " extra"), "trolleybot sim render",
                     "unexpected extra argument 'extra'");
  expectOneErrorLine(run("sim render gen:office -o " + png + " -o " + tmp("y.png")), "trolleybot sim render",
                     "-o: given twice");
  expectOneErrorLine(run("sim export gen:office -o " + png), "trolleybot sim export", "must end in .yaml");
  expectOneErrorLine(run("sim render gen:office -o " + tmp("")), "trolleybot sim render", "is a directory");
  expectOneErrorLine(run("sim render gen:office -o " + tmp("x.bmpx")), "trolleybot sim render", "must end in .png");
  expectOneErrorLine(run("sim render gen:office -o " + png + " --set nonsense.key=1"), "trolleybot sim render",
                     "unknown key 'nonsense.key'");
  expectOneErrorLine(run("sim render gen:office -o " + png + " --set sim.lidar.rows=abc"), "trolleybot sim render",
                     "--set sim.lidar.rows=abc: key 'sim.lidar.rows': expected an integer");
  expectOneErrorLine(run("sim rendr gen:office"), "trolleybot sim rendr", "did you mean 'render'");
  expectOneErrorLine(run("eval segmentation --worlds ''"), "trolleybot eval segmentation", "names no world");
  expectOneErrorLine(run("sim render /tmp -o " + png), "trolleybot sim render",
                     "/tmp: is a directory, not a world file");
  expectOneErrorLine(run("sim render gen:office -o " + png + " --params /tmp"), "trolleybot sim render",
                     "/tmp: is a directory");
  expectOneErrorLine(run("tsp solve /tmp"), "trolleybot tsp solve", "/tmp: is a directory");
}

TEST(Cli, WorldSpecsAreStrict) {
  const std::string png = tmp("x.png");
  expectOneErrorLine(run("sim render 'gen:office?seed=1.5' -o " + png), "trolleybot sim render",
                     "'seed' must be a whole number");
  expectOneErrorLine(run("sim render 'gen:office?trolleys=2.7' -o " + png), "trolleybot sim render",
                     "'trolleys' must be a whole number");
  expectOneErrorLine(run("sim render 'gen:office?seed=1&seed=2' -o " + png), "trolleybot sim render",
                     "'seed' is given twice");
  const CmdResult pose = run("sim scan 'gen:office?seed=1' --pose 500,500,0 -o " + tmp("x.pcd"));
  expectOneErrorLine(pose, "trolleybot sim scan", "--pose: the pose lies outside the building");
}

TEST(Cli, TheShippedSdfHouseCanBeSimulated) {
  const std::string house = std::string(TROLLEYBOT_SHARED_DATA) + "/gazebo/turtlebot3_house.sdf";
  if (!std::filesystem::exists(house)) GTEST_SKIP() << "no shared Gazebo data at " << house;
  const CmdResult r = run("sim scan " + house + " --pose 0,0,0 -o " + tmp("h.pcd"));
  // Either the pose is free or it is refused with a clear reason; the
  // importer's own start pose always simulates.
  const CmdResult sweep = run("sim sweep " + house + " --seconds 5 --quiet --out " + tmp("sweep"));
  EXPECT_EQ(sweep.code, 0) << sweep.out;
  EXPECT_NE(sweep.out.find("coverage"), std::string::npos) << sweep.out;
  EXPECT_TRUE(r.code == 0 || r.code == 2) << r.out;
}

TEST(Cli, ParamsPrintsTheShippedParameterFile) {
  const CmdResult r = run("params");
  ASSERT_EQ(r.code, 0);
  std::ifstream f(std::string(TROLLEYBOT_SOURCE_DIR) + "/config/params.yaml");
  const std::string shipped((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_EQ(r.out, shipped)
      << "config/params.yaml is out of date: regenerate it with `trolleybot params > config/params.yaml`";
}

}  // namespace

namespace {

TEST(CliPlan, PlansOnGroundTruthAndDrawsThePath) {
  const std::string png = tmp("plan.png");
  const CmdResult r = run("plan 'gen:office?seed=1&trolleys=4' --from 3,10,0 --to 17,4,1.57 -o " + png);
  ASSERT_EQ(r.code, 0) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      r.out, m, std::regex("status: found\nlength_m: ([0-9.]+)\ntime_ms: [0-9.]+\nmin_clearance_m: ([0-9.]+)")))
      << r.out;
  // From the corridor through a door into a room 14 m east and 6 m south.
  EXPECT_GT(std::stod(m[1]), 15.0);
  EXPECT_LT(std::stod(m[1]), 30.0);
  EXPECT_GE(std::stod(m[2]), 0.10 - 1e-3);  // the default clearance margin
  EXPECT_GE(pngSize(png).first, 400);
  // A goal in a wall: status and reason, exit 1; bad input: exit 2.
  const CmdResult blocked = run("plan 'gen:office?seed=1' --from 3,10,0 --to 0,0,0");
  EXPECT_EQ(blocked.code, 1) << blocked.out;
  EXPECT_NE(blocked.out.find("status: goal_blocked\nreason: "), std::string::npos) << blocked.out;
  expectOneErrorLine(run("plan 'gen:office?seed=1' --from 3,10 --to 0,0,0"), "trolleybot plan",
                     "--from: expects x,y,yaw");
  expectOneErrorLine(run("plan 'gen:office?seed=1' --to 0,0,0"), "trolleybot plan", "--from: is required");
  expectOneErrorLine(run("plan 'gen:office?seed=1' --from 3,10,0 --to 17,4,1.57 --planner rrt"), "trolleybot plan",
                     "--planner: 'rrt' is not available");
  // OMPL's BIT* on the same query, with the same clearance check.
  const CmdResult bit = run("plan 'gen:office?seed=1' --from 3,10,0 --to 8,10,0 --planner bitstar --seconds 2");
  ASSERT_EQ(bit.code, 0) << bit.out;
  ASSERT_TRUE(
      std::regex_search(bit.out, m, std::regex("status: found\nlength_m: ([0-9.]+)\n[^]*min_clearance_m: ([0-9.]+)")))
      << bit.out;
  EXPECT_GE(std::stod(m[1]), 5.0 - 1e-2);
  EXPECT_GE(std::stod(m[2]), 0.10 - 1e-3);
}

TEST(CliPlan, TheTopologicalPlannerSearchesLegByLeg) {
  // Across the terminal: from a gate room, along the concourse, into a hall.
  const CmdResult r = run("plan 'gen:terminal?seed=1' --from 5,5,0 --to 70,15,1.57 --planner topological");
  ASSERT_EQ(r.code, 0) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m,
                                std::regex("status: found\nlength_m: ([0-9.]+)\n[^]*min_clearance_m: ([0-9.]+)\n[^]*"
                                           "waypoints: ([0-9]+)\nsegments: ([0-9]+)")))
      << r.out;
  EXPECT_GT(std::stod(m[1]), 65.0);  // at least the straight line
  EXPECT_LT(std::stod(m[1]), 90.0);
  EXPECT_GE(std::stod(m[2]), 0.10 - 1e-3);
  EXPECT_GE(std::stoi(m[3]), 3);  // start, doors, goal
  EXPECT_GE(std::stoi(m[4]), 2);
}

}  // namespace

namespace {

const std::string kIpa = std::string(TROLLEYBOT_SHARED_DATA) + "/floorplans/ipa/";

TEST(CliEvalRooms, SegmentsARealFloorPlanAgainstItsGroundTruth) {
  const std::string png = tmp("office_d_rooms.png"), labels = tmp("office_d_labels.png");
  const CmdResult r = run("eval rooms " + kIpa + "office_d_furnitures.png --gt " + kIpa +
                          "office_d_gt_segmentation.png --png " + png + " --labels " + labels);
  ASSERT_EQ(r.code, 0) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m,
                                std::regex("precision: ([0-9.]+)\nrecall: ([0-9.]+)\n[^]*rooms: ([0-9]+)\n"
                                           "gt_rooms: ([0-9]+)")))
      << r.out;
  // A furnished office of 25 rooms (the benchmark's floor: P 0.92 / R 0.90).
  EXPECT_GE(std::stod(m[1]), 0.92);
  EXPECT_GE(std::stod(m[2]), 0.90);
  EXPECT_EQ(std::stoi(m[4]), 25);
  EXPECT_GE(std::stoi(m[3]), 20);
  EXPECT_LE(std::stoi(m[3]), 30);
  EXPECT_EQ(pngSize(png), pngSize(kIpa + "office_d.png"));
  EXPECT_EQ(pngSize(labels), pngSize(kIpa + "office_d.png"));
  // A ground truth of another building (another size): one error line, exit 2.
  expectOneErrorLine(run("eval rooms " + kIpa + "office_d.png --gt " + kIpa + "office_a_gt_segmentation.png"),
                     "trolleybot eval rooms", "the ground truth is");
  expectOneErrorLine(run("eval rooms " + kIpa + "office_d.png"), "trolleybot eval rooms", "--gt: is required");
}

TEST(CliEvalRooms, AGeneratedWorldAgainstItsOwnRoomsWithLabels) {
  const CmdResult r = run("eval rooms 'gen:office?seed=1'");
  ASSERT_EQ(r.code, 0) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("rooms matched: ([0-9]+)/([0-9]+)\nlabel accuracy: ([0-9.]+)")))
      << r.out;
  // Eight or nine offices off one corridor: every room found, the corridor labelled as one.
  EXPECT_EQ(m[1], m[2]);
  EXPECT_GE(std::stoi(m[2]), 7);
  EXPECT_GE(std::stod(m[3]), 0.99);
  const std::string png = tmp("rooms_render.png");
  const CmdResult render = run("sim render 'gen:office?seed=1' --rooms -o " + png);
  ASSERT_EQ(render.code, 0) << render.out;
  EXPECT_NE(render.out.find("ground-truth rooms"), std::string::npos) << render.out;
  // An ipa plan takes its rooms from the NAME_gt_segmentation.png next to it; a YAML world has none.
  const CmdResult ipa = run("sim render " + kIpa + "office_d_furnitures.png --rooms -o " + png);
  ASSERT_EQ(ipa.code, 0) << ipa.out;
  EXPECT_NE(ipa.out.find("25 ground-truth rooms"), std::string::npos) << ipa.out;
  const std::string yaml = tmp("no_rooms.yaml");
  std::ofstream(yaml) << "name: box\nceiling: {height: 3.0}\nwalls:\n  - {from: [0, 0], to: [6, 0]}\n"
                         "  - {from: [6, 0], to: [6, 6]}\n  - {from: [6, 6], to: [0, 6]}\n"
                         "  - {from: [0, 6], to: [0, 0]}\ndock: {pose: [1, 1, 0], radius: 0.8}\nstart: [3, 3, 0]\n";
  expectOneErrorLine(run("sim render " + yaml + " --rooms -o " + png), "trolleybot sim render",
                     "has no ground-truth rooms");
  expectOneErrorLine(run("eval rooms /nonexistent.png --gt " + kIpa + "office_d_gt_segmentation.png"),
                     "trolleybot eval rooms", "/nonexistent.png: file not found");
}

}  // namespace

namespace {

TEST(Cli, BtCheckValidatesTreesAgainstTheMissionPalette) {
  const std::string trees = std::string(TROLLEYBOT_SOURCE_DIR) + "/trees";
  const CmdResult ok = run("bt check " + trees + "/find_and_fetch.xml " + trees + "/explore_only.xml " + trees +
                           "/explore_then_collect.xml");
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("ok: " + trees + "/find_and_fetch.xml (main tree FindAndFetch"), std::string::npos) << ok.out;
  TempDir dir;
  const std::string bad = (dir.path() / "bad.xml").string();
  {
    std::ofstream f(bad);
    f << "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"T\">\n<Sequence>\n"
         "<SelectNextTarget target=\"{t}\" target_kind=\"{k}\"/>\n<NavigateToo target=\"{t}\"/>\n"
         "</Sequence>\n</BehaviorTree>\n</root>\n";
  }
  const CmdResult r = run("bt check " + bad);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("bad.xml:5:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("did you mean 'NavigateTo'"), std::string::npos) << r.out;
  // `run` rejects the same tree before the robot moves: exit 2, no report.
  const std::string out = (dir.path() / "mission").string();
  const CmdResult m = run("run --tree " + bad + " --quiet --out " + out);
  EXPECT_EQ(m.code, 2) << m.out;
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
}

TEST(Cli, BtCheckReportsEveryDataFlowDefectOnItsLine) {
  const std::string trees = std::string(TROLLEYBOT_SOURCE_DIR) + "/trees";
  TempDir dir;
  auto write = [&](const std::string& name, const std::string& body, const std::string& head = "") {
    const std::string path = (dir.path() / name).string();
    std::ofstream(path) << "<root BTCPP_format=\"4\" main_tree_to_execute=\"T\">\n"
                        << head << "<BehaviorTree ID=\"T\">\n<Sequence>\n"
                        << body << "\n</Sequence>\n</BehaviorTree>\n</root>\n";
    return path;
  };
  // A port reading {goal}, which nothing writes.
  const std::string goal = write("goal.xml",
                                 "<SelectNextTarget target=\"{target}\" target_kind=\"{target_kind}\"/>\n"
                                 "<NavigateTo target=\"{goal}\"/>");
  // A misspelt SubTree remap.
  const std::string remap = write("remap.xml",
                                  "<SelectNextTarget target=\"{target}\" target_kind=\"{target_kind}\"/>\n"
                                  "<SubTree ID=\"CollectTrolley\" targte=\"{target}\"/>",
                                  "<include path=\"" + trees + "/subtrees/collect_trolley.xml\"/>\n");
  const CmdResult r = run("bt check " + goal + " " + trees + "/explore_only.xml " + remap);
  EXPECT_EQ(r.code, 2) << r.out;
  // Every tree is checked; each defect is one 'file:line: path: what' line.
  EXPECT_NE(r.out.find("ok: " + trees + "/explore_only.xml"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("trolleybot bt check: error: " + goal +
                       ":5: T/Sequence/NavigateTo: port 'target' reads blackboard entry 'goal', which nothing "
                       "writes before it (written: dock, error_code, error_msg, target, target_kind"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("trolleybot bt check: error: " + remap +
                       ":6: T/Sequence/CollectTrolley: remap 'targte' is not a port of SubTree 'CollectTrolley' "
                       "(its keys: "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("did you mean 'target'?)"), std::string::npos) << r.out;
  // The subtree's own reads of {target}, left unwritten, come on their lines.
  EXPECT_NE(
      r.out.find("CollectTrolley/Fallback/give_up/MarkTrolleyFailed: port 'target' reads blackboard entry 'target'"),
      std::string::npos)
      << r.out;
  // A value its port does not allow, on its line; the mission's own input {dock} counts as written.
  const std::string kind = write("kind.xml",
                                 "<SelectNextTarget target=\"{target}\" target_kind=\"{target_kind}\"/>\n"
                                 "<IsTargetKind kind=\"fronteir\"/>\n<NavigateToPose goal=\"{dock}\"/>");
  const CmdResult k = run("bt check " + kind);
  EXPECT_EQ(k.code, 2) << k.out;
  EXPECT_NE(
      k.out.find(kind + ":5: T/Sequence/IsTargetKind: port 'kind': 'fronteir' is not one of frontier | proposal | "
                        "trolley (did you mean 'frontier'?)"),
      std::string::npos)
      << k.out;
  EXPECT_EQ(k.out.find("dock"), std::string::npos) << "{dock} is the mission's input: " << k.out;
  // A mission input, or a subtree file checked alone, names what its caller provides.
  EXPECT_EQ(run("bt check " + goal + " --input goal").code, 0);
  EXPECT_EQ(run("bt check " + trees + "/subtrees/collect_trolley.xml").code, 2);
  const CmdResult sub = run("bt check " + trees + "/subtrees/collect_trolley.xml " + trees +
                            "/subtrees/explore_target.xml --input target");
  EXPECT_EQ(sub.code, 0) << sub.out;
  // `run` rejects the tree before the robot moves.
  const std::string out = (dir.path() / "mission").string();
  const CmdResult m = run("run --tree " + goal + " --quiet --out " + out);
  EXPECT_EQ(m.code, 2) << m.out;
  EXPECT_NE(m.out.find("reads blackboard entry 'goal'"), std::string::npos) << m.out;
  EXPECT_FALSE(std::filesystem::exists(out + "/summary.json"));
}

TEST(Cli, RunRejectsABadAreaBeforeTheRobotMoves) {
  TempDir dir;
  for (const char* area : {"1,2,3", "0,0,-1,5", "a,b,c,d", "0,0,5,5,6"}) {
    const CmdResult r =
        run(std::string("run --area ") + area + " --max-sim-time 5 --quiet --out " + dir.path().string());
    EXPECT_EQ(r.code, 2) << area << ": " << r.out;
    EXPECT_NE(r.out.find("--area"), std::string::npos) << r.out;
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "summary.json")) << area;
  }
}

TEST(Cli, RunWritesTheMissionReport) {
  TempDir dir;
  const std::string out = (dir.path() / "mission").string();
  // A mission cut short by its time bound still writes its whole report.
  const CmdResult r = run("run --world 'gen:office?seed=2&trolleys=2' --max-sim-time 20 --quiet --out " + out);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("outcome: timeout"), std::string::npos) << r.out;
  for (const char* f : {"summary.json", "coverage.csv", "coverage.png", "map.png", "mission.btlog",
                        "map/hybrid_map.txt", "map/layers.bin", "mission_state.txt"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  std::ifstream js(out + "/summary.json");
  const std::string summary((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  for (const char* key :
       {"\"outcome\": \"timeout\"", "\"sim_time_s\"", "\"wall_time_s\"", "\"distance_m\"", "\"coverage\"",
        "\"trolleys_total\": 2", "\"trolleys_collected\"", "\"collisions\"", "\"trolleys\": [",
        "\"mapping_ms\": {\"median\": ", "\"selection_ms\"", "\"planning_ms\"", "\"total_s\": "})
    EXPECT_NE(summary.find(key), std::string::npos) << key;

  // `plan --map` plans on what the mission saw: along the corridor it saw,
  // found; into the rooms it had not seen after 20 s, not (on ground truth,
  // found). --holding plans with the load ahead: a goal facing the
  // corridor's wall 1.3 m ahead fits the bare base, not the base holding.
  const std::string world = "'gen:office?seed=2&trolleys=2'";
  EXPECT_EQ(run("plan " + world + " --map " + out + "/map --from 2,9.3,0 --to 6,9.3,0").code, 0);
  const CmdResult unseen = run("plan " + world + " --map " + out + "/map --from 2,9.3,0 --to 17,4,1.57");
  EXPECT_EQ(unseen.code, 1) << unseen.out;
  EXPECT_EQ(run("plan " + world + " --from 2,9.3,0 --to 17,4,1.57").code, 0);
  EXPECT_EQ(run("plan " + world + " --map " + out + "/map --from 2,9.3,0 --to 5,9.0,1.5708").code, 0);
  const CmdResult held = run("plan " + world + " --map " + out + "/map --from 2,9.3,0 --to 5,9.0,1.5708 --holding");
  EXPECT_EQ(held.code, 1) << held.out;
  EXPECT_NE(held.out.find("status: goal_blocked"), std::string::npos) << held.out;
  expectOneErrorLine(run("plan " + world + " --map " + out + "/nothing --from 2,9.3,0 --to 6,9.3,0"), "trolleybot plan",
                     "nothing/hybrid_map.txt");
}

// Every ending has a report: a tree that succeeds before exploring is
// `incomplete`, a node that throws is `error` with its reason, SIGINT is
// `aborted` — each with summary.json. A used --out is refused unless
// --force, and an --area that misses the world is bad input.
std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string writeTree(const TempDir& dir, const std::string& name, const std::string& body) {
  const std::string path = (dir.path() / name).string();
  std::ofstream(path) << "<root BTCPP_format=\"4\"><BehaviorTree ID=\"T\">" << body << "</BehaviorTree></root>\n";
  return path;
}

// --trace writes, each second, the robot's state, the pose error and where
// the simulator's people stand (what a ghost in the map can be checked against).
TEST(CliRun, TheTraceHasTheRobotAndThePeopleEverySecond) {
  TempDir dir;
  const std::string trace = (dir.path() / "mission.trace").string();
  const CmdResult r =
      run("run --world 'gen:office?seed=2&trolleys=1' --max-sim-time 5 --quiet --set sim.faults.people=2 "
          "--trace " +
          trace + " --out " + (dir.path() / "m").string());
  EXPECT_EQ(r.code, 1) << r.out;
  std::istringstream in(readFile(trace));
  int states = 0, seconds = 0, people = 0;
  for (std::string line; std::getline(in, line);) {
    states += line.rfind("state t=", 0) == 0;
    seconds += line.rfind("localization t=", 0) == 0;
    if (line.rfind("people t=", 0) != 0) continue;
    ++people;
    // Two people, each "(x, y)" inside the 20 m office (and "waiting" or "standing" when they are).
    static const std::regex kAt(R"(\((-?[0-9.]+), (-?[0-9.]+)\))");
    int here = 0;
    for (std::sregex_iterator m(line.begin(), line.end(), kAt), end; m != end; ++m, ++here)
      for (int k : {1, 2}) {
        const double v = std::stod((*m)[k].str());
        EXPECT_TRUE(v >= 0.0 && v <= 20.5) << line;
      }
    EXPECT_EQ(here, 2) << line;
  }
  EXPECT_GE(states, 4);
  EXPECT_GE(seconds, 4);
  EXPECT_EQ(people, seconds) << "one line of people with each second's pose error";
  // The summary records the fault settings the mission ran with.
  const std::string summary = readFile((dir.path() / "m" / "summary.json").string());
  EXPECT_NE(summary.find("\"settings\": {\"odometry_drift\": \"0.0\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"people\": \"2\""), std::string::npos) << summary;
}

TEST(CliRun, ATreeThatSucceedsAtOnceIsIncompleteAndAUsedDirectoryIsRefused) {
  TempDir dir;
  const std::string out = (dir.path() / "m").string();
  const std::string tree = writeTree(dir, "nothing.xml", "<AlwaysSuccess/>");
  const CmdResult r = run("run --tree " + tree + " --max-sim-time 30 --quiet --out " + out);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("outcome: incomplete"), std::string::npos) << r.out;
  const std::string summary = readFile(out + "/summary.json");
  EXPECT_NE(summary.find("\"outcome\": \"incomplete\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("exploration unfinished"), std::string::npos) << summary;
  // The same directory again: refused, the report left as it was.
  const CmdResult again = run("run --tree " + tree + " --max-sim-time 30 --quiet --out " + out);
  EXPECT_EQ(again.code, 2) << again.out;
  EXPECT_NE(again.out.find("--force"), std::string::npos) << again.out;
  EXPECT_EQ(readFile(out + "/summary.json"), summary);
  EXPECT_EQ(run("run --tree " + tree + " --max-sim-time 30 --quiet --force --out " + out).code, 1);
}

TEST(CliRun, ANodeErrorEndsTheMissionWithAReport) {
  TempDir dir;
  const std::string out = (dir.path() / "m").string();
  const std::string tree = writeTree(
      dir, "bad_goal.xml", R"(<Sequence><Script code="g := 'the dock'"/><NavigateToPose goal="{g}"/></Sequence>)");
  const CmdResult r = run("run --tree " + tree + " --max-sim-time 30 --quiet --out " + out);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("outcome: error"), std::string::npos) << r.out;
  const std::string summary = readFile(out + "/summary.json");
  EXPECT_NE(summary.find("\"outcome\": \"error\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("x;y;yaw"), std::string::npos) << "the reason names what was wrong: " << summary;
  EXPECT_TRUE(std::filesystem::exists(out + "/map.png"));
}

// A stop on request does not end the mission: its journal stays open, and
// `run --resume` goes on to the time limit (not from the beginning).
TEST(CliRun, SigintAbortsWithAReportAndTheMissionGoesOnWhenResumed) {
  TempDir dir;
  const std::string out = (dir.path() / "m").string();
  // The mission runs in the background; SIGINT once it has started (its
  // header printed and a snapshot journaled, however slow the machine) and
  // a second after that.
  const std::string cmd =
      std::string(TROLLEYBOT_BIN) + " run --quiet --max-sim-time 60 --journal-period 1 --out " + out + " > " + out +
      ".log 2>&1 & pid=$!; for i in $(seq 600); do grep -q \"time limit\" " + out + ".log && test -f " + out +
      "/journal/CURRENT && break; sleep 0.1; done; sleep 1; kill -INT $pid; wait $pid; echo $? > " + out + ".rc";
  ASSERT_EQ(std::system(("bash -c '" + cmd + "'").c_str()), 0);
  EXPECT_EQ(readFile(out + ".rc"), "130\n") << readFile(out + ".log");
  const std::string summary = readFile(out + "/summary.json");
  EXPECT_NE(summary.find("\"outcome\": \"aborted\""), std::string::npos) << summary << readFile(out + ".log");
  EXPECT_NE(readFile(out + ".log").find("the journal stays open: run --resume"), std::string::npos)
      << readFile(out + ".log");
  EXPECT_FALSE(std::filesystem::exists(out + "/journal/ENDED"));
  const CmdResult resumed = run("run --resume " + out + " --quiet");
  EXPECT_EQ(resumed.code, 1) << resumed.out;  // the time limit, exploration unfinished
  EXPECT_NE(resumed.out.find("resumed from"), std::string::npos) << resumed.out;
  const std::string whole = readFile(out + "/summary.json");
  EXPECT_NE(whole.find("\"outcome\": \"timeout\""), std::string::npos) << whole;
  EXPECT_TRUE(std::filesystem::exists(out + "/journal/ENDED"));
  // Ended now: a second resume is refused.
  EXPECT_EQ(run("run --resume " + out + " --quiet").code, 2);
}

TEST(CliRun, AnAreaThatMissesTheWorldIsBadInput) {
  TempDir dir;
  const CmdResult r = run("run --area 100,100,120,120 --quiet --out " + (dir.path() / "m").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("misses the world"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "m" / "summary.json"));
}

TEST(CliRun, ExecutiveFlagsAreCheckedByTheirTable) {
  // --tick-rate, --max-sim-time and --progress are ExecutiveOptions' keys:
  // the table's range, the flag's name in the error.
  TempDir dir;
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--tick-rate", "0"}, {"--max-sim-time", "0.5"}, {"--progress", "-3"}}) {
    const CmdResult r = run("run " + flag + " " + value + " --out " + (dir.path() / "m").string());
    EXPECT_EQ(r.code, 2) << flag << ": " << r.out;
    EXPECT_NE(r.out.find(flag), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("must be in"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "m" / "summary.json"));
}

TEST(CliRun, ATrolleyTheRobotCannotFetchIsReportedAtLoad) {
  TempDir dir;
  // A world whose one trolley stands in a closed room.
  const std::string world = (dir.path() / "closed.yaml").string();
  std::ofstream(world) << R"(name: closed_room
ceiling: {height: 3.0}
start: [2.0, 4.0, 0.0]
dock: {pose: [1.5, 6.5, 3.14159], radius: 0.8}
walls:
  - {from: [0, 0], to: [16, 0], thickness: 0.2}
  - {from: [16, 0], to: [16, 8], thickness: 0.2}
  - {from: [16, 8], to: [0, 8], thickness: 0.2}
  - {from: [0, 8], to: [0, 0], thickness: 0.2}
  - {from: [9, 0], to: [9, 8], thickness: 0.2}
trolleys:
  - {pose: [12.5, 4.0, 0.0]}
)";
  const CmdResult r = run("run --world " + world + " --max-sim-time 20 --quiet --out " + (dir.path() / "m").string());
  EXPECT_NE(r.out.find("warning: trolley 0 at (12.5, 4.0) cannot be fetched"), std::string::npos) << r.out;
  const std::string summary = readFile((dir.path() / "m" / "summary.json").string());
  EXPECT_NE(summary.find("\"fetchable\": false"), std::string::npos) << summary;
  EXPECT_NE(summary.find("cannot fetch it from its start"), std::string::npos) << summary;
}

}  // namespace

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

// The soak end to end on the two-room world: three short missions in one
// process (0.03 h of simulated time), a row each with the memory it
// measured, the plot, and the first and the last reports kept.
TEST(Cli, BenchSoakRunsMissionsBackToBackInOneProcess) {
  const std::string out = tmp("soak");
  const std::string world = std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml";
  const CmdResult r = run("bench soak --hours 0.03 --world " + world + " --first-seed 4 --out " + out +
                          " --set sim.lidar.rows=16 --set sim.lidar.cols=256");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream csv(out + "/soak.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line.rfind("mission,seed,outcome,trolleys_collected,trolleys_reachable,", 0), 0u) << line;
  int rows = 0;
  double hours = 0.0;
  while (std::getline(csv, line)) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(
        line, m, std::regex(R"(([0-9]+),([0-9]+),complete,1,1,1,0,([0-9.]+),([0-9.]+),[0-9.]+,([0-9.]+),.*)")))
        << line;
    ++rows;
    EXPECT_EQ(std::stoi(m[1]), rows);
    EXPECT_EQ(std::stoi(m[2]), rows + 3) << "seeds from --first-seed on";
    EXPECT_GT(std::stod(m[4]), hours) << "simulated time adds up";
    hours = std::stod(m[4]);
    EXPECT_GT(std::stod(m[5]), 10.0) << "resident memory [MB]";
  }
  EXPECT_GE(rows, 2);
  EXPECT_GE(hours, 0.03);
  EXPECT_NE(r.out.find("bench soak: " + std::to_string(rows) + " missions (0 not complete)"), std::string::npos)
      << r.out;
  EXPECT_TRUE(std::filesystem::exists(out + "/soak.png"));
  EXPECT_TRUE(std::filesystem::exists(out + "/soak_memory.csv"));
  EXPECT_TRUE(std::filesystem::exists(out + "/missions/1/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(out + "/missions/" + std::to_string(rows) + "/summary.json"));
  if (rows > 2) EXPECT_FALSE(std::filesystem::exists(out + "/missions/2")) << "only the first and last are kept";
}

// The exploration benchmark end to end on the two-room world: one seed, two
// strategies, two jobs. Its files exist and parse, every curve is
// monotone, and a second call skips the finished runs; other settings on
// the same directory are refused.
TEST(Cli, BenchExploreRunsResumesAndRefusesOtherSettings) {
  const std::string out = tmp("bench");
  const std::string world = std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml";
  const std::string args = "bench explore --worlds " + world +
                           " --seeds 1 --strategies tsppc,frontier --profile fast --jobs 2 --max-sim-time 300 --out " +
                           out;
  const CmdResult r = run(args);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("2 runs, 0 done before, 2 to run"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[2/2]"), std::string::npos) << r.out;
  // The curves: the header, then time,coverage,strategy,seed rows, each run's coverage never falling.
  std::ifstream csv(out + "/coverage_two_rooms.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line, "time,coverage,strategy,seed");
  std::map<std::string, std::pair<int, double>> last;  // strategy -> (time, coverage)
  int rows = 0;
  while (std::getline(csv, line)) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(line, m, std::regex(R"(([0-9]+),([0-9.e+-]+),([a-z_]+),1)"))) << line;
    const int t = std::stoi(m[1]);
    const double c = std::stod(m[2]);
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, 1.0);
    auto it = last.find(m[3]);
    if (it != last.end()) {
      EXPECT_EQ(t, it->second.first + 1) << line;
      EXPECT_GE(c, it->second.second) << line;
    } else {
      EXPECT_EQ(t, 0) << line;
    }
    last[m[3]] = {t, c};
    ++rows;
  }
  EXPECT_EQ(last.size(), 2u);
  EXPECT_GT(rows, 4);
  // Both explored the two rooms (95 % reached).
  for (const auto& [s, tc] : last) EXPECT_GE(tc.second, 0.95) << s;
  EXPECT_GT(pngSize(out + "/coverage_two_rooms.png").first, 0);
  const std::string md = slurp(out + "/results.md");
  EXPECT_NE(md.find("| tsppc | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| frontier | 1 |"), std::string::npos) << md;
  EXPECT_NE(md.find("tsppc − baseline"), std::string::npos) << md;
  // Each run's own report.
  for (const char* s : {"tsppc", "frontier"}) {
    const std::string dir = out + "/runs/two_rooms/" + s + "/seed_1";
    EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json")) << dir;
    EXPECT_NE(slurp(dir + "/summary.json").find(std::string("\"strategy\": \"") + s + "\""), std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(dir + "/bench_done")) << dir;
  }
  // Resumed: nothing is run again, the same results are written.
  const std::string summary_before = slurp(out + "/runs/two_rooms/tsppc/seed_1/summary.json");
  const CmdResult again = run(args);
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("2 runs, 2 done before, 0 to run"), std::string::npos) << again.out;
  EXPECT_EQ(slurp(out + "/runs/two_rooms/tsppc/seed_1/summary.json"), summary_before);
  EXPECT_EQ(slurp(out + "/results.md"), md);
  // A run removed is the only one run again.
  std::filesystem::remove(out + "/runs/two_rooms/frontier/seed_1/bench_done");
  const CmdResult third = run(args);
  ASSERT_EQ(third.code, 0) << third.out;
  EXPECT_NE(third.out.find("2 runs, 1 done before, 1 to run"), std::string::npos) << third.out;
  // --no-run: only the tables, from the runs there (none is started).
  std::filesystem::remove(out + "/results.md");
  const CmdResult tables = run(args + " --no-run");
  ASSERT_EQ(tables.code, 0) << tables.out;
  EXPECT_EQ(tables.out.find("to run"), std::string::npos) << tables.out;
  EXPECT_NE(slurp(out + "/results.md").find("| frontier | 1 |"), std::string::npos);
  // Other settings on the same directory: refused.
  expectOneErrorLine(
      run("bench explore --worlds " + world + " --seeds 1 --strategies tsppc --profile default --out " + out),
      "trolleybot bench explore", "holds a bench run with other settings");
  // Bad input.
  expectOneErrorLine(run("bench explore --strategies tsppc,nearest --out " + out + "x"), "trolleybot bench explore",
                     "'nearest' is not");
  expectOneErrorLine(run("bench explore --seeds 3-1 --out " + out + "x"), "trolleybot bench explore",
                     "'3-1' is not a range");
  expectOneErrorLine(run("bench explore --worlds ipa:no_such_plan --out " + out + "x"), "trolleybot bench explore",
                     "no floor plan");
}

// The strategy parameter is checked where it enters.
TEST(Cli, UnknownStrategyIsBadInput) {
  expectOneErrorLine(run("run --set skills.targets.strategy=nearest --out " + tmp("s")), "trolleybot run",
                     "'nearest' is not one of tsppc | frontier | explore_lite | greedy_seg | fael");
}

// Restart without loss (#34): a mission killed with SIGKILL at three fixed
// moments — while it explores, while it carries the trolley, after it
// released it — and resumed with `run --resume DIR` (nothing else on the
// command line) collects what the uninterrupted mission collects, covers
// as much within 2 %, and its summary covers the whole mission.
double summaryNumber(const std::string& summary, const std::string& key) {
  const size_t at = summary.find("\"" + key + "\": ");
  if (at == std::string::npos) return -1e9;
  return std::atof(summary.c_str() + at + key.size() + 4);
}

TEST(CliRun, AMissionKilledAtThreeMomentsResumesAndLosesNothing) {
  TempDir dir;
  const std::string world = std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml";
  const std::string base = "run --world " + world + " --quiet --journal-period 2 --out ";
  const CmdResult whole = run(base + (dir.path() / "whole").string());
  ASSERT_EQ(whole.code, 0) << whole.out;
  const std::string ref = readFile((dir.path() / "whole/summary.json").string());
  const double ref_coverage = summaryNumber(ref, "coverage");
  ASSERT_EQ(summaryNumber(ref, "trolleys_collected"), 1);
  // The moments (s): the robot on its way to the trolley (grasped at 18 s), carrying it, back from the dock (35 s).
  for (const char* at : {"10", "25", "37"}) {
    const std::string out = (dir.path() / (std::string("killed_") + at)).string();
    ::setenv("TROLLEYBOT_KILL_AT", at, 1);
    const CmdResult killed = run(base + out);
    ::unsetenv("TROLLEYBOT_KILL_AT");
    EXPECT_EQ(killed.code, 128 + 9) << "SIGKILL (the shell's status for it)";
    ASSERT_FALSE(std::filesystem::exists(out + "/summary.json")) << "killed at " << at << " s before its report";
    ASSERT_TRUE(std::filesystem::exists(out + "/journal/CURRENT")) << at;
    const CmdResult resumed = run("run --resume " + out + " --quiet");
    EXPECT_EQ(resumed.code, 0) << at << ": " << resumed.out;
    EXPECT_NE(resumed.out.find("resumed from"), std::string::npos) << resumed.out;
    const std::string s = readFile(out + "/summary.json");
    EXPECT_EQ(summaryNumber(s, "trolleys_collected"), 1) << at << ": " << s;
    EXPECT_NEAR(summaryNumber(s, "coverage"), ref_coverage, 0.02) << at;
    EXPECT_EQ(summaryNumber(s, "collisions"), 0) << at;
    const double from = summaryNumber(s, "resumed_from_s");
    EXPECT_GT(from, std::atof(at) - 2.5) << "the newest snapshot, at most a journal period old";
    EXPECT_LE(from, std::atof(at));
    // The summary covers the whole mission: its time and distance from the start.
    EXPECT_NEAR(summaryNumber(s, "sim_time_s"), summaryNumber(ref, "sim_time_s"), 10.0) << at;
    EXPECT_NEAR(summaryNumber(s, "distance_m"), summaryNumber(ref, "distance_m"), 5.0) << at;
    EXPECT_NE(s.find("grasped trolley 0"), std::string::npos) << "events before the kill are kept" << s;
    // A mission that ended is not resumed again.
    expectOneErrorLine(run("run --resume " + out), "trolleybot run", "has ended (complete)");
  }
}

// On a robot the odometry restarts at the origin with the process: resumed
// with --odometry-restarted, the mission re-aligns its first scan with the
// saved map before the robot moves, and delivers the trolley it carried.
TEST(CliRun, AResumeAfterTheOdometryRestartedReAlignsWithTheSavedMap) {
  TempDir dir;
  const std::string out = (dir.path() / "m").string();
  const std::string world = std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml";
  ::setenv("TROLLEYBOT_KILL_AT", "25", 1);  // carrying the trolley
  run("run --world " + world + " --quiet --journal-period 2 --out " + out);
  ::unsetenv("TROLLEYBOT_KILL_AT");
  ASSERT_TRUE(std::filesystem::exists(out + "/journal/CURRENT"));
  const CmdResult resumed = run("run --resume " + out + " --odometry-restarted --quiet");
  EXPECT_EQ(resumed.code, 0) << resumed.out;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("\"realign\": \"done\""), std::string::npos) << s;
  EXPECT_GE(summaryNumber(s, "realign_scans"), 1);
  EXPECT_EQ(summaryNumber(s, "trolleys_collected"), 1) << s;
  EXPECT_EQ(summaryNumber(s, "collisions"), 0);
  // The mission's pose (the restarted odometry's, corrected) against the truth.
  EXPECT_LT(summaryNumber(s, "pose_error_m"), 0.15) << s;
  EXPECT_NE(s.find("holding: re-aligning the restarted odometry with the saved map"), std::string::npos) << s;
  expectOneErrorLine(run("run --odometry-restarted --out " + out + "x"), "trolleybot run",
                     "--odometry-restarted: goes with --resume");
  // A re-alignment that cannot succeed (a LiDAR that sees 0.6 m: no wall in
  // range to match): the mission gives up before the robot moves, says
  // why, and leaves its journal open to be resumed again.
  const std::string strict = (dir.path() / "strict").string();
  ::setenv("TROLLEYBOT_KILL_AT", "9", 1);
  run("run --world " + world + " --quiet --journal-period 2 --set sim.lidar.max_range=0.6 --out " + strict);
  ::unsetenv("TROLLEYBOT_KILL_AT");
  const CmdResult refused = run("run --resume " + strict + " --odometry-restarted --quiet");
  EXPECT_EQ(refused.code, 1) << refused.out;
  const std::string r = readFile(strict + "/summary.json");
  EXPECT_NE(r.find("cannot re-align the restarted odometry with the saved map within 20 scans"), std::string::npos)
      << r;
  EXPECT_NE(r.find("\"realign\": \"failed\""), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(strict + "/journal/ENDED"));
  EXPECT_NE(run("run --resume " + strict + " --odometry-restarted --quiet").out.find("cannot re-align"),
            std::string::npos)
      << "resumed again";
}

TEST(CliRun, ACorruptJournalIsBadInputAndFreshStartsAnewKeepingIt) {
  TempDir dir;
  const std::string out = (dir.path() / "m").string();
  const std::string world = std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml";
  ::setenv("TROLLEYBOT_KILL_AT", "9", 1);
  run("run --world " + world + " --quiet --journal-period 2 --set sim.lidar.range_noise=0.01 --out " + out);
  ::unsetenv("TROLLEYBOT_KILL_AT");
  ASSERT_TRUE(std::filesystem::exists(out + "/journal/CURRENT"));
  std::string snap;
  for (const auto& e : std::filesystem::directory_iterator(out + "/journal"))
    if (e.path().filename().string().rfind("snap-", 0) == 0) snap = e.path().string();
  ASSERT_FALSE(snap.empty());
  // The simulator's record cut short.
  const std::string sim = readFile(snap + "/sim.bin");
  std::ofstream(snap + "/sim.bin", std::ios::binary) << sim.substr(0, sim.size() / 2);
  expectOneErrorLine(run("run --resume " + out), "trolleybot run", "sim.bin: truncated or replaced");
  // Other options go with the journal's, not the command line's.
  expectOneErrorLine(run("run --resume " + out + " --seed 3"), "trolleybot run", "--seed: run --resume takes");
  expectOneErrorLine(run("run --resume " + dir.file("none")), "trolleybot run", "holds no mission journal");
  expectOneErrorLine(run("run --fresh --out " + out), "trolleybot run", "--fresh: goes with --resume");
  // --fresh: the journal's mission from its start; the broken journal kept beside it.
  const CmdResult fresh = run("run --resume " + out + " --fresh --quiet");
  EXPECT_EQ(fresh.code, 0) << fresh.out;
  EXPECT_TRUE(std::filesystem::exists(out + "/journal.old-1/header.txt"));
  EXPECT_TRUE(std::filesystem::exists(out + "/journal.old-1/CURRENT")) << "nothing is overwritten";
  EXPECT_TRUE(std::filesystem::exists(out + "/journal.old-1/mission.btlog")) << "the old run's files move with it";
  const std::string s = readFile(out + "/summary.json");
  EXPECT_EQ(summaryNumber(s, "resumed_from_s"), -1) << s;
  EXPECT_EQ(summaryNumber(s, "trolleys_collected"), 1) << s;
  // The --set of the first run came along (the journal's parameter overrides).
  EXPECT_NE(readFile(out + "/journal/header.txt").find("sim.lidar.range_noise=0.01"), std::string::npos);
}

// A resume takes the mission's inputs as they were: a relative world path
// and a parameter file work from anywhere (the header names the world by
// its absolute path and the parameters by their copy in the journal); a
// world file changed since, or a journal whose CURRENT is gone, is refused.
TEST(CliRun, AResumeTakesTheMissionsInputsAsTheyWereOrRefuses) {
  TempDir dir;
  namespace fs = std::filesystem;
  fs::copy_file(std::string(TROLLEYBOT_SOURCE_DIR) + "/worlds/two_rooms.yaml", dir.file("w.yaml"));
  std::ofstream(dir.file("p.yaml")) << "robot:\n  base:\n    max_speed: 1.2\n";
  const fs::path was = fs::current_path();
  fs::current_path(dir.path());
  ::setenv("TROLLEYBOT_KILL_AT", "12", 1);
  run("run --world w.yaml --params p.yaml --quiet --journal-period 2 --out m");
  ::unsetenv("TROLLEYBOT_KILL_AT");
  fs::current_path(was);
  const std::string out = dir.file("m");
  ASSERT_TRUE(fs::exists(out + "/journal/CURRENT"));
  EXPECT_EQ(readFile(out + "/journal/header.txt").find("journal.new"), std::string::npos);
  // Moved elsewhere, the mission still resumes (after the checks below).
  fs::rename(out, dir.file("moved"));
  const std::string moved = dir.file("moved");
  // The world file edited since: refused with the header's line.
  const std::string world = readFile(dir.file("w.yaml"));
  std::ofstream(dir.file("w.yaml")) << world << "# edited\n";
  expectOneErrorLine(run("run --resume " + moved), "trolleybot run", "changed since the mission started");
  std::ofstream(dir.file("w.yaml")) << world;
  // CURRENT lost with a snapshot there: refused, not started over.
  fs::rename(moved + "/journal/CURRENT", dir.file("CURRENT.kept"));
  expectOneErrorLine(run("run --resume " + moved), "trolleybot run", "CURRENT: missing, while the snapshot");
  fs::rename(dir.file("CURRENT.kept"), moved + "/journal/CURRENT");
  const CmdResult r = run("run --resume " + moved + " --quiet");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("resumed from"), std::string::npos) << r.out;
  EXPECT_EQ(summaryNumber(readFile(moved + "/summary.json"), "trolleys_collected"), 1);
}
