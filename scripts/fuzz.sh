#!/usr/bin/env bash
# Fuzzes the readers of files from strangers (fuzz/, one harness per reader) for
# SECONDS each (default 60): builds the harnesses with clang++ and libFuzzer, ASan and
# UBSan in ${ARAPGS_CACHE:-~/.cache/arap_gs}/fuzz-build, makes the seed corpora
# (scripts/fuzz_seeds.py: cut from ../shared/data, plus generated ones), replays
# tests/fuzz_regressions/<harness>/, then fuzzes each harness with its dictionary,
# keeping the corpus it grows in the cache for the next run.
#
# Limits (a finding when passed): one input may run 10 s (-timeout), the process may
# hold 2 GiB (-rss_limit_mb) and no single allocation may exceed 512 MiB
# (-malloc_limit_mb): the inputs are at most a few tens of KiB and every reader
# checks the sizes a header promises against the bytes it has, so a reader that asks
# for more believed a lying header.
#
# Prints per harness: executions, coverage (cov/ft of libFuzzer's last status line),
# corpus (units/bytes libFuzzer keeps) and findings (crash, leak, timeout or OOM inputs, kept in
# <cache>/fuzz/<harness>/findings/). Exits non-zero when there is any finding.
# Usage: scripts/fuzz.sh [SECONDS] [HARNESS...]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CACHE="${ARAPGS_CACHE:-$HOME/.cache/arap_gs}"
BUILD="$CACHE/fuzz-build"
WORK="$CACHE/fuzz"
DATA="${ARAPGS_TEST_DATA:-$ROOT/../shared/data}"
SECONDS_EACH="${1:-60}"
mkdir -p "$CACHE"
shift || true
# The build folder lives in the cache, outside the checkout: one made from another
# checkout (CI clones afresh) is made again rather than refused by CMake.
if [[ -f $BUILD/CMakeCache.txt ]] && ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$ROOT" "$BUILD/CMakeCache.txt"; then
  rm -rf "$BUILD"
fi
HARNESSES=(fuzz_ply_header fuzz_ply fuzz_scene_file fuzz_sog_files fuzz_gltf_files fuzz_recipe fuzz_track fuzz_colmap_text
           fuzz_colmap_binary fuzz_camera_json fuzz_keras_model fuzz_ncnn_model)
if [[ $# -gt 0 ]]; then HARNESSES=("$@"); fi
declare -A DICT=([fuzz_ply_header]=ply [fuzz_ply]=ply [fuzz_scene_file]=scene_file [fuzz_sog_files]=scene_file [fuzz_gltf_files]=gltf_files [fuzz_recipe]=recipe [fuzz_track]=track
                 [fuzz_colmap_text]=colmap_text [fuzz_colmap_binary]=colmap_binary [fuzz_camera_json]=camera_json
                 [fuzz_keras_model]=keras_model [fuzz_ncnn_model]=ncnn_model)

# The fuzz build has no Python module, tests, images or libtorch; OpenMP is clang's libomp.
CC=clang CXX=clang++ cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARAPGS_FUZZ=ON \
  -DARAPGS_WITH_TORCH=OFF -DARAPGS_WITH_IMAGES=OFF -DARAPGS_BUILD_TESTS=OFF -DARAPGS_BUNDLE_OPENMP=OFF \
  -DPython3_EXECUTABLE=/usr/bin/python3 -DARAPGS_PACKAGE_DIR="$BUILD/package" > "$BUILD.configure.log" 2>&1 \
  || { cat "$BUILD.configure.log" >&2; exit 1; }
cmake --build "$BUILD" -j"${ARAPGS_JOBS:-2}" --target "${HARNESSES[@]}" > "$BUILD.build.log" 2>&1 \
  || { tail -50 "$BUILD.build.log" >&2; exit 1; }
/usr/bin/python3 "$ROOT/scripts/fuzz_seeds.py" "$WORK" "$DATA" "${ARAPGS_MODEL_CACHE:-$ROOT/.cache/models}"

# One thread: the readers' OpenMP loops gain nothing on inputs this small, and a run
# then replays exactly. Sanitizer reports with symbolised stacks; UB aborts (built
# with -fno-sanitize-recover).
export OMP_NUM_THREADS=1
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
LIMITS=(-rss_limit_mb=2048 -malloc_limit_mb=512 -timeout=10)

failed=0
report=()
for h in "${HARNESSES[@]}"; do
  dir="$WORK/$h"
  mkdir -p "$dir/corpus" "$dir/findings"
  log="$dir/last.log"
  before=$(ls "$dir/findings" | { grep -v '^slow-unit' || true; } | wc -l)
  # Every input a bug was found with runs first; each must now be a clean refusal.
  regressions="$ROOT/tests/fuzz_regressions/$h"
  regression_note="-"
  if compgen -G "$regressions/*" > /dev/null; then
    if "$BUILD/fuzz/$h" "${LIMITS[@]}" "$regressions"/* > "$dir/regressions.log" 2>&1; then
      regression_note="$(ls "$regressions" | wc -l) ok"
    else
      regression_note="FAILED (see $dir/regressions.log)"
      failed=1
    fi
  fi
  extra=()
  if [[ -d $regressions ]]; then extra=("$regressions"); fi
  set +e
  "$BUILD/fuzz/$h" "${LIMITS[@]}" -max_total_time="$SECONDS_EACH" -print_final_stats=1 \
    -dict="$ROOT/fuzz/dictionaries/${DICT[$h]}.dict" -artifact_prefix="$dir/findings/" \
    "$dir/corpus" "$dir/seeds" "${extra[@]}" > "$log" 2>&1
  rc=$?
  # Read what the log has; a run that crashed at once may lack any of it.
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  status=$(grep -E '^#[0-9]+.*cov: ' "$log" | tail -1)
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<< "$status")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<< "$status")
  corpus=$(sed -n 's/.*corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p' <<< "$status")
  [[ -n $execs ]] || execs=$(sed -n 's/^#\([0-9]*\).*/\1/p' <<< "$status")  # no final stats after a crash
  found=$(( $(ls "$dir/findings" | { grep -v '^slow-unit' || true; } | wc -l) - before ))
  note=""
  if [[ $rc -ne 0 || $found -gt 0 ]]; then
    failed=1
    note="$(grep -m1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|terminate called|does not name' "$log" \
            | cut -c1-110)"
    note="${note:-exit $rc} (log: $log)"
  fi
  set -e
  report+=("$(printf '%-20s %10s %6s %7s %7s %9s  %-14s %s' "$h" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$corpus" \
              "$found" "$regression_note" "$note")")
done

printf '\n%-20s %10s %6s %7s %7s %9s  %-14s %s\n' harness executions cov ft corpus findings regressions notes
printf '%s\n' "${report[@]}"
exit $failed
