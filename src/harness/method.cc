#include "harness/method.h"

#include <algorithm>

#include "common/config_error.h"
#include "harness/cell.h"

namespace adb::harness {
namespace {

// same JSON kind: numbers of any representation count as one kind, except that an integer
// default also demands an integer
bool SameKind(const nlohmann::json& def, const nlohmann::json& v) {
  if (def.is_null()) return true;
  if (def.is_number_integer() || def.is_number_unsigned()) return v.is_number_integer() || v.is_number_unsigned();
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

}  // namespace

const char* ToString(CellStatus status) {
  switch (status) {
    case CellStatus::kOk: return "ok";
    case CellStatus::kDiverged: return "diverged";
    case CellStatus::kFailed: return "failed";
  }
  return "failed";
}

void MethodRegistry::Register(MethodInfo info) {
  if (Find(info.name) != nullptr) throw std::logic_error("method '" + info.name + "' registered twice");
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
  for (const ParamSpec& p : info.params) out[p.name] = p.default_value;
  if (params.is_object()) {
    for (const auto& [key, value] : params.items()) {
      const auto spec = std::find_if(info.params.begin(), info.params.end(),
                                     [&](const ParamSpec& p) { return p.name == key; });
      const std::string where = path + ".params." + key;
      if (spec == info.params.end()) {
        std::string allowed;
        for (const ParamSpec& p : info.params) allowed += (allowed.empty() ? "" : ", ") + p.name;
        throw ConfigError(file, where,
                          "unknown parameter of method '" + info.name + "' (allowed: " +
                              (allowed.empty() ? "none" : allowed) + ")");
      }
      if (!SameKind(spec->default_value, value)) {
        throw ConfigError(file, where, "must be " + KindName(spec->default_value) + ", got " + value.dump());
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

}  // namespace adb::harness
