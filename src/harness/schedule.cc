#include "harness/schedule.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <string>

namespace adb::harness {
namespace {

using nlohmann::json;

// CPU seconds per simulated second of the test episode, by method, on the 3-joint arm (arm3)
// and the 7-joint arm (iiwa14), of a static or sudden load without sensor noise; and the factors
// by which random switching and sensor noise multiply it (a learner grows more receptive
// fields). Measured: timing.cpu_s / (iterations × period), means over seeds and loads, with
// `adaptbench run --jobs 2`: pd, oracle and lwpr on assets/sweeps/default.json (10 iterations),
// the others on assets/sweeps/compare-all.json (6 iterations, 3 training periods per labeled
// condition: training phases are included, so a method that trains more costs more per test
// second; a drifting load costs what a static one does). multi-model and em-separation apply to
// switching loads alone: their base rates are those of random switching.
// Random switching with a least dwell of a trajectory period or more ("settled": the default
// sweep's switch_3_settled dwells 4 periods) switches seldom, and a learner grows few receptive
// fields more than under a static load: lwpr on iiwa14 costs x1.09 its static rate there
// (measured on assets/sweeps/default.json, 12 iterations, --jobs 2: timing.cpu_s 0.0184 against
// 0.0169 per simulated second), not the x3.37 of unrestricted switching. With the x3.37 the
// longest-first sweep starts with those cells, finishes them at 2.5x less than expected of the
// rest, and the ETA scaled by them read half the remaining time.
struct MethodRate {
  const char* method;
  double nq3, nq7;                // [CPU s / simulated s]
  double switching3, switching7;  // factor of a random_switch load
  double noisy3, noisy7;          // factor of sensor noise
  double settled3, settled7;      // factor of a random_switch load with a dwell >= 1 period
};
constexpr MethodRate kRates[] = {
    {"pd", 0.0035, 0.0056, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0},
    {"oracle", 0.0044, 0.0073, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0},
    {"lwpr", 0.0061, 0.0169, 1.16, 3.37, 1.11, 1.96, 1.0, 1.09},
    {"multi-model", 0.0191, 0.0618, 1.0, 1.0, 1.08, 2.31, 1.0, 1.0},
    {"em-separation", 0.0595, 0.266, 1.0, 1.0, 1.05, 2.60, 1.0, 1.0},
    {"augmented", 0.0133, 0.0226, 0.95, 0.90, 1.0, 2.2, 0.95, 0.90},
    {"load-est", 0.0420, 0.090, 0.92, 0.86, 1.0, 2.3, 0.92, 0.86},
    {"load-est-unlabeled", 0.0400, 0.083, 0.96, 0.91, 1.04, 2.5, 0.96, 0.91},
    {"adaptive-analytic", 0.0172, 0.0328, 1.0, 1.0, 1.03, 1.03, 1.0, 1.0},
    {"pidm", 0.0215, 0.0485, 1.0, 1.0, 1.02, 1.03, 1.0, 1.0},
    {"spgp-test", 0.0174, 0.050, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0},
};

// linear in the joint count through the two measured arms, never below the smaller value
double InJoints(double nq, double at3, double at7) {
  return std::max(std::min(at3, at7), at3 + (at7 - at3) * (nq - 3.0) / 4.0);
}

// a number of a configuration, or `fallback`
double Number(const json& j, const char* key, double fallback) {
  return j.is_object() && j.contains(key) && j.at(key).is_number() ? j.at(key).get<double>()
                                                                   : fallback;
}

}  // namespace

double EstimateCellCost(const json& config) {
  const json& robot = config.contains("robot") ? config.at("robot") : json();
  const json& episode = config.contains("episode") ? config.at("episode") : json();
  const json& method = config.contains("method") ? config.at("method") : json();
  const std::string name =
      method.is_object() && method.contains("name") && method.at("name").is_string()
          ? method.at("name").get<std::string>()
          : std::string();
  // the method's rate, the dearest one for a method not measured
  const MethodRate* rate = nullptr;
  for (const MethodRate& r : kRates) {
    if (name == r.method) rate = &r;
  }
  if (rate == nullptr) {
    rate =
        &*std::max_element(std::begin(kRates), std::end(kRates),
                           [](const MethodRate& a, const MethodRate& b) { return a.nq7 < b.nq7; });
  }
  const double nq = Number(robot, "nq", 7.0);
  double per_s = InJoints(nq, rate->nq3, rate->nq7);
  const json& load = config.contains("load") ? config.at("load") : json();
  if (load.is_object() && load.value("type", "") == "random_switch") {
    // a least dwell of a trajectory period or more: seldom switching
    const bool settled = Number(load, "min_dwell_periods", 0.0) >= 1.0 ||
                         Number(load, "min_dwell", 0.0) >= Number(robot, "period", 4.0);
    per_s *= settled ? InJoints(nq, rate->settled3, rate->settled7)
                     : InJoints(nq, rate->switching3, rate->switching7);
  }
  const json& noise = config.contains("noise") ? config.at("noise") : json();
  if (Number(noise, "q", 0.0) > 0.0 || Number(noise, "qd", 0.0) > 0.0 ||
      Number(noise, "tau", 0.0) > 0.0) {
    per_s *= InJoints(nq, rate->noisy3, rate->noisy7);
  }
  const double simulated = Number(episode, "iterations", 20.0) * Number(robot, "period", 4.0);
  return std::max(1e-6, per_s * simulated);
}

bool HasMeasuredRate(const std::string& method) {
  return std::any_of(std::begin(kRates), std::end(kRates),
                     [&](const MethodRate& r) { return method == r.method; });
}

std::vector<double> ExpectedCosts(const std::vector<CellCost>& cells) {
  // the ratio of recorded to estimated cost in each group
  std::map<int, std::pair<double, double>> sums;  // group -> (recorded, estimated)
  for (const CellCost& c : cells) {
    if (c.recorded < 0.0) continue;
    auto& [recorded, estimated] = sums[c.group];
    recorded += c.recorded;
    estimated += c.estimate;
  }
  std::vector<double> out(cells.size());
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const CellCost& c = cells[i];
    if (c.recorded >= 0.0) {
      out[i] = c.recorded;
      continue;
    }
    const auto it = sums.find(c.group);
    const bool scaled = it != sums.end() && it->second.first > 0.0 && it->second.second > 0.0;
    out[i] = scaled ? c.estimate * it->second.first / it->second.second : c.estimate;
  }
  return out;
}

std::vector<std::size_t> LongestFirst(const std::vector<double>& cost) {
  std::vector<std::size_t> order(cost.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cost[a] > cost[b]; });
  return order;
}

}  // namespace adb::harness
