"""Prepares the Blender lanes of lanes.json; quick when everything is already there.

    /usr/bin/python3 scripts/lanes/prepare.py [LANE ...]     (default: every lane)

Builds the cp313 modules (build_cp313.py: the zip carries both ABIs), then for
each lane: downloads its wheels into the cache (pip, every file pinned by
version and sha256), makes its Debian root when it has one (roots.py), and
makes its virtual environment (``--system-site-packages``, so Debian's pytest
and numpy are shared; the wheels installed with ``--no-deps --no-index``),
which must then import bpy and report the lane's Blender version. A lane that
fails keeps its reason in ``$ARAPGS_CACHE/lanes/<id>.error``, which the tests
report; the exit status is 1 when any lane failed. Needs root for the Debian
roots (debootstrap, chroot).
"""

import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import build_cp313  # noqa: E402
import roots  # noqa: E402
import source_python  # noqa: E402
import table  # noqa: E402
from roots import log  # noqa: E402

VERSION_PROBE = "import bpy; print('BLENDER_VERSION', bpy.app.version_string)"


def wheels_dir():
    return table.cache_dir() / "wheels"


def sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def wheel_ok(name, expected):
    path = wheels_dir() / name
    return path.is_file() and sha256(path) == expected


def target_args(name):
    """pip download's target options for a wheel file name (its Python, ABI and platform tags)."""
    python, abi, platforms = name[:-len(".whl")].split("-")[-3:]
    if abi == "none":
        return []
    args = ["--implementation", "cp", "--python-version", f"{python[2]}.{python[3:]}", "--abi", abi]
    for platform in platforms.split("."):
        args += ["--platform", platform]
    return args


def download_wheels(lane):
    """Downloads the lane's wheels that are not in the cache yet (pip checks each hash)."""
    missing = {n: h for n, h in lane.wheels.items() if not wheel_ok(n, h)}
    if not missing:
        return
    wheels_dir().mkdir(parents=True, exist_ok=True)
    log(f"downloading {', '.join(sorted(missing))}")
    for name, digest in sorted(missing.items()):
        (wheels_dir() / name).unlink(missing_ok=True)
        with tempfile.NamedTemporaryFile("w", suffix=".txt") as req:
            req.write(table.wheel_requirement(name, digest) + "\n")
            req.flush()
            proc = subprocess.run([sys.executable, "-m", "pip", "download", "--quiet", "--no-deps",
                                   "--only-binary=:all:", "--no-cache-dir", "--require-hashes", "-r", req.name,
                                   "--dest", str(wheels_dir()), *target_args(name)],
                                  capture_output=True, text=True)
        if proc.returncode != 0 or not wheel_ok(name, digest):
            raise RuntimeError(f"could not download {name} from PyPI:\n{(proc.stdout + proc.stderr)[-3000:]}")


def install_args(wheel_dir, requirements):
    return ["-m", "pip", "install", "--quiet", "--no-index", "--find-links", wheel_dir, "--no-deps",
            "--no-compile", "--require-hashes", "-r", requirements]


def checked(proc, what):
    if proc.returncode != 0:
        raise RuntimeError(f"{what} failed:\n{(proc.stdout + proc.stderr)[-3000:]}")
    return proc.stdout


def blender_version(output):
    for line in output.splitlines():
        if line.startswith("BLENDER_VERSION "):
            return line.split()[1]
    return None


def make_venv(lane):
    """The lane's environment on this machine (Debian 12's Python)."""
    env_dir = lane.env_dir
    shutil.rmtree(env_dir, ignore_errors=True)
    run = dict(capture_output=True, text=True)
    checked(subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(env_dir)], **run),
            f"making the virtual environment {env_dir}")
    (env_dir / "requirements.txt").write_text(lane.requirements())
    python = str(env_dir / "bin" / "python")
    checked(subprocess.run([python, *install_args(str(wheels_dir()), str(env_dir / "requirements.txt"))], **run),
            f"pip install into {env_dir}")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    return checked(subprocess.run([python, "-c", VERSION_PROBE], env=env, **run), f"import bpy in {lane.id}")


def make_root_venv(lane):
    """The lane's environment inside its Debian root."""
    root = roots.ensure_root(lane.root_name, lane.root_spec)
    python = source_python.root_python(lane.root_name, table.load()["roots"])
    inside = f"{table.LANE_DIR_IN_ROOT}/{lane.id}"
    shutil.rmtree(lane.env_dir, ignore_errors=True)
    run = dict(capture_output=True, text=True)
    checked(roots.run_in_root(root, [python, "-m", "venv", "--system-site-packages", inside], **run),
            f"making the virtual environment {inside} in {lane.root_name}")
    (lane.env_dir / "requirements.txt").write_text(lane.requirements())
    binds = [(str(wheels_dir()), "/wheels", True)]
    checked(roots.run_in_root(root, [f"{inside}/bin/python", *install_args("/wheels", f"{inside}/requirements.txt")],
                              binds=binds, **run), f"pip install into {inside} in {lane.root_name}")
    return checked(roots.run_in_root(root, [f"{inside}/bin/python", "-c", VERSION_PROBE], **run),
                   f"import bpy in {lane.id}")


def prepare(lane):
    """Makes the lane ready (or leaves it as it is when its stamp matches)."""
    if lane.runner == "blender":
        return
    if lane.root is not None:
        roots.ensure_root(lane.root_name, lane.root_spec)
        source_python.root_python(lane.root_name, table.load()["roots"])
    if lane.stamp.is_file() and json.loads(lane.stamp.read_text()) == lane.stamp_content():
        return
    download_wheels(lane)
    log(f"making lane {lane.id}")
    output = make_venv(lane) if lane.runner == "venv" else make_root_venv(lane)
    version = blender_version(output)
    if version is None or not version.startswith(lane.blender):
        raise RuntimeError(f"lane {lane.id}: bpy reports Blender {version!r}, lanes.json says {lane.blender}:\n"
                           f"{output[-2000:]}")
    lane.stamp.write_text(json.dumps(lane.stamp_content(), indent=1) + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("lanes", nargs="*", help="lane ids (default: all)")
    parser.add_argument("--no-build", action="store_true", help="do not build the cp313 modules")
    options = parser.parse_args()
    start = time.monotonic()
    selected = [table.lane(i) for i in options.lanes] if options.lanes else table.lanes()
    failed = []
    if not options.no_build:
        try:
            build_cp313.build()
        except RuntimeError as exc:
            log(f"warning: {exc}")
            failed.append("cp313 build")
    for lane in selected:
        error = lane.error_file
        error.parent.mkdir(parents=True, exist_ok=True)
        try:
            prepare(lane)
            error.unlink(missing_ok=True)
        except (RuntimeError, OSError) as exc:
            error.write_text(str(exc))
            log(f"lane {lane.id} is not ready: {exc}")
            failed.append(lane.id)
    log(f"prepared {len(selected) - len([f for f in failed if f != 'cp313 build'])} of {len(selected)} lanes "
        f"in {time.monotonic() - start:.0f} s")
    if failed:
        sys.exit(f"lanes: not ready: {', '.join(failed)} (the tests of these lanes will fail with the reason)")


if __name__ == "__main__":
    main()
