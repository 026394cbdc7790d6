#pragma once

/// @file
/// The true payload over time, from a canonical load schedule (episode_config.h): static, random
/// switching among K payloads with a probability per step (or per `switch_interval`), a single
/// sudden switch, or a mass that random-walks continuously; or a random load drawn per seed from
/// declared ranges, once
/// (`random_static`) or afresh at random switches (`random_switch_continuous`, piecewise
/// constant, with random_switch's clock). Randomness comes from the cell's seed: the switching
/// times from the stream "load_schedule", the drawn loads from the stream "load_draw".
///
/// The random-load entries of a sweep (checked by ResolveLoadEntry, episode_config.h):
/// ```
/// {"type": "random_static", "link": -1 | index | "link name", "mass": [lo, hi],
///  "com_axis": "x" | "y" | "z", "com": [lo, hi],
///  "shape": "point" | {"box": [x, y, z]} | {"sphere": r} | {"cylinder": [r, h]}}
/// {"type": "random_switch_continuous", ...the same keys...,
///  "switch_interval": s | null, "switch_probability": p, "min_dwell": s}
/// ```
/// Masses in kg, lengths in m, in the frame of the moving link (default -1, the last one);
/// `com` defaults to [0, 0] and `shape` to "point". A switching schedule draws a new load
/// with probability p (in (0, 1], default 1) on every tick of its clock (every switch_interval
/// seconds, or every control step when null; p = 1 needs an interval), no sooner than
/// min_dwell after the last switch (default 0): a mean dwell of switch_interval / p.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/rng.h"
#include "sim/arm_model.h"
#include "sim/payload.h"

namespace adb::harness {

/// A canonical payload object (or null) attached to `arm`; null gives an empty list.
std::vector<sim::Payload> AttachCanonicalPayload(const sim::ArmModel& arm, const nlohmann::json& p);

/// Whether a canonical load schedule type has no discrete contexts (continuous,
/// random_static, random_switch_continuous).
bool IsContinuousSchedule(const std::string& type);

/// The moving link index a random load's `link` entry names on `arm`: an integer (-1 for the
/// last link, else 0 .. nq-1) or the name of a moving link; -1 if `arm` has no such link.
int RandomLoadLink(const sim::ArmModel& arm, const nlohmann::json& link);

/// The declared ranges of a random load (canonical keys link, mass, com_axis, com, shape): a
/// point of mass m ~ U[mass] with its centre of mass c ~ U[com] along axis com_axis of the link
/// frame, and the inertia of a uniform `shape` of mass m about it, axes of the link frame.
struct RandomLoadRanges {
  int link = 0;                              // moving link index
  double mass_lo = 0.0, mass_hi = 0.0;       // [kg]
  int com_axis = 2;                          // 0, 1, 2: x, y, z of the link frame
  double com_lo = 0.0, com_hi = 0.0;         // [m]
  Matrix3d unit_inertia = Matrix3d::Zero();  // the shape's inertia per kg [m^2]

  /// Reads the canonical keys of a random load schedule for `arm`.
  static RandomLoadRanges FromCanonical(const nlohmann::json& canonical, const sim::ArmModel& arm);
  /// One draw: the mass, then the centre of mass.
  sim::Payload Draw(Rng* rng, const std::string& name) const;
};

class LoadSchedule {
 public:
  LoadSchedule(const nlohmann::json& canonical, const sim::ArmModel& arm, std::uint64_t seed);

  /// Advances to time t (one call per control step, t increasing). Returns true when the
  /// payloads changed (and on the first call).
  bool Advance(double t, double dt);

  const std::vector<sim::Payload>& payloads() const { return current_; }
  /// The discrete context index (position in the schedule's payload list), or -1 for
  /// continuous schedules.
  int context() const { return context_; }
  /// Number of discrete contexts (1 for static, 2 for sudden, K for switching, 0 continuous,
  /// random_static and random_switch_continuous).
  int num_contexts() const { return static_cast<int>(contexts_.size()); }
  const std::string& context_name(int k) const { return names_[k]; }
  const std::vector<sim::Payload>& context_payloads(int k) const { return contexts_[k]; }
  /// Total mass currently mounted [kg].
  double mass() const;
  /// Every link any payload of this schedule can sit on.
  std::vector<int> links() const;
  bool switches() const {
    return type_ == "random_switch" || type_ == "sudden" || type_ == "random_switch_continuous";
  }
  const std::string& type() const { return type_; }

 private:
  std::string type_;
  std::vector<std::vector<sim::Payload>> contexts_;
  std::vector<std::string> names_;
  std::vector<sim::Payload> current_;
  int context_ = -1;
  bool started_ = false;
  double switch_probability_ = 0.0, min_dwell_ = 0.0, last_switch_ = 0.0, switch_time_ = 0.0;
  double switch_interval_ = 0.0, next_draw_ = 0.0;  // 0: a draw every step
  // continuous
  sim::Payload base_;
  double mass_ = 0.0, mass_min_ = 0.0, mass_max_ = 0.0, rate_ = 0.0, update_period_ = 0.01,
         next_update_ = 0.0;
  Rng rng_;
  // random loads
  RandomLoadRanges ranges_;
  int draws_ = 0;  // loads drawn so far
  Rng draw_rng_;
};

}  // namespace adb::harness
