// accelcal::calibration: the static poses of a whole recording.
//
// Runs the core's streaming StaticDetector over the recording, then works on
// each pose with the whole recording at hand: drops glitch samples (isolated
// spikes, as bad bus reads produce) and, where the pose was preceded by a
// settling swing, fits the transient over swing and pose together so that
// X_static uses the unsettled samples too. This is what the calibrator
// consumes.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <limits>
#include <vector>

#include "accelcal/calibration/transient_fit.hpp"
#include "accelcal/result.hpp"
#include "accelcal/status.hpp"

namespace accelcal::calibration {

struct SegmentationOptions {
  /// Poses shorter than this (s) are not reported.
  double min_still_duration = 0.5;
  /// A sample farther than glitch_k white-noise σ (from first differences)
  /// from the median of its 7 neighbours is a glitch.
  double glitch_k = 6.0;
  /// Look for a settling swing before each pose and fit it.
  bool fit_transients = true;
  /// How far before a pose (s) a settling swing is looked for; never past the
  /// previous pose's end.
  double max_settle_lookback = 2.0;
  /// A transient fit is used only if its residual RMS is within this factor
  /// of the pose's noise (so hand motion was not taken for a swing).
  double max_fit_rms_ratio = 1.25;
  /// The fit sees the swing and at most this much of the pose (s); the rest
  /// of the pose, settled, enters as a plain mean combined with the fit's
  /// offset by their σ. Keeps the cost per pose bounded on long holds.
  double fit_window = 4.0;
  /// Above this rate (Hz) the fit runs on block means of consecutive samples
  /// (a swing of a few Hz is oversampled at 1 kHz): same information about
  /// the offset, a fraction of the cost.
  double fit_rate_hz = 100.0;
  /// Where the readings pin (the chip's full scale, in their unit): a value
  /// at or beyond either is saturated. A pose's saturated still samples are
  /// counted (RecordedPose::saturated), and no settling swing is fitted over
  /// saturated samples. Default: nothing saturates.
  double clip_low = -std::numeric_limits<double>::infinity();
  double clip_high = std::numeric_limits<double>::infinity();
  TransientFitOptions fit;
};

struct RecordedPose {
  double t_begin = 0.0;      ///< first still sample (as detected)
  double t_end = 0.0;        ///< last still sample
  std::size_t first = 0;     ///< index of the first still sample
  std::size_t last = 0;      ///< index of the last still sample
  std::size_t samples = 0;   ///< samples behind the mean (without glitches)
  std::size_t glitches = 0;  ///< samples dropped as glitches
  /// Per axis: still samples (glitches aside) at or beyond the clip limits.
  /// Any at all make the mean a bound, not a value: the caller rejects it.
  std::array<std::size_t, 3> saturated{};
  Eigen::VectorXd mean;        ///< per axis: X_static
  Eigen::VectorXd noise;       ///< per axis: standard deviation of the still samples
  Eigen::VectorXd mean_sigma;  ///< per axis: 1σ uncertainty of mean
  /// True when `mean` comes from a transient fit that began at settle_begin.
  bool transient_fitted = false;
  double settle_begin = 0.0;
};

/// Finds the static poses of a recording: `readings` one row per sample and
/// one column per axis (1 to 3), times `t` non-decreasing.
/// Returns kInvalidArgument for mismatched sizes, fewer than 10 samples,
/// more than 3 or no axes, non-finite values, time going backwards or options
/// out of domain (clip_low < clip_high is required). An empty list is a valid answer (no pose).
Result<std::vector<RecordedPose>> segment_recording(
    const Eigen::Ref<const Eigen::VectorXd>& t, const Eigen::Ref<const Eigen::MatrixXd>& readings,
    const SegmentationOptions& options = {});

}  // namespace accelcal::calibration
