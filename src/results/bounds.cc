#include "results/bounds.h"

namespace adb::results {

using nlohmann::json;

std::string MethodBound::Label() const {
  switch (kind) {
    case BoundKind::kFeedbackOnly:
      return "feedback only";
    case BoundKind::kPrivileged:
      return what.empty() ? "privileged" : "privileged: " + what;
    case BoundKind::kNone:
      break;
  }
  return "";
}

const char* MethodBound::Id() const {
  switch (kind) {
    case BoundKind::kFeedbackOnly:
      return "feedback-only";
    case BoundKind::kPrivileged:
      return "privileged";
    case BoundKind::kNone:
      break;
  }
  return "";
}

MethodBound BoundByName(const std::string& method_name) {
  if (method_name == "pd") return {BoundKind::kFeedbackOnly, ""};
  if (method_name == "oracle") return {BoundKind::kPrivileged, "true dynamics"};
  return {};
}

MethodBound CellBound(const json& costs, const std::string& method_name) {
  // no costs recorded: the method's name decides
  if (!costs.is_object()) return BoundByName(method_name);
  const json privileged = costs.value("privileged", json());
  if (privileged.is_boolean() && privileged.get<bool>()) {
    const json by = costs.value("privileged_by", json());
    return {BoundKind::kPrivileged, by.is_string() ? by.get<std::string>() : ""};
  }
  const json feedback_only = costs.value("feedback_only", json());
  if (feedback_only.is_boolean()) {
    return feedback_only.get<bool>() ? MethodBound{BoundKind::kFeedbackOnly, ""} : MethodBound{};
  }
  // costs written before feedback_only existed
  const MethodBound by_name = BoundByName(method_name);
  return by_name.kind == BoundKind::kFeedbackOnly ? by_name : MethodBound{};
}

MethodBound CellBound(const json& cell) {
  std::string name;
  if (cell.contains("config") && cell.at("config").contains("method") &&
      cell.at("config").at("method").is_object() &&
      cell.at("config").at("method").value("name", json()).is_string()) {
    name = cell.at("config").at("method").at("name").get<std::string>();
  } else if (cell.contains("labels") && cell.at("labels").value("method", json()).is_string()) {
    name = cell.at("labels").at("method").get<std::string>();
  }
  return CellBound(cell.value("costs", json()), name);
}

MethodBound CellBound(const CellDocument& cell) {
  std::string name = cell.labels.method;
  if (cell.config.is_object() && cell.config.contains("method") &&
      cell.config.at("method").is_object() &&
      cell.config.at("method").value("name", json()).is_string()) {
    name = cell.config.at("method").at("name").get<std::string>();
  }
  return CellBound(cell.costs, name);
}

MethodBound CombineBounds(const MethodBound& a, const MethodBound& b) {
  if (a.kind == BoundKind::kPrivileged && b.kind == BoundKind::kPrivileged) {
    MethodBound out = a;
    // the distinct `what`s, in the order met
    std::string rest = b.what;
    while (!rest.empty()) {
      const std::size_t sep = rest.find("; ");
      const std::string part = rest.substr(0, sep);
      rest = sep == std::string::npos ? "" : rest.substr(sep + 2);
      bool seen = false;
      std::string have = out.what;
      while (!have.empty() && !seen) {
        const std::size_t s = have.find("; ");
        seen = have.substr(0, s) == part;
        have = s == std::string::npos ? "" : have.substr(s + 2);
      }
      if (!seen && !part.empty()) out.what += (out.what.empty() ? "" : "; ") + part;
    }
    return out;
  }
  if (a.kind == BoundKind::kPrivileged) return a;
  if (b.kind == BoundKind::kPrivileged) return b;
  if (a.kind == BoundKind::kFeedbackOnly) return a;
  return b;
}

std::map<std::string, MethodBound> MethodBounds(std::span<const json> cells) {
  std::map<std::string, MethodBound> out;
  for (const json& c : cells) {
    if (!c.contains("labels") || !c.at("labels").value("method", json()).is_string()) continue;
    const std::string label = c.at("labels").at("method").get<std::string>();
    const MethodBound b = CellBound(c);
    const auto it = out.find(label);
    out[label] = it == out.end() ? b : CombineBounds(it->second, b);
  }
  return out;
}

}  // namespace adb::results
