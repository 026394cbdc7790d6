#!/usr/bin/env bash
# Installs what adaptbench needs on Debian 12, idempotently and without questions.
# Nothing is downloaded at build time; everything comes from Debian's packages, except the
# report's JavaScript libraries: pinned npm packages (reports/package-lock.json), installed below.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libbullet-dev nlohmann-json3-dev liburdfdom-dev liborocos-kdl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libosmesa6-dev libpng-dev liblbfgspp-dev libnanoflann-dev libsqlite3-dev zlib1g-dev sqlite3
  python3 python3-jsonschema valgrind clang-format ccache
  chromium
)
# the report's front end: node and npm (Debian's, unless the machine has its own)
if ! command -v npm >/dev/null; then packages+=(nodejs npm); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present" >&2
fi

# the report's JavaScript (vega, vega-lite, vega-embed; playwright-core drives the browser test),
# exactly as pinned in reports/package-lock.json; skipped when that lock file is installed already
lock=reports/package-lock.json
stamp=reports/node_modules/.adb-installed-lock
cd "$(dirname "$0")/.."
if [[ -f $stamp ]] && cmp -s "$lock" "$stamp"; then
  echo "setup: reports/node_modules up to date" >&2
else
  echo "setup: npm ci in reports/" >&2
  (cd reports && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --ignore-scripts)
  cp "$lock" "$stamp"
fi
