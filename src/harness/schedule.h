#pragma once

/// @file
/// The order in which a sweep runs its cells and what it expects them to cost: cells start
/// longest-expected-first, so that the last to finish are short ones and no worker idles while
/// one long cell runs alone; the progress line's ETA comes from the same estimates.
///
/// A cell's expected CPU time is its test episode's simulated time times the CPU seconds per
/// simulated second of its method on an arm of its joint count (EstimateCellCost). The costs
/// that cells of the same configuration recorded in the result directory (timing.cpu_s) replace
/// the estimate, and scale the estimates of the other cells of their robot and method.

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace adb::harness {

/// Expected CPU time of a cell [s] from its canonical configuration (cell.h).
using CellCostModel = std::function<double(const nlohmann::json& config)>;

/// The built-in model: iterations × period of the test episode [s] × the measured CPU seconds
/// per simulated second of the method on the arm (interpolated in the joint count between the
/// 3- and 7-joint arms; a method not measured counts as the dearest one), times the measured
/// factors of random switching and of sensor noise. Always > 0.
double EstimateCellCost(const nlohmann::json& config);

/// Whether the model has measured rates of the method (registry name).
bool HasMeasuredRate(const std::string& method);

/// What is known of a cell's cost before it runs.
struct CellCost {
  double estimate = 0.0;   // of the model [s]
  double recorded = -1.0;  // timing.cpu_s of an earlier run of the same configuration, or < 0
  int group = 0;           // cells of one robot and method share a group
};

/// The expected cost of each cell [s]: its recorded cost when it has one, else its estimate
/// times the ratio of recorded to estimated cost over the recorded cells of its group (1 when
/// the group has none).
std::vector<double> ExpectedCosts(const std::vector<CellCost>& cells);

/// The positions 0..cost.size()-1 ordered by decreasing cost, ties in increasing position.
std::vector<std::size_t> LongestFirst(const std::vector<double>& cost);

}  // namespace adb::harness
