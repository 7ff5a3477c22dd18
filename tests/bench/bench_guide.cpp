// SPDX-License-Identifier: MIT
// accelcal guide's session length, measured over many simulated sessions
// (docs/performance.md quotes it): the virtual hand follows the guided
// session's instructions (4° placement error, the settling swing after each
// placement, 0.05 % glitches, 2 mg noise at 100 Hz) until the default target
// (every bias σ ≤ 1 mg, every scale σ ≤ 1e-3) is reached.
//
// Prints the median and 90th percentile of the session time (device time
// from the first pose to the last acceptance) and of the poses used, and
// the RMS of error/σ over all sessions' biases and scales. Exits 1 when the
// median session is not under 45 s, when a session misses the target, or
// when the σ are not honest (RMS error/σ outside [0.7, 1.3]).
//
//   bench_guide [--sessions=N] [--min-still=S] [--min-poses=N]
//   (defaults: 100, the session's 0.3 s and 12 poses)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "../support/guided_run.hpp"

int main(int argc, char** argv) {
  int sessions = 100;
  double min_still = 0.0;  // 0: the session's default
  int min_poses = 0;       // 0: the session's default
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--sessions=", 11) == 0) sessions = std::atoi(argv[i] + 11);
    if (std::strncmp(argv[i], "--min-still=", 12) == 0) min_still = std::atof(argv[i] + 12);
    if (std::strncmp(argv[i], "--min-poses=", 12) == 0) min_poses = std::atoi(argv[i] + 12);
  }
  using accelcal::calibration::GuidedSession;
  using accelcal::calibration::SessionEvent;
  std::vector<double> seconds, poses;
  int missed = 0;
  double z2 = 0.0, zb_sum = 0.0, zs_sum = 0.0;
  int nz = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int s = 0; s < sessions; ++s) {
    accelcal::calibration::GuidedSessionOptions options;
    if (min_still > 0.0) options.min_still_s = min_still;
    if (min_poses > 0) options.min_poses = min_poses;
    GuidedSession session(options);
    auto hand = accelcal::test_support::guided_hand(static_cast<std::uint64_t>(1000 + s));
    const auto run = accelcal::test_support::run_guided(session, hand);
    if (run.end != SessionEvent::Kind::kTargetReached || !session.result()) {
      ++missed;
      continue;
    }
    seconds.push_back(run.session_s);
    poses.push_back(run.poses);
    const auto& r = *session.result();
    for (int i = 0; i < 3; ++i) {
      const double zb = (r.bias[i] - hand.sensor().bias[i]) / r.bias_sigma[i];
      const double zs = (r.scale[i] - hand.sensor().M.row(i).norm()) / r.scale_sigma[i];
      z2 += zb * zb + zs * zs;
      zb_sum += zb;
      zs_sum += zs;
      nz += 2;
    }
  }
  const double cpu =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  auto quantile = [](std::vector<double> v, double q) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    return v[static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1) + 0.5))];
  };
  const double median_s = quantile(seconds, 0.5), p90_s = quantile(seconds, 0.9);
  const double rms = nz > 0 ? std::sqrt(z2 / nz) : std::nan("");
  std::printf("guided sessions: %d, target reached in %zu\n", sessions, seconds.size());
  std::printf("session time (device): median %.1f s, 90th percentile %.1f s (min %.1f, max %.1f)\n",
              median_s, p90_s, quantile(seconds, 0.0), quantile(seconds, 1.0));
  std::printf("poses: median %.0f, 90th percentile %.0f (max %.0f)\n", quantile(poses, 0.5),
              quantile(poses, 0.9), quantile(poses, 1.0));
  std::printf(
      "RMS error/sigma over %d bias and scale estimates: %.3f (mean: bias %+.3f, scale "
      "%+.3f)\n",
      nz, rms, nz > 0 ? 2.0 * zb_sum / nz : 0.0, nz > 0 ? 2.0 * zs_sum / nz : 0.0);
  std::printf("computation: %.2f s for all sessions (%.0f ms a session)\n", cpu,
              1e3 * cpu / sessions);
  const bool pass = missed == 0 && median_s < 45.0 && rms > 0.7 && rms < 1.3;
  std::printf("%s  median session < 45 s, every session reaches the target, honest sigma\n",
              pass ? "PASS" : "FAIL");
  return pass ? 0 : 1;
}
