#include "hw/sim/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "common/errors.h"
#include "hw/sim/trolley_model.h"

namespace trolleybot::hw::sim {

namespace {

cv::Scalar ceilingTint(double h, double reference) {
  if (h > reference) return {255, 225, 205};
  if (h < reference) return {200, 240, 250};
  return {255, 255, 255};
}

cv::Scalar classColor(PointClass c) {
  switch (c) {
    case PointClass::kFloor: return {190, 190, 190};
    case PointClass::kCeiling: return {230, 200, 150};
    case PointClass::kWall: return {200, 60, 20};
    case PointClass::kObstacle: return {40, 160, 40};
    case PointClass::kPillar: return {180, 40, 160};
    case PointClass::kTrolley: return {0, 120, 255};
    case PointClass::kPerson: return {0, 200, 255};
    default: return {0, 0, 0};
  }
}

const cv::Scalar kWallColor{30, 30, 30}, kPillarColor{140, 40, 120}, kTrolleyColor{0, 120, 255};
const cv::Scalar kDockColor{60, 180, 60}, kStartColor{0, 0, 220}, kRobotColor{0, 0, 200};
const cv::Scalar kTrajectoryColor{200, 0, 0}, kCoverageColor{150, 230, 150};
constexpr double kFont = 0.42;

/// A nice scale-bar length: 1, 2 or 5 × 10^k metres, about a fifth of `width_m`.
double niceLength(double width_m) {
  const double target = std::max(width_m / 5.0, 0.01);
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}

std::string metres(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, x >= 1.0 ? "%.0f m" : "%.2g m", x);
  return buf;
}

}  // namespace

struct WorldRenderer::Impl {
  enum class Mark { kBox, kDot, kLine, kOutline };
  struct Entry {
    std::string text;
    cv::Scalar color;
    Mark mark;
  };
  const World* world;
  Vec2 view_min, view_max;  ///< [m] the part of the world shown
  double scale = 1.0;       ///< [px/m]
  int max_pixels = 1400;
  cv::Mat img;  ///< the map; the band is added by compose()
  std::vector<Entry> legend;
  std::string title;

  void setView(const Vec2& lo, const Vec2& hi) {
    view_min = lo;
    view_max = hi;
    const Vec2 ext = hi - lo;
    scale = std::min(max_pixels / std::max({ext.x(), ext.y(), 1e-3}), 40.0);
    img = cv::Mat(static_cast<int>(std::ceil(ext.y() * scale)) + 1, static_cast<int>(std::ceil(ext.x() * scale)) + 1,
                  CV_8UC3, cv::Scalar(255, 255, 255));
  }
  cv::Point px(const Vec2& p) const {
    return {static_cast<int>(std::lround((p.x() - view_min.x()) * scale)),
            static_cast<int>(std::lround((view_max.y() - p.y()) * scale))};
  }
  std::vector<cv::Point> poly(const Polygon2& p) const {
    std::vector<cv::Point> out;
    for (const auto& v : p) out.push_back(px(v));
    return out;
  }
  void key(const std::string& text, const cv::Scalar& color, Mark mark) {
    if (text.empty()) return;
    for (const auto& e : legend)
      if (e.text == text) return;
    legend.push_back({text, color, mark});
  }
  /// The map with the band below it: title lines, key entries (flowing onto
  /// as many lines as needed), the scale bar.
  cv::Mat compose() const;
};

namespace {
/// Splits `text` into lines of at most `width` pixels.
std::vector<std::string> wrap(const std::string& text, int width) {
  std::vector<std::string> lines;
  std::string line, word;
  std::istringstream in(text);
  int baseline = 0;
  while (in >> word) {
    const std::string candidate = line.empty() ? word : line + " " + word;
    if (!line.empty() && cv::getTextSize(candidate, cv::FONT_HERSHEY_SIMPLEX, kFont, 1, &baseline).width > width) {
      lines.push_back(line);
      line = word;
    } else {
      line = candidate;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}
}  // namespace

cv::Mat WorldRenderer::Impl::compose() const {
  const int W = std::max(560, img.cols);
  constexpr int kLine = 20, kPad = 8;
  int baseline = 0;
  // Lay out the key first to know the band's height.
  struct Placed {
    const Entry* e;
    int x, line;
  };
  std::vector<Placed> placed;
  int x = kPad, line = 0;
  for (const auto& e : legend) {
    const int w = 22 + cv::getTextSize(e.text, cv::FONT_HERSHEY_SIMPLEX, kFont, 1, &baseline).width + 14;
    if (x + w > W - kPad && x > kPad) {
      x = kPad;
      ++line;
    }
    placed.push_back({&e, x, line});
    x += w;
  }
  const std::vector<std::string> title_lines = wrap(title, W - 2 * kPad);
  const int key_lines = legend.empty() ? 0 : line + 1;
  const int band = kPad + kLine * (static_cast<int>(title_lines.size()) + key_lines + 1) + kPad;
  cv::Mat out(img.rows + band, W, CV_8UC3, cv::Scalar(255, 255, 255));
  img.copyTo(out(cv::Rect(0, 0, img.cols, img.rows)));
  cv::line(out, {0, img.rows}, {W, img.rows}, {0, 0, 0}, 1);
  int y = img.rows + kPad + 14;
  for (const auto& t : title_lines) {
    cv::putText(out, t, {kPad, y}, cv::FONT_HERSHEY_SIMPLEX, kFont, {0, 0, 0}, 1, cv::LINE_AA);
    y += kLine;
  }
  for (const auto& p : placed) {
    const int yy = y + kLine * p.line;
    const cv::Point c(p.x + 6, yy - 4);
    switch (p.e->mark) {
      case Mark::kBox:
        cv::rectangle(out, {p.x, yy - 10}, {p.x + 12, yy + 2}, p.e->color, cv::FILLED);
        cv::rectangle(out, {p.x, yy - 10}, {p.x + 12, yy + 2}, {0, 0, 0}, 1);
        break;
      case Mark::kDot: cv::circle(out, c, 3, p.e->color, cv::FILLED, cv::LINE_AA); break;
      case Mark::kLine: cv::line(out, {p.x, yy - 4}, {p.x + 14, yy - 4}, p.e->color, 2, cv::LINE_AA); break;
      case Mark::kOutline: cv::rectangle(out, {p.x, yy - 10}, {p.x + 12, yy + 2}, p.e->color, 1); break;
    }
    cv::putText(out, p.e->text, {p.x + 20, yy}, cv::FONT_HERSHEY_SIMPLEX, kFont, {0, 0, 0}, 1, cv::LINE_AA);
  }
  y += kLine * key_lines;
  // Scale bar, and the view's extent.
  const double len = niceLength(img.cols / scale);
  const int bar = static_cast<int>(std::lround(len * scale));
  cv::rectangle(out, {kPad, y - 8}, {kPad + bar, y - 3}, {0, 0, 0}, cv::FILLED);
  cv::putText(out, "0", {kPad - 3, y + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(out, metres(len), {kPad + bar - 8, y + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {0, 0, 0}, 1, cv::LINE_AA);
  char buf[160];
  std::snprintf(buf, sizeof buf, "view x %.1f .. %.1f m, y %.1f .. %.1f m (world frame)", view_min.x(), view_max.x(),
                view_min.y(), view_max.y());
  cv::putText(out, buf, {kPad + bar + 50, y}, cv::FONT_HERSHEY_SIMPLEX, kFont, {0, 0, 0}, 1, cv::LINE_AA);
  return out;
}

WorldRenderer::WorldRenderer(const World& world, int max_pixels) : impl_(std::make_unique<Impl>()) {
  impl_->world = &world;
  impl_->max_pixels = max_pixels;
  impl_->setView(world.bounds_min, world.bounds_max);
}

WorldRenderer::~WorldRenderer() = default;
int WorldRenderer::width() const { return impl_->compose().cols; }
int WorldRenderer::height() const { return impl_->compose().rows; }

std::vector<std::string> WorldRenderer::legendEntries() const {
  std::vector<std::string> out;
  for (const auto& e : impl_->legend) out.push_back(e.text);
  return out;
}

void WorldRenderer::zoomTo(const Vec2& center, double size) {
  const Vec2 half(size / 2, size / 2);
  impl_->setView(center - half, center + half);
}

void WorldRenderer::drawWorld() {
  const World& w = *impl_->world;
  cv::Mat& img = impl_->img;
  using Mark = Impl::Mark;
  // Ceiling regions: blue above the default height, yellow below it.
  for (const auto& r : w.ceiling_regions) {
    const cv::Scalar tint = ceilingTint(r.height, w.default_ceiling);
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{impl_->poly(r.polygon)}, tint);
    char buf[64];
    std::snprintf(buf, sizeof(buf), "ceiling %.1f m", r.height);
    impl_->key(buf, tint, Mark::kBox);
  }
  if (!w.ceiling_regions.empty()) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), "ceiling %.1f m (elsewhere)", w.default_ceiling);
    impl_->key(buf, {255, 255, 255}, Mark::kBox);
  }
  for (const auto& s : w.solids) {
    cv::Scalar color;
    if (s.label == PointClass::kWall) {
      color = kWallColor;
      impl_->key("wall", color, Mark::kBox);
    } else if (s.label == PointClass::kPillar) {
      color = kPillarColor;
      impl_->key("pillar", color, Mark::kBox);
    } else {
      const double h = std::isinf(s.z_max) ? 3.0 : s.z_max;
      const int g = static_cast<int>(200 - 40 * std::clamp(h, 0.0, 2.5));
      color = {static_cast<double>(g), static_cast<double>(g), static_cast<double>(g)};
      impl_->key(s.touchesFloor() ? "obstacle (darker = taller)" : "overhang (outline)", {130, 130, 130},
                 s.touchesFloor() ? Mark::kBox : Mark::kOutline);
    }
    if (!s.touchesFloor()) {
      cv::polylines(img, std::vector<std::vector<cv::Point>>{impl_->poly(s.footprint())}, true, color, 1);
      continue;
    }
    cv::fillConvexPoly(img, impl_->poly(s.footprint()), color, cv::LINE_AA);
  }
  // Dock and start.
  cv::circle(img, impl_->px(w.dock.pose.position()), std::max(2, static_cast<int>(w.dock.radius * impl_->scale)),
             kDockColor, 2, cv::LINE_AA);
  impl_->key("dock", kDockColor, Mark::kOutline);
  const Vec2 s = w.start.position();
  const Vec2 tip = s + 1.0 * Vec2(std::cos(w.start.yaw), std::sin(w.start.yaw));
  cv::arrowedLine(img, impl_->px(s), impl_->px(tip), kStartColor, 2, cv::LINE_AA, 0, 0.4);
  impl_->key("start pose", kStartColor, Mark::kLine);
  drawTrolleys([&] {
    std::vector<TrolleyState> ts;
    for (const auto& t : w.trolleys) ts.push_back({t.pose, false, false});
    return ts;
  }());
  // The world origin's axes, 1 m long, when in view.
  const cv::Point o = impl_->px({0.0, 0.0});
  if (o.x >= 0 && o.y >= 0 && o.x < img.cols && o.y < img.rows) {
    cv::arrowedLine(img, o, impl_->px({1.0, 0.0}), {0, 0, 255}, 1, cv::LINE_AA, 0, 0.25);
    cv::arrowedLine(img, o, impl_->px({0.0, 1.0}), {0, 160, 0}, 1, cv::LINE_AA, 0, 0.25);
    impl_->key("origin: x (red), y (green), 1 m", {0, 0, 255}, Mark::kLine);
  }
}

void WorldRenderer::drawTrolleys(const std::vector<TrolleyState>& trolleys) {
  for (const auto& t : trolleys) {
    if (t.collected) continue;
    impl_->key("trolley (handle dark)", kTrolleyColor, Impl::Mark::kBox);
    cv::fillConvexPoly(impl_->img, impl_->poly(TrolleyModel::footprint(t.pose)), {0, 120, 255}, cv::LINE_AA);
    const Pose2 h = TrolleyModel::handlePose(t.pose);
    const Vec2 side(-std::sin(h.yaw), std::cos(h.yaw));
    cv::line(impl_->img, impl_->px(h.position() + 0.3 * side), impl_->px(h.position() - 0.3 * side), {0, 40, 120}, 2,
             cv::LINE_AA);
  }
}

void WorldRenderer::drawCoverage(const CoverageTracker& cov) {
  const FloorGrid& g = cov.grid();
  cv::Mat overlay = impl_->img.clone();
  for (size_t i = 0; i < cov.seen().size(); ++i) {
    if (!cov.seen()[i]) continue;
    const Vec2 c = g.cellCenter(static_cast<int>(i));
    const double h = 0.5 * g.resolution();
    cv::rectangle(overlay, impl_->px(c + Vec2(-h, h)), impl_->px(c + Vec2(h, -h)), kCoverageColor, cv::FILLED);
  }
  impl_->key("floor seen", kCoverageColor, Impl::Mark::kBox);
  cv::addWeighted(overlay, 0.5, impl_->img, 0.5, 0.0, impl_->img);
}

void WorldRenderer::drawText(const Vec2& at, const std::string& text, const std::array<uint8_t, 3>& bgr) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.4, 1, &base);
  const cv::Point p = impl_->px(at) - cv::Point(sz.width / 2, -sz.height / 2);
  cv::putText(impl_->img, text, p, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(bgr[0], bgr[1], bgr[2]), 1, cv::LINE_AA);
}

void WorldRenderer::drawGrid(const OccupancyGrid2D& g, const std::vector<int32_t>* labels,
                             const std::function<bool(int)>& corridor) {
  const double h = 0.5 * g.resolution;
  bool any_free = false, any_occupied = false, any_room = false, any_corridor = false;
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const size_t i = static_cast<size_t>(y) * g.width + x;
      const Cell c = g.cells[i];
      if (c == Cell::kUnknown) continue;
      cv::Scalar colour(235, 235, 235);
      if (c == Cell::kOccupied) {
        colour = cv::Scalar(40, 40, 40);
        any_occupied = true;
      } else if (labels && i < labels->size() && (*labels)[i] > 0) {
        const int l = (*labels)[i];
        const bool is_corridor = corridor && corridor(l);
        // A pale hue per room (golden-angle steps), corridors in yellow tones.
        const double hue = std::fmod(l * 137.508, 360.0);
        const double r = 0.5 + 0.5 * std::cos(hue * M_PI / 180), gr = 0.5 + 0.5 * std::cos((hue - 120) * M_PI / 180),
                     b = 0.5 + 0.5 * std::cos((hue + 120) * M_PI / 180);
        colour =
            is_corridor ? cv::Scalar(150 + 40 * b, 230, 245) : cv::Scalar(150 + 90 * b, 150 + 90 * gr, 150 + 90 * r);
        (is_corridor ? any_corridor : any_room) = true;
      } else {
        any_free = true;
      }
      const Vec2 ctr = g.center(x, y);
      cv::rectangle(impl_->img, impl_->px(ctr + Vec2(-h, h)), impl_->px(ctr + Vec2(h, -h)), colour, cv::FILLED);
    }
  if (any_free) impl_->key("free", cv::Scalar(235, 235, 235), Impl::Mark::kBox);
  if (any_room) impl_->key("room (tint per id)", cv::Scalar(200, 170, 230), Impl::Mark::kBox);
  if (any_corridor) impl_->key("corridor", cv::Scalar(170, 230, 245), Impl::Mark::kBox);
  if (any_occupied) impl_->key("occupied", cv::Scalar(40, 40, 40), Impl::Mark::kBox);
}

void WorldRenderer::drawTrajectory(const std::vector<Pose2>& poses) {
  if (poses.size() > 1) impl_->key("trajectory", kTrajectoryColor, Impl::Mark::kLine);
  for (size_t i = 1; i < poses.size(); ++i)
    cv::line(impl_->img, impl_->px(poses[i - 1].position()), impl_->px(poses[i].position()), kTrajectoryColor, 2,
             cv::LINE_AA);
}

void WorldRenderer::drawScan(const SimScan& s) {
  const Pose2& sensor = s.scan.sensor_pose;
  for (size_t i = 0; i < s.scan.points.size(); ++i) {
    if (s.scan.range[i] <= 0.0f) continue;
    const auto& p = s.scan.points[i];
    const Vec2 w = sensor.transform({p.x(), p.y()});
    cv::circle(impl_->img, impl_->px(w), 1, classColor(s.labels[i]), cv::FILLED);
    impl_->key(std::string("scan: ") + toString(s.labels[i]), classColor(s.labels[i]), Impl::Mark::kDot);
  }
}

void WorldRenderer::drawPoints(const std::vector<Vec2>& points, const std::array<uint8_t, 3>& bgr, int radius,
                               const std::string& label) {
  const cv::Scalar c(bgr[0], bgr[1], bgr[2]);
  if (!points.empty()) impl_->key(label, c, Impl::Mark::kDot);
  for (const Vec2& p : points) cv::circle(impl_->img, impl_->px(p), radius, c, cv::FILLED);
}

void WorldRenderer::drawOutline(const Polygon2& polygon, const std::array<uint8_t, 3>& bgr, int thickness,
                                const std::string& label) {
  if (polygon.size() < 2) return;
  impl_->key(label, cv::Scalar(bgr[0], bgr[1], bgr[2]), Impl::Mark::kOutline);
  const std::vector<std::vector<cv::Point>> pts{impl_->poly(polygon)};
  cv::polylines(impl_->img, pts, true, cv::Scalar(bgr[0], bgr[1], bgr[2]), thickness, cv::LINE_AA);
}

void WorldRenderer::drawRobot(const Pose2& pose, const BaseOptions& base) {
  cv::fillConvexPoly(impl_->img, impl_->poly(transformPolygon(pose, base.footprint())), kRobotColor, cv::LINE_AA);
  impl_->key("robot", kRobotColor, Impl::Mark::kBox);
}

void WorldRenderer::drawTitle(const std::string& text) { impl_->title = text; }

void WorldRenderer::save(const std::string& path) const {
  bool ok = false;
  try {
    ok = cv::imwrite(path, impl_->compose());
  } catch (const cv::Exception& e) {
    throw InputError(path, std::string("cannot write image: ") + e.what());
  }
  if (!ok) throw InputError(path, "cannot write image");
}

void writeCoveragePlot(const std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>>& curves,
                       const std::string& title, const std::string& path) {
  const int W = 800, H = 500, L = 70, R = 20, T = 40, B = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double tmax = 1.0;
  for (const auto& c : curves)
    for (const auto& p : c.second) tmax = std::max(tmax, p.first);
  auto px = [&](double t, double f) {
    return cv::Point(L + static_cast<int>((W - L - R) * t / tmax), H - B - static_cast<int>((H - T - B) * f));
  };
  for (int k = 0; k <= 10; ++k) {
    const double f = k / 10.0;
    cv::line(img, px(0, f), px(tmax, f), {230, 230, 230}, 1);
    cv::putText(img, std::to_string(k * 10) + "%", px(0, f) + cv::Point(-45, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                {0, 0, 0}, 1, cv::LINE_AA);
  }
  for (int k = 0; k <= 5; ++k) {
    const double t = tmax * k / 5;
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.0f", t);
    cv::putText(img, buf, px(t, 0) + cv::Point(-10, 20), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::rectangle(img, px(0, 1), px(tmax, 0), {0, 0, 0}, 1);
  cv::putText(img, "time [s]", {W / 2 - 30, H - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, title, {L, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  const cv::Scalar palette[] = {{200, 0, 0}, {0, 140, 0}, {0, 0, 200}, {0, 140, 200}, {140, 0, 140}};
  for (size_t i = 0; i < curves.size(); ++i) {
    const auto& pts = curves[i].second;
    const cv::Scalar col = palette[i % 5];
    for (size_t k = 1; k < pts.size(); ++k)
      cv::line(img, px(pts[k - 1].first, pts[k - 1].second), px(pts[k].first, pts[k].second), col, 2, cv::LINE_AA);
    cv::putText(img, curves[i].first, {L + 10, T + 20 + 18 * static_cast<int>(i)}, cv::FONT_HERSHEY_SIMPLEX, 0.45, col,
                1, cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw InputError(path, "cannot write image");
}

}  // namespace trolleybot::hw::sim
