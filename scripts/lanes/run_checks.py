"""Runs the in-Blender checks (tests/blender/check_*.py) in one lane and shows their output.

    /usr/bin/python3 scripts/lanes/run_checks.py LANE [--zip ZIP] [pytest arguments ...]
    /usr/bin/python3 scripts/lanes/run_checks.py --list

What tests/test_blender_lanes.py does for one lane, for working on a lane: the
zip (default: ``bash scripts/package.sh --no-build``) is installed into a fresh
user folder in a temporary directory, then tests/blender/run.py runs pytest
inside that Blender (every check but check_no_native.py unless the arguments
name tests, e.g. ``/src/tests/blender/check_io.py`` for a lane in a Debian root,
or ``-k export``). A lane with ``checks: portable`` runs
tests/blender/portable_session.py and prints its results. Prepare the lane first
(prepare.py LANE). Exit status: the checks'.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import launch  # noqa: E402
import table  # noqa: E402


def default_zip():
    proc = subprocess.run(["bash", str(table.ROOT / "scripts" / "package.sh"), "--no-build"],
                          stdout=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        sys.exit("run_checks: making the zip failed (see above)")
    return proc.stdout.strip().splitlines()[-1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("lane", nargs="?")
    parser.add_argument("--list", action="store_true", help="list the lanes and whether each can run")
    parser.add_argument("--zip", help="the add-on zip (default: made from what is built)")
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    options, pytest_args = parser.parse_known_args()
    if options.list or not options.lane:
        for lane in table.lanes():
            print(f"{lane.id:18} Blender {lane.blender:7} Python {lane.python}  {lane.problem() or 'ready'}")
        return
    lane = table.lane(options.lane)
    problem = lane.problem()
    if problem:
        sys.exit(f"run_checks: {problem}")
    work = tempfile.mkdtemp(prefix=f"arapgs-{lane.id}-")
    try:
        zip_copy = os.path.join(work, "arap_gs.zip")
        shutil.copyfile(options.zip or default_zip(), zip_copy)
        if lane.checks == "portable":  # no pytest in that root: the session writes its results
            out = os.path.join(work, "out")
            proc = launch.run(lane, table.ROOT / "tests" / "blender" / "portable_session.py", [zip_copy, out], work)
            print(proc.stdout)
            results = os.path.join(out, "results.json")
            print(open(results).read() if os.path.isfile(results) else "run_checks: no results.json")
            sys.exit(proc.returncode)
        mode = "--install-zip" if lane.install == "legacy" else "--install-extension"
        args = [mode, zip_copy, *pytest_args, "--basetemp", os.path.join(work, "inner")]
        env = {**launch.check_inputs(work), **({"ARAPGS_EXPECT_INSTALLED": "1"} if lane.install == "legacy" else {})}
        proc = launch.run(lane, table.ROOT / "tests" / "blender" / "run.py", args, work, env=env)
        print(proc.stdout)
        sys.exit(proc.returncode)
    finally:
        if options.keep:
            print(f"run_checks: kept {work}", file=sys.stderr)
        else:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
