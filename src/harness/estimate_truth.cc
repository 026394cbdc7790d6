#include "harness/estimate_truth.h"

#include <limits>
#include <set>
#include <stdexcept>

#include "common/check.h"

namespace adb::harness {

// the builders of EstimatedQuantity declared in method.h

EstimatedQuantity MassQuantity() {
  EstimatedQuantity q;
  q.name = "mass";
  q.unit = "kg";
  q.kind = EstimateKind::kMass;
  return q;
}

EstimatedQuantity LoadParamQuantity(const std::string& link, int param) {
  ADB_THROW_UNLESS_MSG(param >= 0 && param < kNumInertialParams,
                       "inertial parameter index must be in [0, 10)");
  ADB_THROW_UNLESS_MSG(!link.empty(), "a load parameter needs a link name");
  EstimatedQuantity q;
  q.name = "load." + link + "." + kInertialParamNames[param];
  q.unit = kInertialParamUnits[param];
  q.kind = EstimateKind::kLoadParam;
  q.link = link;
  q.param = param;
  return q;
}

std::vector<EstimatedQuantity> LoadParamQuantities(const std::string& link) {
  std::vector<EstimatedQuantity> out;
  for (int k = 0; k < kNumInertialParams; ++k) out.push_back(LoadParamQuantity(link, k));
  return out;
}

EstimatedQuantity VectorQuantity(const std::string& name, int size, const std::string& unit) {
  ADB_THROW_UNLESS_MSG(size >= 1, "a vector estimate needs at least one value");
  ADB_THROW_UNLESS_MSG(!name.empty() && name != "mass" && name.rfind("load.", 0) != 0,
                       "a vector estimate's name must not be empty, \"mass\" or load.*");
  EstimatedQuantity q;
  q.name = name;
  q.unit = unit;
  q.kind = EstimateKind::kVector;
  q.size = size;
  return q;
}

int EstimateSize(const std::vector<EstimatedQuantity>& quantities) {
  int n = 0;
  for (const EstimatedQuantity& q : quantities) n += q.size;
  return n;
}

EstimateTruth::EstimateTruth(const sim::ArmModel& arm, std::vector<EstimatedQuantity> quantities)
    : arm_(&arm), quantities_(std::move(quantities)) {
  std::set<std::string> names;
  for (const EstimatedQuantity& q : quantities_) {
    const std::string what = "estimated quantity '" + q.name + "': ";
    if (q.name.empty()) throw std::invalid_argument("an estimated quantity has no name");
    if (!names.insert(q.name).second) throw std::invalid_argument(what + "declared twice");
    Source s;
    s.kind = q.kind;
    switch (q.kind) {
      case EstimateKind::kMass:
        if (q.size != 1) throw std::invalid_argument(what + "a mass has one value");
        break;
      case EstimateKind::kLoadParam: {
        if (q.size != 1) throw std::invalid_argument(what + "a load parameter has one value");
        if (q.param < 0 || q.param >= kNumInertialParams) {
          throw std::invalid_argument(what + "parameter index must be in [0, 10)");
        }
        if (q.name != "load." + q.link + "." + kInertialParamNames[q.param]) {
          throw std::invalid_argument(what + "must be named load." + q.link + "." +
                                      kInertialParamNames[q.param]);
        }
        s.link = arm.FindLink(q.link);
        if (s.link < 0) {
          throw std::invalid_argument(what + "no moving link '" + q.link + "' on robot '" +
                                      arm.name + "'");
        }
        s.param = q.param;
        break;
      }
      case EstimateKind::kVector:
        if (q.size < 1) throw std::invalid_argument(what + "needs at least one value");
        break;
    }
    // one source per flattened value
    for (int k = 0; k < q.size; ++k) source_.push_back(s);
    size_ += q.size;
  }
}

void EstimateTruth::Compute(const std::vector<sim::Payload>& payloads,
                            Eigen::Ref<Eigen::VectorXd> truth) const {
  ADB_CHECK_SIZE(truth.size(), size_);
  for (int i = 0; i < size_; ++i) {
    const Source& s = source_[i];
    switch (s.kind) {
      case EstimateKind::kMass: {
        double m = 0.0;
        for (const sim::Payload& p : payloads) m += p.inertia.mass;
        truth[i] = m;
        break;
      }
      case EstimateKind::kLoadParam:
        truth[i] = sim::LinkInertialParameters(*arm_, payloads, s.link)[s.param];
        break;
      case EstimateKind::kVector:
        truth[i] = std::numeric_limits<double>::quiet_NaN();
        break;
    }
  }
}

}  // namespace adb::harness
