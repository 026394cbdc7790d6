#pragma once

// Counts global operator new calls between Start and Stop, so that no-allocation tests see
// std containers too, not only Eigen's EIGEN_RUNTIME_NO_MALLOC check. Not under ASan, which
// owns operator new: there AllocationsAreCounted() is false and Stop returns 0.

namespace adb::test {

bool AllocationsAreCounted();
void StartCountingAllocations();
long StopCountingAllocations();

}  // namespace adb::test
