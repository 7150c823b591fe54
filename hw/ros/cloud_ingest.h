#pragma once
/// A LiDAR sweep as a ROS driver publishes it (sensor_msgs/PointCloud2) into
/// the mapper's Scan: the fields checked, the points de-skewed with their
/// per-point time and the odometry, brought into a gravity-aligned sensor
/// frame with the odometry's roll and pitch, and binned into the organized
/// range image the mapper reads (row 0 the highest beam, column 0 along +x,
/// columns counter-clockwise: common/scan.h).
///
/// Accepted layouts (`describe()` says which was found):
///  - organized, as ouster-ros publishes by default: height = beams, width =
///    columns, fields x y z (float32), optionally `t` (uint32, ns within the
///    sweep), `ring`, `range`, ...; no return as a zero or NaN point;
///  - unorganized (height 1) with a `ring` field, uint8 or uint16 (the two
///    that ouster-ros and the Velodyne/Hesai drivers use), any beam count.
/// Either way a point's row is its beam (ordered by elevation, highest
/// first) and its column is its azimuth binned into `columns` (an organized
/// cloud's width): the same points give the same Scan in every layout.

#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <sensor_msgs/PointCloud2.h>

#include "common/scan.h"

namespace trolleybot::hw::ros {

struct CloudIngestOptions {
  int columns = 1024;            ///< azimuth bins of an unorganized cloud (an organized one: its width)
  int max_beams = 256;           ///< a ring value at or above this is malformed
  size_t max_points = 4u << 20;  ///< a larger cloud is refused (a corrupt header or a wrong topic)
  double min_range = 0.3;        ///< [m] nearer returns are dropped (the robot itself)
  double max_range = 10.0;       ///< [m] farther returns are dropped; the Scan's max_range
  double sensor_height = 1.0;    ///< [m] the sensor above the floor (robot.lidar.height)
  bool deskew = true;            ///< correct each point with its time (needs `t` and the pose over the sweep)
  /// Beam elevations [rad], row 0 highest (the driver's metadata,
  /// beam_altitude_angles); empty: estimated from the points, row by row.
  std::vector<float> beam_elevation;
  bool isValid(std::string* why) const;
};

/// The layout a cloud was found to have.
struct CloudLayout {
  bool organized = false;
  int beams = 0, columns = 0;
  std::string ring_type;  ///< "uint8", "uint16" or "" (none)
  bool has_time = false;  ///< a `t` field (uint32, ns)
  std::string describe() const;
};

/// The sensor's pose in the map frame at time t [s] (the odometry, through
/// the fixed transforms); nullopt where it is not known (no odometry there,
/// or a jump in it).
using SensorPoseAt = std::function<std::optional<Eigen::Isometry3d>(double t)>;

struct CloudIngestResult {
  std::optional<Scan> scan;  ///< nullopt: the cloud was refused (`error` says why)
  std::string error;         ///< e.g. "field 'x' is uint16, expected float32"
  CloudLayout layout;
  int non_finite = 0;           ///< points with an inf or NaN coordinate (NaN is "no return" too)
  int out_of_range = 0;         ///< returns outside [min_range, max_range]
  int deskewed = 0;             ///< points corrected with their own time
  bool deskew_skipped = false;  ///< the pose over the sweep was not known: not corrected
};

/// Converts one cloud. The Scan's sensor pose is the planar part of
/// `pose_at(stamp)` (stamp = the header's), its points are in the
/// gravity-aligned sensor frame at that stamp. Never throws: a malformed
/// cloud comes back with its reason.
CloudIngestResult cloudToScan(const sensor_msgs::PointCloud2& cloud, const SensorPoseAt& pose_at,
                              const CloudIngestOptions& options);

/// How scanToCloud lays a cloud out.
enum class CloudFormat {
  kOuster,             ///< organized beams x columns, ouster-ros's default fields (48-byte points), zeros for no return
  kUnorganizedRing8,   ///< height 1, returns only, x y z intensity (float32) ring (uint8) t (uint32)
  kUnorganizedRing16,  ///< the same with a uint16 ring
};
/// A Scan (in its sensor frame) as a driver would publish it: for the
/// simulator node and for tests. Every point gets `t` = column_time_ns ·
/// column (0: an instantaneous sweep, as the simulator's).
sensor_msgs::PointCloud2 scanToCloud(const Scan& scan, CloudFormat format, const std::string& frame,
                                     uint32_t column_time_ns = 0);

/// The roll and pitch of `R` (yaw removed): the rotation that takes a vector
/// in the rotated frame into the gravity-aligned frame with the same yaw.
Eigen::Matrix3d tiltOf(const Eigen::Matrix3d& R);
/// Yaw of a rotation (about z of the parent frame).
double yawOf(const Eigen::Matrix3d& R);

}  // namespace trolleybot::hw::ros
