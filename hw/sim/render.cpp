#include "hw/sim/render.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/errors.h"
#include "hw/sim/trolley_model.h"

namespace trolleybot::hw::sim {

namespace {
constexpr int kLegendBand = 56;  // [px] below the map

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
    default: return {0, 0, 0};
  }
}
}  // namespace

struct WorldRenderer::Impl {
  const World* world;
  double scale;
  cv::Mat img;
  cv::Point px(const Vec2& p) const {
    return {static_cast<int>(std::lround((p.x() - world->bounds_min.x()) * scale)),
            static_cast<int>(std::lround((world->bounds_max.y() - p.y()) * scale))};
  }
  std::vector<cv::Point> poly(const Polygon2& p) const {
    std::vector<cv::Point> out;
    for (const auto& v : p) out.push_back(px(v));
    return out;
  }
};

WorldRenderer::WorldRenderer(const World& world, int max_pixels) : impl_(std::make_unique<Impl>()) {
  impl_->world = &world;
  const Vec2 ext = world.bounds_max - world.bounds_min;
  impl_->scale = max_pixels / std::max({ext.x(), ext.y(), 1e-3});
  impl_->scale = std::min(impl_->scale, 40.0);
  // The map, and a legend band below it.
  impl_->img = cv::Mat(static_cast<int>(std::ceil(ext.y() * impl_->scale)) + 1 + kLegendBand,
                       std::max(520, static_cast<int>(std::ceil(ext.x() * impl_->scale)) + 1), CV_8UC3,
                       cv::Scalar(255, 255, 255));
}

WorldRenderer::~WorldRenderer() = default;
int WorldRenderer::width() const { return impl_->img.cols; }
int WorldRenderer::height() const { return impl_->img.rows; }

void WorldRenderer::drawWorld() {
  const World& w = *impl_->world;
  cv::Mat& img = impl_->img;
  // Ceiling regions: blue above the default height, yellow below it.
  for (const auto& r : w.ceiling_regions) {
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{impl_->poly(r.polygon)}, ceilingTint(r.height, w.default_ceiling));
  }
  for (const auto& s : w.solids) {
    cv::Scalar color;
    if (s.label == PointClass::kWall) color = {30, 30, 30};
    else if (s.label == PointClass::kPillar) color = {140, 40, 120};
    else {
      const double h = std::isinf(s.z_max) ? 3.0 : s.z_max;
      const int g = static_cast<int>(200 - 40 * std::clamp(h, 0.0, 2.5));
      color = {static_cast<double>(g), static_cast<double>(g), static_cast<double>(g)};
    }
    if (!s.touchesFloor()) {
      cv::polylines(img, std::vector<std::vector<cv::Point>>{impl_->poly(s.footprint())}, true, color, 1);
      continue;
    }
    cv::fillConvexPoly(img, impl_->poly(s.footprint()), color, cv::LINE_AA);
  }
  // Dock and start.
  cv::circle(img, impl_->px(w.dock.pose.position()), std::max(2, static_cast<int>(w.dock.radius * impl_->scale)),
             {60, 180, 60}, 2, cv::LINE_AA);
  cv::putText(img, "dock", impl_->px(w.dock.pose.position() + Vec2(-0.5, w.dock.radius + 0.2)),
              cv::FONT_HERSHEY_SIMPLEX, 0.4, {60, 140, 60}, 1, cv::LINE_AA);
  const Vec2 s = w.start.position();
  const Vec2 tip = s + 1.0 * Vec2(std::cos(w.start.yaw), std::sin(w.start.yaw));
  cv::arrowedLine(img, impl_->px(s), impl_->px(tip), {0, 0, 220}, 2, cv::LINE_AA, 0, 0.4);
  drawTrolleys([&] {
    std::vector<TrolleyState> ts;
    for (const auto& t : w.trolleys) ts.push_back({t.pose, false, false});
    return ts;
  }());
  // Legend band.
  const int top = img.rows - kLegendBand;
  cv::line(img, {0, top}, {img.cols, top}, {0, 0, 0}, 1);
  int x = 8, y = top + 18;
  auto legend = [&](const std::string& text, cv::Scalar color) {
    cv::rectangle(img, {x, y - 9}, {x + 10, y + 1}, color, cv::FILLED);
    cv::rectangle(img, {x, y - 9}, {x + 10, y + 1}, {0, 0, 0}, 1);
    cv::putText(img, text, {x + 15, y}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
    x += 22 + 8 * static_cast<int>(text.size());
  };
  legend("wall", {30, 30, 30});
  legend("obstacle (darker = taller)", {130, 130, 130});
  legend("pillar", {140, 40, 120});
  legend("trolley (handle dark)", {0, 120, 255});
  x = 8;
  y += 22;
  char buf[96];
  std::snprintf(buf, sizeof(buf), "ceiling %.1f m", w.default_ceiling);
  legend(buf, {255, 255, 255});
  std::vector<double> seen;
  for (const auto& r : w.ceiling_regions) {
    if (std::find(seen.begin(), seen.end(), r.height) != seen.end()) continue;
    seen.push_back(r.height);
    std::snprintf(buf, sizeof(buf), "ceiling %.1f m", r.height);
    legend(buf, ceilingTint(r.height, w.default_ceiling));
  }
  std::snprintf(buf, sizeof(buf), "%.0f m x %.0f m", (w.bounds_max - w.bounds_min).x(), (w.bounds_max - w.bounds_min).y());
  cv::putText(img, buf, {x + 10, y}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
}

void WorldRenderer::drawTrolleys(const std::vector<TrolleyState>& trolleys) {
  for (const auto& t : trolleys) {
    if (t.collected) continue;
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
    cv::rectangle(overlay, impl_->px(c + Vec2(-h, h)), impl_->px(c + Vec2(h, -h)), {150, 230, 150}, cv::FILLED);
  }
  cv::addWeighted(overlay, 0.5, impl_->img, 0.5, 0.0, impl_->img);
}

void WorldRenderer::drawTrajectory(const std::vector<Pose2>& poses) {
  for (size_t i = 1; i < poses.size(); ++i)
    cv::line(impl_->img, impl_->px(poses[i - 1].position()), impl_->px(poses[i].position()), {200, 0, 0}, 2,
             cv::LINE_AA);
}

void WorldRenderer::drawScan(const SimScan& s) {
  const Pose2& sensor = s.scan.sensor_pose;
  for (size_t i = 0; i < s.scan.points.size(); ++i) {
    if (s.scan.range[i] <= 0.0f) continue;
    const auto& p = s.scan.points[i];
    const Vec2 w = sensor.transform({p.x(), p.y()});
    cv::circle(impl_->img, impl_->px(w), 1, classColor(s.labels[i]), cv::FILLED);
  }
}

void WorldRenderer::drawPoints(const std::vector<Vec2>& points, const std::array<uint8_t, 3>& bgr, int radius) {
  const cv::Scalar c(bgr[0], bgr[1], bgr[2]);
  for (const Vec2& p : points) cv::circle(impl_->img, impl_->px(p), radius, c, cv::FILLED);
}

void WorldRenderer::drawOutline(const Polygon2& polygon, const std::array<uint8_t, 3>& bgr, int thickness) {
  if (polygon.size() < 2) return;
  const std::vector<std::vector<cv::Point>> pts{impl_->poly(polygon)};
  cv::polylines(impl_->img, pts, true, cv::Scalar(bgr[0], bgr[1], bgr[2]), thickness, cv::LINE_AA);
}

void WorldRenderer::drawRobot(const Pose2& pose, const BaseOptions& base) {
  cv::fillConvexPoly(impl_->img, impl_->poly(transformPolygon(pose, base.footprint())), {0, 0, 200}, cv::LINE_AA);
}

void WorldRenderer::drawTitle(const std::string& text) {
  // In the legend band, right-aligned, so that it never covers the map.
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &baseline);
  cv::putText(impl_->img, text, {std::max(8, impl_->img.cols - size.width - 8), impl_->img.rows - 12},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
}

void WorldRenderer::save(const std::string& path) const {
  bool ok = false;
  try {
    ok = cv::imwrite(path, impl_->img);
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
