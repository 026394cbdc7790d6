#!/usr/bin/env bash
# The README's test command: installs what is missing, builds and runs the whole test suite.
#   ci/test.sh            release preset (unit tests and benchmark smoke tests)
#   ci/test.sh dev        Debug with AddressSanitizer + UBSan, NaN init and malloc checks
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
ci/setup.sh
ci/build.sh "$preset"
ctest --preset "$preset" -j "$(nproc)"
