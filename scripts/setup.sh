#!/usr/bin/env bash
# Installs the Debian packages in scripts/packages.txt that are missing, then
# configures and builds the engine. Quick when everything is already there.
# Source it (". scripts/setup.sh") or run it; needs root for apt-get on a fresh machine.
set -euo pipefail
ARAPGS_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export ARAPGS_ROOT
PYTHON=/usr/bin/python3

arapgs_missing_packages() {
  local pkg
  grep -v '^\s*#' "$ARAPGS_ROOT/scripts/packages.txt" | grep -v '^\s*$' | while read -r pkg; do
    dpkg-query -W -f='${Status}\n' "$pkg" 2>/dev/null | grep -q "install ok installed" || echo "$pkg"
  done
}

arapgs_install_packages() {
  local missing
  missing="$(arapgs_missing_packages | tr '\n' ' ')"
  if [ -n "${missing// /}" ]; then
    echo "setup: installing Debian packages: $missing" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    # shellcheck disable=SC2086
    apt-get install -y -qq --no-install-recommends $missing >&2
  fi
}

arapgs_build() {
  local build="$ARAPGS_ROOT/build"
  if [ ! -f "$build/CMakeCache.txt" ]; then
    echo "setup: configuring $build" >&2
    cmake -S "$ARAPGS_ROOT" -B "$build" -DPython3_EXECUTABLE="$PYTHON" -DCMAKE_BUILD_TYPE=Release >&2
  fi
  # The build log is shown only when something goes wrong.
  local log="$build/build.log"
  if ! cmake --build "$build" -j"$(nproc)" > "$log" 2>&1; then
    cat "$log" >&2
    echo "setup: the build failed (log: $log)" >&2
    return 1
  fi
}

arapgs_install_packages
arapgs_build
export PYTHONPATH="$ARAPGS_ROOT/addon${PYTHONPATH:+:$PYTHONPATH}"
