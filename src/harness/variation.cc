#include "harness/variation.h"

namespace adb::harness {
namespace {

// uniform in [-bound, bound) (exactly zero for a zero bound)
double Symmetric(double bound, Rng* rng) { return bound * (2.0 * rng->Uniform01() - 1.0); }

}  // namespace

Variation::Variation(const VariationSettings& settings, int nq, std::uint64_t seed)
    : settings_(settings), nq_(nq), rng_(seed, "variation") {
  // the trajectory's draws, the same count for either kind of trajectory
  trajectory_.phase.resize(nq);
  trajectory_.amplitude_scale.resize(nq);
  for (int i = 0; i < nq; ++i) trajectory_.phase[i] = Symmetric(settings.phase, &rng_);
  for (int i = 0; i < nq; ++i)
    trajectory_.amplitude_scale[i] = 1.0 + Symmetric(settings.amplitude, &rng_);
  trajectory_.eight_phase = Symmetric(settings.phase, &rng_);
  trajectory_.eight_width_scale = 1.0 + Symmetric(settings.amplitude, &rng_);
  trajectory_.eight_height_scale = 1.0 + Symmetric(settings.amplitude, &rng_);
  // the test episode's start
  DrawStart(&test_q_, &test_qd_);
}

void Variation::DrawStart(Eigen::VectorXd* q_offset, Eigen::VectorXd* qd_offset) {
  q_offset->resize(nq_);
  qd_offset->resize(nq_);
  for (int i = 0; i < nq_; ++i) (*q_offset)[i] = Symmetric(settings_.initial_q, &rng_);
  for (int i = 0; i < nq_; ++i) (*qd_offset)[i] = Symmetric(settings_.initial_qd, &rng_);
}

void Variation::NextTrainingStart(Eigen::VectorXd* q_offset, Eigen::VectorXd* qd_offset) {
  DrawStart(q_offset, qd_offset);
}

TrajectoryVariation Variation::WorstCase(const VariationSettings& settings, int nq) {
  TrajectoryVariation t;
  t.phase = Eigen::VectorXd::Zero(nq);
  t.amplitude_scale = Eigen::VectorXd::Constant(nq, 1.0 + settings.amplitude);
  t.eight_width_scale = 1.0 + settings.amplitude;
  t.eight_height_scale = 1.0 + settings.amplitude;
  return t;
}

}  // namespace adb::harness
