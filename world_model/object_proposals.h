#pragma once
/// Object proposals from one segmented scan (paper Sec. III-C, Eq. 4):
/// P_non_arch projected to the floor and grouped into clusters; a cluster
/// whose footprint area s, convex-hull volume v and inertia eigenvalue ratios
/// I_max/I_mid, I_mid/I_min all lie in the Table I intervals is a trolley
/// proposal, every other cluster a polygonal obstacle. Per scan only: the
/// tracking of proposals across scans (new -> inspected -> trolley |
/// rejected) and the camera-frustum filter belong to the hybrid mapper.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "common/scan.h"
#include "world_model/cloud_segmenter.h"
#include "world_model/options.h"

namespace trolleybot::world_model {

/// The shape features of Eq. 4 for one point cluster (map frame, z up).
struct ShapeFeatures {
  int points = 0;
  double area = 0.0;    ///< [m²] s: area of the 2D convex hull of the floor projection
  double volume = 0.0;  ///< [m³] v: volume of the 3D convex hull (qhull via PCL)
  double i1 = 0.0;      ///< I_max / I_mid of the inertia tensor about the centroid
  double i2 = 0.0;      ///< I_mid / I_min
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Polygon2 footprint;   ///< the 2D convex hull, counter-clockwise
};

/// Computes all features; `with_volume` false skips the 3D hull (volume 0).
/// Fewer than 4 points, or points on one plane, give volume 0 and ratios of
/// +inf where an eigenvalue vanishes; never throws.
ShapeFeatures shapeOf(const std::vector<Eigen::Vector3d>& points, bool with_volume = true);

/// Whether the features satisfy Eq. 4 (open intervals, as in the paper).
bool isProposal(const ShapeFeatures& f, const ObjectProposalOptions& o);

struct ObjectCandidate {
  ShapeFeatures shape;
  std::vector<int> point_indices;  ///< into the scan
  bool proposal = false;
};

struct ObjectExtraction {
  std::vector<ObjectCandidate> proposals;  ///< M_object candidates of this scan
  std::vector<ObjectCandidate> obstacles;  ///< M_obstacle polygons of this scan
  double ms = 0.0;
};

class ObjectProposalExtractor {
 public:
  /// Throws InputError for invalid options.
  explicit ObjectProposalExtractor(const ObjectProposalOptions& options);
  /// Clusters the scan's P_non_arch. Never throws for bad data: a result
  /// whose sizes do not match the scan gives an empty extraction.
  ObjectExtraction extract(const Scan& scan, const SegmentedScan& segmented) const;

 private:
  ObjectProposalOptions options_;
};

}  // namespace trolleybot::world_model
