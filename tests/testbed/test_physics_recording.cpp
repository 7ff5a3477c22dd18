// SPDX-License-Identifier: MIT
// The testbed's recordings against the physics they claim: truth, masks, geometry, units.
#include "physics_recording.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace {

using testbed::Family;
using testbed::Recording;

Family named(const std::string& name) {
  const std::optional<Family> f = testbed::family(name);
  EXPECT_TRUE(f.has_value()) << name;
  return f.value_or(Family{});
}

Family noise_free(Family f) {
  f.noise_g = {0, 0};
  return f;
}

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Eigen::Index row(std::size_t i) {
  return static_cast<Eigen::Index>(i);
}

TEST(Testbed, ListsTheFamiliesInOrder) {
  const std::vector<std::string> want = {
      "axis1_head_swing",     "axis1_head_slow",      "axis2_table_swing",
      "axis2_table_two_mode", "axis3_fixture_swing",  "axis3_fixture_overdamped",
      "axis3_hand",           "axis3_hand_quantized", "axis3_hand_counts"};
  const std::vector<Family> fs = testbed::families();
  ASSERT_EQ(fs.size(), want.size());
  for (std::size_t i = 0; i < fs.size(); ++i) EXPECT_EQ(fs[i].name, want[i]);
  EXPECT_FALSE(testbed::family("no_such_family").has_value());
}

TEST(Testbed, IsDeterministicInFamilyAndSeed) {
  for (const Family& f : testbed::families()) {
    const Recording a = testbed::generate(f, 7), b = testbed::generate(f, 7);
    const Recording c = testbed::generate(f, 8);
    ASSERT_EQ(a.readings.rows(), b.readings.rows()) << f.name;
    EXPECT_TRUE(a.readings == b.readings) << f.name;
    EXPECT_TRUE(a.t == b.t) << f.name;
    EXPECT_EQ(a.still, b.still) << f.name;
    EXPECT_TRUE(a.sensor.M == b.sensor.M && a.sensor.a == b.sensor.a) << f.name;
    const bool same = a.readings.rows() == c.readings.rows() && a.readings == c.readings;
    EXPECT_FALSE(same) << f.name;
  }
}

void expect_consistent(const Family& f, const Recording& r) {
  const auto n = static_cast<std::size_t>(r.t.size());
  ASSERT_GT(n, 0u);
  ASSERT_EQ(static_cast<std::size_t>(r.readings.rows()), n);
  ASSERT_EQ(r.readings.cols(), f.axes);
  ASSERT_EQ(r.still.size(), n);
  ASSERT_EQ(r.glitch.size(), n);
  ASSERT_EQ(r.repeat.size(), n);
  ASSERT_EQ(r.poses.size(), static_cast<std::size_t>(f.poses));
  EXPECT_TRUE(r.readings.allFinite());
  std::vector<char> in_pose(n, 0);
  for (std::size_t p = 0; p < r.poses.size(); ++p) {
    const testbed::PoseTruth& pose = r.poses[p];
    ASSERT_LE(pose.first, pose.last) << f.name << " pose " << p;
    ASSERT_LT(pose.last, n);
    if (p > 0) {
      EXPECT_LT(r.poses[p - 1].last, pose.first) << f.name << " pose " << p;
    }
    // The swing starts no earlier than the pose's first row (up to the logger's jitter),
    // unless a time gap swallowed the pose's start.
    const double tol = 0.5 / f.rate_hz, first_t = r.t(row(pose.first));
    if (first_t > pose.swing.t0 + tol) {
      bool swallowed = false;
      for (const testbed::TimeGap& g : r.gaps) {
        swallowed = swallowed || (g.start_s <= pose.swing.t0 + tol && g.end_s >= first_t - tol);
      }
      EXPECT_TRUE(swallowed) << f.name << " pose " << p;
    }
    for (std::size_t i = pose.first; i <= pose.last; ++i) in_pose[i] = 1;
  }
  std::size_t still = 0;
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(!r.still[i] || in_pose[i]) << f.name << " row " << i;
    EXPECT_TRUE(!r.glitch[i] || !r.still[i]) << f.name << " row " << i;
    still += static_cast<std::size_t>(r.still[i]);
  }
  // axis1_head_swing's 1.5 s poses end before a 20-60 mg swing has decayed below 0.2 mg.
  if (f.name != "axis1_head_swing") {
    EXPECT_GT(still, 0u) << f.name;
  }
}

TEST(Testbed, EveryFamilyGeneratesConsistentTruth) {
  for (const Family& f : testbed::families())
    for (std::uint64_t seed : {1u, 2u}) {
      SCOPED_TRACE(f.name + " seed " + std::to_string(seed));
      expect_consistent(f, testbed::generate(f, seed));
    }
}

TEST(Testbed, SensorDrawsStayInTheirRanges) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Recording r1 = testbed::generate(named("axis1_head_swing"), seed);
    EXPECT_NEAR(r1.sensor.a, 1.0, 0.02);
    EXPECT_NEAR(r1.sensor.b, 0.0, 0.08);
    const Recording r2 = testbed::generate(named("axis2_table_swing"), seed);
    EXPECT_NEAR(r2.sensor.alpha, 0.0, kDeg);
    EXPECT_NEAR(r2.sensor.b_z, 0.0, 0.05);
    const Recording r3 = testbed::generate(named("axis3_fixture_swing"), seed);
    const Eigen::Vector3d norms = r3.sensor.M.rowwise().norm();
    EXPECT_LE((norms.array() - 1.0).abs().maxCoeff(), 0.03);
    EXPECT_LE(r3.sensor.b3.cwiseAbs().maxCoeff(), 0.05);
  }
}

struct Moments {
  Eigen::VectorXd mean, sd;
  std::size_t n = 0;
};

// Reading minus static reading over the still rows (first of each logged sample), in g.
Moments still_deviation(const Recording& r) {
  const Eigen::Index m = r.readings.cols();
  Eigen::VectorXd s1 = Eigen::VectorXd::Zero(m), s2 = Eigen::VectorXd::Zero(m);
  Moments out;
  for (std::size_t p = 0; p < r.poses.size(); ++p) {
    const Eigen::VectorXd ref = testbed::static_reading(r, p);
    for (std::size_t i = r.poses[p].first; i <= r.poses[p].last; ++i) {
      if (!r.still[i] || r.repeat[i]) continue;
      const Eigen::VectorXd d = (r.readings.row(row(i)).transpose() - ref) / r.sensor.counts_per_g;
      s1 += d;
      s2 += d.cwiseProduct(d);
      ++out.n;
    }
  }
  const double n = static_cast<double>(out.n);
  out.mean = s1 / n;
  out.sd = (s2 / n - out.mean.cwiseProduct(out.mean)).cwiseSqrt();
  return out;
}

TEST(Testbed, StillRowsAreTheStaticReadingPlusNoise) {
  std::size_t fixtures_tested = 0;
  for (const Family& f : testbed::families()) {
    if (f.hand) continue;  // tremor: below
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const Recording r = testbed::generate(f, seed);
      const Moments m = still_deviation(r);
      if (m.n < 100) continue;  // short, lively poses (axis1_head_swing) leave few still rows
      ++fixtures_tested;
      const double sigma = r.sensor.noise_g, n = static_cast<double>(m.n);
      for (Eigen::Index j = 0; j < m.mean.size(); ++j) {
        EXPECT_LT(std::abs(m.mean(j)), 5.0 * sigma / std::sqrt(n)) << f.name << " axis " << j;
        EXPECT_NEAR(m.sd(j) / sigma, 1.0, 5.0 / std::sqrt(2.0 * n)) << f.name << " axis " << j;
      }
    }
  }
  EXPECT_GE(fixtures_tested, 10u);
}

TEST(Testbed, HandStillRowsAverageToTheStaticReading) {
  for (const std::string name : {"axis3_hand", "axis3_hand_quantized", "axis3_hand_counts"}) {
    const Recording r = testbed::generate(named(name), 1);
    const Moments m = still_deviation(r);
    ASSERT_GT(m.n, 1000u) << name;
    const testbed::SensorTruth& s = r.sensor;
    const double floor = std::sqrt(s.noise_g * s.noise_g + s.lsb_g * s.lsb_g / 12.0);
    const double ceiling = std::sqrt(floor * floor + 3.0 * s.tremor_g * s.tremor_g);
    for (Eigen::Index j = 0; j < 3; ++j) {
      EXPECT_LT(std::abs(m.mean(j)), 5e-4) << name << " axis " << j;
      EXPECT_GT(m.sd(j), 0.9 * floor) << name << " axis " << j;
      EXPECT_LT(m.sd(j), 1.1 * ceiling) << name << " axis " << j;
    }
  }
}

// The mask itself: with the noise switched off (same seed, so the same swings), a row the
// noisy recording calls still deviates from the static reading by less than 0.1 noise, and
// the rows it leaves out include ones that deviate far more.
TEST(Testbed, StillMaskBoundsTheSwingDeviation) {
  for (const Family& f : testbed::families()) {
    if (f.hand) continue;
    const Recording noisy = testbed::generate(f, 4), clean = testbed::generate(noise_free(f), 4);
    ASSERT_EQ(noisy.t.size(), clean.t.size()) << f.name;
    const double limit = 0.1 * noisy.sensor.noise_g;
    double worst_still = 0, worst_moving = 0;
    for (std::size_t p = 0; p < clean.poses.size(); ++p) {
      const Eigen::VectorXd ref = testbed::static_reading(clean, p);
      for (std::size_t i = clean.poses[p].first; i <= clean.poses[p].last; ++i) {
        const double d = (clean.readings.row(row(i)).transpose() - ref).cwiseAbs().maxCoeff();
        double& worst = noisy.still[i] ? worst_still : worst_moving;
        worst = std::max(worst, d);
      }
    }
    EXPECT_LT(worst_still, limit) << f.name;
    EXPECT_GT(worst_moving, 20 * limit) << f.name;
  }
}

// A tilt swing theta about a horizontal axis: along gravity the reading moves by
// cos(theta) - 1 = -theta^2/2 (second order, twice the frequency), across it by sin(theta).
TEST(Testbed, SwingGeometryIsExact) {
  const Recording r = testbed::generate(noise_free(named("axis3_fixture_swing")), 3);
  const Eigen::Matrix3d c = r.sensor.M.inverse();
  double largest = 0;
  std::size_t checked = 0;
  for (const testbed::PoseTruth& pose : r.poses) {
    ASSERT_EQ(pose.swing.form, "damped_sine");
    ASSERT_NEAR(pose.swing_axis.dot(pose.u), 0.0, 1e-12);
    const Eigen::Vector3d across = pose.swing_axis.cross(pose.u);
    for (std::size_t i = pose.first; i <= pose.last; ++i) {
      const double th = testbed::swing_angle(pose.swing, r.t(row(i)));
      const Eigen::Vector3d u = c * (r.readings.row(row(i)).transpose() - r.sensor.b3);
      const double along = u.dot(pose.u) - 1.0, tang = u.dot(across);
      EXPECT_NEAR(along, std::cos(th) - 1.0, 1e-12);
      EXPECT_NEAR(along, -th * th / 2, std::pow(th, 4) / 20 + 1e-12);
      EXPECT_NEAR(tang, std::sin(th), 1e-12);
      EXPECT_NEAR(tang, th, std::pow(std::abs(th), 3) / 5 + 1e-12);
      if (std::abs(th) > 1e-3) {
        EXPECT_NEAR(along / (-th * th / 2), 1.0, th * th / 10);
        ++checked;
      }
      largest = std::max(largest, std::abs(th));
    }
  }
  EXPECT_GT(largest, 0.01);
  EXPECT_GT(checked, 500u);
}

// 1-axis, axis up (alpha = 0): a swing can only lower the reading, by a (1 - cos theta).
TEST(Testbed, OneAxisSwingAtTheTopIsSecondOrder) {
  const Recording r = testbed::generate(noise_free(named("axis1_head_swing")), 2);
  const testbed::PoseTruth& pose = r.poses[0];
  ASSERT_EQ(pose.angle_rad, 0.0);
  const double top = testbed::static_reading(r, 0)(0);
  for (std::size_t i = pose.first; i <= pose.last; ++i) {
    const double th = testbed::swing_angle(pose.swing, r.t(row(i)));
    const double d = r.readings(row(i), 0) - top;
    EXPECT_LE(d, 1e-15);
    EXPECT_NEAR(d, r.sensor.a * (std::cos(th) - 1.0), 1e-13);
  }
}

TEST(Testbed, CountsAreTheGReadingsScaledAndOffset) {
  const Family counts = named("axis3_hand_counts");
  Family in_g = counts;
  in_g.counts_per_g = 1;
  in_g.offset = 0;
  in_g.unsigned_bits = 0;
  const Recording rc = testbed::generate(counts, 5), rg = testbed::generate(in_g, 5);
  ASSERT_EQ(rc.t.size(), rg.t.size());
  for (Eigen::Index i = 0; i < rc.t.size(); ++i) {
    if (rc.glitch[static_cast<std::size_t>(i)]) continue;
    for (Eigen::Index j = 0; j < 3; ++j)
      ASSERT_NEAR(rc.readings(i, j), 2048 * rg.readings(i, j) + 32768, 1e-6) << i << "," << j;
  }
  EXPECT_EQ(rc.sensor.counts_per_g, 2048);
  EXPECT_EQ(rc.sensor.offset, 32768);
  EXPECT_LT((rc.sensor.M - 2048 * rg.sensor.M).norm(), 1e-9);
  EXPECT_LT(
      (rc.sensor.b3 - (2048 * rg.sensor.b3).array().matrix() - Eigen::Vector3d::Constant(32768))
          .norm(),
      1e-9);
  for (std::size_t p = 0; p < rc.poses.size(); ++p) {
    const Eigen::Vector3d want = rc.sensor.M * rc.poses[p].u + rc.sensor.b3;
    EXPECT_LT((testbed::static_reading(rc, p) - want).norm(), 1e-9);
    EXPECT_LT(
        (testbed::static_reading(rc, p) - (2048 * testbed::static_reading(rg, p)).array().matrix() -
         Eigen::Vector3d::Constant(32768))
            .norm(),
        1e-9);
  }
}

TEST(Testbed, MetresPerSecondSquaredScaleEverything) {
  Family ms2 = named("axis2_table_swing");
  ms2.counts_per_g = 9.80665;
  const Recording rm = testbed::generate(ms2, 6);
  const Recording rg = testbed::generate(named("axis2_table_swing"), 6);
  ASSERT_EQ(rm.t.size(), rg.t.size());
  EXPECT_LT((rm.readings - 9.80665 * rg.readings).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(rm.sensor.a_x, 9.80665 * rg.sensor.a_x, 1e-12);
  EXPECT_NEAR(rm.sensor.b_z, 9.80665 * rg.sensor.b_z, 1e-12);
  EXPECT_EQ(rm.sensor.alpha, rg.sensor.alpha);
}

TEST(Testbed, QuantizedOutputIsWholeCounts) {
  for (const std::string name : {"axis3_hand_quantized", "axis3_hand_counts"}) {
    const Recording r = testbed::generate(named(name), 1);
    const double step = r.sensor.lsb_g * r.sensor.counts_per_g;
    ASSERT_NEAR(step, 1.0, 1e-12) << name;  // one count is one LSB
    ASSERT_GE(r.sensor.lsb_g, name == "axis3_hand_counts" ? 1.0 / 2048 : 0.001);
    const Eigen::ArrayXXd q = (r.readings.array() - r.sensor.offset) / step;
    EXPECT_EQ((q - q.round()).abs().maxCoeff(), 0.0) << name;
  }
  // Not by accident: without quantisation the readings are not whole multiples of 1 mg.
  const Recording r = testbed::generate(named("axis3_hand"), 1);
  const Eigen::ArrayXXd q = r.readings.array() / 0.001;
  EXPECT_GT((q - q.round()).abs().maxCoeff(), 0.1);
}

std::size_t identical_neighbours(const Recording& r) {
  std::size_t n = 0;
  for (Eigen::Index i = 1; i < r.t.size(); ++i)
    if (!r.glitch[static_cast<std::size_t>(i)] && r.readings.row(i) == r.readings.row(i - 1)) ++n;
  return n;
}

TEST(Testbed, TheFastLoggerRepeatsSamples) {
  const Recording q = testbed::generate(named("axis3_hand_quantized"), 1);
  std::size_t repeats = 0;
  for (Eigen::Index i = 1; i < q.t.size(); ++i) {
    if (!q.repeat[static_cast<std::size_t>(i)]) continue;
    ++repeats;
    EXPECT_TRUE(q.readings.row(i) == q.readings.row(i - 1)) << i;
    EXPECT_GE(q.t(i), q.t(i - 1));
  }
  const double fraction = static_cast<double>(repeats) / static_cast<double>(q.t.size());
  EXPECT_GT(fraction, 0.4);  // 1-3 copies each: half the rows repeat on average
  EXPECT_LT(fraction, 0.6);
  EXPECT_GE(identical_neighbours(q), repeats);
  EXPECT_EQ(identical_neighbours(testbed::generate(named("axis3_hand"), 1)), 0u);
}

TEST(Testbed, TimeIsNonDecreasingWithGapsOnlyWhereSaid) {
  for (const Family& f : testbed::families()) {
    const Recording r = testbed::generate(f, 1);
    std::vector<std::pair<double, double>> found;
    for (Eigen::Index i = 1; i < r.t.size(); ++i) {
      const double dt = r.t(i) - r.t(i - 1);
      ASSERT_GE(dt, 0.0) << f.name << " row " << i;
      if (dt > 3.0 / f.rate_hz) found.emplace_back(r.t(i - 1), r.t(i));
    }
    ASSERT_EQ(found.size(), static_cast<std::size_t>(f.gaps)) << f.name;
    ASSERT_EQ(r.gaps.size(), found.size()) << f.name;
    for (std::size_t g = 0; g < found.size(); ++g) {
      const testbed::TimeGap& want = r.gaps[g];
      EXPECT_GE(want.end_s - want.start_s, 0.05);
      EXPECT_LE(want.end_s - want.start_s, 0.5);
      EXPECT_LT(found[g].first, want.start_s + 0.01) << f.name;
      EXPECT_GT(found[g].second, want.end_s - 0.01) << f.name;
      EXPECT_NEAR(found[g].second - found[g].first, want.end_s - want.start_s, 0.03) << f.name;
    }
    if (f.jitter_periods == 0 && f.max_repeats == 1 && f.gaps == 0) {
      for (Eigen::Index i = 0; i < r.t.size(); ++i) {
        ASSERT_DOUBLE_EQ(r.t(i), static_cast<double>(i) / f.rate_hz) << f.name;
      }
    }
  }
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(Testbed, WritesTheRecordingCsv) {
  const std::string dir = ::testing::TempDir();
  const Recording r3 = testbed::generate(named("axis3_fixture_swing"), 1);
  ASSERT_TRUE(testbed::write_csv(r3, dir + "/tb3.csv", true));
  std::vector<std::string> lines = read_lines(dir + "/tb3.csv");
  std::size_t in_poses = 0;
  for (const testbed::PoseTruth& p : r3.poses) in_poses += p.last - p.first + 1;
  ASSERT_EQ(lines.size(), 2 + in_poses);
  EXPECT_EQ(lines[0][0], '#');
  EXPECT_EQ(lines[1], "t,ax,ay,az,ref_x,ref_y,ref_z,pose");
  EXPECT_EQ(lines.back().substr(lines.back().rfind(',')), ",23");
  const Recording r1 = testbed::generate(named("axis1_head_swing"), 1);
  ASSERT_TRUE(testbed::write_csv(r1, dir + "/tb1.csv", false));
  lines = read_lines(dir + "/tb1.csv");
  ASSERT_EQ(lines.size(), 2 + static_cast<std::size_t>(r1.t.size()));
  EXPECT_EQ(lines[1], "t,ax");
  const Recording rh = testbed::generate(named("axis3_hand"), 1);
  ASSERT_TRUE(testbed::write_csv(rh, dir + "/tbh.csv", true));
  EXPECT_EQ(read_lines(dir + "/tbh.csv")[1], "t,ax,ay,az,pose");  // no fixture, no reference
  EXPECT_FALSE(testbed::write_csv(r1, dir + "/no/such/dir/x.csv", false));
}

}  // namespace
