#include "methods/builtin.h"

namespace adb::methods {

void RegisterBuiltinMethods(harness::MethodRegistry* registry) {
  registry->Register(PdMethodInfo());
  registry->Register(OracleMethodInfo());
  registry->Register(LwprMethodInfo());
  registry->Register(MultiModelMethodInfo());
  registry->Register(EmSeparationMethodInfo());
  registry->Register(LoadEstMethodInfo());
  registry->Register(LoadEstUnlabeledMethodInfo());
  registry->Register(AdaptiveAnalyticMethodInfo());
  registry->Register(AugmentedMethodInfo());
  registry->Register(PidmMethodInfo());
  registry->Register(SpgpTestMethodInfo());
}

const harness::MethodRegistry& BuiltinMethods() {
  static const harness::MethodRegistry registry = [] {
    harness::MethodRegistry r;
    RegisterBuiltinMethods(&r);
    return r;
  }();
  return registry;
}

}  // namespace adb::methods
