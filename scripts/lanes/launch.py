"""Runs a script in a lane: Blender's ``--python``, or the lane's Python with the bpy module.

The script is started the way the lane's Blender runs add-on code:

    blender lane:   blender -b --factory-startup --python-exit-code 1 --python SCRIPT -- ARGS
    bpy lanes:      LANE_PYTHON SCRIPT -- ARGS

with a fresh user folder under ``work`` (BLENDER_USER_SCRIPTS, _CONFIG and, for
4.2+, _EXTENSIONS) and the shared test data in ARAPGS_TEST_DATA. A lane in a
Debian root sees the checkout at /src, the test data read-only at /data, ``work``
at its own path and a scratch folder as /tmp, so paths under ``work`` mean the
same inside and outside; everything else is the root's own.
"""

import os
import pathlib
import shutil
import subprocess

import roots
from table import ROOT

DATA = pathlib.Path(os.environ.get("ARAPGS_TEST_DATA", ROOT.parent / "shared" / "data"))
SRC_IN_ROOT = "/src"
DATA_IN_ROOT = "/data"


def splat_transform():
    """PlayCanvas splat-transform's command line (fetched by scripts/setup.sh), or None."""
    cache = pathlib.Path(os.environ.get("ARAPGS_MODEL_CACHE", ROOT / ".cache" / "models"))
    cli = cache / "splat-transform" / "node_modules" / "@playcanvas" / "splat-transform" / "bin" / "cli.mjs"
    return ["node", str(cli)] if cli.is_file() and shutil.which("node") else None


def check_inputs(work):
    """Inputs the in-Blender checks take from the environment, made under work: ARAPGS_TEST_SPZ, an
    SPZ file written by a third-party writer (splat-transform) from a PLY of the shared data. When
    it cannot be made the variable is left out and the check that needs it says so."""
    command = splat_transform()
    if command is None:
        return {}
    target = pathlib.Path(work) / "playbot_lod4.spz"
    proc = subprocess.run([*command, str(DATA / "playbot" / "playbot_lod4.ply"), str(target)],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    return {"ARAPGS_TEST_SPZ": str(target)} if proc.returncode == 0 and target.is_file() else {}


def user_env(work):
    user = pathlib.Path(work) / "user"
    return {"BLENDER_USER_SCRIPTS": str(user / "scripts"), "BLENDER_USER_CONFIG": str(user / "config"),
            "BLENDER_USER_EXTENSIONS": str(user / "extensions")}


def checkout_path(lane, path):
    """A path in the checkout as the lane sees it (under /src in a Debian root)."""
    path = pathlib.Path(path).resolve()
    return path if lane.root is None else SRC_IN_ROOT + "/" + path.relative_to(ROOT).as_posix()


def argv_for(lane, script, args):
    if lane.runner == "blender":
        return [lane.row["executable"], "-b", "--factory-startup", "--python-exit-code", "1",
                "--python", str(script), "--", *map(str, args)]
    return [lane.python_in_lane, str(script), "--", *map(str, args)]


def run(lane, script, args, work, env=None, timeout=None):
    """Runs ``script`` (a path in the checkout) with ``args`` in the lane; returns the CompletedProcess.

    stdout and stderr are captured together (text). ``env`` adds variables.
    """
    work = pathlib.Path(work)
    work.mkdir(parents=True, exist_ok=True)
    script = pathlib.Path(script).resolve()
    extra = {**user_env(work), **(env or {})}
    common = dict(stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    if lane.root is None:
        base = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
        return subprocess.run(argv_for(lane, script, args), env={**base, "ARAPGS_TEST_DATA": str(DATA), **extra},
                              cwd=work, **common)
    scratch = work / "root-tmp"
    scratch.mkdir(exist_ok=True)
    inside = checkout_path(lane, script)
    binds = [(str(scratch), "/tmp", False), (str(ROOT), SRC_IN_ROOT, True), (str(DATA), DATA_IN_ROOT, True),
             (str(work), str(work), False)]
    return roots.run_in_root(lane.root, argv_for(lane, inside, args), binds=binds, cwd=str(work),
                             env={"ARAPGS_TEST_DATA": DATA_IN_ROOT, "TMPDIR": "/tmp", **extra}, **common)
