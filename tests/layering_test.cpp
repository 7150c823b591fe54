// The build's layering (docs/architecture.md): which folder may include and
// link which. Every `#include "folder/..."` of the source tree and every link
// between our CMake targets is checked against the allowed edges, so that a
// world-model file including the simulator, or bt linking anything but
// common, fails here rather than being noticed by link order.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"

namespace trolleybot {
namespace {

namespace fs = std::filesystem;

/// The module a repository-relative path belongs to: its top folder, except
/// hw/sim and hw/ros (implementations of the hw interface).
std::string moduleOf(const std::string& rel) {
  const size_t slash = rel.find('/');
  if (slash == std::string::npos) return "";
  const std::string top = rel.substr(0, slash);
  if (top == "hw") {
    if (rel.rfind("hw/sim/", 0) == 0) return "hw/sim";
    if (rel.rfind("hw/ros/", 0) == 0) return "hw/ros";
  }
  return top;
}

/// What each module may include (itself included). Folders not listed
/// (docs, config, ...) hold no code.
const std::map<std::string, std::set<std::string>>& allowedIncludes() {
  static const std::map<std::string, std::set<std::string>> m{
      {"common", {"common"}},
      {"bt", {"bt", "common"}},
      {"world_model", {"world_model", "common"}},
      {"skills", {"skills", "world_model", "common"}},
      {"hw", {"hw", "common"}},
      {"hw/sim", {"hw/sim", "hw", "common"}},
      {"hw/ros", {"hw/ros", "hw", "common"}},
      {"nodes", {"nodes", "skills", "world_model", "bt", "hw", "common"}},
      {"eval", {"eval", "world_model", "skills", "hw/sim", "hw", "common"}},
      {"apps", {"apps", "eval", "nodes", "skills", "world_model", "bt", "hw/sim", "hw/ros", "hw", "common"}},
      {"bench", {"bench", "eval", "nodes", "skills", "world_model", "bt", "hw/sim", "hw", "common"}},
      {"tests", {"tests", "apps", "eval", "nodes", "skills", "world_model", "bt", "hw/sim", "hw/ros", "hw", "common"}},
  };
  return m;
}

/// Our CMake targets and what each may link (directly).
const std::map<std::string, std::set<std::string>>& allowedLinks() {
  static const std::map<std::string, std::set<std::string>> m{
      {"trolleybot_common", {}},
      {"trolleybot_bt", {"trolleybot_common"}},
      {"trolleybot_world_model", {"trolleybot_common"}},
      {"trolleybot_skills", {"trolleybot_world_model", "trolleybot_common"}},
      {"trolleybot_hw", {"trolleybot_common"}},
      {"trolleybot_ros", {"trolleybot_hw", "trolleybot_common"}},
      {"trolleybot_sim", {"trolleybot_hw", "trolleybot_common"}},
      {"trolleybot_eval",
       {"trolleybot_world_model", "trolleybot_skills", "trolleybot_sim", "trolleybot_hw", "trolleybot_common"}},
      {"trolleybot_nodes",
       {"trolleybot_skills", "trolleybot_world_model", "trolleybot_bt", "trolleybot_hw", "trolleybot_common"}},
  };
  return m;
}

/// Every include of `root`'s code that crosses a forbidden edge, as
/// "file:line: includes x (module m may not include n)".
std::vector<std::string> includeViolations(const fs::path& root) {
  std::vector<std::string> out;
  const std::regex include_re(R"re(^\s*#\s*include\s*"([^"]+)")re");
  for (const auto& [module, allowed] : allowedIncludes()) {
    const fs::path dir = root / module;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      const std::string ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".h" && ext != ".cpp" && ext != ".hpp")) continue;
      const std::string rel = fs::relative(e.path(), root).generic_string();
      if (moduleOf(rel) != module) continue;  // hw/sim files are checked as hw/sim, not hw
      std::ifstream f(e.path());
      std::string line;
      int line_no = 0;
      while (std::getline(f, line)) {
        ++line_no;
        std::smatch m;
        if (!std::regex_search(line, m, include_re)) continue;
        const std::string target = m[1];
        if (target.rfind("../", 0) == 0) {
          out.push_back(rel + ":" + std::to_string(line_no) + ": includes " + target +
                        " (relative paths out of a folder)");
          continue;
        }
        const std::string to = moduleOf(target);
        if (to.empty() || !allowedIncludes().count(to)) continue;  // a file of the same folder, or a library
        if (!allowed.count(to))
          out.push_back(rel + ":" + std::to_string(line_no) + ": includes " + target + " (" + module +
                        " may not include " + to + ")");
      }
    }
  }
  return out;
}

/// ROS headers (<ros/...>, <sensor_msgs/...>, ...) outside hw/ros, apps and
/// the ROS tests (tests/hw/ros), as "file:line: includes <x>": the core builds
/// and runs without ROS, and a ROS 2 port replaces those folders only.
std::vector<std::string> rosHeaderViolations(const fs::path& root) {
  static const std::set<std::string> ros_packages{
      "ros",      "sensor_msgs", "nav_msgs",           "geometry_msgs",   "std_msgs", "std_srvs",      "tf2",
      "tf2_ros",  "tf2_msgs",    "visualization_msgs", "diagnostic_msgs", "rosbag",   "rosgraph_msgs", "xmlrpcpp",
      "XmlRpc.h", "roscpp",      "message_filters",    "rosconsole"};
  const std::regex include_re(R"re(^\s*#\s*include\s*[<"]([^>"/]+)(/|>|"))re");
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".h" && ext != ".cpp" && ext != ".hpp")) continue;
    const std::string rel = fs::relative(e.path(), root).generic_string();
    if (rel.rfind("build", 0) == 0 || rel.rfind("hw/ros/", 0) == 0 || rel.rfind("apps/", 0) == 0 ||
        rel.rfind("tests/hw/ros/", 0) == 0 || rel.find('/') == std::string::npos)
      continue;
    std::ifstream f(e.path());
    std::string line;
    int line_no = 0;
    while (std::getline(f, line)) {
      ++line_no;
      std::smatch m;
      if (std::regex_search(line, m, include_re) && ros_packages.count(m[1]))
        out.push_back(rel + ":" + std::to_string(line_no) + ": includes a ROS header (" + m[1].str() +
                      "/...): only hw/ros, apps and tests/hw/ros may");
    }
  }
  return out;
}

/// Forbidden links in a "target: lib;lib;..." file (one target a line).
std::vector<std::string> linkViolations(const std::string& graph) {
  std::vector<std::string> out;
  std::istringstream in(graph);
  std::string line;
  while (std::getline(in, line)) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string target = line.substr(0, colon);
    auto allowed = allowedLinks().find(target);
    if (allowed == allowedLinks().end()) continue;
    std::stringstream libs(line.substr(colon + 1));
    std::string lib;
    while (std::getline(libs, lib, ';')) {
      lib.erase(0, lib.find_first_not_of(' '));
      if (lib.rfind("trolleybot_", 0) == 0 && !allowed->second.count(lib)) out.push_back(target + " links " + lib);
    }
  }
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += "\n  " + x;
  return s;
}

TEST(Layering, TheCheckerFindsForbiddenIncludes) {
  const testsupport::TempDir tmp;
  const auto write = [&](const std::string& rel, const std::string& text) {
    fs::create_directories((tmp.path() / rel).parent_path());
    std::ofstream(tmp.path() / rel) << text;
  };
  write("world_model/map.cpp", "#include \"world_model/map.h\"\n#include <vector>\n#include \"hw/sim/world.h\"\n");
  write("bt/node.h", "#include \"common/clock.h\"\n#include \"skills/x.h\"\n");
  write("skills/a.cpp", "#include \"apps/params.h\"\n");
  write("bench/b.cpp", "#include \"../tests/util.h\"\n#include \"tests/util.h\"\n");
  write("hw/sim/s.cpp", "#include \"hw/robot.h\"\n#include \"world_model/map.h\"\n");
  write("common/ok.h", "#include \"common/errors.h\"\n");
  const auto v = includeViolations(tmp.path());
  const std::string all = joined(v);
  EXPECT_EQ(v.size(), 6u) << all;
  for (const char* expected : {"world_model/map.cpp:3: includes hw/sim/world.h (world_model may not include hw/sim)",
                               "bt/node.h:2: includes skills/x.h", "skills/a.cpp:1: includes apps/params.h",
                               "bench/b.cpp:1: includes ../tests/util.h", "bench/b.cpp:2: includes tests/util.h",
                               "hw/sim/s.cpp:2: includes world_model/map.h (hw/sim may not include world_model)"})
    EXPECT_NE(all.find(expected), std::string::npos) << expected << " not in:" << all;
}

TEST(Layering, TheCheckerFindsRosHeadersOutsideTheBridge) {
  const testsupport::TempDir tmp;
  const auto write = [&](const std::string& rel, const std::string& text) {
    fs::create_directories((tmp.path() / rel).parent_path());
    std::ofstream(tmp.path() / rel) << text;
  };
  write("nodes/a.cpp", "#include <vector>\n#include <ros/ros.h>\n");
  write("world_model/b.h", "#include <sensor_msgs/PointCloud2.h>\n");
  write("hw/sim/c.cpp", "#include \"tf2_ros/buffer.h\"\n");
  write("hw/ros/ok.cpp", "#include <ros/ros.h>\n");
  write("apps/ros/ok.cpp", "#include <nav_msgs/Odometry.h>\n");
  write("tests/hw/ros/ok.cpp", "#include <ros/ros.h>\n");
  write("skills/fine.cpp", "#include <rosy/thing.h>\n#include \"common/scan.h\"\n");
  const auto v = rosHeaderViolations(tmp.path());
  const std::string all = joined(v);
  EXPECT_EQ(v.size(), 3u) << all;
  for (const char* expected : {"nodes/a.cpp:2: includes a ROS header (ros/...)", "world_model/b.h:1",
                               "hw/sim/c.cpp:1: includes a ROS header (tf2_ros/...)"})
    EXPECT_NE(all.find(expected), std::string::npos) << expected << " not in:" << all;
}

TEST(Layering, RosHeadersStayInTheBridge) {
  const auto v = rosHeaderViolations(TROLLEYBOT_SOURCE_DIR);
  EXPECT_TRUE(v.empty()) << "ROS headers outside hw/ros, apps and tests/hw/ros:" << joined(v);
}

TEST(Layering, TheCheckerFindsForbiddenLinks) {
  const auto v = linkViolations(
      "trolleybot_bt: trolleybot_common;PkgConfig::TINYXML2\n"
      "trolleybot_world_model: trolleybot_common;trolleybot_sim\n"
      "trolleybot_skills: trolleybot_world_model;trolleybot_app\n");
  EXPECT_EQ(joined(v), "\n  trolleybot_world_model links trolleybot_sim\n  trolleybot_skills links trolleybot_app");
}

TEST(Layering, SourceIncludesFollowTheArchitecture) {
  const auto v = includeViolations(TROLLEYBOT_SOURCE_DIR);
  EXPECT_TRUE(v.empty()) << "forbidden includes:" << joined(v);
}

TEST(Layering, TargetLinksFollowTheArchitecture) {
  std::ifstream f(std::string(TROLLEYBOT_BINARY_DIR) + "/link_graph.txt");
  ASSERT_TRUE(f) << "the build writes link_graph.txt when it configures";
  std::stringstream ss;
  ss << f.rdbuf();
  // Every library target is in the file.
  // (trolleybot_ros only in a build with ROS: TROLLEYBOT_ROS=OFF has none.)
  for (const auto& [target, allowed] : allowedLinks()) {
    if (target == "trolleybot_ros") continue;
    EXPECT_NE(ss.str().find(target + ":"), std::string::npos) << target;
  }
  const auto v = linkViolations(ss.str());
  EXPECT_TRUE(v.empty()) << "forbidden links:" << joined(v);
}

}  // namespace
}  // namespace trolleybot
