#!/usr/bin/env bash
# The engine under a sanitizer, in a build folder of the cache
# (${ARAPGS_CACHE:-~/.cache/arap_gs}/sanitize-<lane>), never the normal build.
#
#   address  gcc, -fsanitize=address,undefined (UB aborts): the C++ tests (ctest), then a
#            pytest subset against the instrumented _core: the readers (PLY, splat formats,
#            COLMAP, camera JSON, recipes, the fuzz regressions), deformation (solver, kNN,
#            SH rotation) and the rasterizer forward and backward.
#   thread   clang++ with -fsanitize=thread and clang's libomp, whose OpenMP runtime
#            TSan only understands through the Archer tool (libarcher.so, loaded by
#            libomp from OMP_TOOL_LIBRARIES): the C++ tests, whose test_parallel_paths
#            runs the kNN, ARAP solve and render paths with 4 threads.
#
# Usage: scripts/sanitize.sh [address|thread] [extra pytest arguments (address only)]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CACHE="${ARAPGS_CACHE:-$HOME/.cache/arap_gs}"
LANE="${1:-address}"
shift || true
BUILD="$CACHE/sanitize-$LANE"
JOBS="${ARAPGS_JOBS:-2}"
mkdir -p "$CACHE"
# The build folder lives in the cache, outside the checkout: one made from another
# checkout (CI clones afresh) is made again rather than refused by CMake.
if [[ -f $BUILD/CMakeCache.txt ]] && ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$ROOT" "$BUILD/CMakeCache.txt"; then
  rm -rf "$BUILD"
fi
# The pytest subset of the address lane: every reader of files, deformation, kNN, rendering.
# The lane builds neither _image (OpenImageIO) nor _refine (libtorch), so the one test here
# that reads image files is left out.
PYTEST_SUBSET=(tests/test_fuzz_regressions.py tests/test_ply_io.py tests/test_colmap_io.py tests/test_camera_json.py
               tests/test_knn.py tests/test_arap_solver.py tests/test_deform.py tests/test_sh_rotation.py
               tests/test_render_forward.py tests/test_render_backward.py tests/test_format_splat.py
               tests/test_format_compressed_ply.py tests/test_format_spz.py tests/test_format_sog.py
               tests/test_animation_track.py
               --deselect tests/test_camera_json.py::test_transforms_json_sizes_from_images_and_angle)

configure() {  # configure <compiler> <sanitizers> [cmake args...]
  local cxx="$1" sanitizers="$2"
  shift 2
  CXX="$cxx" cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARAPGS_SANITIZE="$sanitizers" \
    -DARAPGS_WITH_TORCH=OFF -DARAPGS_WITH_IMAGES=OFF -DARAPGS_BUNDLE_OPENMP=OFF \
    -DPython3_EXECUTABLE=/usr/bin/python3 "$@" > "$BUILD.configure.log" 2>&1 \
    || { cat "$BUILD.configure.log" >&2; exit 1; }
}

case "$LANE" in
  address)
    # pytest runs in a copy of the checkout's add-on and tests (tests/conftest.py puts
    # <root>/addon first on sys.path), with the instrumented _core built into the copy.
    TREE="$BUILD/tree"
    configure g++ address,undefined -DARAPGS_PACKAGE_DIR="$TREE/addon/arap_gs"
    cmake --build "$BUILD" -j"$JOBS" --target _core arapgs_native_tests > "$BUILD.build.log" 2>&1 \
      || { tail -50 "$BUILD.build.log" >&2; exit 1; }
    start=$SECONDS
    ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS"
    echo "sanitize.sh address: C++ tests took $((SECONDS - start)) s" >&2
    mkdir -p "$TREE"
    (cd "$ROOT" && git ls-files -co --exclude-standard addon tests fuzz pyproject.toml | grep -v '\.so$' \
       | tar -cf - -T -) | tar -xf - -C "$TREE"
    start=$SECONDS
    # The ASan runtime must be the first library of the process, so it is preloaded into
    # the (uninstrumented) interpreter, and libstdc++ with it: the interpreter does not
    # load libstdc++ itself, so ASan's __cxa_throw interceptor would find no real
    # __cxa_throw and abort at the first C++ exception. Leak checking is off: CPython and
    # numpy keep their interned objects and caches allocated until exit by design, which
    # LSan would report on every run; the C++ tests above run with it on.
    (cd "$TREE" && LD_PRELOAD="$(gcc -print-file-name=libasan.so):$(gcc -print-file-name=libstdc++.so)" \
       ASAN_OPTIONS="detect_leaks=0:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1" \
       ARAPGS_TEST_DATA="${ARAPGS_TEST_DATA:-$ROOT/../shared/data}" PYTHONDONTWRITEBYTECODE=1 \
       ARAPGS_MODEL_CACHE="${ARAPGS_MODEL_CACHE:-$ROOT/.cache/models}" \
       /usr/bin/python3 -m pytest -q -p no:cacheprovider "${PYTEST_SUBSET[@]}" "$@")
    echo "sanitize.sh address: pytest subset took $((SECONDS - start)) s" >&2
    ;;
  thread)
    ARCHER="$(clang++ -print-file-name=libarcher.so)"
    [[ -f $ARCHER ]] || ARCHER=/usr/lib/llvm-14/lib/libarcher.so
    [[ -f $ARCHER ]] || { echo "sanitize.sh thread: libarcher.so not found (Debian: libomp-dev)" >&2; exit 1; }
    configure clang++ thread -DARAPGS_PACKAGE_DIR="$BUILD/package"
    cmake --build "$BUILD" -j"$JOBS" --target arapgs_native_tests > "$BUILD.build.log" 2>&1 \
      || { tail -50 "$BUILD.build.log" >&2; exit 1; }
    start=$SECONDS
    # ARCHER_OPTIONS verbose: Archer says on stderr that it is active, so a run without
    # it (OpenMP's synchronisation invisible to TSan, every parallel loop a false race)
    # is caught below rather than mistaken for a clean one.
    # libomp itself is not instrumented, but the memset/malloc it calls are intercepted:
    # its internal allocator recycling a team's blocks between threads (___kmp_free,
    # seen in the render's parallel loops) then shows as a race on memory that no engine
    # code touches. called_from_lib drops only the intercepted calls made from inside
    # libomp; every access by the engine's own (instrumented) code is still checked.
    printf 'called_from_lib:libomp.so.5\n' > "$BUILD/tsan.supp"
    OMP_TOOL_LIBRARIES="$ARCHER" ARCHER_OPTIONS="verbose=1" OMP_NUM_THREADS=4 \
      TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$BUILD/tsan.supp" \
      "$BUILD/native/arapgs_native_tests" 2>&1 | tee "$BUILD/last.log"
    status=${PIPESTATUS[0]}
    grep -q "Archer detected OpenMP application with TSan" "$BUILD/last.log" \
      || { echo "sanitize.sh thread: Archer did not load; the OpenMP results are not meaningful" >&2; exit 1; }
    echo "sanitize.sh thread: C++ tests took $((SECONDS - start)) s" >&2
    exit "$status"
    ;;
  *)
    echo "usage: scripts/sanitize.sh [address|thread] [pytest arguments]" >&2
    exit 2
    ;;
esac
