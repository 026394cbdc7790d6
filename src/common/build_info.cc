#include "common/build_info.h"

// the values come from src/common/CMakeLists.txt, on this file alone
#if !defined(ADB_SOURCE_DIR) || !defined(ADB_BUILD_TYPE) || !defined(ADB_CXX_COMPILER) || \
    !defined(ADB_CXX_FLAGS) || !defined(ADB_VERSION) || !defined(ADB_CONFIGURED_COMMIT)
#error "build_info.cc needs the ADB_* build definitions"
#endif

namespace adb::build {

std::string_view SourceDir() { return ADB_SOURCE_DIR; }
std::string_view BuildType() { return ADB_BUILD_TYPE; }
std::string_view Compiler() { return ADB_CXX_COMPILER; }
std::string_view CxxFlags() { return ADB_CXX_FLAGS; }
std::string_view Version() { return ADB_VERSION; }
std::string_view ConfiguredCommit() { return ADB_CONFIGURED_COMMIT; }

}  // namespace adb::build
