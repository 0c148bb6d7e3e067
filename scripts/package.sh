#!/usr/bin/env bash
# Builds the installable add-on: dist/arap_gs-<version>-linux-x86_64.zip, a zip of the
# arap_gs/ package with the compiled engine inside, bl_info (Blender 3.4 - 4.1 legacy
# installer) and blender_manifest.toml (4.2+ extensions) both.
# Usage: bash scripts/package.sh [--no-build]   (prints the zip's path)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ "${1:-}" != "--no-build" ]; then
  . "$ROOT/scripts/setup.sh"
fi
/usr/bin/python3 "$ROOT/scripts/make_addon_zip.py" "$ROOT/addon/arap_gs" "$ROOT/dist"
