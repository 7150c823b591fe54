#include "hw/ros/cloud_ingest.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

namespace trolleybot::hw::ros {

namespace {

using sensor_msgs::PointField;

const char* typeName(uint8_t t) {
  switch (t) {
    case PointField::INT8: return "int8";
    case PointField::UINT8: return "uint8";
    case PointField::INT16: return "int16";
    case PointField::UINT16: return "uint16";
    case PointField::INT32: return "int32";
    case PointField::UINT32: return "uint32";
    case PointField::FLOAT32: return "float32";
    case PointField::FLOAT64: return "float64";
    default: return "an unknown type";
  }
}

int typeSize(uint8_t t) {
  switch (t) {
    case PointField::INT8:
    case PointField::UINT8: return 1;
    case PointField::INT16:
    case PointField::UINT16: return 2;
    case PointField::INT32:
    case PointField::UINT32:
    case PointField::FLOAT32: return 4;
    case PointField::FLOAT64: return 8;
    default: return 0;
  }
}

const PointField* findField(const sensor_msgs::PointCloud2& c, const char* name) {
  for (const PointField& f : c.fields)
    if (f.name == name) return &f;
  return nullptr;
}

/// Checks a field's type and that it fits in a point; "" when fine.
std::string checkField(const sensor_msgs::PointCloud2& c, const PointField& f, std::initializer_list<uint8_t> types,
                       const char* expected) {
  if (std::find(types.begin(), types.end(), f.datatype) == types.end())
    return "field '" + f.name + "' is " + typeName(f.datatype) + ", expected " + expected;
  if (f.count != 1) return "field '" + f.name + "' has count " + std::to_string(f.count) + ", expected 1";
  if (static_cast<uint64_t>(f.offset) + typeSize(f.datatype) > c.point_step)
    return "field '" + f.name + "' at offset " + std::to_string(f.offset) + " does not fit a point of " +
           std::to_string(c.point_step) + " bytes";
  return "";
}

template <typename T>
T readAt(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

/// A return of the first pass: its beam, raw point and time.
struct RawPoint {
  int beam;
  Eigen::Vector3f p;
  uint32_t t;
};

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

}  // namespace

bool CloudIngestOptions::isValid(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (columns < 8 || columns > 1 << 16) return fail("columns must be in [8, 65536]");
  if (max_beams < 1 || max_beams > 65536) return fail("max_beams must be in [1, 65536]");
  if (max_points < 1) return fail("max_points must be positive");
  if (!(min_range >= 0.0) || !(max_range > min_range)) return fail("need 0 <= min_range < max_range");
  if (!std::isfinite(sensor_height)) return fail("sensor_height must be finite");
  for (float e : beam_elevation)
    if (!std::isfinite(e) || std::abs(e) > M_PI / 2) return fail("beam_elevation values must be in [-pi/2, pi/2]");
  return true;
}

std::string CloudLayout::describe() const {
  std::string s = organized ? "organized " + std::to_string(beams) + " x " + std::to_string(columns)
                            : "unorganized, " + std::to_string(beams) + " beams by a " + ring_type +
                                  " ring field, binned into " + std::to_string(columns) + " columns";
  s += has_time ? ", per-point time t (de-skewed)" : ", no per-point time (not de-skewed)";
  return s;
}

sensor_msgs::PointCloud2 scanToCloud(const Scan& s, CloudFormat format, const std::string& frame,
                                     uint32_t column_time_ns) {
  sensor_msgs::PointCloud2 c;
  c.header.frame_id = frame;
  c.header.stamp.fromSec(s.stamp);
  auto field = [&](const char* name, uint32_t offset, uint8_t type) {
    PointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    c.fields.push_back(f);
  };
  field("x", 0, PointField::FLOAT32);
  field("y", 4, PointField::FLOAT32);
  field("z", 8, PointField::FLOAT32);
  const bool organized = format == CloudFormat::kOuster;
  if (organized) {
    // ouster-ros's default point: x y z, pad, intensity, t, reflectivity, ring, ambient, pad, range.
    field("intensity", 16, PointField::FLOAT32);
    field("t", 20, PointField::UINT32);
    field("reflectivity", 24, PointField::UINT16);
    field("ring", 26, PointField::UINT16);
    field("ambient", 28, PointField::UINT16);
    field("range", 32, PointField::UINT32);
    c.point_step = 48;
    c.height = s.rows;
    c.width = s.cols;
  } else {
    field("intensity", 12, PointField::FLOAT32);
    field("ring", 16, format == CloudFormat::kUnorganizedRing8 ? PointField::UINT8 : PointField::UINT16);
    field("t", 20, PointField::UINT32);
    c.point_step = 24;
    c.height = 1;
    int n = 0;
    for (int i = 0; i < s.rows * s.cols; ++i) n += s.range[i] > 0.0f;
    c.width = n;
  }
  c.is_bigendian = false;
  c.is_dense = false;
  c.row_step = c.width * c.point_step;
  c.data.assign(static_cast<size_t>(c.row_step) * c.height, 0);
  size_t k = 0;
  for (int r = 0; r < s.rows; ++r)
    for (int col = 0; col < s.cols; ++col) {
      const int i = s.index(r, col);
      const bool ret = s.range[i] > 0.0f;
      if (!organized && !ret) continue;
      uint8_t* pt = c.data.data() + (organized ? static_cast<size_t>(i) : k++) * c.point_step;
      const Eigen::Vector3f p = ret ? s.points[i] : Eigen::Vector3f::Zero();
      std::memcpy(pt + 0, &p.x(), 4);
      std::memcpy(pt + 4, &p.y(), 4);
      std::memcpy(pt + 8, &p.z(), 4);
      const uint32_t t = column_time_ns * static_cast<uint32_t>(col);
      const float intensity = ret ? 100.0f : 0.0f;
      if (organized) {
        const uint16_t ring = static_cast<uint16_t>(r);
        const uint32_t range_mm = ret ? static_cast<uint32_t>(std::lround(s.range[i] * 1000.0f)) : 0u;
        std::memcpy(pt + 16, &intensity, 4);
        std::memcpy(pt + 20, &t, 4);
        std::memcpy(pt + 26, &ring, 2);
        std::memcpy(pt + 32, &range_mm, 4);
      } else {
        std::memcpy(pt + 12, &intensity, 4);
        if (format == CloudFormat::kUnorganizedRing8) {
          const uint8_t ring = static_cast<uint8_t>(r);
          std::memcpy(pt + 16, &ring, 1);
        } else {
          const uint16_t ring = static_cast<uint16_t>(r);
          std::memcpy(pt + 16, &ring, 2);
        }
        std::memcpy(pt + 20, &t, 4);
      }
    }
  return c;
}

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

Eigen::Matrix3d tiltOf(const Eigen::Matrix3d& R) {
  return Eigen::AngleAxisd(-yawOf(R), Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
}

CloudIngestResult cloudToScan(const sensor_msgs::PointCloud2& c, const SensorPoseAt& pose_at,
                              const CloudIngestOptions& o) {
  CloudIngestResult res;
  auto refuse = [&](const std::string& why) {
    res.error = why;
    res.scan.reset();
    return res;
  };
  const uint64_t n = static_cast<uint64_t>(c.width) * c.height;
  if (n == 0)
    return refuse("empty cloud (width " + std::to_string(c.width) + ", height " + std::to_string(c.height) + ")");
  if (n > o.max_points)
    return refuse("cloud of " + std::to_string(n) + " points is larger than the limit of " +
                  std::to_string(o.max_points));
  if (c.is_bigendian) return refuse("big-endian clouds are not supported");
  if (c.point_step == 0) return refuse("point_step is 0");
  if (static_cast<uint64_t>(c.row_step) < static_cast<uint64_t>(c.width) * c.point_step)
    return refuse("row_step " + std::to_string(c.row_step) + " is less than width x point_step (" +
                  std::to_string(static_cast<uint64_t>(c.width) * c.point_step) + ")");
  if (c.data.size() < static_cast<uint64_t>(c.row_step) * c.height)
    return refuse("data holds " + std::to_string(c.data.size()) + " bytes, the header promises " +
                  std::to_string(static_cast<uint64_t>(c.row_step) * c.height));
  const PointField* fx = findField(c, "x");
  const PointField* fy = findField(c, "y");
  const PointField* fz = findField(c, "z");
  for (const auto& [f, name] : {std::pair{fx, "x"}, std::pair{fy, "y"}, std::pair{fz, "z"}}) {
    if (!f) return refuse(std::string("field '") + name + "' is missing");
    const std::string bad = checkField(c, *f, {PointField::FLOAT32}, "float32");
    if (!bad.empty()) return refuse(bad);
  }
  const PointField* fring = findField(c, "ring");
  if (fring) {
    const std::string bad = checkField(c, *fring, {PointField::UINT8, PointField::UINT16}, "uint8 or uint16");
    if (!bad.empty()) return refuse(bad);
  }
  const PointField* ft = findField(c, "t");
  if (ft) {
    const std::string bad = checkField(c, *ft, {PointField::UINT32}, "uint32 (ns within the sweep)");
    if (!bad.empty()) return refuse(bad);
  }
  res.layout.organized = c.height > 1;
  res.layout.has_time = ft != nullptr;
  res.layout.ring_type = fring ? typeName(fring->datatype) : "";
  if (!res.layout.organized && !fring)
    return refuse("an unorganized cloud (height 1) needs a 'ring' field to tell its beams apart");
  const int C = res.layout.organized ? static_cast<int>(c.width) : o.columns;
  if (C < 8) return refuse("an organized cloud needs at least 8 columns, got " + std::to_string(C));
  res.layout.columns = C;

  // Pass 1: the returns, each with its beam.
  std::vector<RawPoint> raw;
  raw.reserve(n);
  int beams = res.layout.organized ? static_cast<int>(c.height) : 0;
  if (res.layout.organized && beams > o.max_beams)
    return refuse("an organized cloud of " + std::to_string(beams) + " rows has more beams than the limit of " +
                  std::to_string(o.max_beams));
  for (uint32_t row = 0; row < c.height; ++row) {
    for (uint32_t col = 0; col < c.width; ++col) {
      const uint8_t* pt =
          c.data.data() + static_cast<size_t>(row) * c.row_step + static_cast<size_t>(col) * c.point_step;
      const Eigen::Vector3f p(readAt<float>(pt + fx->offset), readAt<float>(pt + fy->offset),
                              readAt<float>(pt + fz->offset));
      if (!p.allFinite()) {
        ++res.non_finite;
        continue;
      }
      const float r = p.norm();
      if (r == 0.0f) continue;  // no return
      if (r < o.min_range || r > o.max_range) {
        ++res.out_of_range;
        continue;
      }
      int beam = static_cast<int>(row);
      if (fring) {
        const int ring = fring->datatype == PointField::UINT8 ? readAt<uint8_t>(pt + fring->offset)
                                                              : readAt<uint16_t>(pt + fring->offset);
        if (!res.layout.organized) {
          if (ring >= o.max_beams)
            return refuse("ring " + std::to_string(ring) + " at point " + std::to_string(col) +
                          " is at or above the limit of " + std::to_string(o.max_beams) + " beams");
          beam = ring;
          beams = std::max(beams, ring + 1);
        }
      }
      raw.push_back({beam, p, ft ? readAt<uint32_t>(pt + ft->offset) : 0u});
    }
  }
  if (raw.empty()) return refuse("no return in range (" + std::to_string(res.non_finite) + " non-finite points)");
  res.layout.beams = beams;

  // The beams' elevations: the metadata's, else each beam's median.
  std::vector<double> elevation(beams, std::numeric_limits<double>::quiet_NaN());
  if (static_cast<int>(o.beam_elevation.size()) == beams) {
    for (int b = 0; b < beams; ++b) elevation[b] = o.beam_elevation[b];
  } else {
    std::vector<std::vector<double>> per(beams);
    for (const RawPoint& rp : raw) per[rp.beam].push_back(std::atan2(rp.p.z(), std::hypot(rp.p.x(), rp.p.y())));
    std::vector<int> known;
    for (int b = 0; b < beams; ++b)
      if (!per[b].empty()) {
        elevation[b] = median(per[b]);
        known.push_back(b);
      }
    if (known.size() < 2 && beams > 1)
      return refuse("cannot tell the beams' elevations: only " + std::to_string(known.size()) +
                    " beam(s) have returns and no beam angles were given");
    // Beams without returns: linear in the beam index between their neighbours.
    for (int b = 0; b < beams; ++b) {
      if (std::isfinite(elevation[b]) || known.size() < 2) continue;
      auto hi = std::upper_bound(known.begin(), known.end(), b);
      if (hi == known.end()) --hi;
      if (hi == known.begin()) ++hi;
      const int b1 = *hi, b0 = *(hi - 1);
      elevation[b] = elevation[b0] + (elevation[b1] - elevation[b0]) * (b - b0) / static_cast<double>(b1 - b0);
    }
    if (beams == 1 && !known.empty()) elevation[0] = elevation[known[0]];
  }
  // Rows: the beams from the highest down.
  std::vector<int> order(beams);
  for (int b = 0; b < beams; ++b) order[b] = b;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return elevation[a] > elevation[b]; });
  std::vector<int> row_of(beams);
  for (int r = 0; r < beams; ++r) row_of[order[r]] = r;

  // The sensor's pose at the stamp, and over the sweep for de-skewing.
  const double stamp = c.header.stamp.toSec();
  const std::optional<Eigen::Isometry3d> ref = pose_at ? pose_at(stamp) : std::nullopt;
  if (!ref) return refuse("no sensor pose at the cloud's stamp " + std::to_string(stamp));
  const Eigen::Isometry3d ref_inv = ref->inverse();
  const Eigen::Matrix3d tilt = tiltOf(ref->rotation());
  std::unordered_map<uint32_t, Eigen::Isometry3d> motion;  // per time: the pose at t relative to the stamp's
  bool deskew = o.deskew && ft;
  if (deskew) {
    for (const RawPoint& rp : raw) {
      if (motion.count(rp.t)) continue;
      const std::optional<Eigen::Isometry3d> at = pose_at(stamp + rp.t * 1e-9);
      if (!at) {
        deskew = false;
        res.deskew_skipped = true;
        break;
      }
      motion.emplace(rp.t, ref_inv * *at);
    }
  }

  Scan& s = res.scan.emplace();
  s.rows = beams;
  s.cols = C;
  s.points.assign(static_cast<size_t>(beams) * C, Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  s.range.assign(static_cast<size_t>(beams) * C, 0.0f);
  s.row_elevation.resize(beams);
  for (int r = 0; r < beams; ++r) s.row_elevation[r] = static_cast<float>(elevation[order[r]]);
  const Eigen::Vector3d t_ref = ref->translation();
  s.sensor_pose = {t_ref.x(), t_ref.y(), yawOf(ref->rotation())};
  s.sensor_height = o.sensor_height;
  s.max_range = o.max_range;
  s.stamp = stamp;
  const double bins_per_rad = C / (2.0 * M_PI);
  for (const RawPoint& rp : raw) {
    double az = std::atan2(static_cast<double>(rp.p.y()), static_cast<double>(rp.p.x()));
    if (az < 0) az += 2.0 * M_PI;
    const int col = static_cast<int>(std::floor(az * bins_per_rad + 0.5)) % C;
    Eigen::Vector3d q = rp.p.cast<double>();
    if (deskew) {
      q = motion.at(rp.t) * q;
      ++res.deskewed;
    }
    q = tilt * q;
    const float range = static_cast<float>(q.norm());
    const size_t i = static_cast<size_t>(row_of[rp.beam]) * C + col;
    if (s.range[i] > 0.0f && s.range[i] <= range) continue;  // two returns in one bin: the nearer
    s.points[i] = q.cast<float>();
    s.range[i] = range;
  }
  return res;
}

}  // namespace trolleybot::hw::ros
