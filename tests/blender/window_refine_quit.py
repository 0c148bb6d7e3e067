"""Quitting Blender while a refinement runs, in a real window (run under Xvfb by
tests/test_blender.py, with TMPDIR set so that Blender's quit.blend lands in the test's folder):

    xvfb-run -a -s "-screen 0 1280x800x24" blender --factory-startup --enable-event-simulate \
        SAMPLE.blend --python tests/blender/window_refine_quit.py -- --out DIR

The sample's Figure is deformed and saved (DIR/deformed.blend); a Refine (modal, worker thread)
is started, and while it runs Blender is told to quit, as File > Quit does. Blender writes the
session (its last undo step) into quit.blend as it quits: that file must hold the deformed, unrefined splat whole
(the refinement writes its result only on the main thread, when it has finished), and Blender
must exit at once with status 0 (the operator's cancel stops the worker; no thread keeps the
process alive). DIR/results.json is written just before quitting.
"""

import json
import os
import sys
import threading
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from window_steps import deform_figure_and_save, enable_addon, run_steps, slow_refine  # noqa: E402
from window_steps import start_refine as start_figure_refine  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
OUT = ARGS[ARGS.index("--out") + 1]
RESULTS = {"steps": []}


def deform_and_save():
    enable_addon(**slow_refine())
    # Deform makes an undo step, as a click does: Blender writes quit.blend from the last undo
    # step's memory file, so without one it would hold the file as opened.
    RESULTS["deformed_file"] = deform_figure_and_save(OUT)


def start_refine():
    RESULTS["refine_invoke"] = start_figure_refine("Figure")


def quit_while_refining():
    from arap_gs.blender.ui_state import REFINE_STATES

    RESULTS["state_before_quit"] = REFINE_STATES.get("Figure")
    RESULTS["threads_before_quit"] = [t.name for t in threading.enumerate() if t.name == "arap_gs refine"]
    RESULTS["quit_at"] = time.time()
    RESULTS["steps"].append("quit_while_refining")
    with open(os.path.join(OUT, "results.json"), "w") as f:
        json.dump(RESULTS, f, indent=2)
    bpy.ops.wm.quit_blender()


run_steps([(0.5, deform_and_save), (0.5, start_refine), (1.5, quit_while_refining)], RESULTS, OUT)
