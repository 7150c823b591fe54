#include "world_model/object_proposals.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/convex_hull.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "common/errors.h"

namespace trolleybot::world_model {

namespace {

double hullVolume(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) return 0.0;
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const auto& p : points)
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  pcl::ConvexHull<pcl::PointXYZ> hull;
  hull.setInputCloud(cloud);
  hull.setDimension(3);
  pcl::PointCloud<pcl::PointXYZ> vertices;
  std::vector<pcl::Vertices> facets;
  hull.reconstruct(vertices, facets);  // degenerate (flat) input gives no facets
  if (facets.empty() || vertices.empty()) return 0.0;
  // Divergence theorem over the facets (triangle fans) from an inner point.
  // (PCL's own setComputeAreaVolume makes qhull print its statistics.)
  Eigen::Vector3d inner = Eigen::Vector3d::Zero();
  for (const auto& v : vertices) inner += Eigen::Vector3d(v.x, v.y, v.z);
  inner /= static_cast<double>(vertices.size());
  auto at = [&](uint32_t k) -> Eigen::Vector3d {
    const auto& v = vertices[k];
    return Eigen::Vector3d(v.x, v.y, v.z) - inner;
  };
  double volume = 0.0;
  for (const auto& f : facets)
    for (size_t k = 1; k + 1 < f.vertices.size(); ++k)
      volume += std::abs(at(f.vertices[0]).dot(at(f.vertices[k]).cross(at(f.vertices[k + 1])))) / 6.0;
  return volume;
}

}  // namespace

ShapeFeatures shapeOf(const std::vector<Eigen::Vector3d>& points, bool with_volume) {
  ShapeFeatures f;
  f.points = static_cast<int>(points.size());
  if (points.empty()) return f;
  for (const auto& p : points) f.centroid += p;
  f.centroid /= static_cast<double>(points.size());
  // Footprint: the 2D convex hull of the floor projection.
  std::vector<cv::Point2f> flat;
  flat.reserve(points.size());
  for (const auto& p : points) flat.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  std::vector<cv::Point2f> hull;
  cv::convexHull(flat, hull, /*clockwise=*/false);
  for (const auto& q : hull) f.footprint.push_back({q.x, q.y});
  f.area = hull.size() >= 3 ? std::abs(cv::contourArea(hull)) : 0.0;
  // Inertia tensor of unit point masses about the centroid.
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d r = p - f.centroid;
    inertia += r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
  }
  const Eigen::Vector3d ev =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly).eigenvalues();
  auto ratio = [](double a, double b) { return b > 1e-12 ? a / b : std::numeric_limits<double>::infinity(); };
  f.i1 = ratio(ev[2], ev[1]);
  f.i2 = ratio(ev[1], ev[0]);
  if (with_volume) f.volume = hullVolume(points);
  return f;
}

bool isProposal(const ShapeFeatures& f, const ObjectProposalOptions& o) {
  auto in = [](double x, double lo, double hi) { return x > lo && x < hi; };
  return in(f.area, o.s_lower, o.s_upper) && in(f.volume, o.v_lower, o.v_upper) && in(f.i1, o.i1_lower, o.i1_upper) &&
         in(f.i2, o.i2_lower, o.i2_upper);
}

ObjectProposalExtractor::ObjectProposalExtractor(const ObjectProposalOptions& options) : options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("object proposal options", why);
}

ObjectExtraction ObjectProposalExtractor::extract(const Scan& scan, const SegmentedScan& seg) const {
  const auto t0 = std::chrono::steady_clock::now();
  ObjectExtraction out;
  const size_t n = scan.points.size();
  if (seg.label.size() != n || seg.non_arch.empty() || !scan.sensor_pose.isFinite()) return out;
  // Map-frame points of P_non_arch and their bounding box.
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(seg.non_arch.size());
  Eigen::Vector2d lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  const Vec2 sensor = scan.sensor_pose.position();
  const double reach = std::isfinite(scan.max_range) && scan.max_range > 0 ? scan.max_range + 1.0 : 100.0;
  std::vector<int> index;  // scan index of each point in pts
  index.reserve(seg.non_arch.size());
  const ScanToMap to_map(scan);
  for (int i : seg.non_arch) {
    const Eigen::Vector3d m = to_map(scan.points[i]);
    if (!(m.z() >= options_.min_height && m.z() <= options_.max_height)) continue;
    if (!((m.head<2>() - sensor).norm() <= reach)) continue;  // a stray far return must not blow up the image
    pts.push_back(m);
    index.push_back(i);
    lo = lo.cwiseMin(m.head<2>());
    hi = hi.cwiseMax(m.head<2>());
  }
  if (pts.empty()) return out;
  // Floor projection, gaps up to cluster_gap closed, 8-connected components.
  const double res = options_.resolution;
  const int margin = 2;
  const int w = static_cast<int>(std::ceil((hi.x() - lo.x()) / res)) + 2 * margin + 1;
  const int h = static_cast<int>(std::ceil((hi.y() - lo.y()) / res)) + 2 * margin + 1;
  if (w <= 0 || h <= 0 || static_cast<double>(w) * h > 4e7) return out;  // a stray far point: no sane image
  cv::Mat mask = cv::Mat::zeros(h, w, CV_8UC1);
  std::vector<cv::Point> pixel(pts.size());
  for (size_t k = 0; k < pts.size(); ++k) {
    pixel[k] = {static_cast<int>((pts[k].x() - lo.x()) / res) + margin,
                static_cast<int>((pts[k].y() - lo.y()) / res) + margin};
    mask.at<uint8_t>(pixel[k]) = 255;
  }
  const int k = 2 * static_cast<int>(std::lround(options_.cluster_gap / res / 2)) + 1;
  if (k > 1)
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
  cv::Mat labels;
  const int count = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<std::vector<int>> members(count);
  for (size_t q = 0; q < pts.size(); ++q) members[labels.at<int>(pixel[q])].push_back(static_cast<int>(q));
  std::vector<Eigen::Vector3d> cluster;
  for (int c = 1; c < count; ++c) {
    if (static_cast<int>(members[c].size()) < options_.min_cluster_points) continue;
    cluster.clear();
    ObjectCandidate cand;
    for (int q : members[c]) {
      cluster.push_back(pts[q]);
      cand.point_indices.push_back(index[q]);
    }
    // The hull volume (qhull) only for clusters whose footprint can pass.
    cand.shape = shapeOf(cluster, false);
    const ObjectProposalOptions& e = options_;
    const ShapeFeatures& f = cand.shape;
    const bool may_pass = f.area > e.s_lower && f.area < e.s_upper && f.i1 > e.i1_lower && f.i1 < e.i1_upper &&
                          f.i2 > e.i2_lower && f.i2 < e.i2_upper;
    if (may_pass) cand.shape.volume = hullVolume(cluster);
    cand.proposal = may_pass && isProposal(cand.shape, e);
    (cand.proposal ? out.proposals : out.obstacles).push_back(std::move(cand));
  }
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

// ------------------------------------------------------------- tracking

const char* toString(ProposalState s) {
  switch (s) {
    case ProposalState::kNew: return "new";
    case ProposalState::kTrolley: return "trolley";
    case ProposalState::kRejected: return "rejected";
    case ProposalState::kInspected: return "inspected";
  }
  return "?";
}

ProposalTracker::ProposalTracker(double match_distance) : match_distance_(match_distance) {
  if (!(match_distance > 0.0)) throw InputError("proposal tracker", "match_distance must be positive");
}

std::vector<int> ProposalTracker::update(const ObjectExtraction& x, double stamp) {
  const size_t n = x.proposals.size();
  std::vector<int> ids(n, -1);
  // All (proposal, track) pairs within reach, nearest first; greedy one-to-one.
  struct Pair {
    double d;
    size_t proposal, track;
  };
  std::vector<Pair> pairs;
  for (size_t p = 0; p < n; ++p)
    for (size_t t = 0; t < tracks_.size(); ++t) {
      const double d = (x.proposals[p].shape.centroid.head<2>() - tracks_[t].centroid).norm();
      if (d < match_distance_) pairs.push_back({d, p, t});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<uint8_t> track_taken(tracks_.size(), 0);
  for (const Pair& pr : pairs) {
    if (ids[pr.proposal] >= 0 || track_taken[pr.track]) continue;
    TrackedProposal& t = tracks_[pr.track];
    const ShapeFeatures& f = x.proposals[pr.proposal].shape;
    t.centroid = (t.centroid * t.sightings + f.centroid.head<2>()) / (t.sightings + 1.0);
    t.last = f;
    ++t.sightings;
    t.last_seen = stamp;
    track_taken[pr.track] = 1;
    ids[pr.proposal] = t.id;
  }
  for (size_t p = 0; p < n; ++p) {
    if (ids[p] >= 0) continue;
    TrackedProposal t;
    t.id = next_id_++;
    t.last = x.proposals[p].shape;
    t.centroid = t.last.centroid.head<2>();
    t.sightings = 1;
    t.first_seen = t.last_seen = stamp;
    ids[p] = t.id;
    tracks_.push_back(std::move(t));
  }
  return ids;
}

bool ProposalTracker::judge(int id, bool is_trolley) {
  for (TrackedProposal& t : tracks_)
    if (t.id == id) {
      t.state = is_trolley ? ProposalState::kTrolley : ProposalState::kRejected;
      return true;
    }
  return false;
}

bool ProposalTracker::setState(int id, ProposalState state) {
  for (TrackedProposal& t : tracks_)
    if (t.id == id) {
      t.state = state;
      return true;
    }
  return false;
}

void ProposalTracker::restore(std::vector<TrackedProposal> tracks, int next_id) {
  tracks_ = std::move(tracks);
  next_id_ = next_id;
}

bool ProposalTracker::remove(int id) {
  const auto it = std::find_if(tracks_.begin(), tracks_.end(), [&](const TrackedProposal& t) { return t.id == id; });
  if (it == tracks_.end()) return false;
  tracks_.erase(it);
  return true;
}

std::vector<TrackedProposal> ProposalTracker::pending() const {
  std::vector<TrackedProposal> out;
  for (const TrackedProposal& t : tracks_)
    if (t.state == ProposalState::kNew || t.state == ProposalState::kInspected) out.push_back(t);
  return out;
}

}  // namespace trolleybot::world_model
