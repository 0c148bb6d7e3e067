#!/usr/bin/env bash
# The main job: installs and builds what is missing, then deforms the embedded
# demo scene and prints where the results are (out/demo/ by default).
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
/usr/bin/python3 "$ARAPGS_ROOT/scripts/demo.py" "$@"
