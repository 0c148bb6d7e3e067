"""Refinement from Blender: the worker job, the API, cancelling, against the engine's own refine."""

import bpy
import numpy as np
import pytest
from mathutils import Vector
from splat_data import positions

SMALL = {"prior": "none", "iterations": 8, "size": 48, "orbit": 4}


def deformed_playbot(data, api):
    obj = api.import_ply(data("playbot/playbot_lod5.ply"), axis="Y_DOWN")
    obj.arap_gs.nodes = 600
    p = positions(obj)
    world = lambda q: tuple(obj.matrix_world @ Vector([float(v) for v in q]))  # noqa: E731
    api.add_handle(obj, "ANCHOR", location=world(p[np.argmax(p[:, 1])]), radius=0.4)
    drag = api.add_handle(obj, "DRAG", at="NEAREST", location=world(p[np.argmin(p[:, 1])]), radius=0.4)
    drag.location.x += 0.15
    bpy.context.view_layer.update()
    api.deform(obj)
    return obj


def columns(obj):
    from arap_gs.blender.adapter import splat_object as so
    return so.scene_from_object(obj, keep_layout=False)


def test_refine_matches_the_engine_and_keeps_unmoved_gaussians(fresh, data, addon):
    from arap_gs.blender import api
    from arap_gs.blender.adapter import refine_inputs as ri

    obj = deformed_playbot(data, api)
    deformed, original = ri.scene_pair(obj)
    report = api.refine(obj, "ORBIT", **SMALL)
    assert not report.get("cancelled", False)
    expected, _ = addon.refine(deformed, original, None, None, up=tuple(ri.local_up(obj)), seed=0, **SMALL)
    got = columns(obj)
    for field in ("means", "f_dc", "f_rest", "opacity", "log_scales", "rotations"):
        np.testing.assert_array_equal(getattr(got, field), getattr(expected, field), err_msg=field)
    moved = addon.moved_mask(deformed, original)
    assert 0 < moved.sum() < len(moved)
    changed = np.abs(got.f_dc - deformed.f_dc).max(axis=1) > 0
    assert changed.any() and not changed[~moved].any()  # only the moved Gaussians are refined


def test_cancel_leaves_the_object_unchanged(fresh, data, addon):
    from arap_gs.blender import api

    obj = deformed_playbot(data, api)
    before = columns(obj)
    with pytest.raises(addon.Cancelled):
        api.refine(obj, "ORBIT", progress=lambda i, n, loss, left: i >= 2, **SMALL)
    after = columns(obj)
    for field in ("means", "f_dc", "opacity"):
        np.testing.assert_array_equal(getattr(after, field), getattr(before, field))


def test_refine_job_runs_in_a_worker_thread(fresh, data):
    from arap_gs.blender import api
    from arap_gs.bridge.refine_job import RefineJob

    obj = deformed_playbot(data, api)
    args, options = api.refine_settings(obj, "ORBIT", **{k: SMALL[k] for k in ("prior", "iterations", "size",
                                                                                 "orbit")})
    job = RefineJob(*args, **options).start()
    assert job.poll() in ("running", "finished")
    job.wait(120)
    assert job.poll() == "finished", job.error
    assert job.iteration == job.iterations == 8 and "8/8" in job.status()


def test_scene_cameras_and_operator(fresh, data):
    from arap_gs.blender import api

    obj = deformed_playbot(data, api)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    bpy.context.scene.collection.objects.link(cam)
    cam.location = (0.0, -4.0, 0.5)
    cam.rotation_euler = (np.radians(90), 0, 0)
    from arap_gs.blender.preferences import preferences
    prefs = preferences()
    prefs.prior, prefs.refine_iterations, prefs.refine_size = "none", 4, 40
    bpy.context.view_layer.objects.active = obj
    before = columns(obj).f_dc.copy()
    assert bpy.ops.arap_gs.refine(cameras="SCENE") == {"FINISHED"}
    assert not np.array_equal(columns(obj).f_dc, before)


def test_refine_errors_are_clear(fresh, data):
    from arap_gs.blender import api

    obj = api.import_ply(data("playbot/playbot_lod5.ply"))
    with pytest.raises(ValueError, match="is not deformed"):
        api.refine(obj, "ORBIT", **SMALL)
    obj = deformed_playbot(data, api)
    with pytest.raises(ValueError, match="no-such-prior"):
        api.refine(obj, "ORBIT", **dict(SMALL, prior="no-such-prior"))
    with pytest.raises(ValueError, match="cameras: expected one of"):
        api.refine(obj, "EVERYWHERE", **SMALL)
    with pytest.raises(ValueError, match="has no cameras"):
        api.refine(obj, "SCENE", **SMALL)


def test_refine_with_its_defaults_uses_the_model_the_installed_addon_carries(fresh, data, monkeypatch):
    """Refine's default prior (esrgan: ESRGAN slim) works from the zip alone: the installed add-on
    carries its model (arap_gs/models/), which is found with no Model Cache preference and no
    $ARAPGS_MODEL_CACHE, and the refinement runs with it."""
    import os

    from arap_gs.blender import api
    from arap_gs.blender.preferences import preferences
    from arap_gs.bridge import prior_models

    monkeypatch.delenv("ARAPGS_MODEL_CACHE", raising=False)
    for name in ("prior", "model_cache"):  # the defaults (another check may have changed them)
        preferences().property_unset(name)
    assert all(os.path.isfile(os.path.join(prior_models.BUNDLED_DIR, f)) for f in prior_models.BUNDLED)
    obj = deformed_playbot(data, api)
    _, options = api.refine_settings(obj, "ORBIT")
    assert options["prior"] == "esrgan" and options["model_cache"] == prior_models.BUNDLED_DIR
    report = api.refine(obj, "ORBIT", iterations=2, size=32, orbit=2)
    assert report["parameters"]["prior"].startswith("esrgan:slim") and not report.get("cancelled", False)


def test_a_missing_prior_model_says_what_to_do_in_blender(fresh, data, tmp_path, monkeypatch):
    """A prior whose model no folder holds is refused before the refinement starts, with a message
    saying where the add-on looked and what to do in Blender (not a script an artist does not
    have), and a short form for the status bar."""
    from arap_gs.blender import api
    from arap_gs.bridge.prior_models import PriorModelMissing

    monkeypatch.delenv("ARAPGS_MODEL_CACHE", raising=False)
    obj = deformed_playbot(data, api)
    with pytest.raises(PriorModelMissing) as failure:
        api.refine(obj, "ORBIT", prior="esrgan:medium", model_cache=str(tmp_path), **{k: SMALL[k] for k in (
            "iterations", "size", "orbit")})
    message = str(failure.value)
    assert str(tmp_path) in message and "esrgan-medium/models/x2/model.json" in message
    assert "Edit > Preferences > Add-ons > ARAP-GS" in message and "setup.sh" not in message
    assert len(failure.value.short) <= 96 and "ESRGAN (medium)" in failure.value.short
    from arap_gs.blender.preferences import preferences
    prefs = preferences()
    prefs.prior, prefs.model_cache = "esrgan:medium", str(tmp_path)
    try:
        bpy.context.view_layer.objects.active = obj
        with pytest.raises(RuntimeError, match="Edit > Preferences > Add-ons > ARAP-GS"):
            bpy.ops.arap_gs.refine(cameras="ORBIT")
    finally:
        prefs.property_unset("prior")
        prefs.property_unset("model_cache")
