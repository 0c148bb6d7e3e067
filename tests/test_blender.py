"""The Blender add-on in Debian's real Blender, run from plain pytest.

Each test starts Blender in background mode with a fresh user folder
(BLENDER_USER_SCRIPTS / BLENDER_USER_CONFIG in a temporary directory). The
installed zip's in-Blender checks (tests/blender/check_*.py) run in every
Blender lane, this one included: tests/test_blender_lanes.py. Here: the add-on
without its engine, the sample scene, and a real window.
"""

import json
import os
import pathlib
import shutil
import subprocess

import pytest

from conftest import DATA, ROOT

BLENDER = shutil.which("blender")
RUN = ROOT / "tests" / "blender" / "run.py"
CHECKS = ROOT / "tests" / "blender"
pytestmark = pytest.mark.skipif(BLENDER is None, reason="Blender is not installed (apt-get install blender)")


def blender_env(tmp_path, **extra):
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.update(BLENDER_USER_SCRIPTS=str(tmp_path / "user" / "scripts"),
               BLENDER_USER_CONFIG=str(tmp_path / "user" / "config"),
               ARAPGS_TEST_DATA=str(DATA), **extra)
    return env


def run_checks(tmp_path, loader, checks, timeout=300, **env):
    command = [BLENDER, "-b", "--factory-startup", "--python-exit-code", "1", "--python", str(RUN), "--",
               *loader, *[str(CHECKS / c) for c in checks], "--basetemp", str(tmp_path / "inner")]
    proc = subprocess.run(command, env=blender_env(tmp_path, **env), capture_output=True, text=True,
                          timeout=timeout, cwd=str(tmp_path))
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output[-8000:]
    return output


def test_addon_registers_without_native_module(tmp_path):
    package = tmp_path / "addons" / "arap_gs"
    shutil.copytree(ROOT / "addon" / "arap_gs", package,
                    ignore=shutil.ignore_patterns("_core*.so", "__pycache__"))
    output = run_checks(tmp_path, ["--module-path", str(package.parent)], ["check_no_native.py"])
    assert "3 passed" in output


SAMPLE = ROOT / "blend_samples" / "figure_and_bar.blend"


def blender(tmp_path, *args, timeout=300, **env):
    command = [BLENDER, "-b", *map(str, args)]
    proc = subprocess.run(command, env=blender_env(tmp_path, **env), capture_output=True, text=True,
                          timeout=timeout, cwd=str(tmp_path))
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-6000:]
    return proc.stdout


def read_png(path):
    """(H, W, 4) uint8 pixels of a PNG, decoded with zlib only (no image library needed)."""
    import struct
    import zlib

    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks = 8, {}
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        chunks.setdefault(kind, []).append(data[pos + 8:pos + 8 + length])
        pos += 12 + length
    width, height, depth, color_type = struct.unpack(">IIBB", chunks[b"IHDR"][0][:10])
    assert depth == 8 and color_type in (2, 6), (depth, color_type)
    channels = 3 if color_type == 2 else 4
    raw = zlib.decompress(b"".join(chunks[b"IDAT"]))
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b, c = previous[i], previous[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        previous = line
    import numpy as np

    image = np.frombuffer(b"".join(rows), dtype=np.uint8).reshape(height, width, channels)
    return image if channels == 4 else np.concatenate([image, np.full((height, width, 1), 255, np.uint8)], 2)


def test_sample_runs_headless_and_matches_the_engine(tmp_path, addon_zip):
    """The README's main job as a user with the add-on installed runs it, and `-f 1` renders the file."""
    import numpy as np

    import arap_gs

    blender(tmp_path, "--factory-startup", "--python", CHECKS / "enable_and_save_prefs.py", "--", addon_zip)
    out = tmp_path / "demo"
    blender(tmp_path, SAMPLE, "--python-exit-code", "1", "--python", ROOT / "blend_samples" / "run_sample.py",
            "--", "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["objects"]) == {"Figure", "Bar"}
    for name, entry in summary["objects"].items():
        recipe = arap_gs.load_recipe(out / f"{name}_recipe.json")
        expected, _ = arap_gs.deform(arap_gs.load_ply(out / f"{name}.ply"), recipe)
        edited = arap_gs.load_ply(out / f"{name}_edited.ply")
        assert entry["deform"]["moved_gaussians"] > 1000
        for field in ("means", "rotations", "log_scales", "f_rest", "f_dc", "opacity"):
            np.testing.assert_allclose(getattr(edited, field), getattr(expected, field), atol=1e-6, err_msg=field)

    before, after = read_png(out / "before.png"), read_png(out / "after.png")
    assert before.shape == after.shape == (400, 640, 4)
    changed = np.abs(before.astype(int) - after.astype(int)).max(axis=2) > 8
    assert 0.005 < changed.mean() < 0.3  # the head and the bar's end moved, the rest did not

    # `blender -b file.blend -f 1`: the render engine from the saved preferences renders the file as saved.
    blender(tmp_path, SAMPLE, "-o", tmp_path / "frame_####", "-F", "PNG", "-f", "1")
    frame = read_png(tmp_path / "frame_0001.png")
    assert np.abs(frame.astype(int) - before.astype(int)).max() <= 1


ANIMATED_SAMPLE = ROOT / "blend_samples" / "figure_nod.blend"


@pytest.mark.parametrize("sample", [SAMPLE, ANIMATED_SAMPLE], ids=lambda p: p.name)
def test_committed_sample_is_what_the_script_makes(tmp_path, sample):
    import numpy as np

    blender(tmp_path, "--factory-startup", "--python", ROOT / "blend_samples" / "make_samples.py", "--",
            "--out", tmp_path)
    dumps = []
    for name, blend in (("committed", sample), ("made", tmp_path / sample.name)):
        target = tmp_path / f"{name}.npz"
        blender(tmp_path, "--factory-startup", blend, "--python", CHECKS / "dump_splats.py", "--", target)
        dumps.append(np.load(target))
    committed, made = dumps
    assert sorted(committed.files) == sorted(made.files) and len(committed.files) > 20
    for key in committed.files:
        np.testing.assert_array_equal(committed[key], made[key], err_msg=key)
    assert sample.stat().st_size < 3e6


def test_animated_sample_renders_its_frames_and_the_cli_reproduces_them(tmp_path, addon_zip):
    """blend_samples/run_animation.py: the nodding Figure's frames rendered and exported; the CLI's animate
    of the exported track gives the same files; `blender -b figure_nod.blend -a` renders those frames."""
    import numpy as np

    import arap_gs
    from arap_gs.animation import animate

    blender(tmp_path, "--factory-startup", "--python", CHECKS / "enable_and_save_prefs.py", "--", addon_zip)
    out = tmp_path / "animation"
    blender(tmp_path, ANIMATED_SAMPLE, "--python-exit-code", "1", "--python",
            ROOT / "blend_samples" / "run_animation.py", "--", "--out", out, "--frames", "1", "7", "19")
    summary = json.loads((out / "summary.json").read_text())
    assert [summary["frames"][f]["source"] for f in ("1", "7", "19")] == ["EXACT"] * 3
    renders = {f: read_png(out / f"frame_{f:04d}.png") for f in (1, 7, 19)}
    for a, b in ((1, 7), (1, 19), (7, 19)):  # the head nods: only a part of each frame changes
        changed = (abs(renders[a].astype(int) - renders[b].astype(int)).max(axis=2) > 8).mean()
        assert 0.002 < changed < 0.2, (a, b, changed)
    animate(str(out / "Figure_rest.ply"), str(out / "Figure.track.json"), str(tmp_path / "cli_####.ply"))
    for f in (1, 7, 19):
        exported, cli = arap_gs.load_ply(out / f"Figure_{f:04d}.ply"), arap_gs.load_ply(tmp_path / f"cli_{f:04d}.ply")
        for field in ("means", "rotations", "log_scales", "f_rest"):
            assert np.array_equal(getattr(exported, field), getattr(cli, field)), (f, field)
    # The render job: `-a` over frames 7..7 renders what the sample rendered at frame 7.
    blender(tmp_path, ANIMATED_SAMPLE, "-o", tmp_path / "job_####", "-F", "PNG", "-s", "7", "-e", "7", "-a")
    assert np.abs(read_png(tmp_path / "job_0007.png").astype(int) - renders[7].astype(int)).max() <= 1


def saturated_fraction(image):
    rgb = image[..., :3].astype(int)
    return float(((rgb.max(axis=2) - rgb.min(axis=2)) > 80).mean())


def test_a_normal_second_start_keeps_the_addon_enabled_with_its_preferences(tmp_path, addon_zip):
    """Enabled once and saved (as a user does in Preferences), the add-on is there at the next
    normal start (no --factory-startup), with the preferences the user set."""
    blender(tmp_path, "--factory-startup", "--python", CHECKS / "enable_and_save_prefs.py", "--", addon_zip,
            "--set", "live_nodes=2345", "--set", "viewport_scale=0.75")
    found_file = tmp_path / "second_start.json"
    blender(tmp_path, "--python", CHECKS / "second_start.py", "--", found_file)
    found = json.loads(found_file.read_text())
    assert found["enabled"] and found["module"] == "arap_gs"
    assert found["preferences"]["live_nodes"] == 2345
    assert found["preferences"]["viewport_scale"] == pytest.approx(0.75)
    assert found["preferences"]["settle_delay"] == pytest.approx(0.3)  # untouched: the default
    assert found["operators"] and found["panel"]


needs_xvfb = pytest.mark.skipif(shutil.which("xvfb-run") is None,
                                reason="xvfb-run is not installed (apt-get install xvfb)")


def run_in_own_session(command, timeout, **kwargs):
    """subprocess.run with stdout and stderr captured, in a session of its own: when it runs past
    ``timeout`` the whole group is killed (xvfb-run's Xvfb and Blender too, which a plain timeout
    leaves running, loading the machine for the tests after it), then TimeoutExpired is raised."""
    import signal

    proc = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, **kwargs)
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise
    return subprocess.CompletedProcess(command, proc.returncode, stdout, stderr)


def window_results(tmp_path, addon_zip, script, out, *args, timeout, env=None, blend=None):
    """Runs ``script`` (tests/blender/) in a real Blender window under Xvfb on the sample (or ``blend``),
    with the add-on installed from the zip, writing into ``out``; returns its results.json (and the
    environment's ``env`` added)."""
    blender(tmp_path, "--factory-startup", "--python", CHECKS / "enable_and_save_prefs.py", "--", addon_zip)
    command = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", BLENDER, "--factory-startup",
               "--enable-event-simulate", str(blend or SAMPLE), "--python", str(CHECKS / script),
               "--", "--out", str(out), *map(str, args)]
    proc = run_in_own_session(command, env=blender_env(tmp_path, **(env or {})), timeout=timeout, cwd=str(tmp_path))
    window_results.last = proc
    results_file = out / "results.json"
    assert results_file.exists(), (proc.stdout + proc.stderr)[-6000:]
    results = json.loads(results_file.read_text())
    assert "error" not in results, results["error"]
    return results


def assert_same_splats(tmp_path, first, second):
    """Two .blend files, read back by another Blender, hold the same splat attributes, rest copies
    and handles, bit for bit."""
    import numpy as np

    dumps = []
    for i, path in enumerate((first, second)):
        target = tmp_path / f"dump_{i}.npz"
        blender(tmp_path, "--factory-startup", path, "--python", CHECKS / "dump_splats.py", "--", target)
        dumps.append(np.load(target))
    a, b = dumps
    assert sorted(a.files) == sorted(b.files) and any(k.endswith("/rest") for k in a.files)
    for key in a.files:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)


@needs_xvfb
def test_saving_and_opening_files_while_a_refinement_runs_loses_nothing(tmp_path, addon_zip):
    """A file saved while Refine runs holds the whole unrefined splat; opening a file while it runs
    stops the job (no worker thread left, state "cancelled") and nothing writes into the opened
    splat afterwards. The saved files, read back by another Blender, hold every attribute and
    handle exactly as before the refinement."""
    results = window_results(tmp_path, addon_zip, "window_refine_files.py", tmp_path / "files", timeout=300)
    assert results["steps"][-1] == "still_untouched"
    assert results["refine_invoke"] == ["RUNNING_MODAL"]
    assert results["state_while_saving"] == "running" and results["threads_while_saving"] == ["arap_gs refine"]
    assert results["threads_before_open"] == ["arap_gs refine"]  # still running when the file was opened
    assert results["during"] == results["deformed"]
    assert results["threads_after_open"] == [] and results["state_after_open"] == "cancelled"
    assert results["opened"] == results["opened_later"] == results["deformed"]
    assert_same_splats(tmp_path, results["deformed_file"], results["during_file"])


@needs_xvfb
def test_quitting_while_a_refinement_runs_exits_at_once_and_keeps_the_whole_splat(tmp_path, addon_zip):
    """File > Quit while Refine runs: Blender exits at once with status 0 (no worker keeps it
    alive), and the quit.blend it writes holds the deformed splat exactly, unrefined."""
    import time

    temp = tmp_path / "tmp"
    temp.mkdir()
    results = window_results(tmp_path, addon_zip, "window_refine_quit.py", tmp_path / "quit", timeout=300,
                             env={"TMPDIR": str(temp)})
    exited = time.time()
    assert results["steps"][-1] == "quit_while_refining" and results["refine_invoke"] == ["RUNNING_MODAL"]
    assert results["state_before_quit"] == "running" and results["threads_before_quit"] == ["arap_gs refine"]
    assert window_results.last.returncode == 0, window_results.last.stderr[-3000:]
    assert exited - results["quit_at"] < 30  # a 3000-iteration refinement would take minutes
    quit_file = temp / "quit.blend"
    assert quit_file.is_file(), sorted(p.name for p in temp.iterdir())
    assert_same_splats(tmp_path, results["deformed_file"], quit_file)


@needs_xvfb
def test_two_refinements_at_once_both_work_and_edits_of_a_refining_splat_are_refused(tmp_path, addon_zip):
    """Refine started on two objects at once: both run (a worker thread each) and give bit for bit
    what each gives when refined alone. While they run, a second Refine, Deform, Reset and a live
    step of a refining object are refused, from the operators and from the API, with a message
    naming it, and nothing changes either splat before its refinement ends."""
    results = window_results(tmp_path, addon_zip, "window_two_edits.py", tmp_path / "two", timeout=400)
    assert results["steps"][-1] == "refine_each_alone"
    assert results["invoke_Figure"] == results["invoke_Bar"] == ["RUNNING_MODAL"]
    assert results["states_while_running"] == {"Figure": "running", "Bar": "running"}
    assert results["threads_while_running"] == ["arap_gs refine", "arap_gs refine"]
    for what, message in results["refusals"].items():
        assert message is not None and "'Figure' is being refined" in message, (what, message)
    assert results["digests_while_running"] == results["deformed"]
    assert results["states_after"] == {"Figure": "finished", "Bar": "finished"} and results["threads_after"] == []
    assert results["reopened"] == results["deformed"]
    for name in ("Figure", "Bar"):
        assert results["concurrent"][name] != results["deformed"][name]  # the refinement changed it
        assert results["concurrent"][name] == results["alone"][name], name


def orangeish(rgb):
    """Pixels of an orange hue, dimmed ones too (the outline's speckle between a splat's points)."""
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return (r > 100) & (r - b > 60) & (r - g > 30)


def selection_orange(image):
    """Pixels in Blender's default selection oranges (outline and the engine's bounding box)."""
    rgb = image[..., :3].astype(int)
    return (rgb[..., 0] > 200) & (rgb[..., 1] > 90) & (rgb[..., 1] < 200) & (rgb[..., 2] < 100)


@needs_xvfb
def test_rendered_shading_shows_the_selected_splat_with_a_box_not_an_outline_over_it(tmp_path, addon_zip):
    """Blender outlines a selected splat along every shard of its display, an orange mesh over the
    engine's image in Rendered shading. There the view's outline is switched off and the splat's
    bounding box drawn instead; Solid shading gets the outline back; an artist who switches it on
    in Rendered shading keeps it. The same in Material Preview with EEVEE, where the outline was an
    orange speckle between the points. Overlays behind the splat (the floor grid) are hidden by it."""
    import numpy as np

    results = window_results(tmp_path, addon_zip, "window_selection_outline.py", tmp_path / "outline", timeout=240)
    assert results["steps"][-1] == "material_outline_shot"
    assert results["outline_at_start"] is True
    assert results["outline_in_rendered"] is False
    assert results["outline_in_solid"] is True
    assert results["outline_in_rendered_again"] is False
    assert results["outline_after_artist"] is True
    x, y, w, h = results["view_region"]
    boxed = selection_orange(read_png(results["rendered_selected"])[800 - (y + h):800 - y, x:x + w]).sum()
    outlined = selection_orange(read_png(results["rendered_outline_on"])[800 - (y + h):800 - y, x:x + w]).sum()
    assert boxed > 500  # the box's twelve edges are drawn (the Bar's orange stripe counts in both)
    assert outlined > 3 * boxed and outlined - boxed > 15000, (outlined, boxed)  # the outline covered the splat

    # Material Preview with EEVEE (Points display): the outline off, the box drawn; the artist's outline
    # would speckle the splat's gaps with orange
    assert results["outline_in_material"] is False and results["outline_in_material_after_artist"] is True
    boxed = read_png(results["material_selected"])[800 - (y + h):800 - y, x:x + w, :3].astype(int)
    outlined = read_png(results["material_outline_on"])[800 - (y + h):800 - y, x:x + w, :3].astype(int)
    box_only, speckle = (orangeish(boxed) & ~orangeish(outlined)).sum(), (orangeish(outlined) & ~orangeish(boxed)).sum()
    assert box_only > 500 and speckle > 2 * box_only, (box_only, speckle)

    # The floor grid seen behind the splat (Rendered, Points display, nothing selected): drawn around the
    # splat but not over it, the engine writing the splat's depth (without it: 453 pixels of grid lines
    # over the body, measured)
    on = read_png(results["grid_on"])[800 - (y + h):800 - y, x:x + w, :3].astype(int)
    off = read_png(results["grid_off"])[800 - (y + h):800 - y, x:x + w, :3].astype(int)
    splat = (off.max(axis=2) - off.min(axis=2)) > 80
    inner = splat.copy()  # away from the splat's soft edge, where the grid rightly shows through
    for dy in (-3, 0, 3):
        for dx in (-3, 0, 3):
            inner &= np.roll(np.roll(splat, dy, 0), dx, 1)
    overlay = np.abs(on - off).max(axis=2) > 40
    assert inner.sum() > 20000 and (overlay & ~splat).sum() > 1000  # the splat is there, and so is the grid
    assert (overlay & inner).sum() <= 10, (overlay & inner).sum()


@needs_xvfb
def test_window_session_sidebar_undo_and_f12(tmp_path, addon_zip):
    """A real window under Xvfb: the ARAP-GS tab, Rendered shading, Deform + Ctrl-Z, Refine + Esc (its
    progress bar in the status bar), F12, and the file browsers of File > Export and File > Import."""
    results = window_results(tmp_path, addon_zip, "window_session.py", tmp_path / "window", timeout=240)
    assert results["steps"][-1] == "imported"

    shot = read_png(results["screenshot"])
    assert shot.shape[:2] == (800, 1280)
    assert shot[..., :3].std() > 20  # not a blank window
    x, y, w, h = results["sidebar_region"]  # window coordinates, origin bottom-left
    sidebar = shot[800 - (y + h):800 - y, x:x + w]
    assert (sidebar[..., :3].max(axis=2) > 200).mean() > 0.01  # the panel's text is drawn
    assert saturated_fraction(shot[:, :x]) > 0.02  # the splats, drawn by the renderer in the view

    # Numpad 1 (orthographic Front view): the renderer draws it too (it once refused, leaving it blank)
    assert results["ortho_is_perspective"] is False
    ortho = read_png(results["ortho_screenshot"])
    x, y, w, h = results["view_region"]
    assert saturated_fraction(ortho[800 - (y + h):800 - y, x:x + w]) > 0.02
    # No visible splat: the view says so in the notice colour (view_notices.PROBLEM_COLOUR), top left
    empty = read_png(results["nothing_screenshot"])[800 - (y + h):800 - y, x:x + w]
    notice = empty[:160, :520, :3].astype(int)
    reddish = (notice[..., 0] > 200) & (notice[..., 0] - notice[..., 1] > 70) & (notice[..., 0] - notice[..., 2] > 70)
    assert reddish.sum() > 200

    assert results["deform_moved"] > 0.1 and results["undo_max_difference"] == 0.0
    assert results["refine_invoke"] == ["RUNNING_MODAL"]  # the worker runs while the window stays live
    assert results["state_before_escape"] == "running" and results["state_after_escape"] == "cancelled"
    assert results["f_dc_after_escape"] == results["f_dc_before_refine"]  # Esc: unchanged
    assert results["state_after_refine"] == "finished"
    assert results["f_dc_after_refine"] != results["f_dc_before_refine"]  # a full run writes its result
    assert saturated_fraction(read_png(results["f12"])) > 0.05
    # A prior whose model is missing: refused before a job starts; the whole message (what to do in
    # Blender) and a short line for the status bar, the last report, which the status bar shows
    reports = results["missing_model_reports"]
    assert reports is not None and "Edit > Preferences > Add-ons > ARAP-GS" in reports and "setup.sh" not in reports
    last = reports.strip().splitlines()[-1]
    assert "ESRGAN (medium) model not found" in last and len(last) <= 110, last
    assert "common.py" not in window_results.last.stderr  # reported without a Python error
    # (Blender's status bar shows no report banner under Xvfb with simulated events, for any operator,
    # so the short line's place there is not checked here; it is the last report, which is the one shown)

    # Refine's progress: the status bar shows a bar filled to the job's fraction, and its status line
    progress = results["refine_progress"]
    assert 0.05 <= progress["drawn_fraction"] < 1 and "iteration" in progress["status"]
    height = progress["status_bar"][3]
    strip = read_png(progress["screenshot"])[800 - height:, :, :3].astype(int)
    filled = ((strip[..., 2] - strip[..., 0]) > 30).any(axis=0).sum()  # the bar's blue fill, in columns
    assert abs(filled - progress["drawn_fraction"] * progress["bar_px"]) <= 3, (filled, progress)

    # File > Export > Gaussian Splat: the browser's sidebar draws the options (a property named
    # "layout" once hid Operator.layout, and draw() failed on every redraw: a blank sidebar)
    assert results["export_invoke"] == ["RUNNING_MODAL"]
    assert "io_ply.py" not in window_results.last.stderr, window_results.last.stderr[-3000:]
    assert results["export_sidebar"] is not None  # Blender drops the sidebar when draw() fails
    # PLY: Layout and ASCII; SPZ: SPZ Version; glTF: Compression
    for shot, rows in (("export_ply", 6), ("export_spz", 5), ("export_gltf", 5)):
        x, y, w, h = results["export_sidebar"]["region"]
        top = results["export_sidebar"]["window_height"] - (y + h)
        sidebar = read_png(results[shot])[top:top + h, x:x + w, :3]
        text_rows = (sidebar.max(axis=2) > 170).any(axis=1)
        lines = int((text_rows[1:] & ~text_rows[:-1]).sum())  # runs of rows with text: one per option
        assert lines >= rows, (shot, lines)
    assert results["export_ply_layout"] == "SOURCE"  # the PLY layout's default, under its new name
    # File > Import: a SOG folder's meta.json and a set's lod-meta.json are listed (the filter once hid
    # them), other files are not; meta.json picked in the browser imports an object named after the folder
    assert results["import_listed"] == {"browse/notes.txt": False, "browse/robot": True, "browse/scene.glb": True,
                                        "browse/text.gltf": True, "browse/text.bin": False, "robot/meta.json": True,
                                        "robot/means_l.webp": False, "set/lod-meta.json": True}
    assert results["imported_name"] == "robot" and results["imported_count"] == 2000


@needs_xvfb
def test_live_drag_stays_live_in_every_shading_mode(tmp_path, addon_zip):
    """A handle dragged in a real window, in Solid (Points and Quality), Material Preview and
    Rendered shading: however long a redraw takes, the moves get live steps, a release solve
    starts at most once while the handle moves (the first move, before the drag has a rhythm),
    and the release is solved and written once it stops. (Figures: bench/blender_live_window.py.)
    Then a real grab and what the Live indicator says, and where."""
    import numpy as np

    passes = 10
    results = window_results(tmp_path, addon_zip, "window_live_drag.py", tmp_path / "drag", "--count", 30000,
                             "--seconds", 1, "--passes", passes, timeout=400)
    modes = {(m["shading"], m["display"]): m for m in results["modes"]}
    assert sorted(modes) == [("MATERIAL", "quality"), ("RENDERED", "quality"), ("SOLID", "points"),
                             ("SOLID", "quality")]
    for key, mode in modes.items():
        assert mode["live_steps"] >= passes // 2, (key, mode)
        assert mode["releases_started_while_moving"] <= 1, (key, mode)
        assert mode["release_written"], (key, mode)
        shot = read_png(mode["screenshot"])
        assert shot[..., :3].std() > 20, key  # a drawn window, not a blank one

    # A real grab (G, mouse moves, a click): the indicator follows with a rate it can show (it once read
    # "0 steps/s" at these rates), says "held still" once the rest is solved while the handle is still
    # held (it said "up to date"), and "up to date" after the click
    grab = results["grab"]
    assert len(grab["moving"]) >= 3 and all(text.startswith("following") for text in grab["moving"]), grab["moving"]
    assert any("step" in text for text in grab["moving"]) and not any("0 steps/s" in t for t in grab["moving"])
    assert grab["held_still"] == "held still: solved in full" and grab["released"] == "up to date"
    # ... drawn at the view's bottom right, clear of the last operator's panel that the grab opened
    x, y, w, h = grab["view_region"]
    view = read_png(grab["released_screenshot"])[800 - (y + h):800 - y, x:x + w, :3].astype(int)
    live_orange = (view[..., 0] > 200) & (np.abs(view[..., 1] - 140) < 45) & (view[..., 2] < 110)  # LIVE_COLOUR
    rows, cols = np.nonzero(live_orange[-60:])  # the bottom strip
    assert len(cols) > 50 and cols.min() > w // 2, (len(cols), cols.min() if len(cols) else None)
    if grab["hud_region"] is not None:  # the panel, in window pixels
        hx, hy, hw, hh = grab["hud_region"]
        assert cols.min() + x > hx + hw
    # Ctrl-Z undoes the grab while the add-on's event watcher runs
    assert grab["after_grab"] != grab["before_grab"] and grab["after_undo"] == grab["before_grab"]


def camera_frame_pixels(shot, size):
    """The camera frame of a screenshot (``shot``: its path and frame, window pixels from the bottom
    left) resampled to ``size`` (h, w) by nearest pixel, so that it lies over F12's image."""
    import numpy as np

    image = read_png(shot["path"])[..., :3].astype(float)
    x0, y0, x1, y1 = shot["frame"]
    h, w = size
    rows = np.clip((image.shape[0] - y1 + (np.arange(h) + 0.5) * (y1 - y0) / h).astype(int), 0, image.shape[0] - 1)
    cols = np.clip((x0 + (np.arange(w) + 0.5) * (x1 - x0) / w).astype(int), 0, image.shape[1] - 1)
    return image[rows][:, cols]


@needs_xvfb
def test_solid_and_material_preview_show_the_splats_colours_as_f12_does(tmp_path, addon_zip):
    """Solid shading (Points and Quality displays: the colour overlay) and Material Preview (drawn
    by Gaussian Splat, the sample's engine; then with EEVEE as the scene's engine, Points: the
    overlay, as EEVEE below 4.2 draws no point cloud, and Quality: EEVEE's shards), and Rendered
    shading with EEVEE and Points (the overlay; it once showed nothing but the outline) beside F12
    through the same camera: where F12 shows a coloured splat, the view shows colour too (the
    grey display alone fails, none of its pixels being coloured, and so does EEVEE's empty Points
    view), of the same mean within 8 of 255 per channel and a median pixel within 12. (Measured:
    1-3 and 5 in Solid and EEVEE's Points, 0.7 and 2 in EEVEE's Quality, 0.3 and 1 with Gaussian
    Splat; Solid's discs are opaque and hard-edged where F12 blends the Gaussians.)
    A cube between the camera and the head hides the colours behind it."""
    import numpy as np

    results = window_results(tmp_path, addon_zip, "window_colour_overlay.py", tmp_path / "colours", timeout=300)
    assert results["steps"][-1] == "timings"
    f12 = read_png(results["f12"])[..., :3].astype(float)
    coloured = f12.max(axis=2) - f12.min(axis=2) > 60  # the splats' skin, blue, yellow, teal, orange
    assert coloured.mean() > 0.05
    for name in ("solid_points", "solid_quality", "material_engine", "eevee_points", "eevee_quality",
                 "eevee_rendered_points"):
        view = camera_frame_pixels(results["shots"][name], f12.shape[:2])
        shown = coloured & (view.max(axis=2) - view.min(axis=2) > 40)
        assert shown.sum() > 0.6 * coloured.sum(), (name, shown.sum(), coloured.sum())  # gaps between points
        mean_difference = np.abs(view[shown].mean(axis=0) - f12[shown].mean(axis=0))
        assert mean_difference.max() <= 8, (name, mean_difference)
        assert np.median(np.abs(view[shown] - f12[shown]).max(axis=1)) <= 12, name
    drawn = {name: shot["drawn"] for name, shot in results["shots"].items()}
    assert drawn["solid_points"] == drawn["eevee_points"] == drawn["eevee_rendered_points"] == 2, drawn  # the
    # overlay where EEVEE draws no points: Material Preview and Rendered shading
    assert drawn["material_engine"] == drawn["eevee_quality"] == 0, drawn
    # The cube hides the head: grey where the face was coloured.
    x, y = (int(c) for c in results["occluder_centre"])
    patch = lambda shot: read_png(results["shots"][shot]["path"])[800 - y - 10:800 - y + 10, x - 10:x + 10, :3]  # noqa: E731
    saturation = lambda p: (p.max(axis=2).astype(int) - p.min(axis=2)).mean()  # noqa: E731
    assert saturation(patch("solid_points")) > 25 and saturation(patch("solid_occluded")) < 8
    redraw = results["redraw"]["points"]
    assert redraw["with_overlay_s"] > 0 and redraw["without_overlay_s"] > 0


@needs_xvfb
def test_window_playback_is_coarse_then_exact_and_plays_the_bake(tmp_path, addon_zip):
    """The nodding Figure played in a real window: coarse frames while it plays, the frame it stops at
    solved exactly by itself (bit for bit arap_gs.deform), Bake Animation modal with the window drawing
    meanwhile, then playback from the bake with no solve."""
    results = window_results(tmp_path, addon_zip, "window_playback.py", tmp_path / "play", timeout=600,
                             blend=ANIMATED_SAMPLE)
    first = results["first_playback"]
    assert first["sources"] == ["COARSE"] and len(set(first["frames"])) >= 12, first
    assert results["exact_frame"] == results["stopped_at"] and results["exact_equals_deform"] is True
    cancelled = results["cancelled_bake"]  # Esc: stopped after a frame, whole frames only, then resumed
    assert cancelled["state"] == "cancelled" and cancelled["done"] < cancelled["total"] == 240, cancelled
    frames = [f for f in cancelled["files"] if f.startswith("frame_")]
    assert len(frames) == cancelled["done"] and all(f.endswith(".bin") for f in frames), cancelled["files"]
    assert results["resumed_bake_total"] == 24 - min(cancelled["done"], 24)
    # (the Esc above reached the bake while its worker ran: the window handled events meanwhile)
    assert results["bake_state"] == "finished"
    # frames 1-24, and those past 24 that the long cancelled bake finished (still valid for that range)
    assert results["bake_summary"]["frames"] == max(24, cancelled["done"]) and results["bake_summary"]["stale"] == []
    baked = results["baked_playback"]
    assert baked["sources"] == ["BAKED"] and len(set(baked["frames"])) >= 12, baked
    print(f"playback: {first['frames_per_s']:.1f} frames/s coarse (handler {first['handler_median_s']:.3f} s), "
          f"{baked['frames_per_s']:.1f} from the bake (handler {baked['handler_median_s']:.3f} s); "
          f"exact {results['exact_after_s']:.2f} s after stopping; bake {results['bake_s']:.1f} s")
    for name in ("playing_screenshot", "baked_screenshot"):
        assert read_png(results[name]).shape[0] == 800

