#!/usr/bin/env bash
# Builds the installable add-on: dist/arap_gs-<version>-linux-x86_64.zip, a zip of the
# arap_gs/ package with the compiled engine inside for both Python ABIs Blender uses
# (cp311: Blender 3.4 - 5.0; cp313: 5.1+, built in a Debian 13 root), bl_info (Blender
# 3.4 - 4.1 legacy installer) and blender_manifest.toml (4.2+ extensions) both, and the default
# image prior's model (ESRGAN slim, from the model cache setup.sh fills; see make_addon_zip.py).
# Usage: bash scripts/package.sh [--no-build] [--abis cp311|cp313|cp311,cp313]
#   --no-build   zip what is built (the tests use this)
#   --abis       the ABIs the zip is for (default both; a zip missing one is refused)
# Prints the zip's path.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build=1
abis=cp311,cp313
while [ $# -gt 0 ]; do
  case "$1" in
    --no-build) build=0 ;;
    --abis) abis="$2"; shift ;;
    *) echo "package.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
if [ "$build" = 1 ]; then
  . "$ROOT/scripts/setup.sh"
  case ",$abis," in
    *,cp313,*) /usr/bin/python3 "$ROOT/scripts/lanes/build_cp313.py" ;;
  esac
fi
/usr/bin/python3 "$ROOT/scripts/make_addon_zip.py" "$ROOT/addon/arap_gs" "$ROOT/dist" --abis "$abis"
