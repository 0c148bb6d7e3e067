"""Running a benchmark script in the Blender lanes (scripts/lanes/lanes.json, prepared by
scripts/lanes/prepare.py) with this checkout's add-on, for the *_lanes.py drivers."""

import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts" / "lanes"))
import launch  # noqa: E402
import table  # noqa: E402


def lanes_named(names, prog):
    """The lanes called ``names``, in that order; exits naming the unknown ones."""
    lanes = {lane.id: lane for lane in table.lanes()}
    unknown = [name for name in names if name not in lanes]
    if unknown:
        sys.exit(f"{prog}: unknown lanes {unknown}; known: {sorted(lanes)}")
    return [lanes[name] for name in names]


def run_in_lane(lane, script, args, work, prog):
    """Runs bench/``script`` in ``lane`` with ``args`` + ``--out``; returns the JSON it wrote."""
    problem = lane.problem()
    if problem:
        sys.exit(f"{prog}: lane {lane.id} cannot run: {problem}")
    out = pathlib.Path(work) / f"{lane.id}.json"
    addon = launch.checkout_path(lane, ROOT / "addon")
    proc = launch.run(lane, ROOT / "bench" / script, [*args, "--out", str(out)], work,
                      env={"ARAPGS_ADDON_PATH": str(addon)}, timeout=3600)
    if proc.returncode != 0 or not out.is_file():
        sys.exit(f"{prog}: lane {lane.id} failed:\n{proc.stdout[-4000:]}")
    return json.loads(out.read_text())
