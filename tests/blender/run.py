"""Runs the in-Blender tests (tests/blender/check_*.py) inside Blender.

    blender -b --factory-startup --python-exit-code 1 --python tests/blender/run.py -- \
        (--install-zip ZIP | --install-extension ZIP | --module-path DIR) [pytest arguments ...]
    python tests/blender/run.py -- ...        (the same with the bpy module)

``--install-zip`` installs and enables the add-on zip as a user would with the
legacy installer (into BLENDER_USER_SCRIPTS, which the caller points at a
temporary folder); ``--install-extension`` installs it as a Blender 4.2+
extension into the "user_default" repository (BLENDER_USER_EXTENSIONS), where
it is the package ``bl_ext.user_default.arap_gs``: ``arap_gs`` is then made an
alias of it (module_alias.py), so the checks import it by either name;
``--module-path`` enables the ``arap_gs`` package found in DIR instead
(addon_install.py). Pytest arguments that name no test file run the default set
(every check but check_no_native.py; check_native.py only where Blender has native
splat objects). The shared test data folder comes from ARAPGS_TEST_DATA.
Exit status: pytest's.
Files are named check_*.py so that the outer pytest run does not collect them.
"""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def parse(argv):
    argv = argv[argv.index("--") + 1:] if "--" in argv else []
    mode, value = argv[0], argv[1]
    if mode not in ("--install-zip", "--install-extension", "--module-path"):
        sys.exit(f"run.py: expected --install-zip ZIP, --install-extension ZIP or --module-path DIR, got {mode!r}")
    return mode, value, argv[2:]


def enable_addon(mode, value):
    sys.path.insert(0, HERE)
    import addon_install

    install = {"--install-zip": addon_install.install_zip, "--install-extension": addon_install.install_extension,
               "--module-path": addon_install.enable_from}[mode]
    try:
        return install(value)
    except RuntimeError as exc:
        sys.exit(f"run.py: {exc}")


def has_native_splats():
    """Blender 5.3+: point clouds of type GAUSSIAN_SPLAT, which Blender draws itself."""
    import bpy

    pointcloud = getattr(bpy.types, "PointCloud", None)
    return (pointcloud is not None and "type" in pointcloud.bl_rna.properties
            and "GAUSSIAN_SPLAT" in pointcloud.bl_rna.properties["type"].enum_items.keys())


def default_checks():
    """What runs when the pytest arguments name no test: every check file except the one that
    needs a package without the native module, and check_native.py only where Blender has
    native splat objects."""
    skip = {"check_no_native.py"} | (set() if has_native_splats() else {"check_native.py"})
    names = sorted(n for n in os.listdir(HERE) if n.startswith("check_") and n.endswith(".py"))
    return [os.path.join(HERE, n) for n in names if n not in skip]


def main():
    mode, value, pytest_args = parse(sys.argv)
    module = enable_addon(mode, value)
    print(f"run.py: add-on loaded from {module.__file__}", flush=True)
    sys.path.insert(0, HERE)
    import blender_fixtures
    import pytest

    names_tests = any(a.endswith(".py") or "::" in a for a in pytest_args)
    args = ["-q", "-p", "no:cacheprovider", "--rootdir", HERE, "--confcutdir", HERE,
            "-o", "python_files=check_*.py"] + pytest_args + ([] if names_tests else default_checks())
    status = pytest.main(args, plugins=[blender_fixtures])
    import addon_install

    addon_install.finish(module, int(status))


main()
