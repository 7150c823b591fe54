#include "eval/exploration_eval.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/errors.h"

namespace trolleybot::eval {

RoomVisitCounter::RoomVisitCounter(const hw::sim::World& world, const hw::sim::CoverageTracker& coverage,
                                   double unfinished, int dwell)
    : coverage_(coverage), unfinished_(unfinished), dwell_(std::max(1, dwell)) {
  const hw::sim::FloorGrid& g = coverage.grid();
  const std::vector<uint8_t>& reachable = coverage.reachable();
  for (const hw::sim::GroundTruthRoom& r : world.rooms) {
    if (r.kind != hw::sim::GroundTruthRoom::Kind::kRoom || r.polygon.size() < 3) continue;
    // The room's reachable cells, from its bounding box.
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (const Vec2& v : r.polygon) {
      x0 = std::min(x0, v.x());
      y0 = std::min(y0, v.y());
      x1 = std::max(x1, v.x());
      y1 = std::max(y1, v.y());
    }
    std::vector<int> cells;
    const double res = g.resolution();
    for (double y = y0 + 0.5 * res; y < y1; y += res)
      for (double x = x0 + 0.5 * res; x < x1; x += res) {
        const int i = g.cellIndex({x, y});
        if (i >= 0 && reachable[static_cast<size_t>(i)] && pointInPolygon(r.polygon, {x, y})) cells.push_back(i);
      }
    if (cells.empty()) continue;
    polygons_.push_back(r.polygon);
    cells_.push_back(std::move(cells));
  }
  left_unfinished_.assign(cells_.size(), false);
}

void RoomVisitCounter::save(ArchiveWriter& w) const {
  w.section("room visits");
  std::vector<uint8_t> left(left_unfinished_.begin(), left_unfinished_.end());
  w.pods(left);
  for (int v : {current_, candidate_, candidate_samples_, entries_, revisits_}) w.i32(v);
}

void RoomVisitCounter::load(ArchiveReader& r) {
  r.section("room visits");
  const std::vector<uint8_t> left = r.pods<uint8_t>("rooms left unfinished");
  if (left.size() != left_unfinished_.size()) r.fail("saved for another number of rooms");
  left_unfinished_.assign(left.begin(), left.end());
  const int rooms = static_cast<int>(left.size());
  current_ = static_cast<int>(r.i32("current room"));
  candidate_ = static_cast<int>(r.i32("candidate room"));
  if (current_ < -1 || current_ >= rooms || candidate_ < -1 || candidate_ >= rooms) r.fail("no such room");
  candidate_samples_ = r.i32("candidate samples");
  entries_ = r.i32("room entries");
  revisits_ = r.i32("room revisits");
}

int RoomVisitCounter::roomAt(const Vec2& p) const {
  for (size_t i = 0; i < polygons_.size(); ++i)
    if (pointInPolygon(polygons_[i], p)) return static_cast<int>(i);
  return -1;
}

double RoomVisitCounter::seenFraction(int room) const {
  const std::vector<int>& cells = cells_[static_cast<size_t>(room)];
  const std::vector<uint8_t>& seen = coverage_.seen();
  size_t n = 0;
  for (int c : cells) n += seen[static_cast<size_t>(c)] ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(cells.size());
}

void RoomVisitCounter::observe(const Vec2& robot) {
  const int here = roomAt(robot);
  if (here != candidate_) {
    candidate_ = here;
    candidate_samples_ = 0;
  }
  if (++candidate_samples_ < dwell_ || here == current_) return;
  // The robot has been in `here` (or outside every room) for `dwell` samples: it left current_.
  if (current_ >= 0) left_unfinished_[static_cast<size_t>(current_)] = seenFraction(current_) < unfinished_;
  current_ = here;
  if (here < 0) return;
  ++entries_;
  if (left_unfinished_[static_cast<size_t>(here)]) ++revisits_;
  left_unfinished_[static_cast<size_t>(here)] = false;
}

double timeToReach(const std::vector<std::pair<double, double>>& curve, double level) {
  for (const auto& [t, f] : curve)
    if (f >= level) return t;
  return -1.0;
}

std::vector<double> perSecond(const std::vector<std::pair<double, double>>& curve, int until) {
  std::vector<double> out;
  size_t k = 0;
  double value = curve.empty() ? 0.0 : curve.front().second;
  for (int s = 0; s <= until; ++s) {
    while (k < curve.size() && curve[k].first <= s + 1e-9) value = curve[k++].second;
    out.push_back(value);
  }
  return out;
}

MeanSd meanSd(const std::vector<double>& x) {
  MeanSd r;
  r.n = static_cast<int>(x.size());
  if (x.empty()) return r;
  for (double v : x) r.mean += v;
  r.mean /= x.size();
  if (x.size() > 1) {
    double ss = 0.0;
    for (double v : x) ss += (v - r.mean) * (v - r.mean);
    r.sd = std::sqrt(ss / (x.size() - 1));
  }
  return r;
}

double studentT95(int dof) {
  // Two-sided 95 % (the 0.975 quantile), from the standard table.
  static const double kTable[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                  2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                  2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return 0.0;
  if (dof <= 30) return kTable[dof - 1];
  if (dof <= 60) return 2.042 + (2.000 - 2.042) * (dof - 30) / 30.0;
  if (dof <= 120) return 2.000 + (1.980 - 2.000) * (dof - 60) / 60.0;
  return 1.960;
}

PairedDifference pairedDifference(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) d.push_back(a[i] - b[i]);
  const MeanSd m = meanSd(d);
  PairedDifference r;
  r.n = m.n;
  r.mean = r.low = r.high = m.mean;
  if (m.n >= 2) {
    const double half = studentT95(m.n - 1) * m.sd / std::sqrt(static_cast<double>(m.n));
    r.low = m.mean - half;
    r.high = m.mean + half;
  }
  return r;
}

double roundTickStep(double span, int ticks) {
  if (!(span > 0.0)) return 1.0;
  const double raw = span / std::max(1, ticks);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

void writeCoverageBands(const std::vector<CoverageBand>& bands, const std::string& title, const std::string& path) {
  const int W = 900, H = 560, L = 70, R = 150, T = 45, B = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  size_t longest = 2;
  for (const CoverageBand& b : bands) longest = std::max(longest, b.mean.size());
  const double step = roundTickStep(static_cast<double>(longest - 1));
  const double tmax = std::ceil((longest - 1) / step) * step;
  auto px = [&](double t, double f) {
    return cv::Point(L + static_cast<int>(std::lround((W - L - R) * t / tmax)),
                     H - B - static_cast<int>(std::lround((H - T - B) * std::clamp(f, 0.0, 1.0))));
  };
  for (int k = 0; k <= 10; ++k) {
    const double f = k / 10.0;
    cv::line(img, px(0, f), px(tmax, f), {230, 230, 230}, 1);
    cv::putText(img, std::to_string(k * 10) + "%", px(0, f) + cv::Point(-45, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                {0, 0, 0}, 1, cv::LINE_AA);
  }
  for (double t = 0.0; t <= tmax + 1e-9; t += step) {
    cv::line(img, px(t, 0), px(t, 1), {235, 235, 235}, 1);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", t);
    cv::putText(img, buf, px(t, 0) + cv::Point(-12, 20), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::rectangle(img, px(0, 1), px(tmax, 0), {0, 0, 0}, 1);
  cv::putText(img, "time [s]", {L + (W - L - R) / 2 - 30, H - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1,
              cv::LINE_AA);
  cv::putText(img, "coverage", {5, T - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, title, {L, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  // BGR: tsppc red first, then blue, green, orange, purple.
  const cv::Scalar palette[] = {{40, 40, 220}, {200, 90, 0}, {0, 150, 0}, {0, 140, 230}, {160, 0, 160}};
  for (size_t i = 0; i < bands.size(); ++i) {
    const CoverageBand& b = bands[i];
    const cv::Scalar col = palette[i % 5];
    if (b.mean.size() >= 2) {
      std::vector<cv::Point> poly;
      for (size_t s = 0; s < b.mean.size(); ++s) poly.push_back(px(s, b.mean[s] + (s < b.sd.size() ? b.sd[s] : 0)));
      for (size_t s = b.mean.size(); s-- > 0;) poly.push_back(px(s, b.mean[s] - (s < b.sd.size() ? b.sd[s] : 0)));
      cv::Mat layer = img.clone();
      cv::fillPoly(layer, std::vector<std::vector<cv::Point>>{poly}, col, cv::LINE_AA);
      cv::addWeighted(layer, 0.18, img, 0.82, 0.0, img);
    }
  }
  for (size_t i = 0; i < bands.size(); ++i) {
    const CoverageBand& b = bands[i];
    const cv::Scalar col = palette[i % 5];
    for (size_t s = 1; s < b.mean.size(); ++s)
      cv::line(img, px(s - 1, b.mean[s - 1]), px(s, b.mean[s]), col, 2, cv::LINE_AA);
    const cv::Point at(W - R + 12, T + 20 + 22 * static_cast<int>(i));
    cv::line(img, at + cv::Point(0, -4), at + cv::Point(22, -4), col, 3, cv::LINE_AA);
    cv::putText(img, b.name, at + cv::Point(28, 0), cv::FONT_HERSHEY_SIMPLEX, 0.45, col, 1, cv::LINE_AA);
  }
  cv::putText(img, "mean, band +-1 sd", {W - R + 12, T + 20 + 22 * static_cast<int>(bands.size()) + 10},
              cv::FONT_HERSHEY_SIMPLEX, 0.38, {90, 90, 90}, 1, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw InputError(path, "cannot write image");
}

void writeLinePlot(const std::vector<LineSeries>& series, const std::string& title, const std::string& x_label,
                   const std::string& y_label, const std::string& path) {
  const int W = 900, H = 520, L = 80, R = 190, T = 45, B = 60;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double xmax = 0.0, ymax = 0.0;
  for (const LineSeries& s : series)
    for (const auto& [x, y] : s.points) {
      if (std::isfinite(x)) xmax = std::max(xmax, x);
      if (std::isfinite(y)) ymax = std::max(ymax, y);
    }
  const double xstep = roundTickStep(xmax > 0 ? xmax : 1.0), ystep = roundTickStep(ymax > 0 ? ymax : 1.0, 5);
  const double xtop = std::max(xstep, std::ceil(xmax / xstep) * xstep),
               ytop = std::max(ystep, std::ceil(ymax / ystep) * ystep);
  auto px = [&](double x, double y) {
    return cv::Point(L + static_cast<int>(std::lround((W - L - R) * x / xtop)),
                     H - B - static_cast<int>(std::lround((H - T - B) * std::clamp(y / ytop, 0.0, 1.0))));
  };
  auto label = [](double v, double step) {
    char buf[32];
    std::snprintf(buf, sizeof buf, step < 1.0 ? "%.2g" : "%.0f", v);
    return std::string(buf);
  };
  for (double y = 0.0; y <= ytop + 1e-9; y += ystep) {
    cv::line(img, px(0, y), px(xtop, y), {230, 230, 230}, 1);
    cv::putText(img, label(y, ystep), px(0, y) + cv::Point(-55, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  for (double x = 0.0; x <= xtop + 1e-9; x += xstep) {
    cv::line(img, px(x, 0), px(x, ytop), {235, 235, 235}, 1);
    cv::putText(img, label(x, xstep), px(x, 0) + cv::Point(-12, 20), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, px(0, ytop), px(xtop, 0), {0, 0, 0}, 1);
  cv::putText(img, x_label, {L + (W - L - R) / 2 - 40, H - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1,
              cv::LINE_AA);
  cv::putText(img, title, {L, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, y_label, {5, T - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  const cv::Scalar palette[] = {{40, 40, 220}, {200, 90, 0}, {0, 150, 0}, {0, 140, 230}, {160, 0, 160}};
  for (size_t i = 0; i < series.size(); ++i) {
    const cv::Scalar col = palette[i % 5];
    const auto& pts = series[i].points;
    for (size_t k = 1; k < pts.size(); ++k)
      cv::line(img, px(pts[k - 1].first, pts[k - 1].second), px(pts[k].first, pts[k].second), col, 2, cv::LINE_AA);
    if (pts.size() == 1) cv::circle(img, px(pts[0].first, pts[0].second), 3, col, -1, cv::LINE_AA);
    const cv::Point at(W - R + 12, T + 20 + 22 * static_cast<int>(i));
    cv::line(img, at + cv::Point(0, -4), at + cv::Point(22, -4), col, 3, cv::LINE_AA);
    cv::putText(img, series[i].name, at + cv::Point(28, 0), cv::FONT_HERSHEY_SIMPLEX, 0.42, col, 1, cv::LINE_AA);
  }
  if (!cv::imwrite(path, img)) throw InputError(path, "cannot write image");
}

}  // namespace trolleybot::eval
