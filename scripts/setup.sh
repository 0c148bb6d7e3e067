#!/usr/bin/env bash
# Installs the Debian packages in scripts/packages.txt that are missing, then
# configures and builds the engine (for Debian 12's Python 3.11; the Python 3.13 build
# is scripts/lanes/build_cp313.py). Quick when everything is already there.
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

# Pretrained image priors and the JavaScript reference that checks them, from the
# npm registry, into a cache outside git (ARAPGS_MODEL_CACHE, default .cache/models).
# Pinned versions; npm verifies each tarball's integrity. Nothing is downloaded at
# run time: a missing model is an error that points here. ARAPGS_FETCH_MODELS=0 skips.
ARAPGS_ESRGAN_VERSION=1.0.0
ARAPGS_TFJS_VERSION=4.11.0  # the version the @upscalerjs models declare as peer dependency

arapgs_fetch_esrgan() {
  local cache="$1" size="$2" dir="$1/esrgan-$2" tmp
  [ -f "$dir/models/x2/model.json" ] && return 0
  tmp="$(mktemp -d "$cache/.fetch.XXXXXX")"
  if (cd "$tmp" && npm pack --silent "@upscalerjs/esrgan-$size@$ARAPGS_ESRGAN_VERSION" >/dev/null &&
      mkdir pkg && tar xzf ./*.tgz -C pkg --strip-components=1); then
    rm -rf "$dir" && mv "$tmp/pkg" "$dir"
  else
    echo "setup: warning: could not fetch @upscalerjs/esrgan-$size from npm (offline?)" >&2
  fi
  rm -rf "$tmp"
}

# Installs one pinned npm package into its own folder of the cache: arapgs_npm_tool DIR PACKAGE VERSION.
arapgs_npm_tool() {
  local dir="$1" package="$2" version="$3"
  [ -f "$dir/node_modules/$package/package.json" ] && return 0
  mkdir -p "$dir"
  (cd "$dir" && npm install --silent --no-audit --no-fund --ignore-scripts --no-save "$package@$version" >&2) ||
    echo "setup: warning: could not install $package into $dir (offline?)" >&2
}

# PlayCanvas splat-transform, the third-party reader/writer of SPZ, SOG, compressed PLY and
# .splat that the tests use to make and check those files (npm, pinned; 2.x runs on Node 18+).
ARAPGS_SPLAT_TRANSFORM_VERSION=2.7.1

arapgs_fetch_models() {
  local cache="${ARAPGS_MODEL_CACHE:-$ARAPGS_ROOT/.cache/models}" size
  [ "${ARAPGS_FETCH_MODELS:-1}" = 0 ] && return 0
  if ! command -v npm >/dev/null; then
    echo "setup: warning: npm not found; the esrgan prior needs $cache (see docs/refinement.md)" >&2
    return 0
  fi
  mkdir -p "$cache"
  for size in slim medium thick; do arapgs_fetch_esrgan "$cache" "$size"; done
  arapgs_npm_tool "$cache/tfjs" @tensorflow/tfjs "$ARAPGS_TFJS_VERSION"
  arapgs_npm_tool "$cache/splat-transform" @playcanvas/splat-transform "$ARAPGS_SPLAT_TRANSFORM_VERSION"
}

export PYTHONPATH="$ARAPGS_ROOT/addon${PYTHONPATH:+:$PYTHONPATH}"
# ARAPGS_SETUP_STEPS=none defines the functions only (scripts/test.sh runs them itself).
if [ "${ARAPGS_SETUP_STEPS:-all}" = all ]; then
  arapgs_install_packages
  arapgs_build
  arapgs_fetch_models
fi
