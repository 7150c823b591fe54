#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "common/option_table.h"
#include "common/text.h"
#include "common/yaml_node.h"
#include "hw/sim/trolley_model.h"
#include "hw/sim/world_io.h"

namespace trolleybot::hw::sim {

namespace {

/// Coordinates beyond kMaxWorldExtent are rejected where they are read.
void checkExtent(const YamlNode& n, const Vec2& p) {
  if (!(std::abs(p.x()) <= kMaxWorldExtent && std::abs(p.y()) <= kMaxWorldExtent))
    n.fail("is beyond the simulator's extent (every coordinate within " +
           std::to_string(static_cast<int>(kMaxWorldExtent)) + " m of the origin)");
}

double readPositive(const YamlNode& n, const std::string& what) {
  const double v = n.asDouble();
  if (!(v > 0.0)) n.fail(what + " must be positive, got " + std::to_string(v));
  return v;
}

/// "ceiling" (to the ceiling) or a positive number.
double readTop(const YamlNode& n) {
  if (n.isScalar() && n.asString() == "ceiling") return kToCeiling;
  return readPositive(n, "height");
}

Prism readSolid(const YamlNode& n) {
  n.allowOnly({"shape", "center", "size", "radius", "yaw", "height", "top", "z_min", "class"});
  const std::string shape = n.has("shape") ? n["shape"].asString() : "box";
  PointClass label = PointClass::kObstacle;
  if (auto c = n.find("class")) {
    if (!parseSolidClass(c->asString(), &label))
      c->fail("unknown class '" + c->asString() + "'; expected wall, obstacle or pillar");
  }
  double z_min = 0.0;
  if (auto z = n.find("z_min")) {
    z_min = z->asDouble();
    if (z_min < 0.0) z->fail("z_min must be >= 0");
  }
  // `height` above z_min, or `top`, the absolute height of its top.
  if (n.has("height") == n.has("top")) n.fail("give the solid's height (above z_min) or its top, one of the two");
  double z_max = 0.0;
  if (n.has("top")) {
    const YamlNode t = n["top"];
    z_max = t.isScalar() && t.asString() == "ceiling" ? kToCeiling : t.asDouble();
    if (!(z_max > z_min)) t.fail("top must be above z_min");
  } else {
    const double height = readTop(n["height"]);
    z_max = std::isinf(height) ? kToCeiling : z_min + height;
  }
  const Vec2 center = n["center"].asVec2();
  checkExtent(n["center"], center);
  if (shape == "box") {
    if (n.has("radius")) n["radius"].fail("a box has no radius; use size: [sx, sy]");
    const YamlNode sn = n["size"];
    const Vec2 size = sn.asVec2();
    if (!(size.x() > 0 && size.y() > 0)) sn.fail("size must be positive");
    const double yaw = n.has("yaw") ? n["yaw"].asDouble() : 0.0;
    return Prism::box(center, size, yaw, z_min, z_max, label);
  }
  if (shape == "cylinder") {
    if (n.has("size")) n["size"].fail("a cylinder has no size; use radius");
    return Prism::cylinder(center, readPositive(n["radius"], "radius"), z_min, z_max, label);
  }
  n["shape"].fail("unknown shape '" + shape + "'; expected box or cylinder");
}

}  // namespace

World parseWorldYamlNode(const YamlNode& root) {
  if (!root.isMap()) root.fail("a world file must be a mapping");
  root.allowOnly({"name", "bounds", "ceiling", "walls", "obstacles", "doors", "trolleys", "dock", "start"});
  World w;
  w.source = root.file();
  w.name = root.has("name") ? root["name"].asString() : root.file();
  if (auto c = root.find("ceiling")) {
    c->allowOnly({"height", "regions"});
    w.default_ceiling = readPositive((*c)["height"], "ceiling height");
    if (auto regions = c->find("regions")) {
      for (size_t i = 0; i < regions->size(); ++i) {
        const YamlNode r = regions->at(i);
        r.allowOnly({"polygon", "height"});
        w.ceiling_regions.push_back({r["polygon"].asPolygon(), readPositive(r["height"], "ceiling height")});
      }
    }
  }
  if (auto walls = root.find("walls")) {
    for (size_t i = 0; i < walls->size(); ++i) {
      const YamlNode wn = walls->at(i);
      wn.allowOnly({"from", "to", "thickness"});
      const Vec2 a = wn["from"].asVec2(), b = wn["to"].asVec2();
      checkExtent(wn["from"], a);
      checkExtent(wn["to"], b);
      if ((b - a).norm() < 1e-6) wn.fail("wall has zero length");
      const double t = wn.has("thickness") ? readPositive(wn["thickness"], "thickness") : 0.15;
      w.solids.push_back(Prism::wall(a, b, t));
    }
  }
  if (auto obstacles = root.find("obstacles")) {
    for (size_t i = 0; i < obstacles->size(); ++i) w.solids.push_back(readSolid(obstacles->at(i)));
  }
  if (w.solids.empty()) root.fail("the world has no walls and no obstacles");
  if (auto doors = root.find("doors")) {
    // Doorways a door may close (sim.faults.door_close_time): the gap's two ends.
    for (size_t i = 0; i < doors->size(); ++i) {
      const YamlNode dn = doors->at(i);
      dn.allowOnly({"from", "to", "thickness", "height"});
      Doorway d;
      d.a = dn["from"].asVec2();
      d.b = dn["to"].asVec2();
      checkExtent(dn["from"], d.a);
      checkExtent(dn["to"], d.b);
      if (d.width() < 0.3) dn.fail("a doorway must be at least 0.3 m wide");
      if (dn.has("thickness")) d.thickness = readPositive(dn["thickness"], "thickness");
      if (dn.has("height")) d.height = readPositive(dn["height"], "door height");
      w.doors.push_back(d);
    }
  }
  if (auto d = root.find("dock")) {
    d->allowOnly({"pose", "radius"});
    w.dock.pose = (*d)["pose"].asPose2();
    checkExtent((*d)["pose"], w.dock.pose.position());
    if (d->has("radius")) w.dock.radius = readPositive((*d)["radius"], "dock radius");
  } else {
    root.fail("missing required key 'dock'");
  }
  w.start = root["start"].asPose2();
  checkExtent(root["start"], w.start.position());
  w.fitBounds();
  if (auto b = root.find("bounds")) {
    // An exported world keeps its box (an imported floor plan's is its image).
    b->allowOnly({"min", "max"});
    const Vec2 lo = (*b)["min"].asVec2(), hi = (*b)["max"].asVec2();
    checkExtent((*b)["min"], lo);
    checkExtent((*b)["max"], hi);
    w.fitBounds(0.0);
    if (!(lo.x() <= w.bounds_min.x() + 1e-9 && lo.y() <= w.bounds_min.y() + 1e-9 && hi.x() >= w.bounds_max.x() - 1e-9 &&
          hi.y() >= w.bounds_max.y() - 1e-9))
      b->fail("bounds must enclose every solid, the dock and the start");
    w.bounds_min = lo;
    w.bounds_max = hi;
  }
  if (auto ts = root.find("trolleys")) {
    for (size_t i = 0; i < ts->size(); ++i) {
      const YamlNode tn = ts->at(i);
      tn.allowOnly({"pose"});
      w.trolleys.push_back({tn["pose"].asPose2()});
    }
  }
  // Everything the simulator needs of a world, each problem at its key.
  const size_t walls = root.has("walls") ? root["walls"].size() : 0;
  for (const WorldProblem& p : worldProblems(w)) {
    if (p.element == "start") root["start"].fail(p.what);
    if (p.element == "dock") root["dock"].fail(p.what);
    if (p.element.rfind("trolleys[", 0) == 0) root["trolleys"].at(std::stoul(p.element.substr(9))).fail(p.what);
    if (p.element.rfind("solids[", 0) == 0) {
      const size_t i = std::stoul(p.element.substr(7));
      if (i < walls) root["walls"].at(i).fail(p.what);
      root["obstacles"].at(i - walls).fail(p.what);
    }
    root.fail(p.element + ": " + p.what);
  }
  return w;
}

World loadWorldYaml(const std::string& path) { return parseWorldYamlNode(YamlNode::loadFile(path)); }

World parseWorldYaml(const std::string& text, const std::string& source) {
  return parseWorldYamlNode(YamlNode::loadString(text, source));
}

namespace {
/// A YAML double-quoted string: names may hold any character, and control
/// characters are escaped rather than written raw.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (unsigned char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}
}  // namespace

void saveWorldYaml(const World& w, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot write file");
  // Every number is written so that it reads back to the same double: the
  // exported world simulates exactly like the one it came from.
  const auto num = [](double x) { return formatExact(x); };
  auto vec = [&](const Vec2& v) { return "[" + num(v.x()) + ", " + num(v.y()) + "]"; };
  auto pose = [&](const Pose2& p) { return "[" + num(p.x) + ", " + num(p.y) + ", " + num(p.yaw) + "]"; };
  out << "# trolleybot world (docs/worlds.md)\n";
  out << "name: " << quoted(w.name.empty() ? "world" : w.name) << "\n";
  out << "bounds: {min: " << vec(w.bounds_min) << ", max: " << vec(w.bounds_max) << "}\n";
  out << "ceiling:\n  height: " << num(w.default_ceiling) << "\n";
  if (!w.ceiling_regions.empty()) {
    out << "  regions:\n";
    for (const auto& r : w.ceiling_regions) {
      out << "    - {height: " << num(r.height) << ", polygon: [";
      for (size_t i = 0; i < r.polygon.size(); ++i) out << (i ? ", " : "") << vec(r.polygon[i]);
      out << "]}\n";
    }
  }
  out << "obstacles:\n";
  for (const auto& s : w.solids) {
    out << "  - {class: " << toString(s.label) << ", center: " << vec(s.center);
    if (std::isinf(s.z_max))
      out << ", height: ceiling";
    else if (s.z_min == 0.0)
      out << ", height: " << num(s.z_max);
    else
      out << ", top: " << num(s.z_max);
    if (s.z_min > 0) out << ", z_min: " << num(s.z_min);
    if (s.shape == Prism::Shape::kBox)
      out << ", shape: box, size: " << vec(2.0 * s.half_extent) << ", yaw: " << num(s.yaw) << "}\n";
    else
      out << ", shape: cylinder, radius: " << num(s.radius) << "}\n";
  }
  if (!w.doors.empty()) {
    out << "doors:\n";
    for (const auto& d : w.doors)
      out << "  - {from: " << vec(d.a) << ", to: " << vec(d.b) << ", thickness: " << num(d.thickness)
          << ", height: " << num(d.height) << "}\n";
  }
  out << "trolleys:\n";
  for (const auto& t : w.trolleys) out << "  - {pose: " << pose(t.pose) << "}\n";
  if (w.trolleys.empty()) out << "  []\n";
  out << "dock: {pose: " << pose(w.dock.pose) << ", radius: " << num(w.dock.radius) << "}\n";
  out << "start: " << pose(w.start) << "\n";
  if (!out) throw InputError(path, "cannot write file");
}

std::string trolleyPlacementProblem(const World& world, const Pose2& pose, int ignore_index) {
  if (!pose.isFinite()) return "has a non-finite pose";
  const Polygon2 fp = TrolleyModel::footprint(pose);
  for (const auto& v : fp) {
    if (v.x() < world.bounds_min.x() || v.y() < world.bounds_min.y() || v.x() > world.bounds_max.x() ||
        v.y() > world.bounds_max.y())
      return "is outside the world";
  }
  for (const auto& s : world.solids) {
    if (!s.touchesFloor()) continue;
    const bool overlap = s.shape == Prism::Shape::kCylinder ? convexPolygonIntersectsDisc(fp, s.center, s.radius)
                                                            : convexPolygonsOverlap(fp, s.footprint());
    if (overlap) {
      std::ostringstream os;
      os << "overlaps " << withArticle(toString(s.label)) << " at (" << s.center.x() << ", " << s.center.y() << ")";
      return os.str();
    }
  }
  for (size_t i = 0; i < world.trolleys.size(); ++i) {
    if (static_cast<int>(i) == ignore_index) continue;
    if (convexPolygonsOverlap(fp, TrolleyModel::footprint(world.trolleys[i].pose)))
      return "overlaps trolley " + std::to_string(i);
  }
  return "";
}

}  // namespace trolleybot::hw::sim
