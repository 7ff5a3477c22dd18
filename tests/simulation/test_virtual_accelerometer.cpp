// SPDX-License-Identifier: MIT
#include "accelcal/simulation/virtual_accelerometer.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace accelcal::simulation {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

MotionModel still_fixture() {
  MotionModel m;
  m.placement_error_deg = 0.0;
  m.swing_amplitude_deg = 0.0;
  m.hand_accel_g = 0.0;
  return m;
}

// Mean reading over the last `n` samples of a pose held long enough.
Eigen::Vector3d hold_mean(HandDevice& dev, int n) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) sum += dev.next().reading;
  return sum / n;
}

TEST(VirtualAccelerometer, StaticReadingIsModelPlusBiasWithinNoise) {
  const Preset* p = find_preset("mems-3axis");
  ASSERT_NE(p, nullptr);
  HandDevice dev(p->sensor, still_fixture(), 1);
  const int n = 10000;
  for (const Eigen::Vector3d& u : sphere_spread(8)) {
    dev.place_at(u, 0);
    const Eigen::Vector3d mean = hold_mean(dev, n);
    const Eigen::Vector3d expect = p->sensor.M * u + p->sensor.bias;
    // 5 standard errors of the mean.
    EXPECT_LT((mean - expect).cwiseAbs().maxCoeff(), 5.0 * p->sensor.noise_sigma / std::sqrt(n));
  }
}

TEST(VirtualAccelerometer, NoiseHasTheAskedSigma) {
  SensorModel s;
  s.noise_sigma = 0.01;
  HandDevice dev(s, still_fixture(), 7);
  dev.place_at(Eigen::Vector3d::UnitZ(), 0);
  const int n = 20000;
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) sum2 += std::pow(dev.next().reading.x(), 2);
  const double sigma = std::sqrt(sum2 / n);
  // The sample σ of n Gaussian draws has relative spread 1/sqrt(2n) = 0.5 %.
  EXPECT_NEAR(sigma, 0.01, 0.01 * 4.0 / std::sqrt(2.0 * n));
}

TEST(VirtualAccelerometer, StudyTwoAxisPresetFollowsTheStudysFormulas) {
  const Preset* p = find_preset("study-2axis");
  ASSERT_NE(p, nullptr);
  SensorModel s = p->sensor;
  s.noise_sigma = 0.0;
  HandDevice dev(s, still_fixture(), 3);
  for (double phi = -180.0; phi <= 180.0; phi += 15.0) {
    dev.place_at(orientation_2axis(phi), 0);
    const Eigen::Vector3d r = dev.next().reading;
    const double x = -0.998446 * std::sin((phi - 3.051616) * kDeg) - 0.130315;
    const double z = 1.005995 * std::cos((phi + 7.633132) * kDeg) - 0.066487;
    EXPECT_NEAR(r.x(), x, 1e-12) << phi;
    EXPECT_NEAR(r.z(), z, 1e-12) << phi;
    EXPECT_EQ(r.y(), 0.0);
  }
}

TEST(VirtualAccelerometer, StudyOneAxisPresetFollowsTheStudysFormula) {
  SensorModel s = find_preset("study-1axis")->sensor;
  s.noise_sigma = 0.0;
  HandDevice dev(s, still_fixture(), 3);
  for (double alpha = 0.0; alpha <= 360.0; alpha += 30.0) {
    dev.place_at(orientation_1axis(alpha), 0);
    const Eigen::Vector3d r = dev.next().reading;
    EXPECT_NEAR(r.x(), 1.00607 * std::cos(alpha * kDeg) - 0.07524, 1e-12);
    EXPECT_EQ(r.y(), 0.0);
    EXPECT_EQ(r.z(), 0.0);
  }
}

TEST(VirtualAccelerometer, SwingDecaysAfterPlacement) {
  SensorModel s;
  s.noise_sigma = 0.0;
  MotionModel m;
  m.placement_error_deg = 0.0;
  m.swing_amplitude_deg = 5.0;
  m.swing_damping = 1.0;
  m.swing_spread = 0.0;
  HandDevice dev(s, m, 11);
  dev.place_at(Eigen::Vector3d::UnitZ(), 0);
  dev.move_to(Eigen::Vector3d::UnitX(), 1);
  int carried = 0;
  while (dev.moving()) {
    const Sample smp = dev.next();
    // The sample on arrival already belongs to the new pose.
    EXPECT_EQ(smp.pose, dev.moving() ? -1 : 1);
    ++carried;
  }
  EXPECT_NEAR(carried, m.motion_seconds * m.rate_hz, 1.0);
  // Early after landing the swing is visible; 8 time constants later it is gone.
  double early = 0.0, late = 0.0;
  for (int i = 0; i < 100; ++i) early = std::max(early, std::abs(dev.next().reading.y()));
  for (int i = 0; i < 700; ++i) dev.next();
  for (int i = 0; i < 100; ++i)
    late = std::max(late, std::abs(dev.next().reading.y()) + std::abs(dev.next().reading.z()));
  EXPECT_GT(early, 0.01);
  EXPECT_LT(late, 5.0 * kDeg * std::exp(-8.0) * 3.0);
}

TEST(VirtualAccelerometer, PlacementErrorHasTheAskedSpread) {
  SensorModel s;
  MotionModel m;
  m.placement_error_deg = 3.0;
  HandDevice dev(s, m, 5);
  const int n = 4000;
  double sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    dev.place_at(Eigen::Vector3d::UnitZ(), 0);
    const Sample smp = dev.next();
    const double angle = std::acos(std::clamp(smp.actual.z(), -1.0, 1.0)) / kDeg;
    sum2 += angle * angle;
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 3.0, 0.15);
}

TEST(VirtualAccelerometer, HandMotionIsNotStill) {
  SensorModel s;
  MotionModel m;
  HandDevice dev(s, m, 9);
  dev.place_at(Eigen::Vector3d::UnitZ(), 0);
  dev.move_to(-Eigen::Vector3d::UnitY(), 1);
  double max_dev = 0.0;
  while (dev.moving()) max_dev = std::max(max_dev, std::abs(dev.next().reading.norm() - 1.0));
  EXPECT_GT(max_dev, 0.5 * m.hand_accel_g);
}

TEST(VirtualAccelerometer, GlitchesQuantisationSaturation) {
  SensorModel s;
  s.noise_sigma = 0.0;
  s.lsb = 0.0039;
  s.full_scale = 2.0;
  MotionModel m = still_fixture();
  m.glitch_rate = 0.01;
  HandDevice dev(s, m, 21);
  dev.place_at(Eigen::Vector3d::UnitZ(), 0);
  const int n = 30000;
  int glitches = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d r = dev.next().reading;
    for (int k = 0; k < 3; ++k) {
      EXPECT_LE(std::abs(r[k]), 2.0);
      const double steps = r[k] / s.lsb;
      EXPECT_NEAR(steps, std::round(steps), 1e-9);
    }
    if (std::abs(r.z() - std::round(1.0 / s.lsb) * s.lsb) > 1e-9) ++glitches;
  }
  // Binomial: mean n·p = 300, σ ≈ 17 (glitches landing on the true value are negligible).
  EXPECT_NEAR(glitches, 300, 5 * 17);
}

TEST(VirtualAccelerometer, SameSeedSameRecording) {
  const Preset* p = find_preset("mems-3axis");
  std::vector<PoseStep> script;
  for (const auto& u : six_faces()) script.push_back({u, 1.0});
  HandDevice a(p->sensor, MotionModel{}, 42), b(p->sensor, MotionModel{}, 42),
      c(p->sensor, MotionModel{}, 43);
  const auto ra = run_script(a, script), rb = run_script(b, script), rc = run_script(c, script);
  ASSERT_EQ(ra.size(), rb.size());
  ASSERT_EQ(ra.size(), rc.size());
  bool differs = false;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    ASSERT_EQ(ra[i].reading, rb[i].reading);
    ASSERT_EQ(ra[i].t, rb[i].t);
    differs = differs || ra[i].reading != rc[i].reading;
  }
  EXPECT_TRUE(differs);
  // Six poses of 1 s at 100 Hz plus five carries of 1.5 s.
  EXPECT_NEAR(static_cast<double>(ra.size()), 6 * 100 + 5 * 150, 6.0);
  EXPECT_EQ(ra.front().pose, 0);
  EXPECT_EQ(ra.back().pose, 5);
}

TEST(VirtualAccelerometer, PlanarTableStaysInPlane) {
  SensorModel s = find_preset("study-2axis")->sensor;
  MotionModel m;
  m.planar = true;
  HandDevice dev(s, m, 2);
  dev.place_at(orientation_2axis(0), 0);
  for (double phi : {90.0, 180.0, 270.0}) {
    dev.move_to(orientation_2axis(phi), 1);
    for (int i = 0; i < 500; ++i) EXPECT_NEAR(dev.next().actual.y(), 0.0, 1e-12);
  }
}

TEST(OrientationSets, SphereSpreadIsUnitAndSpread) {
  const auto v = sphere_spread(20);
  ASSERT_EQ(v.size(), 20u);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& u : v) {
    EXPECT_NEAR(u.norm(), 1.0, 1e-12);
    sum += u;
  }
  EXPECT_LT(sum.norm() / 20.0, 0.05);  // evenly spread: no preferred side
}

}  // namespace
}  // namespace accelcal::simulation
