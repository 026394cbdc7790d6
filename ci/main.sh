#!/usr/bin/env bash
# The README's main job: installs what is missing, builds the release preset and runs the
# default job. Extra arguments go to the job.
set -euo pipefail
cd "$(dirname "$0")/.."
ci/setup.sh
ci/build.sh release
build/release/src/app/adaptbench demo "$@"
