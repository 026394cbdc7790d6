#!/usr/bin/env bash
# Configures and builds one CMake preset (default: release).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
# ccache (when installed) keys on paths relative to the checkout, so clones share compilations:
# the object files hold no absolute path (-ffile-prefix-map, cmake/AdbCompileOptions.cmake), so
# the build directory need not be hashed either
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
export CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-true}
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)"
