"""Benchmark: live drags in a real Blender window (Debian's 3.4.1 under Xvfb, Mesa's
software OpenGL), per shading mode: the main loop's pass time while a handle is
dragged (the redraw dominates it), live steps per second, and release solves started
while the handle still moved.

    /usr/bin/python3 bench/blender_live_window.py [--counts 30000 150000] [--seconds 4]
        [--out bench/results/blender_live_window.json] [--shots DIR]

The add-on is built into a zip from the checkout and installed into a temporary user
folder; tests/blender/window_live_drag.py drives the window. Beside each mode's figures,
``fixed_settle_would_release`` says whether its median pass is at least the fixed 0.3 s
settle delay live mode used to wait for: under that rule every move of such a drag was
taken for a release (derived from the measured pass time, not run).
"""

import argparse
import glob
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from json_out import write_json  # noqa: E402

FIXED_SETTLE = 0.3


def parse():
    p = argparse.ArgumentParser(prog="blender_live_window.py")
    p.add_argument("--counts", type=int, nargs="+", default=[30_000, 150_000])
    p.add_argument("--seconds", type=float, default=4.0)
    p.add_argument("--passes", type=int, default=12)
    p.add_argument("--out", default=str(ROOT / "bench" / "results" / "blender_live_window.json"))
    p.add_argument("--shots", default=None, help="folder to keep the mid-drag screenshots in")
    return p.parse_args()


def blender_version():
    out = subprocess.run(["blender", "--version"], capture_output=True, text=True).stdout
    return out.splitlines()[0].strip() if out else "unknown"


def run_count(tmp, zip_path, count, args):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.update(BLENDER_USER_SCRIPTS=str(tmp / "user" / "scripts"), BLENDER_USER_CONFIG=str(tmp / "user" / "config"))
    subprocess.run(["blender", "-b", "--factory-startup", "--python",
                    str(ROOT / "tests" / "blender" / "enable_and_save_prefs.py"), "--", zip_path],
                   env=env, check=True, capture_output=True)
    out = tmp / f"drag_{count}"
    subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", "blender", "--factory-startup",
                    "--enable-event-simulate", str(ROOT / "blend_samples" / "figure_and_bar.blend"), "--python",
                    str(ROOT / "tests" / "blender" / "window_live_drag.py"), "--", "--out", str(out),
                    "--count", str(count), "--seconds", str(args.seconds), "--passes", str(args.passes)],
                   env=env, check=True, capture_output=True, timeout=1200)
    results = json.loads((out / "results.json").read_text())
    if "error" in results:
        raise RuntimeError(results["error"])
    if args.shots:
        os.makedirs(args.shots, exist_ok=True)
        for mode in results["modes"]:
            target = os.path.join(args.shots, f"{count}_{os.path.basename(mode['screenshot'])}")
            shutil.copyfile(mode["screenshot"], target)
            mode["screenshot"] = target
    for mode in results["modes"]:
        if not args.shots:
            mode.pop("screenshot", None)
        mode["fixed_settle_would_release"] = mode["pass_s"] is not None and mode["pass_s"] >= FIXED_SETTLE
    return {"count": count, "modes": results["modes"]}


def main():
    args = parse()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        subprocess.run([sys.executable, str(ROOT / "scripts" / "make_addon_zip.py"), str(ROOT / "addon" / "arap_gs"),
                        str(tmp / "dist")], check=True, capture_output=True)
        zip_path = glob.glob(str(tmp / "dist" / "*.zip"))[0]
        runs = [run_count(tmp, zip_path, count, args) for count in args.counts]
    result = {"benchmark": "blender_live_window", "blender": blender_version(), "cpu_count": os.cpu_count(),
              "seconds": args.seconds, "passes_at_least": args.passes, "fixed_settle_s": FIXED_SETTLE,
              "runs": runs}
    write_json(args.out, result)
    for run in runs:
        for m in run["modes"]:
            print(f"{run['count']:>8,} {m['shading']:<9} {m['display']:<8} pass {m['pass_s']:.3f} s  "
                  f"{m['live_steps_per_s']:.1f} live steps/s  releases while moving {m['releases_started_while_moving']}")


if __name__ == "__main__":
    main()
