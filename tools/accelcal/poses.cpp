#include "poses.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "accelcal/static_detector.hpp"

namespace accelcal::tool {
namespace {

constexpr double kMadToSigma = 1.4826;  // σ of a Gaussian = 1.4826·MAD

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  double m = v[mid];
  if (v.size() % 2 == 0) {
    m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
  }
  return m;
}

const std::vector<double>* axis_column(const io::Recording& rec, int k) {
  if (k == 0) return &rec.ax;
  if (rec.axes() == 2) return k == 1 ? &rec.az : nullptr;
  return k == 1 ? &rec.ay : (k == 2 ? &rec.az : nullptr);
}

// Which of our three slots an axis of the recording goes to: x, y, z.
int slot(const io::Recording& rec, int k) {
  return rec.axes() == 2 && k == 1 ? 2 : k;
}

// Estimates one pose from rows [first, last]: drops the leading settling
// swing (windows whose median still departs from the tail's level by more
// than the noise allows) and the glitches (beyond 5σ of the median).
bool estimate(const io::Recording& rec, std::size_t first, std::size_t last, PoseEstimate& p) {
  const std::size_t n = last - first + 1;
  if (n < 8) return false;
  const int axes = rec.axes();
  const std::size_t tail_begin = first + n / 2;
  std::size_t settled = first;
  for (int k = 0; k < axes; ++k) {
    const std::vector<double>& col = *axis_column(rec, k);
    std::vector<double> tail(col.begin() + static_cast<std::ptrdiff_t>(tail_begin),
                             col.begin() + static_cast<std::ptrdiff_t>(last + 1));
    const double level = median(tail);
    for (double& v : tail) v = std::abs(v - level);
    const double sigma = std::max(kMadToSigma * median(tail), 1e-12);
    const std::size_t w = 9;
    // The median of w samples has σ ≈ 1.25σ/√w; allow 4 of those.
    const double limit = 4.0 * 1.25 * sigma / std::sqrt(static_cast<double>(w));
    std::vector<double> win(w);
    for (std::size_t i = first; i + w <= tail_begin; ++i) {
      std::copy(col.begin() + static_cast<std::ptrdiff_t>(i),
                col.begin() + static_cast<std::ptrdiff_t>(i + w), win.begin());
      if (std::abs(median(win) - level) > limit) settled = std::max(settled, i + w);
    }
  }
  p.first = settled;
  p.last = last;
  p.settling = settled - first;
  p.t_begin = rec.t[settled];
  p.t_end = rec.t[last];

  std::vector<bool> keep(last - settled + 1, true);
  for (int k = 0; k < axes; ++k) {
    const std::vector<double>& col = *axis_column(rec, k);
    std::vector<double> v(col.begin() + static_cast<std::ptrdiff_t>(settled),
                          col.begin() + static_cast<std::ptrdiff_t>(last + 1));
    const double med = median(v);
    for (double& x : v) x = std::abs(x - med);
    const double sigma = std::max(kMadToSigma * median(v), 1e-12);
    for (std::size_t i = settled; i <= last; ++i)
      if (std::abs(col[i] - med) > 5.0 * sigma) keep[i - settled] = false;
  }
  std::size_t used = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  for (std::size_t i = settled; i <= last; ++i) {
    if (!keep[i - settled]) continue;
    ++used;
    for (int k = 0; k < axes; ++k) sum[slot(rec, k)] += (*axis_column(rec, k))[i];
  }
  if (used < 4) return false;
  p.mean = sum / static_cast<double>(used);
  for (std::size_t i = settled; i <= last; ++i) {
    if (!keep[i - settled]) continue;
    for (int k = 0; k < axes; ++k)
      sum2[slot(rec, k)] += std::pow((*axis_column(rec, k))[i] - p.mean[slot(rec, k)], 2);
  }
  p.noise = (sum2 / static_cast<double>(used - 1)).cwiseSqrt();
  p.samples = used;
  p.rejected = (last - settled + 1) - used;
  return true;
}

// The fixture's value over the pose's rows; false if it changes inside it.
bool known_value(const io::Recording& rec, const PoseEstimate& p, Eigen::Vector3d& out) {
  std::vector<const std::vector<double>*> cols;
  if (rec.axes() == 1 && rec.has(io::Column::kAngleDeg)) cols = {&rec.angle_deg};
  if (rec.axes() == 2 && rec.has(io::Column::kPhiDeg)) cols = {&rec.phi_deg};
  if (rec.axes() == 3 && rec.has(io::Column::kRefX)) cols = {&rec.ref_x, &rec.ref_y, &rec.ref_z};
  if (cols.empty()) return false;
  for (std::size_t k = 0; k < cols.size(); ++k) {
    const auto& c = *cols[k];
    const auto [lo, hi] = std::minmax_element(c.begin() + static_cast<std::ptrdiff_t>(p.first),
                                              c.begin() + static_cast<std::ptrdiff_t>(p.last + 1));
    if (*hi - *lo > 1e-9 * (1.0 + std::abs(*lo))) return false;
    out[static_cast<Eigen::Index>(k)] = *lo;
  }
  return true;
}

template <int kAxes>
std::vector<std::pair<std::size_t, std::size_t>> detect(const io::Recording& rec) {
  using Detector = StaticDetector<double, kAxes>;
  Detector detector;
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  std::size_t row = 0;
  auto take = [&](const typename Detector::Segment& s) {
    // Back from times to rows: the segment's first and last sample.
    const auto b = std::lower_bound(rec.t.begin(), rec.t.begin() + static_cast<std::ptrdiff_t>(row),
                                    s.t_begin);
    const auto e = std::upper_bound(b, rec.t.begin() + static_cast<std::ptrdiff_t>(row), s.t_end);
    if (e > b)
      ranges.emplace_back(static_cast<std::size_t>(b - rec.t.begin()),
                          static_cast<std::size_t>(e - rec.t.begin()) - 1);
  };
  for (; row < rec.size(); ++row) {
    typename Detector::Vector x;
    for (int k = 0; k < kAxes; ++k) x[k] = (*axis_column(rec, k))[row];
    const Result<bool> ended = detector.push(rec.t[row], x);
    if (ended.ok() && *ended) {
      ++row;
      take(detector.segment());
      --row;
    }
  }
  if (detector.flush()) take(detector.segment());
  return ranges;
}

}  // namespace

std::vector<PoseEstimate> find_poses(const io::Recording& rec, std::vector<std::string>& warnings) {
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  std::vector<int> labels;
  if (rec.has(io::Column::kPose)) {
    // Contiguous runs of one label; a label met again later joins nothing
    // (a fixture that revisits a pose gives two poses, which is right).
    for (std::size_t i = 0; i < rec.size();) {
      std::size_t j = i;
      while (j + 1 < rec.size() && rec.pose[j + 1] == rec.pose[i]) ++j;
      if (rec.pose[i] >= 0) {
        ranges.emplace_back(i, j);
        labels.push_back(rec.pose[i]);
      }
      i = j + 1;
    }
  } else {
    ranges = rec.axes() == 1 ? detect<1>(rec) : rec.axes() == 2 ? detect<2>(rec) : detect<3>(rec);
    for (std::size_t i = 0; i < ranges.size(); ++i) labels.push_back(static_cast<int>(i));
  }

  std::vector<PoseEstimate> poses;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    PoseEstimate p;
    p.label = labels[i];
    if (!estimate(rec, ranges[i].first, ranges[i].second, p)) {
      warnings.push_back("pose " + std::to_string(p.label) +
                         " at t = " + std::to_string(rec.t[ranges[i].first]) +
                         " s has too few still samples; skipped");
      continue;
    }
    Eigen::Vector3d known;
    const bool fixture = rec.has(io::Column::kAngleDeg) || rec.has(io::Column::kPhiDeg) ||
                         rec.has(io::Column::kRefX);
    if (fixture) {
      if (!known_value(rec, p, known)) {
        warnings.push_back("pose " + std::to_string(p.label) +
                           " at t = " + std::to_string(p.t_begin) +
                           " s: the fixture's known value changes inside the pose; skipped");
        continue;
      }
      p.has_known = true;
      p.known = known;
    }
    poses.push_back(p);
  }
  return poses;
}

}  // namespace accelcal::tool
