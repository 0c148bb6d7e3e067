#!/usr/bin/env bash
# The whole test suite: installs and builds what is missing, then runs the C++
# unit tests (ctest) and pytest against the native module.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
cd "$ARAPGS_ROOT"
ctest --test-dir build --output-on-failure -j2
/usr/bin/python3 -m pytest -q tests "$@"
