// Importers of real floor plans (ROS map_server maps, bare images) and Gazebo
// SDF box worlds, and the world-spec dispatcher.

#include <tinyxml2.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "common/yaml_node.h"
#include "hw/sim/image_io.h"
#include "hw/sim/world_io.h"

namespace trolleybot::hw::sim {

namespace {

enum class Pixel : uint8_t { kFree, kWall, kFurniture };

/// Greedy rectangle cover of the pixels of one class: runs per row, merged
/// with identical runs of the rows below. Rectangles as [x0, x1) x [y0, y1).
struct PixelRect {
  int x0, x1, y0, y1;
};
std::vector<PixelRect> coverRectangles(const std::vector<Pixel>& px, int w, int h, Pixel cls) {
  std::vector<PixelRect> done;
  std::map<std::pair<int, int>, PixelRect> open;  // (x0, x1) -> rectangle growing downwards
  for (int y = 0; y <= h; ++y) {
    std::map<std::pair<int, int>, PixelRect> next;
    if (y < h) {
      for (int x = 0; x < w;) {
        if (px[static_cast<size_t>(y) * w + x] != cls) {
          ++x;
          continue;
        }
        int e = x;
        while (e < w && px[static_cast<size_t>(y) * w + e] == cls) ++e;
        auto it = open.find({x, e});
        if (it != open.end()) {
          PixelRect r = it->second;
          r.y1 = y + 1;
          next[{x, e}] = r;
          open.erase(it);
        } else {
          next[{x, e}] = {x, e, y, y + 1};
        }
        x = e;
      }
    }
    for (const auto& kv : open) done.push_back(kv.second);
    open.swap(next);
  }
  return done;
}

/// A start given with the import (start=x,y,yaw): checked like any pose; the
/// dock moves behind it when the importer's dock would sit under the robot.
void useGivenStart(World& world, const Pose2& start, const BaseOptions& base) {
  world.start = start;
  if ((world.dock.pose.position() - start.position()).norm() < 1.5)
    world.dock.pose = {start.x - 1.5 * std::cos(start.yaw), start.y - 1.5 * std::sin(start.yaw), start.yaw + M_PI};
  const std::string why = poseProblem(world, start, base);
  if (!why.empty()) throw InputError(world.source, "start: " + why);
}

World worldFromPixels(const std::vector<Pixel>& px, int w, int h, double res, const Vec2& origin,
                      const ImportOptions& opt, const std::string& source) {
  World world;
  world.source = source;
  world.name = std::filesystem::path(source).stem().string();
  world.default_ceiling = opt.ceiling > 0 ? opt.ceiling : 3.0;
  for (Pixel cls : {Pixel::kWall, Pixel::kFurniture}) {
    for (const auto& r : coverRectangles(px, w, h, cls)) {
      // Image row 0 is the top of the map; the origin is the lower-left pixel.
      const Vec2 lo = origin + Vec2(r.x0 * res, (h - r.y1) * res);
      const Vec2 hi = origin + Vec2(r.x1 * res, (h - r.y0) * res);
      if (cls == Pixel::kWall) {
        Prism p = Prism::box(0.5 * (lo + hi), hi - lo, 0.0, 0.0, kToCeiling, PointClass::kWall);
        world.solids.push_back(p);
      } else {
        world.solids.push_back(
            Prism::box(0.5 * (lo + hi), hi - lo, 0.0, 0.0, opt.furniture_height, PointClass::kObstacle));
      }
    }
  }
  if (world.solids.empty()) throw InputError(source, "the map has no occupied pixels: nothing to extrude");
  world.bounds_min = origin;
  world.bounds_max = origin + Vec2(w * res, h * res);
  BaseOptions base;
  placeStartAndDock(world, base);
  if (opt.start) useGivenStart(world, *opt.start, base);
  world.bounds_min = origin;
  world.bounds_max = origin + Vec2(w * res, h * res);
  placeTrolleys(world, opt.trolleys, opt.seed, base);
  return world;
}

/// The largest floor plan read: 16384 pixels a side (at 5 cm, 819 m).
constexpr long kMaxImageSide = 16384;

/// Width and height from a PNG's IHDR or a PGM's header, read before the
/// image is decoded, so that a file claiming 100000² pixels or not being an
/// image at all is rejected in our words (not by the decoder).
void checkImageHeader(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw InputError(path, "cannot read file");
  unsigned char h[64] = {0};
  const size_t n = std::fread(h, 1, sizeof h, f);
  std::fclose(f);
  long w = -1, ht = -1;
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 24 && std::equal(kPng, kPng + 8, h)) {
    w = (long(h[16]) << 24) | (long(h[17]) << 16) | (long(h[18]) << 8) | long(h[19]);
    ht = (long(h[20]) << 24) | (long(h[21]) << 16) | (long(h[22]) << 8) | long(h[23]);
  } else if (n >= 2 && h[0] == 'P' && (h[1] == '2' || h[1] == '5')) {
    std::istringstream in(std::string(reinterpret_cast<const char*>(h) + 2, n - 2));
    in >> w >> ht;
  } else {
    throw InputError(path, "not a PNG or PGM image");
  }
  if (w <= 0 || ht <= 0) throw InputError(path, "the image header gives no valid size");
  if (w > kMaxImageSide || ht > kMaxImageSide)
    throw InputError(path, "the image is " + std::to_string(w) + " x " + std::to_string(ht) + " pixels; at most " +
                               std::to_string(kMaxImageSide) + " a side is read");
}

}  // namespace

cv::Mat readGreyImage(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "file not found");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory, not an image");
  checkImageHeader(path);
  cv::Mat img;
  try {
    img = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    img.release();
  }
  if (img.empty()) throw InputError(path, "cannot decode the image (a damaged PNG or PGM?)");
  return img;
}

World importImage(const std::string& path, const ImportOptions& opt) {
  if (!(opt.resolution > 0)) throw InputError(path, "resolution must be positive");
  const cv::Mat img = readGreyImage(path);
  // Everything that is not white is wall (plans draw walls black and the
  // outside in grey). A furniture map NAME_furnitures.png next to its bare
  // NAME.png: pixels free in the bare plan but not in the furnished one are
  // furniture, extruded as low obstacles.
  cv::Mat bare;
  const std::string suffix = "_furnitures";
  const std::filesystem::path p(path);
  const std::string stem = p.stem().string();
  if (stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0) {
    const auto sibling = p.parent_path() / (stem.substr(0, stem.size() - suffix.size()) + p.extension().string());
    if (std::filesystem::exists(sibling)) {
      bare = readGreyImage(sibling.string());
      if (bare.size() != img.size()) throw InputError(sibling.string(), "size differs from " + path);
    }
  }
  std::vector<Pixel> px(static_cast<size_t>(img.rows) * img.cols);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      Pixel cls = Pixel::kFree;
      if (img.at<uint8_t>(y, x) <= 250) {
        cls = !bare.empty() && bare.at<uint8_t>(y, x) > 250 ? Pixel::kFurniture : Pixel::kWall;
      }
      px[static_cast<size_t>(y) * img.cols + x] = cls;
    }
  World world = worldFromPixels(px, img.cols, img.rows, opt.resolution, {0.0, 0.0}, opt, path);
  // Ground-truth rooms: NAME_gt_segmentation.png next to the plan (the ipa
  // benchmark's: rooms as white regions between black separator lines),
  // each region of at least 0.5 m² traced into a polygon.
  const std::string base =
      stem.size() > suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0
          ? stem.substr(0, stem.size() - suffix.size())
          : stem;
  const auto gt_path = p.parent_path() / (base + "_gt_segmentation" + p.extension().string());
  if (std::filesystem::exists(gt_path)) {
    const cv::Mat gt = readGreyImage(gt_path.string());
    if (gt.size() != img.size()) throw InputError(gt_path.string(), "size differs from " + path);
    cv::Mat white = gt > 250, labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(white, labels, stats, centroids, 4, CV_32S);
    const double res = opt.resolution;
    const int min_cells = static_cast<int>(std::ceil(0.5 / (res * res)));
    for (int k = 1; k < n; ++k) {
      if (stats.at<int>(k, cv::CC_STAT_AREA) < min_cells) continue;
      const cv::Rect box(stats.at<int>(k, cv::CC_STAT_LEFT), stats.at<int>(k, cv::CC_STAT_TOP),
                         stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
      cv::Mat mask = labels(box) == k;
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, box.tl());
      if (contours.empty()) continue;
      const auto& outline = *std::max_element(contours.begin(), contours.end(), [](const auto& a, const auto& b) {
        return cv::contourArea(a) < cv::contourArea(b);
      });
      std::vector<cv::Point> simple;
      cv::approxPolyDP(outline, simple, 1.0, true);
      if (simple.size() < 3) continue;
      Polygon2 poly;
      for (const cv::Point& q : simple) poly.push_back({(q.x + 0.5) * res, (img.rows - q.y - 0.5) * res});
      world.rooms.push_back({poly, GroundTruthRoom::Kind::kRoom});
    }
  }
  return world;
}

namespace {
World importRosMapNode(const YamlNode& y, const ImportOptions& opt);
}  // namespace

World importRosMap(const std::string& yaml_path, const ImportOptions& opt) {
  return importRosMapNode(YamlNode::loadFile(yaml_path), opt);
}

namespace {
World importRosMapNode(const YamlNode& y, const ImportOptions& opt) {
  const std::string& yaml_path = y.file();
  y.allowOnly({"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"});
  std::string image = y["image"].asString();
  if (!std::filesystem::path(image).is_absolute())
    image = (std::filesystem::path(yaml_path).parent_path() / image).string();
  const double res = y["resolution"].asDouble();
  if (!(res > 0)) y["resolution"].fail("resolution must be positive");
  const auto origin = y["origin"].asDoubles();
  if (origin.size() != 3) y["origin"].fail("expected [x, y, yaw]");
  if (std::abs(origin[2]) > 1e-9) y["origin"].fail("rotated map origins are not supported (yaw must be 0)");
  int negate = 0;
  readInt(y, "negate", negate, 0, 1);
  double occ = 0.65, fre = 0.196;
  readDouble(y, "occupied_thresh", occ, 0.0, 1.0);
  readDouble(y, "free_thresh", fre, 0.0, 1.0);
  if (!(fre < occ)) y.fail("free_thresh must be below occupied_thresh");
  if (auto m = y.find("mode")) {
    if (m->asString() != "trinary") m->fail("only mode 'trinary' is supported");
  }
  const cv::Mat img = readGreyImage(image);
  std::vector<Pixel> px(static_cast<size_t>(img.rows) * img.cols);
  for (int r = 0; r < img.rows; ++r)
    for (int c = 0; c < img.cols; ++c) {
      const double v = img.at<uint8_t>(r, c);
      const double p = negate ? v / 255.0 : (255.0 - v) / 255.0;
      // Unknown space is not floor the robot may enter: it is extruded like a wall.
      px[static_cast<size_t>(r) * img.cols + c] = p < fre ? Pixel::kFree : Pixel::kWall;
    }
  return worldFromPixels(px, img.cols, img.rows, res, {origin[0], origin[1]}, opt, yaml_path);
}
}  // namespace

namespace {

struct SdfImport {
  std::string path;
  World* world;
  int skipped = 0;
  double wall_top = 0.0;

  Eigen::Isometry3d poseOf(const tinyxml2::XMLElement* e) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    const tinyxml2::XMLElement* p = e->FirstChildElement("pose");
    if (!p || !p->GetText()) return T;
    std::istringstream is(p->GetText());
    double v[6];
    for (double& x : v) {
      if (!(is >> x)) {
        throw InputError(sourceLocation(path, p->GetLineNum()), "<pose> needs six numbers 'x y z roll pitch yaw'");
      }
    }
    T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    T.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    return T;
  }

  void collision(const tinyxml2::XMLElement* c, const Eigen::Isometry3d& parent, const std::string& owner) {
    const Eigen::Isometry3d T = parent * poseOf(c);
    const tinyxml2::XMLElement* geom = c->FirstChildElement("geometry");
    const tinyxml2::XMLElement* box = geom ? geom->FirstChildElement("box") : nullptr;
    if (!box) {
      ++skipped;
      return;
    }
    const tinyxml2::XMLElement* size = box->FirstChildElement("size");
    std::istringstream is(size && size->GetText() ? size->GetText() : "");
    Eigen::Vector3d s;
    if (!(is >> s.x() >> s.y() >> s.z()) || s.minCoeff() <= 0.0) {
      throw InputError(sourceLocation(path, box->GetLineNum()), "<box><size> needs three positive numbers");
    }
    // Find the box axis that is vertical; the other two span its footprint.
    const Eigen::Matrix3d R = T.linear();
    int up = -1;
    for (int k = 0; k < 3; ++k)
      if (std::abs(R(2, k)) > 0.999) up = k;
    if (up < 0) {  // tilted: not a vertical prism
      ++skipped;
      return;
    }
    const int a = (up + 1) % 3, b = (up + 2) % 3;
    const Eigen::Vector3d ax = R.col(a);
    const Vec2 center(T.translation().x(), T.translation().y());
    const double yaw = std::atan2(ax.y(), ax.x());
    const double z0 = T.translation().z() - s[up] / 2, z1 = T.translation().z() + s[up] / 2;
    std::string lower = owner;
    std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
    const double thin = std::min(s[a], s[b]);
    const bool is_wall = lower.find("wall") != std::string::npos || (thin <= 0.3 && s[up] >= 1.5);
    Prism p = Prism::box(center, {s[a], s[b]}, yaw, std::max(0.0, z0), z1,
                         is_wall ? PointClass::kWall : PointClass::kObstacle);
    if (z1 <= 0.0) {
      ++skipped;  // below the floor (ground planes)
      return;
    }
    if (is_wall) wall_top = std::max(wall_top, z1);
    world->solids.push_back(p);
  }

  void visit(const tinyxml2::XMLElement* e, const Eigen::Isometry3d& parent, const std::string& owner) {
    for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      const std::string tag = c->Name();
      const char* name_attr = c->Attribute("name");
      const std::string name = owner + "/" + (name_attr ? name_attr : "");
      if (tag == "model" || tag == "link") {
        visit(c, parent * poseOf(c), name);
      } else if (tag == "collision") {
        collision(c, parent, name);
      } else if (tag == "include") {
        ++skipped;
      }
    }
  }
};

}  // namespace

World importSdf(const std::string& path, const ImportOptions& opt, int* skipped_out) {
  tinyxml2::XMLDocument doc;
  if (!std::filesystem::exists(path)) throw InputError(path, "file not found");
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw InputError(sourceLocation(path, doc.ErrorLineNum()), std::string("XML error: ") + doc.ErrorStr());
  }
  const tinyxml2::XMLElement* root = doc.FirstChildElement("sdf");
  if (!root) throw InputError(path, "not an SDF file: no <sdf> root element");
  World world;
  world.source = path;
  world.name = std::filesystem::path(path).stem().string();
  SdfImport imp{path, &world};
  const tinyxml2::XMLElement* scope = root->FirstChildElement("world");
  imp.visit(scope ? scope : root, Eigen::Isometry3d::Identity(), "");
  if (world.solids.empty()) throw InputError(path, "the SDF has no <box> collision geometry to import");
  if (skipped_out) *skipped_out = imp.skipped;
  // Walls meet the ceiling: unless told, the ceiling is at the tallest wall.
  world.default_ceiling = opt.ceiling > 0 ? opt.ceiling : (imp.wall_top > 0 ? imp.wall_top : 3.0);
  BaseOptions base;
  placeStartAndDock(world, base);
  if (opt.start) useGivenStart(world, *opt.start, base);
  placeTrolleys(world, opt.trolleys, opt.seed, base);
  if (imp.skipped > 0) {
    std::fprintf(stderr, "warning: %s: skipped %d collision geometries that are not vertical boxes\n", path.c_str(),
                 imp.skipped);
  }
  return world;
}

namespace {
/// Loads without the final check; `checked` says whether the loader already
/// ran it (the YAML reader does, to name the key of a problem).
World loadUnchecked(const std::string& spec, bool* checked);
}  // namespace

World loadWorld(const std::string& spec) {
  bool checked = false;
  World w = loadUnchecked(spec, &checked);
  if (!checked) validateWorld(w, spec);
  return w;
}

namespace {

World loadUnchecked(const std::string& spec, bool* checked) {
  std::string head = spec, query;
  const size_t q = spec.find('?');
  if (q != std::string::npos) {
    head = spec.substr(0, q);
    query = spec.substr(q + 1);
  }
  std::error_code ec;
  if (std::filesystem::is_directory(head, ec)) throw InputError(head, "is a directory, not a world file");
  std::map<std::string, std::string> params;
  std::stringstream qs(query);
  for (std::string kv; std::getline(qs, kv, '&');) {
    if (kv.empty()) continue;
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) throw InputError(spec, "expected key=value in '" + kv + "'");
    if (!params.insert({kv.substr(0, eq), kv.substr(eq + 1)}).second)
      throw InputError(spec, "parameter '" + kv.substr(0, eq) + "' is given twice");
  }
  auto number = [&](const std::string& key, double lo, double hi) {
    const std::string& v = params.at(key);
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (v.empty() || *end != '\0' || !(x >= lo && x <= hi)) {
      std::ostringstream os;
      os << "'" << key << "' must be a number in [" << lo << ", " << hi << "], got '" << v << "'";
      throw InputError(spec, os.str());
    }
    return x;
  };
  // Counts and seeds are whole numbers: 1.5 is an error, not 1.
  auto whole = [&](const std::string& key, double lo, double hi) {
    const double x = number(key, lo, hi);
    if (x != std::floor(x))
      throw InputError(spec, "'" + key + "' must be a whole number, got '" + params.at(key) + "'");
    return x;
  };
  auto allow = [&](std::initializer_list<const char*> keys) {
    for (const auto& kv : params) {
      bool ok = false;
      for (const char* k : keys) ok |= kv.first == k;
      if (!ok) {
        std::string all;
        for (const char* k : keys) all += std::string(all.empty() ? "" : ", ") + k;
        throw InputError(spec, "unknown parameter '" + kv.first + "'; expected one of: " + all);
      }
    }
  };
  if (head.rfind("gen:", 0) == 0) {
    allow({"seed", "trolleys"});
    GeneratorOptions g;
    if (params.count("seed")) g.seed = static_cast<uint64_t>(whole("seed", 0, 1e15));
    if (params.count("trolleys")) g.trolleys = static_cast<int>(whole("trolleys", 0, 100));
    const std::string kind = head.substr(4);
    if (kind == "office") return generateOffice(g);
    if (kind == "terminal") return generateTerminal(g);
    throw InputError(spec, "unknown generator '" + kind + "'; expected office or terminal");
  }
  ImportOptions imp;
  imp.ceiling = 0.0;
  auto importParams = [&](bool with_resolution) {
    if (with_resolution)
      allow({"resolution", "ceiling", "trolleys", "seed", "furniture_height", "start"});
    else
      allow({"ceiling", "trolleys", "seed", "furniture_height", "start"});
    if (params.count("start")) {
      std::vector<double> v;
      std::stringstream ss(params.at("start"));
      for (std::string part; std::getline(ss, part, ',');) {
        char* end = nullptr;
        const double x = std::strtod(part.c_str(), &end);
        if (part.empty() || *end != '\0' || !std::isfinite(x))
          throw InputError(spec, "'start' must be x,y,yaw, got '" + params.at("start") + "'");
        v.push_back(x);
      }
      if (v.size() != 3)
        throw InputError(spec, "'start' must be x,y,yaw (three numbers), got '" + params.at("start") + "'");
      imp.start = Pose2{v[0], v[1], v[2]};
    }
    if (params.count("resolution")) imp.resolution = number("resolution", 1e-4, 10.0);
    if (params.count("ceiling")) imp.ceiling = number("ceiling", 0.5, 100.0);
    if (params.count("trolleys")) imp.trolleys = static_cast<int>(whole("trolleys", 0, 100));
    if (params.count("seed")) imp.seed = static_cast<uint64_t>(whole("seed", 0, 1e15));
    if (params.count("furniture_height")) imp.furniture_height = number("furniture_height", 0.05, 10.0);
  };
  std::string ext = std::filesystem::path(head).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  if (ext == ".sdf" || ext == ".world") {
    importParams(false);
    return importSdf(head, imp);
  }
  if (ext == ".png" || ext == ".pgm") {
    importParams(true);
    return importImage(head, imp);
  }
  if (ext == ".yaml" || ext == ".yml") {
    if (!std::filesystem::exists(head)) throw InputError(head, "file not found");
    const YamlNode doc = YamlNode::loadFile(head);
    if (doc.isMap() && doc.has("image")) {
      importParams(false);
      return importRosMapNode(doc, imp);
    }
    if (doc.isMap() && (doc.has("resolution") || doc.has("occupied_thresh") || doc.has("free_thresh")))
      doc.fail(
          "looks like a ROS map_server map (it has resolution/occupied_thresh/free_thresh) but has no "
          "'image:' key naming its picture");
    allow({});
    *checked = true;  // parseWorldYamlNode checks every worldProblems() item at its key
    return parseWorldYamlNode(doc);
  }
  throw InputError(spec,
                   "unknown world source: expected gen:office, gen:terminal, a .yaml world or ROS map, "
                   "a .png/.pgm floor plan or a .sdf world");
}

}  // namespace

}  // namespace trolleybot::hw::sim
