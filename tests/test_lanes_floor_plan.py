"""The lanes' scripts (scripts/lanes/) import one way: each module only from the floors below its own.

A static check with ``ast`` (nothing is imported), of every import statement, at module level
or inside a function: a deferred import inside a function is still a dependency.
"""

import ast
import pathlib

LANES = pathlib.Path(__file__).resolve().parents[1] / "scripts" / "lanes"
# Floor 0 reads lanes.json and says where things are; floor 1 makes and enters Debian roots;
# floor 2 builds, launches and builds a Python on both; floor 3 prepares the lanes and runs the checks.
FLOORS = {"table": 0, "roots": 1, "build_cp313": 2, "launch": 2, "source_python": 2, "prepare": 3,
          "run_checks": 3}


def imported_lane_modules(path):
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found & set(FLOORS)


def test_every_lanes_module_has_a_floor():
    assert {p.stem for p in LANES.glob("*.py")} == set(FLOORS)


def test_imports_go_only_to_lower_floors():
    upward = [(path.stem, other) for path in sorted(LANES.glob("*.py"))
              for other in sorted(imported_lane_modules(path)) if FLOORS[other] >= FLOORS[path.stem]]
    assert upward == []


def test_the_check_sees_a_deferred_import(tmp_path):
    probe = tmp_path / "table.py"
    probe.write_text("def f():\n    from roots import root_problem\n")
    assert imported_lane_modules(probe) == {"roots"}
