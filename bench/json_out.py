"""Writing a benchmark's JSON result: through a temporary file renamed into place.

Kept apart from common.py so that the Blender benchmarks can use it without common's
sys.path change (they measure the add-on Blender has installed)."""

import json
import os


def write_json(path, data):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(data, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)
