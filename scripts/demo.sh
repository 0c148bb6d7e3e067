#!/usr/bin/env bash
# The main job: installs and builds what is missing, then runs the Blender sample
# (blend_samples/figure_and_bar.blend) headless in Debian's Blender: renders it with the
# native splat renderer, turns the figure's head up and stretches the bar with ARAP edits
# driven by the sample's handle empties, renders again, and writes the edited PLYs, the
# recipes and a summary; then the animated sample (blend_samples/figure_nod.blend: the figure's head
# nods on an armature) renders a few frames and exports them with the track. Prints where the
# results are (out/demo/ by default).
#   bash scripts/demo.sh [--out DIR]
# Without Blender, scripts/demo.py runs a plain-Python edit of a generated figure.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/setup.sh"
OUT="$ARAPGS_ROOT/out/demo"
if [ "${1:-}" = "--out" ]; then OUT="$2"; fi
mkdir -p "$OUT"
# The add-on comes from this source tree (run_sample.py falls back to it when the user's
# Blender has no arap_gs installed); PYTHONPATH is not passed to Blender's Python.
blender -b "$ARAPGS_ROOT/blend_samples/figure_and_bar.blend" --python-exit-code 1 \
  --python "$ARAPGS_ROOT/blend_samples/run_sample.py" -- --out "$OUT" > "$OUT/blender.log" 2>&1 || {
  tail -n 40 "$OUT/blender.log" >&2
  exit 1
}
blender -b "$ARAPGS_ROOT/blend_samples/figure_nod.blend" --python-exit-code 1 \
  --python "$ARAPGS_ROOT/blend_samples/run_animation.py" -- --out "$OUT/animation" > "$OUT/animation.log" 2>&1 || {
  tail -n 40 "$OUT/animation.log" >&2
  exit 1
}
/usr/bin/python3 - "$OUT/summary.json" "$OUT/animation/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for name, o in s["objects"].items():
    d = o["deform"]
    print(f"{name}: {o['gaussians']:,} Gaussians, {d.get('nodes', 0):,} nodes, "
          f"{d.get('moved_gaussians', 0):,} moved in {d['seconds']:.2f} s")
    print(f"  edited scene: {o['ply']}")
    print(f"  recipe:       {o['recipe']}")
print(f"renders:        {s['renders'][0]} (before), {s['renders'][1]} (after)")
print(f"summary:        {sys.argv[1]}")
a = json.load(open(sys.argv[2]))
print(f"animation:      {len(a['renders'])} frames of the nodding figure: {a['renders'][0]} ...")
print(f"  sequence:     {a['sequence'][0]} ... (track {a['track']})")
PY
