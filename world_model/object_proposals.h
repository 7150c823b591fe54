#pragma once
/// Object proposals from one segmented scan (paper Sec. III-C, Eq. 4):
/// P_non_arch projected to the floor and grouped into clusters; a cluster
/// whose footprint area s, convex-hull volume v and inertia eigenvalue ratios
/// I_max/I_mid, I_mid/I_min all lie in the Table I intervals is a trolley
/// proposal, every other cluster a polygonal obstacle. ProposalTracker keeps
/// proposals across scans with the camera's verdict (new -> trolley |
/// rejected). The camera-frustum filter belongs to the hybrid mapper.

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
  Polygon2 footprint;  ///< the 2D convex hull, counter-clockwise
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

/// What the camera made of a tracked proposal: new -> inspected (one look
/// saw no trolley) -> trolley | rejected (a second look saw none either).
enum class ProposalState : uint8_t { kNew = 0, kTrolley, kRejected, kInspected };
const char* toString(ProposalState s);

struct TrackedProposal {
  int id = -1;
  Vec2 centroid{0.0, 0.0};  ///< mean of the matched scans' centroids
  ShapeFeatures last;       ///< features of the latest sighting
  ProposalState state = ProposalState::kNew;
  int sightings = 0;
  double first_seen = 0.0, last_seen = 0.0;  ///< [s] scan stamps
};

/// Proposals across scans (DESIGN.md stage 4): each scan's proposals are
/// matched one-to-one, nearest first, to the tracked ones within
/// `match_distance`; the others start new tracks. A track keeps the camera's
/// verdict (new -> trolley | rejected), so a rejected cluster seen again is
/// not proposed again.
class ProposalTracker {
 public:
  /// Throws InputError unless match_distance > 0.
  explicit ProposalTracker(double match_distance = 0.5);
  /// Returns the track id of each proposal of `x`, in order.
  std::vector<int> update(const ObjectExtraction& x, double stamp);
  /// The camera's verdict on track `id`; false for an unknown id.
  bool judge(int id, bool is_trolley);
  /// Sets the state of track `id` (e.g. kInspected); false for an unknown id.
  bool setState(int id, ProposalState state);
  /// A collected trolley leaves the map; false for an unknown id.
  bool remove(int id);
  /// Tracks not judged yet (new or inspected): the object targets T_obj are built from these.
  std::vector<TrackedProposal> pending() const;
  const std::vector<TrackedProposal>& tracks() const { return tracks_; }
  /// Restores saved tracks; the next new track gets `next_id`.
  void restore(std::vector<TrackedProposal> tracks, int next_id);
  int nextId() const { return next_id_; }

 private:
  double match_distance_;
  int next_id_ = 0;
  std::vector<TrackedProposal> tracks_;
};

}  // namespace trolleybot::world_model
