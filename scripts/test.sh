#!/usr/bin/env bash
# The whole test suite: installs and builds what is missing, prepares the Blender lanes
# (scripts/lanes/: the cp313 build in a Debian 13 root, the official Blender builds as
# bpy modules; cached in ${ARAPGS_CACHE:-~/.cache/arap_gs}), then runs the C++ unit
# tests (ctest), pytest against the native module, a fuzzing smoke and the sanitizer
# lanes. A lane that cannot be prepared does not stop the run: its tests fail with the
# reason.
set -euo pipefail
ARAPGS_SETUP_STEPS=none . "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
cd "$ARAPGS_ROOT"
arapgs_install_packages
# The lanes' downloads, Debian roots and environments (network and disk, mostly) are
# made while the engine compiles; the cp313 build follows once both are done.
lanes_log="$(mktemp)"
/usr/bin/python3 scripts/lanes/prepare.py --no-build > "$lanes_log" 2>&1 &
lanes_pid=$!
arapgs_build
arapgs_fetch_models
wait "$lanes_pid" || true
cat "$lanes_log" >&2 && rm -f "$lanes_log"
/usr/bin/python3 scripts/lanes/prepare.py || echo "test.sh: some Blender lanes are not ready (see above)" >&2
ctest --test-dir build --output-on-failure -j2
/usr/bin/python3 -m pytest -q tests "$@"
# Hostile input (docs/robustness.md): a short smoke of every fuzzing harness (longer:
# ARAPGS_FUZZ_SECONDS, or scripts/fuzz.sh 600), then the sanitizer lanes.
bash scripts/fuzz.sh "${ARAPGS_FUZZ_SECONDS:-10}"
bash scripts/sanitize.sh thread
bash scripts/sanitize.sh address
