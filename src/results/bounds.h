#pragma once

/// @file
/// Which methods are bounds rather than learned methods, decided once, from the cells, for the
/// report's every section and for `adaptbench compare`.
///
/// A method is a bound when its cells say so:
/// - **privileged** (`costs.privileged`): it uses what a real controller could not know — the
///   true dynamics or payloads, the true regressor, the true context, data of the test
///   condition itself (`costs.privileged_by` says what). A lower bound on error, whatever the
///   method's name: `oracle`, `spgp-test`, `adaptive-analytic`, and every variant of a learned
///   method run with something privileged (`multi-model` with `models: true`, `augmented` with
///   `context: true`, ...);
/// - **feedback only** (`costs.feedback_only`): it has no model and applies feedback alone
///   (`pd`): what no model gives, the upper bound on error.
/// Cells that record no costs, or costs without `feedback_only` (written before it existed),
/// fall back on the method's name: `pd` is feedback only, `oracle` privileged (the true
/// dynamics); any other method of such cells counts as learned.
///
/// A method label is a bound when any of its cells is (privileged before feedback only): a bound
/// on one robot or load is never ranked among the learned on another.

#include <map>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "results/document.h"

namespace adb::results {

/// What kind of bound a method is.
enum class BoundKind {
  kNone,          ///< a learned method (or an estimator): ranked among the learned
  kFeedbackOnly,  ///< no model, feedback alone: the upper bound on error
  kPrivileged,    ///< knows what a real controller could not: a lower bound on error
};

/// A method's (or one cell's) bound.
struct MethodBound {
  BoundKind kind = BoundKind::kNone;
  /// kPrivileged: what it knows (costs.privileged_by, distinct ones joined by "; "), "" when the
  /// cells do not say.
  std::string what;

  bool is_bound() const { return kind != BoundKind::kNone; }
  /// For display: "feedback only", "privileged: <what>" ("privileged" when `what` is empty);
  /// "" for a learned method.
  std::string Label() const;
  /// For data attributes and CSV: "feedback-only", "privileged" or "".
  const char* Id() const;
};

/// The bound a cell declares (a cell's JSON as in cells/<id>.json, or its fields): from
/// `costs`, else from the method's name (`config.method.name`, else the method label).
MethodBound CellBound(const nlohmann::json& costs, const std::string& method_name);
MethodBound CellBound(const nlohmann::json& cell);
MethodBound CellBound(const CellDocument& cell);

/// The bound of a method over several cells: privileged when either is (the `what`s joined),
/// else feedback only when either is, else none.
MethodBound CombineBounds(const MethodBound& a, const MethodBound& b);

/// Per method label (labels.method), the bound over its cells (JSON documents).
std::map<std::string, MethodBound> MethodBounds(std::span<const nlohmann::json> cells);

/// The bound of a method label known by name only (a summary group without cells): `pd`
/// feedback only, `oracle` privileged, others none — the fallback above.
MethodBound BoundByName(const std::string& method_name);

}  // namespace adb::results
