#include "world_model/options.h"

#include "common/yaml_node.h"

namespace trolleybot::world_model {

namespace {
bool explain(std::string* why, const std::string& text) {
  if (why) *why = text;
  return false;
}
}  // namespace

bool GroundCeilingOptions::isValid(std::string* why) const {
  if (!(theta_thresh > 0.0 && theta_thresh < M_PI / 2)) return explain(why, "theta_thresh must be in (0, 90) deg");
  if (!(h_thresh > 0.0)) return explain(why, "h_thresh must be positive");
  if (min_cluster_points < 1) return explain(why, "min_cluster_points must be >= 1");
  if (!(max_fit_residual > 0.0)) return explain(why, "max_fit_residual must be positive");
  return true;
}

bool WallSeparatorOptions::isValid(std::string* why) const {
  if (!(lambda1 > 0.0 && lambda1 < 1.0)) return explain(why, "lambda1 must be in (0, 1)");
  if (!(d_thresh > 0.0)) return explain(why, "d_thresh must be positive");
  if (!(layer_height > 0.0)) return explain(why, "layer_height must be positive");
  if (!(image_resolution > 0.0)) return explain(why, "image_resolution must be positive");
  if (!(robot_size >= 0.0)) return explain(why, "robot_size must be >= 0");
  if (!(max_occluder_width > 0.0)) return explain(why, "max_occluder_width must be positive");
  return true;
}

bool ObjectProposalOptions::isValid(std::string* why) const {
  if (!(s_lower < s_upper && s_lower >= 0)) return explain(why, "s_thresh must be an interval [lower, upper] with 0 <= lower < upper");
  if (!(v_lower < v_upper && v_lower >= 0)) return explain(why, "v_thresh must be an interval [lower, upper] with 0 <= lower < upper");
  if (!(i1_lower < i1_upper && i1_lower >= 1.0)) return explain(why, "I_thresh1 must be an interval with 1 <= lower < upper");
  if (!(i2_lower < i2_upper && i2_lower >= 1.0)) return explain(why, "I_thresh2 must be an interval with 1 <= lower < upper");
  if (!(resolution > 0.0 && resolution <= 1.0)) return explain(why, "resolution must be in (0, 1] m");
  if (!(cluster_gap >= 0.0 && cluster_gap <= 2.0)) return explain(why, "cluster_gap must be in [0, 2] m");
  if (min_points < 1) return explain(why, "min_cluster_points must be at least 1");
  if (!(min_height >= 0.0 && min_height < 1.0)) return explain(why, "min_height must be in [0, 1) m");
  if (!(max_height > min_height)) return explain(why, "max_height must be above min_height");
  return true;
}

bool OccupancyOptions::isValid(std::string* why) const {
  if (!(resolution >= 0.01 && resolution <= 1.0)) return explain(why, "resolution must be in [0.01, 1] m");
  if (!(band_low >= 0.0 && band_low < band_high && band_high <= 10.0))
    return explain(why, "the height band must satisfy 0 <= band_low < band_high <= 10 m");
  if (!(max_range > 0.0 && max_range <= 200.0)) return explain(why, "max_range must be in (0, 200] m");
  return true;
}

WorldModelOptions loadWorldModelOptions(const YamlNode& section) {
  WorldModelOptions o;
  section.allowOnly({"ground_ceiling", "wall_separator", "proposals", "occupancy"});
  if (auto n = section.find("ground_ceiling")) {
    n->allowOnly({"theta_thresh_deg", "h_thresh", "min_cluster_points", "max_fit_residual"});
    readDegrees(*n, "theta_thresh_deg", o.ground_ceiling.theta_thresh, 0.1, 89.9);
    readDouble(*n, "h_thresh", o.ground_ceiling.h_thresh, 0.01, 10.0);
    readInt(*n, "min_cluster_points", o.ground_ceiling.min_cluster_points, 1, 1000000);
    readDouble(*n, "max_fit_residual", o.ground_ceiling.max_fit_residual, 0.001, 1.0);
  }
  if (auto n = section.find("wall_separator")) {
    n->allowOnly({"lambda1", "d_thresh", "layer_height", "image_resolution", "robot_size", "max_occluder_width",
                  "row_polar_scan", "wall_depth_margin"});
    readDouble(*n, "lambda1", o.wall_separator.lambda1, 0.01, 0.999);
    readDouble(*n, "d_thresh", o.wall_separator.d_thresh, 0.01, 100.0);
    readDouble(*n, "layer_height", o.wall_separator.layer_height, 0.005, 5.0);
    readDouble(*n, "image_resolution", o.wall_separator.image_resolution, 0.005, 1.0);
    readDouble(*n, "robot_size", o.wall_separator.robot_size, 0.0, 5.0);
    readDouble(*n, "max_occluder_width", o.wall_separator.max_occluder_width, 0.05, 50.0);
    readBool(*n, "row_polar_scan", o.wall_separator.row_polar_scan);
    readDouble(*n, "wall_depth_margin", o.wall_separator.wall_depth_margin, 0.0, 10.0);
  }
  if (auto n = section.find("proposals")) {
    n->allowOnly({"s_thresh", "v_thresh", "I_thresh1", "I_thresh2", "cluster_gap", "min_cluster_points", "min_height",
                  "max_height"});
    readInterval(*n, "s_thresh", o.proposals.s_lower, o.proposals.s_upper, 0.0, 100.0);
    readInterval(*n, "v_thresh", o.proposals.v_lower, o.proposals.v_upper, 0.0, 100.0);
    readInterval(*n, "I_thresh1", o.proposals.i1_lower, o.proposals.i1_upper, 1.0, 100.0);
    readInterval(*n, "I_thresh2", o.proposals.i2_lower, o.proposals.i2_upper, 1.0, 100.0);
    readDouble(*n, "cluster_gap", o.proposals.cluster_gap, 0.0, 2.0);
    readInt(*n, "min_cluster_points", o.proposals.min_points, 1, 1000000);
    readDouble(*n, "min_height", o.proposals.min_height, 0.0, 0.99);
    readDouble(*n, "max_height", o.proposals.max_height, 0.1, 10.0);
  }
  if (auto n = section.find("occupancy")) {
    n->allowOnly({"resolution", "band", "max_range"});
    readDouble(*n, "resolution", o.occupancy.resolution, 0.01, 1.0);
    readInterval(*n, "band", o.occupancy.band_low, o.occupancy.band_high, 0.0, 10.0);
    readDouble(*n, "max_range", o.occupancy.max_range, 0.1, 200.0);
  }
  return o;
}

}  // namespace trolleybot::world_model
