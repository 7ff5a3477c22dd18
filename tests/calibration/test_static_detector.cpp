// SPDX-License-Identifier: MIT
// The streaming static detector on synthetic still/moving sequences.
#include <gtest/gtest.h>
#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include "accelcal/static_detector.hpp"

namespace accelcal {
namespace {

constexpr double kRate = 100.0;
constexpr double kNoise = 0.002;  // 2 mg white noise
constexpr int kWindow = 25;       // 0.25 s at 100 Hz
constexpr double kPi = 3.14159265358979323846;

struct Pose {
  double begin, end;
  Eigen::Vector3d g;
};

// Poses joined by hand motion: a smooth move to the next orientation with a
// tremor and jerks on top. Every sample carries white noise.
struct Recording {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> x;
  std::vector<Pose> poses;
};

Eigen::Vector3d unit(double theta, double phi) {
  return Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                         std::cos(theta));
}

Recording make_recording(const std::vector<double>& still, const std::vector<double>& moving,
                         unsigned seed, double glitch_rate = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, kNoise);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Recording r;
  double t0 = 0.0;
  std::vector<Eigen::Vector3d> g;
  for (std::size_t i = 0; i < still.size(); ++i) {
    g.push_back(unit(kPi * u(rng), 2 * kPi * u(rng)));
    r.poses.push_back({t0, t0 + still[i], g.back()});
    t0 += still[i] + (i < moving.size() ? moving[i] : 0.0);
  }
  const double total = t0;
  const auto n = static_cast<std::size_t>(std::floor(total * kRate));
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / kRate;
    Eigen::Vector3d v = g.back();
    for (std::size_t i = 0; i < r.poses.size(); ++i) {
      const Pose& p = r.poses[i];
      if (t < p.begin) break;
      if (t < p.end) {
        v = p.g;
        break;
      }
      if (i + 1 < r.poses.size() && t < r.poses[i + 1].begin) {
        const double T = r.poses[i + 1].begin - p.end;
        const double s = (t - p.end) / T;
        const double w = s * s * (3 - 2 * s);
        const double bump = std::sin(kPi * s);
        v = (1 - w) * p.g + w * r.poses[i + 1].g;
        // Tremor (8 Hz) and a slow wobble, both vanishing at the ends.
        v += bump * Eigen::Vector3d(0.05 * std::sin(2 * kPi * 8 * t),
                                    0.2 * std::sin(2 * kPi * 1.3 * t + 1.0),
                                    0.1 * std::cos(2 * kPi * 3.1 * t));
        break;
      }
    }
    Eigen::Vector3d x = v + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (glitch_rate > 0.0 && u(rng) < glitch_rate) x[static_cast<int>(u(rng) * 3)] += 0.5;
    r.t.push_back(t);
    r.x.push_back(x);
  }
  return r;
}

template <typename Scalar>
std::vector<StaticSegment<Scalar, 3>> run(const Recording& r,
                                          StaticDetector<Scalar, 3, kWindow>& d) {
  std::vector<StaticSegment<Scalar, 3>> out;
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    const Result<bool> got = d.push(static_cast<Scalar>(r.t[k]), r.x[k].cast<Scalar>());
    EXPECT_TRUE(got.ok());
    if (got.ok() && *got) out.push_back(d.segment());
  }
  if (d.flush()) out.push_back(d.segment());
  return out;
}

template <typename Scalar>
void check_found(const Recording& r, const std::vector<StaticSegment<Scalar, 3>>& segs) {
  const double tol = kWindow / kRate;
  ASSERT_EQ(segs.size(), r.poses.size());
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Pose& p = r.poses[i];
    const auto& s = segs[i];
    SCOPED_TRACE(::testing::Message() << "pose " << i << " [" << p.begin << ", " << p.end << ")");
    EXPECT_NEAR(static_cast<double>(s.t_begin), p.begin, tol);
    EXPECT_NEAR(static_cast<double>(s.t_end), p.end, tol);
    // No motion inside a pose: it lies within the true still interval (one
    // window of slack for the gradual start of a move).
    EXPECT_GE(static_cast<double>(s.t_begin), p.begin - 0.15);
    EXPECT_LE(static_cast<double>(s.t_end), p.end + 0.15);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(static_cast<double>(s.mean[a]), p.g[a],
                  4.0 * kNoise / std::sqrt(s.samples) + 2e-4);
      EXPECT_NEAR(static_cast<double>(s.noise[a]), kNoise, 0.3 * kNoise);
    }
    EXPECT_GT(s.samples, 0.8 * (p.end - p.begin) * kRate);
  }
}

TEST(StaticDetector, FindsEveryPoseWithoutInitialRest) {
  // The first pose starts at t = 0 and lasts only 2 s.
  const Recording r =
      make_recording({2.0, 3.0, 1.5, 4.0, 2.5, 1.0, 3.0}, {1.5, 2.0, 1.0, 2.5, 1.2, 1.8}, 11);
  StaticDetector<double, 3, kWindow> d;
  const auto segs = run(r, d);
  check_found(r, segs);
  ASSERT_FALSE(segs.empty());
  EXPECT_NEAR(segs.front().t_begin, 0.0, 1e-12);
}

TEST(StaticDetector, FloatOnAMicrocontrollerBudget) {
  const Recording r = make_recording({2.0, 2.5, 3.0, 1.5}, {1.0, 2.0, 1.5}, 12);
  StaticDetector<float, 3, kWindow> d;
  // Fixed size, no heap: a window of samples and times plus a few vectors.
  static_assert(sizeof(d) < 1024, "detector state too big for a small MCU");
  check_found(r, run(r, d));
}

// Raw counts of a quiet part (100 counts per g around 32768: the 2 mg noise
// is 0.2 LSB), told its step: readings on one code or toggling between two
// are still, every pose is found whole, and a mean's σ is at least the
// rounding's 1/√12 LSB.
template <typename Scalar>
void quantised_counts_are_still() {
  const Recording g = make_recording({3.0, 2.5, 4.0, 2.0, 3.5}, {1.5, 2.0, 1.0, 1.8}, 21);
  Recording r = g;
  for (auto& x : r.x) x = (32768.0 + 100.0 * x.array()).round().matrix();
  StaticDetector<Scalar, 3, kWindow> d;
  StaticDetectorConfig<Scalar> c;
  c.resolution = Scalar(1);
  ASSERT_TRUE(d.configure(c).ok());
  const auto segs = run(r, d);
  ASSERT_EQ(segs.size(), r.poses.size());
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Pose& p = r.poses[i];
    SCOPED_TRACE(::testing::Message() << "pose " << i);
    EXPECT_GT(segs[i].samples, 0.8 * (p.end - p.begin) * kRate);
    // A move's first 0.2 s change the reading by only 1-3 steps: one window.
    EXPECT_GE(static_cast<double>(segs[i].t_begin), p.begin - 0.25);
    EXPECT_LE(static_cast<double>(segs[i].t_end), p.end + 0.25);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(static_cast<double>(segs[i].mean[a]), 32768.0 + 100.0 * p.g[a], 1.0);
      EXPECT_GE(static_cast<double>(segs[i].mean_sigma[a]), 0.99 / std::sqrt(12.0));
    }
  }
}

TEST(StaticDetector, QuantisedCountsAreStill) {
  quantised_counts_are_still<double>();
  quantised_counts_are_still<float>();
}

// Exactly constant readings in each pose (a table of values, no step known):
// every pose is found.
TEST(StaticDetector, ConstantReadingsAreStill) {
  Recording r = make_recording({3.0, 2.5, 4.0, 2.0}, {1.5, 2.0, 1.0}, 22);
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    for (const Pose& p : r.poses) {
      if (r.t[k] >= p.begin && r.t[k] < p.end) r.x[k] = p.g;
    }
  }
  StaticDetector<double, 3, kWindow> d;
  const auto segs = run(r, d);
  ASSERT_EQ(segs.size(), r.poses.size());
  for (std::size_t i = 0; i < segs.size(); ++i) {
    EXPECT_GT(segs[i].samples, 0.9 * (r.poses[i].end - r.poses[i].begin) * kRate);
    EXPECT_EQ(segs[i].noise, Eigen::Vector3d::Zero());
  }
}

TEST(StaticDetector, ManySeedsNoMissNoSplit) {
  for (unsigned seed = 100; seed < 120; ++seed) {
    SCOPED_TRACE(seed);
    const Recording r = make_recording({2.0, 1.2, 2.7, 0.9, 3.5}, {1.1, 0.8, 2.0, 1.4}, seed);
    StaticDetector<double, 3, kWindow> d;
    check_found(r, run(r, d));
  }
}

// Readings clipped at ±0.8 g (a chip's full scale), and the detector told
// so: an axis pinned through a pose, or clipped in part, has a spread far
// below its noise, which must not drag its noise floor down so far that the
// next, noisy poses look like motion.
TEST(StaticDetector, APinnedAxisDoesNotHideLaterPoses) {
  // A pinned axis' floor is first learned from the window its pose ends in,
  // motion. A floor too high comes down by halving its log ratio to the
  // noise once per disjoint window (a pose starting over each time) until it
  // is within 10× of it: from at most 0.8² g² (readings within ±0.8 g) over
  // kNoise², ceil(log2(log10(0.64 / kNoise²))) = 3 windows, plus the window
  // the motion ends in. (x86-64 stays within 2; aarch64's last bits took 2.3.)
  const double jumps = std::ceil(std::log2(std::log10(0.64 / (kNoise * kNoise))));
  const double begin_tol = (jumps + 1.0) * kWindow / kRate;
  int pinned_poses = 0;
  for (unsigned seed = 100; seed < 120; ++seed) {
    SCOPED_TRACE(seed);
    Recording r = make_recording({2.0, 1.2, 2.7, 0.9, 3.5}, {1.1, 0.8, 2.0, 1.4}, seed);
    for (Eigen::Vector3d& x : r.x) x = x.cwiseMax(-0.8).cwiseMin(0.8);
    StaticDetector<double, 3, kWindow> d;
    StaticDetectorConfig<double> c;
    c.clip_low = -0.8;
    c.clip_high = 0.8;
    ASSERT_TRUE(d.configure(c).ok());
    const auto segs = run(r, d);
    ASSERT_EQ(segs.size(), r.poses.size());
    for (std::size_t i = 0; i < segs.size(); ++i) {
      EXPECT_NEAR(segs[i].t_begin, r.poses[i].begin, begin_tol);
      EXPECT_NEAR(segs[i].t_end, r.poses[i].end, kWindow / kRate);
      if (r.poses[i].g.cwiseAbs().maxCoeff() > 0.81) ++pinned_poses;
    }
  }
  EXPECT_GE(pinned_poses, 20);  // of 100
}

TEST(StaticDetector, GlitchesDoNotSplitPoses) {
  const Recording r =
      make_recording({3.0, 4.0, 2.5, 3.5}, {1.5, 1.5, 2.0}, 21, /*glitch_rate=*/0.003);
  StaticDetector<double, 3, kWindow> d;
  const auto segs = run(r, d);
  ASSERT_EQ(segs.size(), r.poses.size());
  for (std::size_t i = 0; i < segs.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(segs[i].mean[a], r.poses[i].g[a], 5.0 * kNoise / std::sqrt(segs[i].samples));
    }
  }
}

TEST(StaticDetector, ContinuousMotionIsNoPose) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, kNoise);
  StaticDetector<double, 3, kWindow> d;
  // Still for 1 s (to learn the floor), then 12 s of hand motion, still again.
  int segments = 0;
  double motion_segment_time = 0.0;
  for (int k = 0; k < 1500; ++k) {
    const double t = k / kRate;
    Eigen::Vector3d x(0.0, 0.0, 1.0);
    if (t >= 1.0 && t < 13.0) {
      const double s = t - 1.0;
      x += Eigen::Vector3d(0.15 * std::sin(2 * kPi * 0.4 * s) + 0.02 * std::sin(2 * kPi * 6 * s),
                           0.1 * std::sin(2 * kPi * 0.7 * s + 2.0),
                           -0.05 * (1 - std::cos(2 * kPi * 0.3 * s)));
    }
    x += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const Result<bool> got = d.push(t, x);
    ASSERT_TRUE(got.ok());
    if (*got) {
      ++segments;
      if (d.segment().t_end > 1.1 && d.segment().t_begin < 12.9) {
        motion_segment_time += d.segment().t_end - d.segment().t_begin;
      }
    }
  }
  if (d.flush()) ++segments;
  EXPECT_EQ(segments, 2);
  EXPECT_EQ(motion_segment_time, 0.0);
}

TEST(StaticDetector, OneAxisAndShortPosesDropped) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> noise(0.0, kNoise);
  StaticDetector<double, 1, 16> d;
  StaticDetectorConfig<double> c;
  c.min_still_duration = 1.0;
  ASSERT_TRUE(d.configure(c).ok());
  // 3 s still, 0.5 s shake, 0.6 s still (too short), 0.5 s shake, 2 s still.
  std::vector<StaticSegment<double, 1>> segs;
  for (int k = 0; k < 660; ++k) {
    const double t = k / kRate;
    const bool shake = (t >= 3.0 && t < 3.5) || (t >= 4.1 && t < 4.6);
    Eigen::Matrix<double, 1, 1> x;
    x[0] = (t < 3.5   ? 0.5
            : t < 4.6 ? -0.2
                      : 0.9) +
           (shake ? 0.3 * std::sin(2 * kPi * 5 * t) : 0.0) + noise(rng);
    const Result<bool> got = d.push(t, x);
    ASSERT_TRUE(got.ok());
    if (*got) segs.push_back(d.segment());
  }
  if (d.flush()) segs.push_back(d.segment());
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_NEAR(segs[0].mean[0], 0.5, 1e-3);
  EXPECT_NEAR(segs[1].mean[0], 0.9, 1e-3);
}

TEST(StaticDetector, RefusesBadInputAndBadConfig) {
  StaticDetector<float, 2> d;
  Eigen::Vector2f x(0.0f, 1.0f);
  ASSERT_TRUE(d.push(1.0f, x).ok());
  EXPECT_EQ(d.push(0.5f, x).status().code(), StatusCode::kInvalidArgument);
  x[1] = std::nanf("");
  EXPECT_EQ(d.push(2.0f, x).status().code(), StatusCode::kInvalidArgument);
  StaticDetectorConfig<float> c;
  c.leave_ratio = 2.0f;
  c.enter_ratio = 3.0f;
  EXPECT_EQ(d.configure(c).code(), StatusCode::kInvalidArgument);
  c = StaticDetectorConfig<float>();
  c.floor_quantile = 1.0f;
  EXPECT_EQ(d.configure(c).code(), StatusCode::kInvalidArgument);
  c = StaticDetectorConfig<float>();
  c.clip_low = 2.0f;
  c.clip_high = 2.0f;
  EXPECT_EQ(d.configure(c).code(), StatusCode::kInvalidArgument);
  c.clip_high = std::nanf("");
  EXPECT_EQ(d.configure(c).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(d.configure(StaticDetectorConfig<float>()).ok());
}

}  // namespace
}  // namespace accelcal
