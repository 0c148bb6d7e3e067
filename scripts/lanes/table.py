"""The lane table (lanes.json) and where each lane lives on this machine.

A *lane* is one Blender the add-on is tested in: Debian's ``blender`` package,
or an official build installed as the PyPI ``bpy`` module into a virtual
environment, either of Debian 12's Python 3.11 (on this machine) or of
Debian 13's Python 3.13 (inside a Debian root, see roots.py). Everything a
lane downloads or builds lives in the cache, ``$ARAPGS_CACHE`` (default
``~/.cache/arap_gs``), never in the checkout:

    wheels/<file>.whl           every wheel of lanes.json, checked against its sha256
    lanes/<lane id>/            the virtual environment of a lane run on this machine
    roots/<root name>/          a Debian root (debootstrap); its lanes' environments are in /opt/lanes/<id>
    build/cp313/                the CMake build folder of the cp313 modules (inside the root: /build)

Used by prepare.py (makes the lanes), run_checks.py and the tests (run them). This
module is the floor of scripts/lanes/: it imports none of the others (roots.py,
which makes and enters the roots, builds on it).
"""

import json
import os
import pathlib

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]  # the checkout
TABLE = HERE / "lanes.json"
LANE_DIR_IN_ROOT = "/opt/lanes"  # where a root's lane environments are, seen from inside the root


def cache_dir():
    return pathlib.Path(os.environ.get("ARAPGS_CACHE") or pathlib.Path.home() / ".cache" / "arap_gs")


STAMP = ".arapgs-root.json"  # in each root: what it was made from (roots.py)


def root_path(name):
    return cache_dir() / "roots" / name


def stamp_content(spec):
    """What a root made from its lanes.json entry records in its stamp."""
    return {"suite": spec["suite"], "mirror": spec["mirror"], "variant": "minbase",
            "packages": sorted(spec["packages"])}


def root_problem(name, spec):
    """Why the root cannot be used (None when it is made and matches lanes.json)."""
    stamp = root_path(name) / STAMP
    if not stamp.is_file():
        return f"Debian root {name} is not made ({root_path(name)}): run /usr/bin/python3 scripts/lanes/prepare.py"
    if json.loads(stamp.read_text()) != stamp_content(spec):
        return f"Debian root {name} was made from another lanes.json: run /usr/bin/python3 scripts/lanes/prepare.py"
    return None


PYTHON_STAMP = ".arapgs-python.json"  # in a source-built Python's prefix (source_python.py)


def root_python_spec(name, roots):
    """The source-built Python a root has (its own "python_source", or the one copied from the root
    named by "python_from"), or None: the root's Debian python3 serves."""
    spec = roots[name]
    if "python_from" in spec:
        return roots[spec["python_from"]]["python_source"]
    return spec.get("python_source")


def python_problem(name, roots):
    """Why the root's source-built Python is missing or stale (None when it matches lanes.json or the root
    needs none)."""
    spec = root_python_spec(name, roots)
    if spec is None:
        return None
    stamp = root_path(name) / spec["prefix"].lstrip("/") / PYTHON_STAMP
    how = "run /usr/bin/python3 scripts/lanes/prepare.py"
    if not stamp.is_file():
        return f"the Python {spec['version']} of Debian root {name} is not built: {how}"
    if json.loads(stamp.read_text()) != spec:
        return f"the Python of Debian root {name} was built from another lanes.json: {how}"
    return None


def load():
    return json.loads(TABLE.read_text())


def wheel_requirement(filename, sha256):
    """``name==version --hash=sha256:...`` for a wheel file name (PEP 427: name-version-tags.whl)."""
    name, version = filename.split("-")[:2]
    return f"{name}=={version} --hash=sha256:{sha256}"


class Lane:
    """One row of the table, with the paths of this machine."""

    def __init__(self, row, table):
        self.row = row
        self.id = row["id"]
        self.blender = row["blender"]
        self.python = row["python"]
        self.abi = row["abi"]
        self.runner = row["runner"]  # "blender" | "venv" | "root-venv"
        self.install = row["install"]  # "legacy" (addon_install) | "extension" (4.2+ extensions)
        self.checks = row.get("checks", "all")  # "all": tests/blender/check_*.py; "portable": portable_session.py
        self.wheels = {name: table["wheels"][name] for name in row.get("wheels", [])}
        self.root_name = row.get("root")
        self.root_spec = table["roots"][self.root_name] if self.root_name else None

    @property
    def root(self):
        """The Debian root this lane runs in (None: this machine)."""
        return cache_dir() / "roots" / self.root_name if self.root_name else None

    @property
    def env_dir(self):
        """The lane's virtual environment as seen by this machine."""
        if self.runner == "venv":
            return cache_dir() / "lanes" / self.id
        if self.runner == "root-venv":
            return self.root / LANE_DIR_IN_ROOT.lstrip("/") / self.id
        return None

    @property
    def python_in_lane(self):
        """The lane's interpreter, as the lane sees it."""
        if self.runner == "root-venv":
            return f"{LANE_DIR_IN_ROOT}/{self.id}/bin/python"
        return str(self.env_dir / "bin" / "python")

    def requirements(self):
        """The lane's pip requirements, every one pinned with == and its hash."""
        return "".join(wheel_requirement(name, sha) + "\n" for name, sha in sorted(self.wheels.items()))

    @property
    def stamp(self):
        return self.env_dir / "arapgs-lane.json" if self.env_dir else None

    @property
    def error_file(self):
        """Where prepare.py keeps why this lane could not be prepared."""
        return cache_dir() / "lanes" / f"{self.id}.error"

    def stamp_content(self):
        return {"id": self.id, "python": self.python, "requirements": self.requirements()}

    def problem(self):
        """Why this lane cannot run now (None when it can)."""
        if self.runner == "blender":
            exe = self.row["executable"]
            return None if os.access(exe, os.X_OK) else f"{exe} is not installed (apt-get install blender)"
        if self.error_file.is_file():
            return f"lane {self.id} could not be prepared (scripts/lanes/prepare.py): {self.error_file.read_text()}"
        if self.root is not None:
            problem = root_problem(self.root_name, self.root_spec) or python_problem(self.root_name,
                                                                                     load()["roots"])
            if problem:
                return problem
        how = f"run /usr/bin/python3 scripts/lanes/prepare.py {self.id}"
        if not self.stamp.is_file():
            return f"lane {self.id} is not prepared ({self.env_dir} missing): {how}"
        if json.loads(self.stamp.read_text()) != self.stamp_content():
            return f"lane {self.id} was prepared from another lanes.json: {how}"
        return None


def lanes():
    table = load()
    return [Lane(row, table) for row in table["lanes"]]


def lane(lane_id):
    for candidate in lanes():
        if candidate.id == lane_id:
            return candidate
    raise KeyError(f"no lane {lane_id!r} in {TABLE} (lanes: {', '.join(l.id for l in lanes())})")
