#include "eval/object_eval.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "hw/sim/trolley_model.h"
#include "world_model/cloud_segmenter.h"

namespace trolleybot::eval {

struct ObjectVisibilityMonitor::Raster {
  Vec2 origin{0, 0};
  double res = 0.05;
  cv::Mat1i ids;    ///< obstacle index + 1, exact footprints
  cv::Mat1i grown;  ///< the same grown by one cell (attribution of surface returns)
  cv::Mat1b truth;  ///< any obstacle, grown by one cell

  bool cell(const Vec2& p, int* x, int* y) const {
    *x = static_cast<int>(std::floor((p.x() - origin.x()) / res));
    *y = static_cast<int>(std::floor((p.y() - origin.y()) / res));
    return *x >= 0 && *y >= 0 && *x < ids.cols && *y < ids.rows;
  }
  std::vector<cv::Point> pixels(const Polygon2& poly) const {
    std::vector<cv::Point> px;
    for (const Vec2& v : poly)
      px.emplace_back(static_cast<int>(std::lround((v.x() - origin.x()) / res - 0.5)),
                      static_cast<int>(std::lround((v.y() - origin.y()) / res - 0.5)));
    return px;
  }
};

namespace {

cv::Mat1b grow(const cv::Mat1b& m) {
  cv::Mat1b out;
  cv::dilate(m, out, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  return out;
}

}  // namespace

ObjectVisibilityMonitor::ObjectVisibilityMonitor(const hw::sim::World& world, const RobotModel& robot,
                                                 const ObjectEvalOptions& options)
    : world_(world), robot_(robot), options_(options), raster_(std::make_unique<Raster>()) {
  Raster& r = *raster_;
  r.res = options_.raster;
  r.origin = world.bounds_min - Vec2(1.0, 1.0);
  const Vec2 size = world.bounds_max - world.bounds_min + Vec2(2.0, 2.0);
  const int w = std::max(1, static_cast<int>(std::ceil(size.x() / r.res)));
  const int h = std::max(1, static_cast<int>(std::ceil(size.y() / r.res)));
  r.ids = cv::Mat1i::zeros(h, w);
  for (size_t i = 0; i < world.solids.size(); ++i) {
    const hw::sim::Prism& s = world.solids[i];
    if (s.label == hw::sim::PointClass::kWall || s.trolley >= 0 || !s.touchesFloor()) continue;
    if (s.z_max <= options_.band_low || s.z_min >= options_.band_high) continue;
    obstacles_.push_back(static_cast<int>(i));
    const std::vector<std::vector<cv::Point>> poly{r.pixels(s.footprint())};
    cv::fillPoly(r.ids, poly, cv::Scalar(static_cast<int>(obstacles_.size())));
  }
  // Grown by one cell (a 3 x 3 maximum; OpenCV's dilate takes no 32-bit labels).
  r.grown = r.ids.clone();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int m = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int ny = y + dy, nx = x + dx;
          if (nx >= 0 && ny >= 0 && nx < w && ny < h) m = std::max(m, r.ids(ny, nx));
        }
      r.grown(y, x) = m;
    }
  r.truth = grow(r.ids > 0);
  obstacle_points_.assign(obstacles_.size(), 0);
  trolleys_.assign(world.trolleys.size(), {});
}

ObjectVisibilityMonitor::~ObjectVisibilityMonitor() = default;

void ObjectVisibilityMonitor::observe(const hw::sim::SimScan& sim_scan, const Pose2& base,
                                      const std::vector<Pose2>& trolleys) {
  const Scan& scan = sim_scan.scan;
  const world_model::ScanToMap to_map(scan);
  std::vector<int> trolley_points(trolleys_.size(), 0);
  const Raster& r = *raster_;
  for (size_t i = 0; i < scan.points.size() && i < sim_scan.labels.size(); ++i) {
    const hw::sim::PointClass label = sim_scan.labels[i];
    if (label != hw::sim::PointClass::kTrolley && label != hw::sim::PointClass::kObstacle &&
        label != hw::sim::PointClass::kPillar)
      continue;
    const Eigen::Vector3f& p = scan.points[i];
    if (!(scan.range[i] > 0.0f) || !p.allFinite()) continue;
    if (std::hypot(p.x(), p.y()) > options_.near_range) continue;
    const Vec2 q = to_map(p).head<2>();
    if (label == hw::sim::PointClass::kTrolley) {
      int best = -1;
      double best_d = 1.0;  // a return belongs to a trolley within 1 m of its centre
      for (size_t t = 0; t < trolleys.size() && t < trolleys_.size(); ++t) {
        const double d = (trolleys[t].position() - q).norm();
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(t);
        }
      }
      if (best >= 0) ++trolley_points[best];
      continue;
    }
    int x = 0, y = 0;
    if (!r.cell(q, &x, &y)) continue;
    const int id = r.grown(y, x);
    if (id > 0) ++obstacle_points_[id - 1];
  }
  for (size_t t = 0; t < trolleys_.size() && t < trolleys.size(); ++t) {
    TrolleySight& sight = trolleys_[t];
    sight.best_points = std::max(sight.best_points, trolley_points[t]);
    if (!world_model::inCameraView(robot_, base, trolleys[t].position())) {
      sight.best_points_outside = std::max(sight.best_points_outside, trolley_points[t]);
      if (trolley_points[t] >= options_.min_points) sight.outside_frustum = true;
    }
  }
}

ObjectScore scoreObjects(const world_model::HybridMap& map, const ObjectVisibilityMonitor& monitor,
                         const std::vector<Pose2>& trolleys) {
  const ObjectEvalOptions& o = monitor.options();
  ObjectScore score;
  // Proposals.
  std::vector<char> true_track(map.proposals.size(), 0);
  for (size_t t = 0; t < trolleys.size() && t < monitor.trolleys().size(); ++t) {
    TrolleyProposalRow row;
    row.trolley = static_cast<int>(t);
    row.centre = trolleys[t].position();
    row.best_points = monitor.trolleys()[t].best_points;
    row.best_points_outside = monitor.trolleys()[t].best_points_outside;
    row.counted = monitor.trolleys()[t].outside_frustum;
    double best = o.match_distance;
    for (size_t k = 0; k < map.proposals.size(); ++k) {
      const double d = (map.proposals[k].centroid - row.centre).norm();
      if (d < o.match_distance) true_track[k] = 1;
      if (d < best) {
        best = d;
        row.proposal = map.proposals[k].id;
        row.distance = d;
      }
    }
    score.trolleys_counted += row.counted;
    score.trolleys_proposed += row.counted && row.proposal >= 0;
    score.rows.push_back(row);
  }
  score.proposal_recall =
      score.trolleys_counted ? static_cast<double>(score.trolleys_proposed) / score.trolleys_counted : 1.0;
  for (char t : true_track) score.false_proposals += !t;
  const double cell_area = map.band.resolution * map.band.resolution;
  score.explored_m2 = map.band.count(Cell::kFree) * cell_area;
  score.false_per_200m2 = score.explored_m2 > 0 ? score.false_proposals * 200.0 / score.explored_m2 : 0.0;

  // Obstacle area.
  const ObjectVisibilityMonitor::Raster& r = monitor.raster();
  cv::Mat1b layer = cv::Mat1b::zeros(r.ids.rows, r.ids.cols);
  for (const world_model::MapObstacle& ob : map.obstacle_layer) {
    const std::vector<std::vector<cv::Point>> poly{r.pixels(ob.polygon)};
    cv::fillPoly(layer, poly, cv::Scalar(255));
  }
  score.layer_polygons = static_cast<int>(map.obstacle_layer.size());
  {
    cv::Mat1b tg = grow(r.truth);
    for (const auto& ob : map.obstacle_layer) {
      cv::Mat1b one = cv::Mat1b::zeros(r.ids.rows, r.ids.cols);
      const std::vector<std::vector<cv::Point>> poly{r.pixels(ob.polygon)};
      cv::fillPoly(one, poly, cv::Scalar(255));
      const int all = cv::countNonZero(one), bad = cv::countNonZero(one & ~tg);
      if (bad * r.res * r.res > 0.1) {
        char line[200];
        std::snprintf(line, sizeof line,
                      "obstacle %d at (%.2f,%.2f) area %.2f false %.2f sightings %d first %.1f last %.1f nv %zu", ob.id,
                      (ob.lo.x() + ob.hi.x()) / 2, (ob.lo.y() + ob.hi.y()) / 2, all * r.res * r.res,
                      bad * r.res * r.res, ob.sightings, ob.first_seen, ob.last_seen, ob.polygon.size());
        score.false_obstacles.push_back(line);
      }
    }
  }
  // Trolleys are obstacles too (a trolley seen only in part fails Eq. 4).
  cv::Mat1b truth_any = r.truth.clone();
  for (const Pose2& t : trolleys) {
    const std::vector<std::vector<cv::Point>> poly{r.pixels(hw::sim::TrolleyModel::footprint(t))};
    cv::fillPoly(truth_any, poly, cv::Scalar(255));
  }
  truth_any = grow(truth_any);
  cv::Mat1b seen = cv::Mat1b::zeros(r.ids.rows, r.ids.cols);
  for (size_t k = 0; k < monitor.obstacles().size(); ++k)
    if (monitor.obstaclePoints()[k] >= o.min_points) {
      seen.setTo(255, r.ids == static_cast<int>(k + 1));
      ++score.obstacles_counted;
    }
  score.obstacles_total = static_cast<int>(monitor.obstacles().size());
  const cv::Mat1b layer_grown = grow(layer);
  const double a = r.res * r.res;
  score.layer_m2 = cv::countNonZero(layer) * a;
  score.layer_on_truth_m2 = cv::countNonZero(layer & truth_any) * a;
  score.truth_m2 = cv::countNonZero(seen) * a;
  score.truth_covered_m2 = cv::countNonZero(seen & layer_grown) * a;
  score.obstacle_precision = score.layer_m2 > 0 ? score.layer_on_truth_m2 / score.layer_m2 : 1.0;
  score.obstacle_recall = score.truth_m2 > 0 ? score.truth_covered_m2 / score.truth_m2 : 1.0;
  return score;
}

}  // namespace trolleybot::eval
