#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "common/yaml_node.h"
#include "hw/sim/trolley_model.h"
#include "hw/sim/world_io.h"

namespace trolleybot::hw::sim {

namespace {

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
  n.allowOnly({"shape", "center", "size", "radius", "yaw", "height", "z_min", "class"});
  const std::string shape = n.has("shape") ? n["shape"].asString() : "box";
  PointClass label = PointClass::kObstacle;
  if (auto c = n.find("class")) {
    if (!parseSolidClass(c->asString(), &label)) c->fail("unknown class '" + c->asString() + "'; expected wall, obstacle or pillar");
  }
  double z_min = 0.0;
  if (auto z = n.find("z_min")) {
    z_min = z->asDouble();
    if (z_min < 0.0) z->fail("z_min must be >= 0");
  }
  const double top = readTop(n["height"]);
  const double z_max = std::isinf(top) ? kToCeiling : z_min + top;
  const Vec2 center = n["center"].asVec2();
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
  root.allowOnly({"name", "ceiling", "walls", "obstacles", "trolleys", "dock", "start"});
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
      if ((b - a).norm() < 1e-6) wn.fail("wall has zero length");
      const double t = wn.has("thickness") ? readPositive(wn["thickness"], "thickness") : 0.15;
      w.solids.push_back(Prism::wall(a, b, t));
    }
  }
  if (auto obstacles = root.find("obstacles")) {
    for (size_t i = 0; i < obstacles->size(); ++i) w.solids.push_back(readSolid(obstacles->at(i)));
  }
  if (w.solids.empty()) root.fail("the world has no walls and no obstacles");
  if (auto d = root.find("dock")) {
    d->allowOnly({"pose", "radius"});
    w.dock.pose = (*d)["pose"].asPose2();
    if (d->has("radius")) w.dock.radius = readPositive((*d)["radius"], "dock radius");
  } else {
    root.fail("missing required key 'dock'");
  }
  w.start = root["start"].asPose2();
  w.fitBounds();
  if (auto ts = root.find("trolleys")) {
    for (size_t i = 0; i < ts->size(); ++i) {
      const YamlNode tn = ts->at(i);
      tn.allowOnly({"pose"});
      w.trolleys.push_back({tn["pose"].asPose2()});
    }
    w.fitBounds();
    for (size_t i = 0; i < ts->size(); ++i) {
      const std::string why = trolleyPlacementProblem(w, w.trolleys[i].pose, static_cast<int>(i));
      if (!why.empty()) ts->at(i).fail("trolley " + std::to_string(i) + " " + why);
    }
  }
  return w;
}

World loadWorldYaml(const std::string& path) { return parseWorldYamlNode(YamlNode::loadFile(path)); }

World parseWorldYaml(const std::string& text, const std::string& source) {
  return parseWorldYamlNode(YamlNode::loadString(text, source));
}

void saveWorldYaml(const World& w, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "cannot write file");
  out << std::setprecision(6);
  auto vec = [](const Vec2& v) {
    std::ostringstream s;
    s << std::setprecision(6) << "[" << v.x() << ", " << v.y() << "]";
    return s.str();
  };
  auto pose = [](const Pose2& p) {
    std::ostringstream s;
    s << std::setprecision(6) << "[" << p.x << ", " << p.y << ", " << p.yaw << "]";
    return s.str();
  };
  out << "# trolleybot world (docs/worlds.md)\n";
  out << "name: " << (w.name.empty() ? "world" : w.name) << "\n";
  out << "ceiling:\n  height: " << w.default_ceiling << "\n";
  if (!w.ceiling_regions.empty()) {
    out << "  regions:\n";
    for (const auto& r : w.ceiling_regions) {
      out << "    - {height: " << r.height << ", polygon: [";
      for (size_t i = 0; i < r.polygon.size(); ++i) out << (i ? ", " : "") << vec(r.polygon[i]);
      out << "]}\n";
    }
  }
  out << "obstacles:\n";
  for (const auto& s : w.solids) {
    const std::string height = std::isinf(s.z_max) ? "ceiling" : std::to_string(s.z_max - s.z_min);
    out << "  - {class: " << toString(s.label) << ", center: " << vec(s.center) << ", height: " << height;
    if (s.z_min > 0) out << ", z_min: " << s.z_min;
    if (s.shape == Prism::Shape::kBox)
      out << ", shape: box, size: " << vec(2.0 * s.half_extent) << ", yaw: " << s.yaw << "}\n";
    else
      out << ", shape: cylinder, radius: " << s.radius << "}\n";
  }
  out << "trolleys:\n";
  for (const auto& t : w.trolleys) out << "  - {pose: " << pose(t.pose) << "}\n";
  if (w.trolleys.empty()) out << "  []\n";
  out << "dock: {pose: " << pose(w.dock.pose) << ", radius: " << w.dock.radius << "}\n";
  out << "start: " << pose(w.start) << "\n";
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
      os << "overlaps a " << toString(s.label) << " at (" << s.center.x() << ", " << s.center.y() << ")";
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
