#include "harness/load_schedule.h"

#include <algorithm>
#include <cmath>

#include "common/check.h"

namespace adb::harness {

using nlohmann::json;

std::vector<sim::Payload> AttachCanonicalPayload(const sim::ArmModel& arm, const json& p) {
  if (p.is_null()) return {};
  sim::PayloadSpec spec;
  spec.name = p.at("name").get<std::string>();
  spec.frame = p.at("link").get<std::string>();
  spec.inertia.mass = p.at("mass").get<double>();
  const json& c = p.at("com");
  spec.inertia.com = Vector3d(c[0].get<double>(), c[1].get<double>(), c[2].get<double>());
  const json& I = p.at("inertia");
  spec.inertia.inertia << I[0].get<double>(), I[1].get<double>(), I[2].get<double>(),
      I[1].get<double>(), I[3].get<double>(), I[4].get<double>(), I[2].get<double>(),
      I[4].get<double>(), I[5].get<double>();
  return {sim::AttachPayload(arm, spec, "", "payload")};
}

bool IsContinuousSchedule(const std::string& type) {
  return type == "continuous" || type == "random_static" || type == "random_switch_continuous";
}

int RandomLoadLink(const sim::ArmModel& arm, const json& link) {
  if (link.is_number_integer()) {
    const long long k = link.get<long long>();
    if (k == -1) return arm.nq - 1;
    return k >= 0 && k < arm.nq ? static_cast<int>(k) : -1;
  }
  if (link.is_string()) return arm.FindLink(link.get<std::string>());
  return -1;
}

RandomLoadRanges RandomLoadRanges::FromCanonical(const json& canonical, const sim::ArmModel& arm) {
  RandomLoadRanges r;
  r.link = RandomLoadLink(arm, canonical.at("link"));
  ADB_THROW_UNLESS_MSG(r.link >= 0, "random load link not on the robot");
  r.mass_lo = canonical.at("mass")[0].get<double>();
  r.mass_hi = canonical.at("mass")[1].get<double>();
  const std::string axis = canonical.at("com_axis").get<std::string>();
  r.com_axis = axis == "x" ? 0 : axis == "y" ? 1 : 2;
  r.com_lo = canonical.at("com")[0].get<double>();
  r.com_hi = canonical.at("com")[1].get<double>();
  r.unit_inertia = sim::ShapeInertia(canonical.at("shape"), 1.0, "", "shape");
  return r;
}

sim::Payload RandomLoadRanges::Draw(Rng* rng, const std::string& name) const {
  sim::Payload p;
  p.name = name;
  p.link = link;
  // the mass first, then the centre of mass: a fixed number of draws per load
  p.inertia.mass = rng->Uniform(mass_lo, mass_hi);
  p.inertia.com = Vector3d::Zero();
  p.inertia.com[com_axis] = rng->Uniform(com_lo, com_hi);
  // a uniform solid: its inertia scales with the mass
  p.inertia.inertia = p.inertia.mass * unit_inertia;
  return p;
}

LoadSchedule::LoadSchedule(const json& canonical, const sim::ArmModel& arm, std::uint64_t seed)
    : type_(canonical.at("type").get<std::string>()),
      rng_(seed, "load_schedule"),
      draw_rng_(seed, "load_draw") {
  auto add = [&](const json& p) {
    contexts_.push_back(AttachCanonicalPayload(arm, p));
    names_.push_back(p.is_null() ? "none" : p.at("name").get<std::string>());
  };
  if (type_ == "static") {
    add(canonical.at("payload"));
  } else if (type_ == "random_switch") {
    for (const json& p : canonical.at("payloads")) add(p);
    switch_probability_ = canonical.at("switch_probability").get<double>();
    min_dwell_ = canonical.at("min_dwell").get<double>();
    const json& interval = canonical.value("switch_interval", json(nullptr));
    switch_interval_ = interval.is_number() ? interval.get<double>() : 0.0;
    context_ = canonical.at("initial").get<int>();
  } else if (type_ == "sudden") {
    add(canonical.at("before"));
    add(canonical.at("after"));
    switch_time_ = canonical.at("time").get<double>();
  } else if (type_ == "continuous") {
    const std::vector<sim::Payload> b = AttachCanonicalPayload(arm, canonical.at("payload"));
    ADB_THROW_UNLESS(b.size() == 1);
    base_ = b[0];
    mass_min_ = canonical.at("mass_min").get<double>();
    mass_max_ = canonical.at("mass_max").get<double>();
    rate_ = canonical.at("mass_rate").get<double>();
    mass_ = canonical.at("initial_mass").get<double>();
    update_period_ = canonical.at("update_period").get<double>();
  } else if (type_ == "random_static") {
    ranges_ = RandomLoadRanges::FromCanonical(canonical, arm);
  } else if (type_ == "random_switch_continuous") {
    ranges_ = RandomLoadRanges::FromCanonical(canonical, arm);
    switch_probability_ = canonical.at("switch_probability").get<double>();
    min_dwell_ = canonical.at("min_dwell").get<double>();
    const json& interval = canonical.at("switch_interval");
    switch_interval_ = interval.is_number() ? interval.get<double>() : 0.0;
  } else {
    throw std::invalid_argument("unknown load schedule type '" + type_ + "'");
  }
  if (context_ < 0 && num_contexts() > 0) context_ = 0;
}

bool LoadSchedule::Advance(double t, double dt) {
  bool changed = !started_;
  if (type_ == "random_static" || type_ == "random_switch_continuous") {
    // random loads: the first on the first call, then (switching) at random_switch's clock
    bool draw_load = !started_;
    if (type_ == "random_switch_continuous" && !started_) {
      next_draw_ = t + switch_interval_;
      last_switch_ = t;
    } else if (type_ == "random_switch_continuous") {
      const bool draw = switch_interval_ <= 0.0 || t >= next_draw_ - 0.5 * dt;
      while (draw && switch_interval_ > 0.0 && next_draw_ - 0.5 * dt <= t) {
        next_draw_ += switch_interval_;
      }
      const double u = draw ? rng_.Uniform(0.0, 1.0) : 1.0;
      if (draw && u < switch_probability_ && t - last_switch_ >= min_dwell_) {
        last_switch_ = t;
        draw_load = true;
      }
    }
    started_ = true;
    if (draw_load) {
      current_ = {ranges_.Draw(&draw_rng_, "random_" + std::to_string(draws_))};
      ++draws_;
    }
    return draw_load;
  }
  if (type_ == "random_switch" && !started_) {
    next_draw_ = t + switch_interval_;
  } else if (type_ == "random_switch") {
    // one draw per step (or per switch interval, on the first step at or after each multiple
    // of it: half a step of slack absorbs the rounding of t), so the sequence depends only on
    // the seed and the step count
    const bool draw = switch_interval_ <= 0.0 || t >= next_draw_ - 0.5 * dt;
    while (draw && switch_interval_ > 0.0 && next_draw_ - 0.5 * dt <= t)
      next_draw_ += switch_interval_;
    const double u = draw ? rng_.Uniform(0.0, 1.0) : 1.0;
    if (u < switch_probability_ && t - last_switch_ >= min_dwell_) {
      const int k = num_contexts();
      int next = static_cast<int>(rng_.Index(k - 1));
      if (next >= context_) ++next;
      context_ = next;
      last_switch_ = t;
      changed = true;
    }
  } else if (type_ == "sudden") {
    const int want = t >= switch_time_ ? 1 : 0;
    if (want != context_) {
      context_ = want;
      changed = true;
    }
  } else if (type_ == "continuous") {
    if (t >= next_update_) {
      if (started_) {
        mass_ += rate_ * std::sqrt(update_period_) * rng_.Gaussian();
        // reflect into [mass_min, mass_max]
        for (int k = 0; k < 4 && (mass_ < mass_min_ || mass_ > mass_max_); ++k) {
          if (mass_ < mass_min_) mass_ = 2 * mass_min_ - mass_;
          if (mass_ > mass_max_) mass_ = 2 * mass_max_ - mass_;
        }
        mass_ = std::clamp(mass_, mass_min_, mass_max_);
      }
      next_update_ += update_period_;
      sim::Payload p = base_;
      const double ratio = base_.inertia.mass > 0.0 ? mass_ / base_.inertia.mass : 0.0;
      p.inertia.mass = mass_;
      p.inertia.inertia = base_.inertia.inertia * ratio;
      current_ = {p};
      started_ = true;
      return true;
    }
    return changed;
  }
  started_ = true;
  if (changed) current_ = contexts_[context_];
  return changed;
}

double LoadSchedule::mass() const {
  double m = 0.0;
  for (const sim::Payload& p : current_) m += p.inertia.mass;
  return m;
}

std::vector<int> LoadSchedule::links() const {
  std::vector<int> out;
  auto add = [&](int l) {
    if (std::find(out.begin(), out.end(), l) == out.end()) out.push_back(l);
  };
  for (const auto& c : contexts_) {
    for (const sim::Payload& p : c) add(p.link);
  }
  if (type_ == "continuous") add(base_.link);
  if (type_ == "random_static" || type_ == "random_switch_continuous") add(ranges_.link);
  return out;
}

}  // namespace adb::harness
