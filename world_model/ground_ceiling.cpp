// Alg. 1 of the paper (Sec. III-A): ground and ceiling labelled by a BFS on
// the range image from its lowest and highest rows (Eq. 1), small clusters
// removed, the ceiling height kept as the piecewise-constant h_ceiling.

#include <algorithm>
#include <cmath>
#include <deque>

#include "world_model/segmentation_stages.h"

namespace trolleybot::world_model::segmentation {

/// Fills `out` (its buffers are reused from call to call).
void labelSurface(const RangeImage& im, bool ground, double sensor_z, const GroundCeilingOptions& o, Clusters* out,
                  std::vector<int>* stack_buffer) {
  const int R = im.rows, C = im.cols;
  Clusters& cl = *out;
  cl.id.assign(im.valid.size(), -1);
  cl.size.clear();
  cl.sum_z.clear();
  cl.seeded.clear();
  const float flat = static_cast<float>(std::tan(o.theta_thresh));
  // Column edge heights h(1, c) / h(rows, c) of Eq. 1.
  std::vector<float> edge_h(C, std::nanf(""));
  std::vector<int> edge_r(C, -1);
  for (int c = 0; c < C; ++c) {
    if (ground) {
      for (int r = R - 1; r >= 0; --r)
        if (im.valid[im.idx(r, c)]) {
          edge_r[c] = r;
          break;
        }
    } else {
      for (int r = 0; r < R; ++r)
        if (im.valid[im.idx(r, c)]) {
          edge_r[c] = r;
          break;
        }
    }
    if (edge_r[c] >= 0) edge_h[c] = im.z[im.idx(edge_r[c], c)];
  }
  // Ground lies below the sensor, ceilings above it.
  auto side = [&](int i) { return ground ? im.z[i] < sensor_z - 0.2 : im.z[i] > sensor_z + 0.2; };
  auto candidate = [&](int i) {
    if (!im.valid[i] || cl.id[i] >= 0 || std::isnan(im.slope[i]) || im.slope[i] >= flat) return false;
    return side(i);
  };
  std::vector<int>& stack = *stack_buffer;
  auto grow = [&](int seed, bool from_edge) {
    const int id = static_cast<int>(cl.size.size());
    cl.size.push_back(0);
    cl.sum_z.push_back(0.0);
    cl.seeded.push_back(from_edge);
    cl.id[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      ++cl.size[id];
      cl.sum_z[id] += im.z[p];
      const int r = p / C, c = p % C;
      const int nb[4][2] = {{r - 1, c}, {r + 1, c}, {r, (c + 1) % C}, {r, (c + C - 1) % C}};
      for (const auto& n : nb) {
        if (n[0] < 0 || n[0] >= R) continue;
        const int q = im.idx(n[0], n[1]);
        if (!candidate(q)) continue;
        // Continuity: the same surface rises by its own tilt, plus noise.
        const float dz = std::abs(im.z[q] - im.z[p]);
        const float dd = std::abs(im.d[q] - im.d[p]);
        if (dz > 0.02f + dd * im.slope[p]) continue;
        cl.id[q] = id;
        stack.push_back(q);
      }
    }
  };
  // Seeds at the edge row of every column (Alg. 1, lines 2-6).
  for (int c = 0; c < C; ++c) {
    const int r = edge_r[c];
    if (r < 0) continue;
    const int i = im.idx(r, c);
    // Alg. 1 seeds at the edge row whatever its tilt; the floor is expected
    // within h_thresh of z = 0.
    if (im.valid[i] && cl.id[i] < 0 && side(i) && (!ground || std::abs(im.z[i]) < o.h_thresh)) grow(i, true);
  }
  // New clusters (Eq. 1): a flat pixel within h_thresh of its column's edge
  // height starts one (a floor after a step, a ceiling past a bulkhead).
  for (int c = 0; c < C; ++c) {
    if (std::isnan(edge_h[c])) continue;
    for (int k = 0; k < R; ++k) {
      const int r = ground ? R - 1 - k : k;
      const int i = im.idx(r, c);
      // Beyond the paper: a ceiling higher than the column's first one (a
      // double-height hall seen under a lintel or past a bulkhead) may rise
      // by more than h_thresh; seen from below, a flat surface above the
      // nearest ceiling is a ceiling too. Floors keep the h_thresh band (a
      // table top is flat as well).
      const bool higher_ceiling = !ground && im.z[i] > edge_h[c];
      if (candidate(i) && (std::abs(im.z[i] - edge_h[c]) < o.h_thresh || higher_ceiling)) grow(i, false);
    }
  }
}

/// Removes small clusters and keeps those that belong with the main surface
/// (Alg. 1 RemoveSmallClusters + MergeLabels). Returns which ids survive.
std::vector<bool> keepClusters(const Clusters& cl, const GroundCeilingOptions& o, bool ground) {
  // A patch of floor seen under a table or between furniture is cut off from
  // the main floor in the image but lies at its level: merged when within
  // kSameLevel. A bench top or a trolley deck is higher and stays.
  constexpr double kSameLevel = 0.06;  // [m]
  const size_t n = cl.size.size();
  std::vector<bool> keep(n, false);
  int main = -1;
  for (size_t k = 0; k < n; ++k)
    if (cl.seeded[k] && (main < 0 || cl.size[k] > cl.size[main])) main = static_cast<int>(k);
  if (main < 0) return keep;
  const double main_h = cl.sum_z[main] / cl.size[main];
  std::vector<double> kept_levels;
  for (size_t k = 0; k < n; ++k) {
    if (!cl.seeded[k] || cl.size[k] < o.min_cluster_points) continue;
    const double h = cl.sum_z[k] / cl.size[k];
    // Edge-seeded clusters: the floor is one height band; ceilings may have
    // several. A floor patch at another level than the main floor must also
    // be large, like any new level below: the deck of a trolley right in
    // front of the robot fills the lowest rows too, 0.15 m up.
    const bool at_main_level = std::abs(h - main_h) < kSameLevel;
    const bool large_step = cl.size[k] >= cl.size[main] / 20 && std::abs(h - main_h) < o.h_thresh;
    keep[k] = !ground || at_main_level || large_step;
    if (keep[k]) kept_levels.push_back(h);
  }
  for (size_t k = 0; k < n; ++k) {
    if (cl.seeded[k]) continue;
    const double h = cl.sum_z[k] / cl.size[k];
    bool same_level = false;
    for (double l : kept_levels) same_level |= std::abs(h - l) < kSameLevel;
    // A new floor level (a step) must be large; a patch at a known level only
    // needs to be more than noise. A ceiling at a new level (the next room's,
    // seen through a door; past a bulkhead) only needs min_cluster_points: from
    // below, a flat surface above the sensor is a ceiling or an underside.
    const int new_level_points = ground ? std::max(o.min_cluster_points, cl.size[main] / 20) : o.min_cluster_points;
    const bool large = cl.size[k] >= new_level_points && (!ground || std::abs(h - main_h) < o.h_thresh);
    keep[k] = (same_level && cl.size[k] >= 3) || large;
  }
  return keep;
}

/// Where a floor or ceiling is only a strip a few pixels wide (the floor
/// between the robot and a wall it passes close to, the ceiling of a narrow
/// corridor seen in the top rows), no column window spans enough of it to fit
/// a tilt, and M_θ is undefined or mixed there. Such pixels join a kept
/// cluster they touch when they continue both the neighbour's height and the
/// cluster's mean height within twice the range noise; the second bound keeps
/// the growth from climbing a wall pixel by pixel near the robot.
void completeSurface(const RangeImage& im, bool ground, double sensor_z, const GroundCeilingOptions& o,
                     const std::vector<bool>& keep, Clusters* cl, std::vector<int>* stack_buffer) {
  // Two range-noise σ (max_fit_residual is about one).
  const float kHeightNoise = static_cast<float>(2.0 * o.max_fit_residual);
  const int R = im.rows, C = im.cols;
  auto open = [&](int q, int p) {
    if (!im.valid[q] || (cl->id[q] >= 0 && keep[cl->id[q]])) return false;
    const int id = cl->id[p];
    if (std::abs(im.z[q] - cl->sum_z[id] / cl->size[id]) > kHeightNoise) return false;
    if (ground) return im.z[q] < sensor_z - 0.2 && std::abs(im.z[q]) < o.h_thresh;
    return im.z[q] > sensor_z + 0.2;
  };
  std::vector<int>& stack = *stack_buffer;
  stack.clear();
  for (size_t i = 0; i < im.valid.size(); ++i)
    if (cl->id[i] >= 0 && keep[cl->id[i]]) stack.push_back(static_cast<int>(i));
  while (!stack.empty()) {
    const int p = stack.back();
    stack.pop_back();
    const int r = p / C, c = p % C;
    const int nb[4][2] = {{r - 1, c}, {r + 1, c}, {r, (c + 1) % C}, {r, (c + C - 1) % C}};
    for (const auto& n : nb) {
      if (n[0] < 0 || n[0] >= R) continue;
      const int q = im.idx(n[0], n[1]);
      if (!open(q, p) || std::abs(im.z[q] - im.z[p]) > kHeightNoise) continue;
      cl->id[q] = cl->id[p];
      stack.push_back(q);
    }
  }
}

void labelGroundAndCeiling(const Scan& scan, const GroundCeilingOptions& o, double extent, Workspace* work,
                           SegmentedScan* out) {
  const RangeImage& im = work->im;
  const double sensor_z = scan.sensor_height;
  const size_t N = im.valid.size();
  Clusters& g = work->ground;
  labelSurface(im, true, sensor_z, o, &g, &work->stack);
  std::vector<bool>& keep_g = work->keep_ground;
  keep_g = keepClusters(g, o, true);
  completeSurface(im, true, sensor_z, o, keep_g, &g, &work->stack);
  Clusters& ceil = work->ceiling;
  labelSurface(im, false, sensor_z, o, &ceil, &work->stack);
  std::vector<bool>& keep_c = work->keep_ceiling;
  keep_c = keepClusters(ceil, o, false);
  completeSurface(im, false, sensor_z, o, keep_c, &ceil, &work->stack);
  const Vec2 s = scan.sensor_pose.position();
  const int cells = static_cast<int>(std::ceil(2 * extent)) + 2;
  out->h_ceiling = CeilingMap(s - Vec2(extent + 1, extent + 1), 1.0, cells, cells);
  std::vector<double> level_h(ceil.size.size(), 0.0);
  for (size_t k = 0; k < ceil.size.size(); ++k)
    if (keep_c[k]) {
      level_h[k] = ceil.sum_z[k] / ceil.size[k];
      out->h_ceiling.levels.push_back(level_h[k]);
    }
  std::sort(out->h_ceiling.levels.begin(), out->h_ceiling.levels.end());
  double ceiling_sum = 0.0;
  int ceiling_n = 0;
  for (size_t i = 0; i < N; ++i) {
    if (!im.valid[i]) continue;
    if (g.id[i] >= 0 && keep_g[g.id[i]]) {
      out->label[i] = SegmentClass::kGround;
    } else if (ceil.id[i] >= 0 && keep_c[ceil.id[i]]) {
      out->label[i] = SegmentClass::kCeiling;
      const Eigen::Vector3d m(im.x[i], im.y[i], im.z[i]);
      const int ix = static_cast<int>(std::floor(m.x() - (s.x() - extent - 1)));
      const int iy = static_cast<int>(std::floor(m.y() - (s.y() - extent - 1)));
      out->h_ceiling.setCell(ix, iy, level_h[ceil.id[i]]);
      ceiling_sum += level_h[ceil.id[i]];
      ++ceiling_n;
    } else {
      out->env.push_back(static_cast<int>(i));
    }
  }
  out->h_ceiling.fallback = ceiling_n ? ceiling_sum / ceiling_n : 3.0;
  if (ceiling_n == 0) out->warnings.push_back("no ceiling found: h_ceiling falls back to 3 m");
  out->h_ceiling.fillUnknown();
  // P_env in the map frame, for the wall separation.
  work->env_map.resize(out->env.size());
  for (size_t k = 0; k < out->env.size(); ++k) {
    const int i = out->env[k];
    work->env_map[k] = Eigen::Vector3d(im.x[i], im.y[i], im.z[i]);
  }
}

}  // namespace trolleybot::world_model::segmentation
