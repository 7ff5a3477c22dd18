// SPDX-License-Identifier: MIT
// A guided session on the virtual accelerometer: a hand that follows the
// session's instructions (with its placement error, the settling swing,
// glitches and noise), for the guided-session tests and benchmark.
#pragma once

#include <Eigen/Core>

#include <cstdint>

#include "accelcal/calibration/guided_session.hpp"
#include "accelcal/simulation/virtual_accelerometer.hpp"

namespace accelcal::test_support {

struct GuidedRun {
  calibration::SessionEvent::Kind end = calibration::SessionEvent::Kind::kNone;
  double session_s = 0.0;  ///< the session's own figure
  int poses = 0;
  int rejected = 0;  ///< too close or moved
};

/// Runs until the session ends or `max_device_s` of device time pass.
inline GuidedRun run_guided(calibration::GuidedSession& session, simulation::HandDevice& hand,
                            double max_device_s = 600.0) {
  GuidedRun run;
  int index = 0;
  hand.move_to(session.next_orientation().u, index++);
  while (hand.time() < max_device_s) {
    const simulation::Sample s = hand.next();
    const calibration::SessionEvent e = session.push(s.t, s.reading, s.temp_c);
    using K = calibration::SessionEvent::Kind;
    if (e.kind == K::kNone || e.kind == K::kMoving) continue;
    if (e.kind == K::kTooClose || e.kind == K::kMoved) ++run.rejected;
    if (e.kind == K::kAccepted || e.kind == K::kTooClose || e.kind == K::kMoved) {
      hand.move_to(session.next_orientation().u, index++);
      continue;
    }
    run.end = e.kind;
    break;
  }
  run.session_s = session.session_seconds();
  run.poses = static_cast<int>(session.poses().size());
  return run;
}

/// The hand of `accelcal guide --device sim`: the mems-3axis preset's
/// sensor, 100 Hz, placed within a few degrees of where asked.
inline simulation::HandDevice guided_hand(std::uint64_t seed, double placement_deg = 4.0,
                                          double glitch_rate = 0.0005) {
  simulation::SensorModel sensor = simulation::find_preset("mems-3axis")->sensor;
  simulation::MotionModel motion;
  motion.rate_hz = 100.0;
  motion.placement_error_deg = placement_deg;
  motion.glitch_rate = glitch_rate;
  simulation::HandDevice hand(sensor, motion, seed);
  hand.place_at(Eigen::Vector3d::UnitZ(), -1);
  return hand;
}

}  // namespace accelcal::test_support
