#include "hw/sim/trolley_model.h"

namespace trolleybot::hw::sim {

namespace {
constexpr double kHalfL = TrolleyModel::kLength / 2;
constexpr double kHalfW = TrolleyModel::kWidth / 2;
constexpr double kSlat = 0.02;                               // slat and rail cross-section [m]
constexpr double kBasketLow = 0.40;                          // basket bottom rail [m]
constexpr double kBasketTop = TrolleyModel::kHeight - 0.05;  // basket top rail [m]
}  // namespace

std::vector<Prism> TrolleyModel::parts(const Pose2& pose, int index) {
  std::vector<Prism> local;
  const auto T = PointClass::kTrolley;
  // Deck and handle bar.
  local.push_back(Prism::box({0.0, 0.0}, {kLength - 0.04, kWidth - 0.04}, 0.0, 0.10, 0.15, T));
  // The handle bar stands kHandleBehind behind the frame at the top, above the
  // base's bumper, so a robot can bring its gripper to it without touching the frame.
  local.push_back(Prism::box({-kHalfL - TrolleyModel::kHandleBehind, 0.0}, {0.03, kWidth}, 0.0, kBasketTop,
                             TrolleyModel::kHeight, T));
  // Corner posts, floor (wheels) to the top rail.
  for (double sx : {-1.0, 1.0})
    for (double sy : {-1.0, 1.0})
      local.push_back(Prism::cylinder({sx * (kHalfL - 0.03), sy * (kHalfW - 0.03)}, 0.02, 0.0, kBasketTop, T));
  // Basket: bottom and top rails all around, vertical slats every 0.1 m on all
  // four sides (the rear one is the basket's gate, below the handle bar).
  for (double z0 : {kBasketLow, kBasketTop - kSlat}) {
    for (double sy : {-1.0, 1.0})
      local.push_back(Prism::box({0.0, sy * (kHalfW - kSlat / 2)}, {kLength, kSlat}, 0.0, z0, z0 + kSlat, T));
    for (double sx : {-1.0, 1.0})
      local.push_back(Prism::box({sx * (kHalfL - kSlat / 2), 0.0}, {kSlat, kWidth}, 0.0, z0, z0 + kSlat, T));
  }
  for (double x = -kHalfL + 0.1; x < kHalfL - 0.05; x += 0.1)
    for (double sy : {-1.0, 1.0})
      local.push_back(Prism::box({x, sy * (kHalfW - kSlat / 2)}, {kSlat, kSlat}, 0.0, kBasketLow, kBasketTop, T));
  for (double y = -kHalfW + 0.1; y < kHalfW - 0.05; y += 0.1)
    for (double sx : {-1.0, 1.0})
      local.push_back(Prism::box({sx * (kHalfL - kSlat / 2), y}, {kSlat, kSlat}, 0.0, kBasketLow, kBasketTop, T));

  std::vector<Prism> out;
  out.reserve(local.size());
  for (Prism p : local) {
    p.center = pose.transform(p.center);
    p.yaw = wrapAngle(p.yaw + pose.yaw);
    p.trolley = index;
    out.push_back(p);
  }
  return out;
}

Polygon2 TrolleyModel::footprint(const Pose2& pose) {
  return transformPolygon(pose, rectanglePolygon({-kHalfL, -kHalfW}, {kHalfL, kHalfW}));
}

Pose2 TrolleyModel::handlePose(const Pose2& pose) {
  const Vec2 p = pose.transform({-kHalfL - kHandleBehind, 0.0});
  return {p.x(), p.y(), pose.yaw};
}

}  // namespace trolleybot::hw::sim
