#pragma once

/// @file
/// The built-in methods (design.md §5). Adding a method: write it in this directory and add one
/// line to RegisterBuiltinMethods in builtin.cc; the harness does not change. A method's
/// parameters are declared with the typed specifications of harness/method.h (Bool, IntAtLeast,
/// NumberInRange, OneOf with EnumNames, ...) and read once, in its factory, from the validated
/// JSON into a struct of its own (enums rather than strings), which its constructor takes.

#include "harness/method.h"

namespace adb::methods {

/// Registers every built-in method into `registry`.
void RegisterBuiltinMethods(harness::MethodRegistry* registry);

/// The process-wide registry holding the built-in methods.
const harness::MethodRegistry& BuiltinMethods();

// the registration entry points of the methods in this directory
harness::MethodInfo PdMethodInfo();
harness::MethodInfo OracleMethodInfo();
harness::MethodInfo LwprMethodInfo();
harness::MethodInfo MultiModelMethodInfo();
harness::MethodInfo EmSeparationMethodInfo();
harness::MethodInfo LoadEstMethodInfo();
harness::MethodInfo LoadEstUnlabeledMethodInfo();
harness::MethodInfo AdaptiveAnalyticMethodInfo();
harness::MethodInfo AugmentedMethodInfo();
harness::MethodInfo PidmMethodInfo();
harness::MethodInfo SpgpTestMethodInfo();

}  // namespace adb::methods
