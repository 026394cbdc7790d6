#include "harness/method.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <sstream>

#include "common/config_error.h"
#include "harness/cell.h"
#include "harness/load_schedule.h"

namespace adb::harness {
namespace {

// same JSON kind: numbers of any representation count as one kind, except that an integer
// default also demands an integer
bool SameKind(const nlohmann::json& def, const nlohmann::json& v) {
  if (def.is_null()) return true;
  if (def.is_number_integer() || def.is_number_unsigned())
    return v.is_number_integer() || v.is_number_unsigned();
  if (def.is_number()) return v.is_number();
  return def.type() == v.type();
}

std::string KindName(const nlohmann::json& def) {
  if (def.is_number_integer() || def.is_number_unsigned()) return "an integer";
  if (def.is_number()) return "a number";
  if (def.is_boolean()) return "a boolean";
  if (def.is_string()) return "a string";
  if (def.is_array()) return "an array";
  if (def.is_object()) return "an object";
  return "a value";
}

// a bound as it reads in messages: 1 as "1", 0.25 as "0.25"
std::string BoundString(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

}  // namespace

ParamSpec Bool(std::string name, bool default_value, std::string description) {
  return {std::move(name), default_value, std::move(description), {}};
}

ParamSpec IntAtLeast(std::string name, int default_value, int min, std::string description) {
  if (default_value < min) throw std::logic_error("parameter '" + name + "': default below min");
  return {std::move(name), default_value, std::move(description),
          [min](const nlohmann::json& v) -> std::string {
            constexpr int kMax = std::numeric_limits<int>::max();
            const bool too_big = v.is_number_unsigned() ? v.get<std::uint64_t>() > kMax
                                                        : v.get<std::int64_t>() > kMax;
            if (!too_big && v.get<std::int64_t>() < min) {
              return "must be at least " + std::to_string(min) + ", got " + v.dump();
            }
            if (too_big) {
              return "must be at most " + std::to_string(std::numeric_limits<int>::max()) +
                     ", got " + v.dump();
            }
            return "";
          }};
}

ParamSpec PositiveNumber(std::string name, double default_value, std::string description) {
  if (!(default_value > 0.0)) throw std::logic_error("parameter '" + name + "': default not > 0");
  return {std::move(name), default_value, std::move(description),
          [](const nlohmann::json& v) -> std::string {
            const double x = v.get<double>();
            return std::isfinite(x) && x > 0.0 ? "" : "must be positive, got " + v.dump();
          }};
}

int DurationSteps(const std::string& name, double seconds, double dt, long limit_steps,
                  const std::string& span) {
  const std::string path = "method.params." + name;
  const double steps = seconds / dt;
  char buf[256];
  if (!(steps >= 1.0 - 1e-9)) {
    std::snprintf(buf, sizeof buf, "%.6g s is shorter than a control step (episode.dt, %.6g s)",
                  seconds, dt);
    throw ConfigError("", path, buf);
  }
  if (limit_steps > 0 && !(steps <= static_cast<double>(limit_steps) * (1.0 + 1e-9))) {
    std::snprintf(buf, sizeof buf, "%.6g s is longer than %s (%.6g s)", seconds, span.c_str(),
                  static_cast<double>(limit_steps) * dt);
    throw ConfigError("", path, buf);
  }
  const double rounded = std::max(1.0, std::round(steps));
  if (!(rounded <= std::numeric_limits<int>::max())) {
    std::snprintf(buf, sizeof buf, "%.6g s is more control steps than an int counts", seconds);
    throw ConfigError("", path, buf);
  }
  return static_cast<int>(rounded);
}

std::string ToString(const Interval& range) {
  return std::string(range.lo_open ? "(" : "[") + BoundString(range.lo) + ", " +
         BoundString(range.hi) + (range.hi_open ? ")" : "]");
}

ParamSpec NumberInRange(std::string name, double default_value, Interval range,
                        std::string description) {
  const auto inside = [range](double x) {
    return (range.lo_open ? x > range.lo : x >= range.lo) &&
           (range.hi_open ? x < range.hi : x <= range.hi);
  };
  if (!inside(default_value)) throw std::logic_error("parameter '" + name + "': default outside");
  return {std::move(name), default_value, std::move(description),
          [range, inside](const nlohmann::json& v) -> std::string {
            if (inside(v.get<double>())) return "";
            return "must be in " + ToString(range) + ", got " + v.dump();
          }};
}

std::string NotOneOfMessage(const std::vector<std::string>& allowed, const nlohmann::json& v) {
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "\"" : " or \"") + a + "\"";
  return "must be " + list + ", got " + v.dump();
}

ParamSpec OneOf(std::string name, std::string default_value, std::vector<std::string> allowed,
                std::string description) {
  if (std::find(allowed.begin(), allowed.end(), default_value) == allowed.end()) {
    throw std::logic_error("parameter '" + name + "': default not among the allowed values");
  }
  return {std::move(name), std::move(default_value), std::move(description),
          [allowed = std::move(allowed)](const nlohmann::json& v) -> std::string {
            if (std::find(allowed.begin(), allowed.end(), v.get<std::string>()) != allowed.end()) {
              return "";
            }
            return NotOneOfMessage(allowed, v);
          }};
}

ParamSpec JsonObject(std::string name, std::string description) {
  return {std::move(name), nlohmann::json::object(), std::move(description), {}};
}

ParamSpec PayloadList(std::string name, std::vector<std::string> default_names, int min_count,
                      std::string description) {
  ParamSpec spec{std::move(name), nlohmann::json(default_names), std::move(description),
                 [min_count](const nlohmann::json& v) -> std::string {
                   if (static_cast<int>(v.size()) < min_count) {
                     return "must list at least " + std::to_string(min_count) + " payloads, got " +
                            std::to_string(v.size());
                   }
                   for (std::size_t i = 0; i < v.size(); ++i) {
                     if (!v[i].is_string() && !v[i].is_object()) {
                       return "[" + std::to_string(i) +
                              "]: must be a payload name or a payload object, got " + v[i].dump();
                     }
                   }
                   return "";
                 }};
  spec.payloads = true;
  return spec;
}

const char* ToString(CellStatus status) {
  switch (status) {
    case CellStatus::kOk:
      return "ok";
    case CellStatus::kDiverged:
      return "diverged";
    case CellStatus::kFailed:
      return "failed";
  }
  return "failed";
}

void MethodRegistry::Register(MethodInfo info) {
  if (Find(info.name) != nullptr)
    throw std::logic_error("method '" + info.name + "' registered twice");
  methods_.push_back(std::move(info));
}

const MethodInfo* MethodRegistry::Find(const std::string& name) const {
  for (const MethodInfo& m : methods_) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::vector<std::string> MethodRegistry::Names() const {
  std::vector<std::string> names;
  for (const MethodInfo& m : methods_) names.push_back(m.name);
  return names;
}

nlohmann::json MethodRegistry::ValidateParams(const MethodInfo& info, const nlohmann::json& params,
                                              const std::string& file,
                                              const std::string& path) const {
  if (!params.is_null() && !params.is_object()) {
    throw ConfigError(file, path + ".params", "must be an object, got " + params.dump());
  }
  nlohmann::json out = nlohmann::json::object();
  for (const ParamSpec& p : info.params) {
    if (!p.optional) out[p.name] = p.default_value;
  }
  if (params.is_object()) {
    for (const auto& [key, value] : params.items()) {
      const auto spec = std::find_if(info.params.begin(), info.params.end(),
                                     [&](const ParamSpec& p) { return p.name == key; });
      const std::string where = path + ".params." + key;
      if (spec == info.params.end()) {
        std::string allowed;
        for (const ParamSpec& p : info.params) allowed += (allowed.empty() ? "" : ", ") + p.name;
        throw ConfigError(file, where,
                          "unknown parameter of method '" + info.name +
                              "' (allowed: " + (allowed.empty() ? "none" : allowed) + ")");
      }
      if (!spec->any_kind && !SameKind(spec->default_value, value)) {
        throw ConfigError(file, where,
                          "must be " + KindName(spec->default_value) + ", got " + value.dump());
      }
      if (spec->check) {
        const std::string err = spec->check(value);
        if (!err.empty()) throw ConfigError(file, where, err);
      }
      out[key] = value;
    }
  }
  if (info.check_all) {
    const std::string err = info.check_all(out);
    if (!err.empty()) throw ConfigError(file, path + ".params", err);
  }
  return out;
}

std::string MethodLabel(const std::string& name, const nlohmann::json& given_params) {
  if (!given_params.is_object() || given_params.empty()) return name;
  std::string label = name + "[";
  bool first = true;
  for (const auto& [key, value] : given_params.items()) {  // nlohmann objects are sorted
    if (!first) label += ",";
    first = false;
    label += key + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
  }
  return label + "]";
}

void Privilege(MethodCosts* costs, const std::string& what) {
  costs->privileged = true;
  if (what.empty() || costs->privileged_by.find(what) != std::string::npos) return;
  if (!costs->privileged_by.empty()) costs->privileged_by += "; ";
  costs->privileged_by += what;
}

nlohmann::json ToJson(const MethodCosts& costs) {
  return {{"labeled_data",
           {{"periods", costs.labeled_periods},
            {"seconds", costs.labeled_seconds},
            {"conditions", costs.conditions}}},
          {"unlabeled_data",
           {{"periods", costs.unlabeled_periods}, {"seconds", costs.unlabeled_seconds}}},
          {"labeled", costs.labeled_periods > 0.0},
          {"online", costs.online},
          {"privileged", costs.privileged},
          {"privileged_by", costs.privileged ? nlohmann::json(costs.privileged_by) : nullptr},
          {"feedback_only", costs.feedback_only},
          {"models", costs.models},
          {"parameters", costs.parameters}};
}

MethodCosts TrainingDataCosts(const std::vector<TrainingRequest>& phases, long period_steps,
                              double dt) {
  MethodCosts c;
  const double period_s = static_cast<double>(period_steps) * dt;
  std::vector<std::vector<sim::Payload>> conditions;
  for (const TrainingRequest& r : phases) {
    if (r.unlabeled_schedule) {
      c.unlabeled_periods += r.iterations;
      c.unlabeled_seconds += r.iterations * period_s;
      continue;
    }
    c.labeled_periods += r.iterations;
    c.labeled_seconds += r.iterations * period_s;
    const auto same = [&](const std::vector<sim::Payload>& other) {
      if (other.size() != r.payloads.size()) return false;
      for (std::size_t i = 0; i < other.size(); ++i) {
        const sim::Payload& a = other[i];
        const sim::Payload& b = r.payloads[i];
        if (a.link != b.link || a.inertia.mass != b.inertia.mass ||
            a.inertia.com != b.inertia.com || a.inertia.inertia != b.inertia.inertia) {
          return false;
        }
      }
      return true;
    };
    if (std::none_of(conditions.begin(), conditions.end(), same)) conditions.push_back(r.payloads);
  }
  c.conditions = static_cast<int>(conditions.size());
  return c;
}

std::string DiscreteContextsApplicability(const nlohmann::json& load) {
  const std::string type = load.value("type", "");
  if (!IsContinuousSchedule(type)) return "";
  return "works on discrete contexts; the " + type + " load schedule has none";
}

std::vector<nlohmann::json> LoadContexts(const nlohmann::json& load) {
  const std::string type = load.value("type", "");
  if (type == "static") return {load.value("payload", nlohmann::json())};
  if (type == "sudden") {
    return {load.value("before", nlohmann::json()), load.value("after", nlohmann::json())};
  }
  if (type == "random_switch") {
    const nlohmann::json payloads = load.value("payloads", nlohmann::json::array());
    return {payloads.begin(), payloads.end()};
  }
  return {};
}

bool SameLoad(const nlohmann::json& a, const nlohmann::json& b) {
  const auto empty = [](const nlohmann::json& p) {
    return p.is_null() || (p.is_string() && p.get<std::string>() == "none") ||
           (p.is_object() && p.contains("mass") && p.at("mass").is_number() &&
            p.at("mass").get<double>() == 0.0);
  };
  if (empty(a) || empty(b)) return empty(a) && empty(b);
  if (!a.is_object() || !b.is_object()) return a == b;
  nlohmann::json x = a, y = b;
  x.erase("name");
  y.erase("name");
  x.erase("description");
  y.erase("description");
  return x == y;
}

}  // namespace adb::harness
