// Walls vs non-architectural parts (paper Sec. III-A, Eqs. 2-3): P_contour
// above λ1·h_ceiling with the occluders of each height layer removed by a
// polar scan, its projection blurred and dilated into the wall polygons
// W_contour, and the membership of P_env in them.

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "world_model/segmentation_stages.h"

namespace trolleybot::world_model::segmentation {

/// Eq. 3 on one polar profile (the distance of the wall candidate in each
/// column, +inf where there is none): counter-clockwise from the farthest
/// point, a stretch that starts with an inward jump larger than d_thresh and
/// ends with an outward one occludes the wall behind it; its columns are
/// marked in `drop`.
void markOccluders(const std::vector<float>& profile, const WallSeparatorOptions& ws, std::vector<uint8_t>* drop_out) {
  const int C = static_cast<int>(profile.size());
  std::vector<uint8_t>& drop = *drop_out;
  std::fill(drop.begin(), drop.end(), 0);
  // The layer's profile in azimuth order; an angular gap of more than a few
  // columns (nothing of this layer there: open space, or beyond range)
  // counts as a far point, so that an occluder in front of nothing is found.
  constexpr int kMaxGap = 3;
  const float kFar = std::numeric_limits<float>::infinity();
  std::vector<int> cols;  // column of each entry, -1 for a virtual far point
  std::vector<float> dist;
  int first = -1, last = -1;
  for (int col = 0; col < C; ++col) {
    if (!std::isfinite(profile[col])) continue;
    if (last >= 0 && col - last > kMaxGap) {
      cols.push_back(-1);
      dist.push_back(kFar);
    }
    if (first < 0) first = col;
    cols.push_back(col);
    dist.push_back(profile[col]);
    last = col;
  }
  if (cols.size() < 3) return;
  if (first + C - last > kMaxGap) {  // the wrap-around gap
    cols.push_back(-1);
    dist.push_back(kFar);
  }
  // Counter-clockwise from the farthest point A: a stretch that starts with
  // an inward jump (r_c - r_d > d_thresh) and ends with an outward jump
  // (r_e - r_f < -d_thresh) occludes the wall behind it. Stretches nest (a
  // pillar in front of a cabinet in front of the wall): open starts are kept
  // on a stack and each outward jump closes the innermost one.
  const size_t n = cols.size();
  const size_t a = std::max_element(dist.begin(), dist.end()) - dist.begin();
  // The outward jump is measured from the farthest point of the stretch, so
  // that one stray nearer return inside it (a ceiling pixel at the top of a
  // pillar) does not end it early.
  struct Open {
    long start;
    float farthest;
  };
  std::vector<Open> open;
  for (size_t step = 1; step <= n; ++step) {
    const size_t ip = (a + step - 1) % n, ic = (a + step) % n, in = (a + step + 1) % n;
    if (cols[ic] < 0) {
      open.clear();  // nothing is known behind a gap
      continue;
    }
    if (dist[ip] - dist[ic] > ws.d_thresh) open.push_back({static_cast<long>(step), dist[ic]});
    if (open.empty()) continue;
    open.back().farthest = std::max(open.back().farthest, dist[ic]);
    if (dist[in] - open.back().farthest > ws.d_thresh) {
      const long start = open.back().start;
      const float farthest = open.back().farthest;
      open.pop_back();
      if (!open.empty()) open.back().farthest = std::max(open.back().farthest, farthest);
      // Occluders are pillars and furniture: a stretch whose points spread
      // wider than max_occluder_width is a wall seen between two openings.
      Vec2 lo(1e9, 1e9), hi(-1e9, -1e9);
      for (long s2 = start; s2 <= static_cast<long>(step); ++s2) {
        const size_t e = (a + s2) % n;
        if (cols[e] < 0) continue;
        const double az = 2.0 * M_PI * cols[e] / C;
        const Vec2 p = dist[e] * Vec2(std::cos(az), std::sin(az));
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      if ((hi - lo).norm() <= ws.max_occluder_width)
        for (long s2 = start; s2 <= static_cast<long>(step); ++s2) {
          const int col = cols[(a + s2) % n];
          if (col >= 0) drop[col] = 1;
        }
    }
  }
}

void extractContour(const WallSeparatorOptions& ws, double sensor_z, Workspace* work, SegmentedScan* out) {
  const RangeImage& im = work->im;
  const int R = im.rows, C = im.cols;
  const std::vector<Eigen::Vector3d>& env_map = work->env_map;
  std::vector<int> contour0;  // indices into env
  int max_layer = 0;
  std::vector<int> layer_of;
  // A vertical surface that fills the top beam of its column while still
  // below λ1·h_ceiling is cut off by the field of view, not by its own top:
  // near the robot a ±45° LiDAR never sees a wall's upper part. Such a top
  // pixel stands in for the wall above it (assumption 1 with the sensor's
  // view), in the layer just above λ1·h_ceiling.
  std::vector<int> top_env(C, -1);
  for (size_t k = 0; k < out->env.size(); ++k) {
    const int i = out->env[k], r = i / C, col = i % C;
    if (r <= 1 && top_env[col] < 0) {
      bool first = true;
      for (int rr = 0; rr < r; ++rr) first &= !im.valid[im.idx(rr, col)];
      if (first) top_env[col] = static_cast<int>(k);
    }
  }
  for (size_t k = 0; k < out->env.size(); ++k) {
    const double h = out->h_ceiling.heightAt(env_map[k].head<2>());
    const int i = out->env[k];
    const bool fov_cut = top_env[i % C] == static_cast<int>(k) && !std::isnan(im.slope[i]) && im.slope[i] > kSteep &&
                         env_map[k].z() > sensor_z;
    if (env_map[k].z() > ws.lambda1 * h || fov_cut) {
      contour0.push_back(static_cast<int>(k));
      const double z = fov_cut ? std::max(env_map[k].z(), ws.lambda1 * h + 1e-3) : env_map[k].z();
      const int layer = static_cast<int>(z / ws.layer_height);
      layer_of.push_back(layer);
      max_layer = std::max(max_layer, layer);
    }
  }
  std::vector<uint8_t> removed(contour0.size(), 0);
  {
    std::vector<float> profile(C);
    std::vector<uint8_t> drop(C);
    // Per height layer: the nearest point of the layer in every column is the
    // layer's polar profile.
    std::vector<std::vector<int>> by_layer(max_layer + 1);
    for (size_t k = 0; k < contour0.size(); ++k) by_layer[layer_of[k]].push_back(static_cast<int>(k));
    for (const auto& members : by_layer) {
      if (members.size() < 3) continue;
      std::fill(profile.begin(), profile.end(), std::numeric_limits<float>::infinity());
      for (int k : members) {
        const int col = out->env[contour0[k]] % C;
        profile[col] = std::min(profile[col], im.d[out->env[contour0[k]]]);
      }
      markOccluders(profile, ws, &drop);
      for (int k : members)
        if (drop[out->env[contour0[k]] % C]) removed[k] = 1;
    }
    // Per beam row as well: a layer's nearest point per column hides what lies
    // behind it in the same column (a pillar in the next room seen through a
    // door, under the wall above the door), one beam sees each of them alone.
    if (ws.row_polar_scan) {
      std::vector<std::vector<int>> by_row(R);
      for (size_t k = 0; k < contour0.size(); ++k) by_row[out->env[contour0[k]] / C].push_back(static_cast<int>(k));
      for (const auto& members : by_row) {
        if (members.size() < 3) continue;
        // The whole beam row is the profile (a nearer return below λ1·h_ceiling
        // or a ceiling return is what the beam saw beside the candidate).
        const int row = out->env[contour0[members[0]]] / C;
        for (int col = 0; col < C; ++col) {
          const int i = im.idx(row, col);
          profile[col] = im.valid[i] ? im.d[i] : std::numeric_limits<float>::infinity();
        }
        markOccluders(profile, ws, &drop);
        for (int k : members)
          if (drop[out->env[contour0[k]] % C]) removed[k] = 1;
      }
    }
  }
  for (size_t k = 0; k < contour0.size(); ++k)
    if (!removed[k]) out->contour.push_back(out->env[contour0[k]]);
}

WallImage wallPolygons(const WallSeparatorOptions& ws, const Vec2& s, double extent, Workspace* work,
                       SegmentedScan* out) {
  const RangeImage& im = work->im;
  WallImage image;
  const double res = ws.image_resolution;
  image.resolution = res;
  image.size = static_cast<int>(std::ceil(2.0 * extent / res)) + 3;
  image.origin = s - Vec2(extent + res, extent + res);
  const int size = image.size;
  const Vec2 origin = image.origin;
  cv::Mat& binary = work->binary;
  binary.create(size, size, CV_8UC1);
  binary.setTo(0);
  for (int i : out->contour) {
    int px, py;
    if (image.pixel(Eigen::Vector3d(im.x[i], im.y[i], im.z[i]), &px, &py)) binary.at<uint8_t>(py, px) = 255;
  }
  cv::Mat& mask = work->mask;
  cv::GaussianBlur(binary, mask, cv::Size(3, 3), 0.0);
  cv::threshold(mask, mask, 0, 255, cv::THRESH_BINARY);
  const int k = std::max(1, static_cast<int>(std::lround(ws.robot_size / res)) | 1);
  cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
  auto& contours = image.contours;
  auto& hierarchy = image.hierarchy;
  cv::findContours(mask, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_SIMPLE);
  auto toMap = [&](const cv::Point& q) { return Vec2(origin.x() + (q.x + 0.5) * res, origin.y() + (q.y + 0.5) * res); };
  for (size_t ci = 0; ci < contours.size(); ++ci) {
    if (hierarchy[ci][3] >= 0) continue;  // holes belong to their outer polygon
    Polygon2 poly;
    for (const auto& q : contours[ci]) poly.push_back(toMap(q));
    out->wall_polygons.push_back(std::move(poly));
  }
  return image;
}

void separateWalls(const WallSeparatorOptions& ws, bool kdtree_membership, const WallImage& image, Workspace* work,
                   SegmentedScan* out) {
  const RangeImage& im = work->im;
  const int R = im.rows, C = im.cols;
  const size_t N = im.valid.size();
  const std::vector<Eigen::Vector3d>& env_map = work->env_map;
  const cv::Mat& mask = work->mask;
  const Vec2 origin = image.origin;
  const double res = image.resolution;
  const auto& contours = image.contours;
  const auto& hierarchy = image.hierarchy;
  std::vector<uint8_t>& in_wall = work->in_wall;
  in_wall.assign(out->env.size(), 0);
  if (!kdtree_membership) {
    for (size_t k2 = 0; k2 < out->env.size(); ++k2) {
      int px, py;
      in_wall[k2] = image.pixel(env_map[k2], &px, &py) && mask.at<uint8_t>(py, px) != 0;
    }
  } else if (!out->env.empty()) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->resize(out->env.size());
    for (size_t k2 = 0; k2 < out->env.size(); ++k2) {
      // Pixel coordinates, so that the polygons can be tested as found.
      (*cloud)[k2] = pcl::PointXYZ(static_cast<float>((env_map[k2].x() - origin.x()) / res - 0.5),
                                   static_cast<float>((env_map[k2].y() - origin.y()) / res - 0.5), 0.0f);
    }
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud(cloud);
    std::vector<int> found;
    std::vector<float> dist;
    for (size_t ci = 0; ci < contours.size(); ++ci) {
      if (hierarchy[ci][3] >= 0) continue;
      // Circumcircle of the polygon (centroid and farthest vertex) narrows the search.
      cv::Point2f centre(0, 0);
      for (const auto& q : contours[ci]) centre += cv::Point2f(q);
      centre *= 1.0f / contours[ci].size();
      float radius = 0.0f;
      for (const auto& q : contours[ci])
        radius = std::max(radius, static_cast<float>(cv::norm(cv::Point2f(q) - centre)));
      tree.radiusSearch(pcl::PointXYZ(centre.x, centre.y, 0.0f), radius + 1.0f, found, dist);
      for (int idx : found) {
        if (in_wall[idx]) continue;
        const cv::Point2f q((*cloud)[idx].x, (*cloud)[idx].y);
        if (cv::pointPolygonTest(contours[ci], q, false) < 0) continue;
        bool in_hole = false;
        for (int h = hierarchy[ci][2]; h >= 0 && !in_hole; h = hierarchy[h][0])
          in_hole = cv::pointPolygonTest(contours[h], q, false) > 0;
        if (!in_hole) in_wall[idx] = 1;
      }
    }
  }
  // The dilation by the robot size also swallows what stands against a wall
  // (a trolley parked along it) or under one (in a doorway, below the
  // lintel). A vertical wall (assumption 3) has one distance per column and
  // runs down from its contour points to the floor (assumption 1): walking
  // down a column from the top, a pixel is on the wall while it keeps the
  // distance of the contour point above it. Something nearer is an occluder
  // in front (the wall goes on behind it); something farther is seen through
  // an opening, and the wall has ended. Columns without P_contour keep the
  // polygon's answer.
  if (ws.wall_depth_margin > 0.0) {
    const float margin = static_cast<float>(ws.wall_depth_margin);
    std::vector<uint8_t>& on_wall = work->on_wall;
    on_wall.assign(N, 0);
    std::vector<uint8_t>& is_contour = work->is_contour;
    is_contour.assign(N, 0);
    std::vector<uint8_t>& has = work->column_has_wall;
    has.assign(C, 0);
    for (int i : out->contour) {
      is_contour[i] = 1;
      has[i % C] = 1;
    }
    for (int col = 0; col < C; ++col) {
      if (!has[col]) continue;
      float wall_d = std::numeric_limits<float>::quiet_NaN();
      for (int row = 0; row < R; ++row) {
        const int i = im.idx(row, col);
        if (!im.valid[i]) continue;
        if (is_contour[i]) {
          wall_d = im.d[i];
          on_wall[i] = 1;
        } else if (std::isnan(wall_d) || im.d[i] > wall_d + margin) {
          wall_d = std::numeric_limits<float>::quiet_NaN();
        } else if (im.d[i] >= wall_d - margin) {
          wall_d = im.d[i];
          on_wall[i] = 1;
        }
      }
    }
    for (size_t k2 = 0; k2 < out->env.size(); ++k2) {
      const int i = out->env[k2];
      if (in_wall[k2] && has[i % C] && !on_wall[i]) in_wall[k2] = 0;
    }
  }
  for (size_t k2 = 0; k2 < out->env.size(); ++k2) {
    const int i = out->env[k2];
    if (in_wall[k2]) {
      out->walls.push_back(i);
      out->label[i] = SegmentClass::kWall;
    } else {
      out->non_arch.push_back(i);
      out->label[i] = SegmentClass::kNonArch;
    }
  }
}

}  // namespace trolleybot::world_model::segmentation
