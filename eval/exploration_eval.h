#pragma once
/// Scoring an exploration against the ground truth (the exploration
/// benchmark, docs/exploration.md): room revisits along the robot's way,
/// the time a coverage curve reaches a level, the summary statistics of a
/// set of runs (mean, sd, a paired difference's 95 % confidence interval),
/// and the coverage-vs-time plot with a ±1 sd band per strategy (the
/// paper's Fig. 7).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "hw/sim/coverage.h"
#include "hw/sim/world.h"

namespace trolleybot::eval {

/// Entries into a ground-truth room (kind kRoom: corridors do not count)
/// that the robot had left while it still had unseen floor — the paper's
/// explanation of FAEL's slowness (Sec. V-B: "revisiting half-explored
/// rooms"). Fed the robot's position at a steady rate (the run's 1 Hz
/// coverage samples); a room counts as entered after `dwell` samples inside
/// it, so a robot turning in a doorway does not enter and leave each time.
class RoomVisitCounter {
 public:
  /// `unfinished`: a room left with less than this fraction of its
  /// reachable floor seen still had unseen floor.
  RoomVisitCounter(const hw::sim::World& world, const hw::sim::CoverageTracker& coverage, double unfinished = 0.95,
                   int dwell = 2);
  void observe(const Vec2& robot);
  int entries() const { return entries_; }
  int revisits() const { return revisits_; }
  /// Rooms with reachable floor (the ones counted).
  int rooms() const { return static_cast<int>(cells_.size()); }
  /// The counts and where the robot is (a resumed mission's journal).
  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  int roomAt(const Vec2& p) const;
  double seenFraction(int room) const;

  const hw::sim::CoverageTracker& coverage_;
  double unfinished_;
  int dwell_;
  std::vector<Polygon2> polygons_;
  std::vector<std::vector<int>> cells_;  ///< per room: its reachable cells on the coverage grid
  std::vector<bool> left_unfinished_;
  int current_ = -1;    ///< the room the robot is in (entered), -1 none
  int candidate_ = -1;  ///< the room it is in now, not yet for `dwell` samples
  int candidate_samples_ = 0;
  int entries_ = 0, revisits_ = 0;
};

/// The first time [s] at which `curve` (time, fraction) reaches `level`;
/// negative when it never does.
double timeToReach(const std::vector<std::pair<double, double>>& curve, double level);

/// `curve` resampled at 0, 1, 2, ... `until` s: the last value at or
/// before each second (the first value before the curve starts).
std::vector<double> perSecond(const std::vector<std::pair<double, double>>& curve, int until);

struct MeanSd {
  double mean = 0.0, sd = 0.0;
  int n = 0;
};
MeanSd meanSd(const std::vector<double>& x);

/// The mean of paired differences a[i] − b[i] and its two-sided 95 %
/// confidence interval (Student's t with n − 1 degrees of freedom); n < 2:
/// the interval is the mean itself.
struct PairedDifference {
  double mean = 0.0, low = 0.0, high = 0.0;
  int n = 0;
};
PairedDifference pairedDifference(const std::vector<double>& a, const std::vector<double>& b);

/// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom.
double studentT95(int dof);

/// One strategy's curves on one world: mean and sd of coverage per second.
struct CoverageBand {
  std::string name;
  std::vector<double> mean, sd;
};
/// The coverage-vs-time plot (Fig. 7): per strategy its mean curve and a
/// ±1 sd band, the time axis with round ticks, a legend. Throws InputError
/// when the file cannot be written.
void writeCoverageBands(const std::vector<CoverageBand>& bands, const std::string& title, const std::string& path);

/// One named series of (x, y) points for writeLinePlot.
struct LineSeries {
  std::string name;
  std::vector<std::pair<double, double>> points;
};
/// A line plot of `series` against round ticks on both axes (y from 0), a
/// legend, the axes' labels: what a soak's memory over time is drawn with.
/// Throws InputError when the file cannot be written.
void writeLinePlot(const std::vector<LineSeries>& series, const std::string& title, const std::string& x_label,
                   const std::string& y_label, const std::string& path);

/// A round tick step (1, 2 or 5 times a power of ten) giving about `ticks` ticks over `span`.
double roundTickStep(double span, int ticks = 6);

}  // namespace trolleybot::eval
