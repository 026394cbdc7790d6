#pragma once

/// @file
/// The variation of a repeated experiment: one seed's draws within the bounds the sweep's
/// `episode.variation` declares (VariationSettings), from the stream Rng(seed, "variation"),
/// so the noise and schedule streams do not shift. Draws, all uniform, in this order: the
/// trajectory's (a phase and an amplitude factor per joint, then the figure-eight's phase, width
/// and height factors), then the test episode's start offsets (angles, then velocities), then
/// each training phase's in turn. With the variation off every draw is exactly zero (factors
/// exactly one): the nominal trajectory and start.

#include <cstdint>

#include "common/rng.h"
#include "harness/episode_settings.h"

namespace adb::harness {

/// A seed's trajectory draws.
struct TrajectoryVariation {
  Eigen::VectorXd phase;            // added to each joint sine's phase [rad] (nq)
  Eigen::VectorXd amplitude_scale;  // each joint sine's amplitude factor (nq)
  double eight_phase = 0.0;         // the figure-eight's phase shift [rad]
  double eight_width_scale = 1.0;   // the figure-eight's width factor
  double eight_height_scale = 1.0;  // and its height factor
};

/// One seed's variation of one episode.
class Variation {
 public:
  Variation(const VariationSettings& settings, int nq, std::uint64_t seed);

  const VariationSettings& settings() const { return settings_; }
  const TrajectoryVariation& trajectory() const { return trajectory_; }
  /// The test episode's start offsets from the trajectory's start (nq each) [rad], [rad/s].
  const Eigen::VectorXd& test_q_offset() const { return test_q_; }
  const Eigen::VectorXd& test_qd_offset() const { return test_qd_; }
  /// The next training phase's start offsets (the phases draw in the order they run).
  void NextTrainingStart(Eigen::VectorXd* q_offset, Eigen::VectorXd* qd_offset);

  /// The largest trajectory the bounds allow (every amplitude factor 1 + amplitude, no phase):
  /// what the feasibility checks of a sweep test, for any seed.
  static TrajectoryVariation WorstCase(const VariationSettings& settings, int nq);

 private:
  void DrawStart(Eigen::VectorXd* q_offset, Eigen::VectorXd* qd_offset);

  VariationSettings settings_;
  int nq_;
  Rng rng_;
  TrajectoryVariation trajectory_;
  Eigen::VectorXd test_q_, test_qd_;
};

}  // namespace adb::harness
