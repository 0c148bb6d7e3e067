"""The main job on its embedded default: builds a small splat figure (a head on a
neck, made from parametric surfaces by arap_gs.samples), turns the head up with an ARAP edit,
and writes the input, the recipe, the edited scene and the report.

    /usr/bin/python3 scripts/demo.py [--out DIR] [--count N]
"""

import argparse
import json
import os
import sys


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "addon"))

import arap_gs  # noqa: E402
from arap_gs.samples import head_on_neck  # noqa: E402
from arap_gs.cli import main as cli_main  # noqa: E402

def look_up_recipe():
    return {"nodes": 16384, "k": 32, "k_interp": 8, "iterations": 16, "seed": 0,
            "weights": "gaussian", "interpolation": "rigid",
            "handles": [{"kind": "anchor", "center": [0.0, 0.05, 0.0], "radius": 0.2},
                        {"kind": "drag", "center": [0.0, 0.9, 0.0], "radius": 0.38, "translate": [0.0, 0.0, -0.05],
                         "rotate": {"axis": [1.0, 0.0, 0.0], "degrees": -35.0}}]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=os.path.join(ROOT, "out", "demo"))
    parser.add_argument("--count", type=int, default=60000)
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    scene_path = os.path.join(args.out, "head_on_neck.ply")
    recipe_path = os.path.join(args.out, "look_up.json")
    edited_path = os.path.join(args.out, "head_on_neck_look_up.ply")
    report_path = os.path.join(args.out, "report.json")
    arap_gs.save_ply(head_on_neck(args.count), scene_path)
    with open(recipe_path, "w", encoding="utf-8") as f:
        json.dump(look_up_recipe(), f, indent=2)
    status = cli_main(["deform", scene_path, "--recipe", recipe_path, "-o", edited_path, "--report", report_path])
    if status:
        return status
    with open(report_path, encoding="utf-8") as f:
        report = json.load(f)
    print(f"input scene:   {scene_path}")
    print(f"recipe:        {recipe_path}")
    print(f"edited scene:  {edited_path}")
    print(f"report:        {report_path}")
    print(f"{report['scene']['count']} Gaussians, {report['nodes']} nodes, {report['moved_gaussians']} moved, "
          f"ARAP energy {report['initial_energy']:.4g} -> {report['energy'][-1]:.4g}, "
          f"{report['timings_s']['total']:.2f} s in all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
