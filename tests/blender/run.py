"""Runs the in-Blender tests (tests/blender/check_*.py) inside Blender.

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/run.py -- \
        (--install-zip ZIP | --module-path DIR) [pytest arguments ...]

``--install-zip`` installs and enables the add-on zip as a user would (into
BLENDER_USER_SCRIPTS, which the caller points at a temporary folder);
``--module-path`` enables the ``arap_gs`` package found in DIR instead. The
shared test data folder comes from ARAPGS_TEST_DATA. Exit status: pytest's.
Files are named check_*.py so that the outer pytest run does not collect them.
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def parse(argv):
    argv = argv[argv.index("--") + 1:] if "--" in argv else []
    mode, value = argv[0], argv[1]
    if mode not in ("--install-zip", "--module-path"):
        sys.exit(f"run.py: expected --install-zip ZIP or --module-path DIR, got {mode!r}")
    return mode, value, argv[2:]


def enable_addon(mode, value):
    import addon_utils
    import bpy

    if mode == "--install-zip":
        result = bpy.ops.preferences.addon_install(filepath=value, overwrite=True)
        if result != {"FINISHED"}:
            sys.exit(f"run.py: installing {value} failed: {result}")
    else:
        sys.path.insert(0, value)
    module = addon_utils.enable("arap_gs", default_set=True, handle_error=None)
    if module is None:
        sys.exit("run.py: enabling the add-on arap_gs failed")
    return module


def default_checks():
    """Every check file except the one that needs a package without the native module."""
    names = sorted(n for n in os.listdir(HERE) if n.startswith("check_") and n.endswith(".py"))
    return [os.path.join(HERE, n) for n in names if n != "check_no_native.py"]


def main():
    mode, value, pytest_args = parse(sys.argv)
    module = enable_addon(mode, value)
    print(f"run.py: add-on loaded from {module.__file__}", flush=True)
    sys.path.insert(0, HERE)
    import blender_fixtures
    import pytest

    args = ["-q", "-p", "no:cacheprovider", "--rootdir", HERE, "--confcutdir", HERE,
            "-o", "python_files=check_*.py"] + (pytest_args or default_checks())
    sys.exit(pytest.main(args, plugins=[blender_fixtures]))


main()
