#!/usr/bin/env bash
# The whole test suite: installs and builds what is missing, then runs pytest
# against the native module (and the Blender tests inside Blender).
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
cd "$ARAPGS_ROOT"
/usr/bin/python3 -m pytest -q tests "$@"
