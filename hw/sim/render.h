#pragma once
/// Pictures of the simulator's ground truth: a top-down map of a world with
/// optional overlays (scan, trajectory, coverage, robot), and coverage curves.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "common/occupancy_grid.h"
#include "hw/sim/coverage.h"
#include "hw/sim/lidar.h"
#include "hw/sim/sim_options.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world.h"

namespace trolleybot::hw::sim {

/// A top-down picture in metres. Everything drawn with a name gets a key
/// entry (only what the picture shows is in the key); save() adds the key,
/// the title (wrapped to fit), a scale bar and, when in view, the world
/// origin's axes, in a band below the map.
class WorldRenderer {
 public:
  /// Scales the world to at most `max_pixels` on its longer side.
  explicit WorldRenderer(const World& world, int max_pixels = 1400);
  ~WorldRenderer();

  /// Shows only the `size` m square around `center` (e.g. a scan around the
  /// sensor), at the same pixel budget. Call before drawing.
  void zoomTo(const Vec2& center, double size);

  /// Floor, ceiling regions (tinted by height), walls, obstacles, pillars, dock, start.
  void drawWorld();
  void drawTrolleys(const std::vector<TrolleyState>& trolleys);
  void drawCoverage(const CoverageTracker& coverage);
  void drawTrajectory(const std::vector<Pose2>& poses);
  /// Scan points coloured by ground-truth class.
  void drawScan(const SimScan& scan);
  /// Map-frame points as dots and polygons as outlines, colour as (B, G, R);
  /// `label` names them in the key ("" = not in the key).
  void drawPoints(const std::vector<Vec2>& points, const std::array<uint8_t, 3>& bgr, int radius = 1,
                  const std::string& label = "");
  void drawOutline(const Polygon2& polygon, const std::array<uint8_t, 3>& bgr, int thickness = 1,
                   const std::string& label = "");
  void drawRobot(const Pose2& pose, const BaseOptions& base);
  /// A map's occupancy grid (free light, occupied dark, unknown left as it
  /// is); with `labels` (one per cell, 0 = none) free cells are tinted by
  /// label, and `corridor(label)` true draws that label in the corridor hue.
  void drawGrid(const OccupancyGrid2D& grid, const std::vector<int32_t>* labels = nullptr,
                const std::function<bool(int)>& corridor = {});
  void drawTitle(const std::string& text);
  /// A short text (an id) centred at a map point.
  void drawText(const Vec2& at, const std::string& text, const std::array<uint8_t, 3>& bgr);
  /// Writes a PNG; throws InputError when the file cannot be written.
  void save(const std::string& path) const;
  int width() const;
  int height() const;
  /// The key's entries so far, in order.
  std::vector<std::string> legendEntries() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A coverage-vs-time plot (one or more labelled curves) as PNG.
void writeCoveragePlot(const std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>>& curves,
                       const std::string& title, const std::string& path);

/// Writes one scan as an organized binary PCD (PCL) with fields x y z label
/// (label = PointClass), in the sensor frame; NaN where no return.
void writeScanPcd(const SimScan& scan, const std::string& path);

}  // namespace trolleybot::hw::sim
