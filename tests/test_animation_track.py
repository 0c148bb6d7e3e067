"""The track file: what it holds, and its errors (one line naming the file, the frame and the handle,
the recipe's own messages for the recipe's keys)."""

import json

import pytest

import arap_gs
from animation_scenes import nod_recipe, nod_scene, nod_track
from arap_gs.animation import Track

SHA = "ab" * 32


def track_dict(frames=(1, 2)):
    return {"format": "arap_gs.track", "version": 1, "scene": {"sha256": SHA, "count": 3000},
            "edit": {"nodes": 300, "handles": [{"kind": "anchor", "center": [0, 0.05, 0], "radius": 0.2, "name": "base"},
                                               {"kind": "drag", "center": [0, 0.9, 0], "radius": 0.38, "name": "head"},
                                               {"kind": "drag", "center": [0, 0.5, 0.1], "radius": 0.1}]},
            "frames": [{"frame": f, "handles": [{"translate": [0, 0.01 * f, 0], "name": "head"},
                                                {"rotate": {"axis": [0, 1, 0], "degrees": f}}]} for f in frames]}


def parse(data, name="walk.track.json"):
    return Track.parse(json.dumps(data), name)


def error_of(data, name="walk.track.json"):
    with pytest.raises(ValueError) as info:
        parse(data, name) if not isinstance(data, str) else Track.parse(data, name)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_a_track_gives_each_frame_the_edit_with_its_motion():
    data = track_dict(frames=(13, -4, 0))
    track = parse(data)
    assert track.frames == [13, -4, 0]
    assert track.scene_sha256 == SHA and track.scene_count == 3000
    assert track.handle_names == ["base", "head", ""]
    recipe = json.loads(track.recipe_json(13))
    edit = arap_gs.validate_recipe(data["edit"])
    assert {k: v for k, v in recipe.items() if k != "handles"} == {k: v for k, v in edit.items() if k != "handles"}
    expected = [data["edit"]["handles"][0],
                dict(data["edit"]["handles"][1], translate=[0, 0.13, 0]),
                dict(data["edit"]["handles"][2], rotate={"axis": [0, 1, 0], "degrees": 13})]
    assert recipe["handles"] == arap_gs.validate_recipe({"handles": expected})["handles"]
    assert track.edit["handles"][1] == {"kind": "drag", "center": [0, 0.9, 0], "radius": 0.38}


def test_the_add_on_writes_a_track_from_one_recipe_per_frame(tmp_path):
    scene = nod_scene(500)
    track = nod_track(scene, [5, 1, 3])
    assert track.frames == [1, 3, 5] and track.handle_names == ["neck base", "head"]
    for f in (1, 3, 5):
        assert json.loads(track.recipe_json(f)) == arap_gs.validate_recipe(nod_recipe(f))
    path = tmp_path / "nod.track.json"
    track.save(path)
    again = Track.load(path)
    assert again.digest() == track.digest() and again.data == track.data
    moved = {1: nod_recipe(1), 2: nod_recipe(2)}
    moved[2]["handles"][0]["radius"] = 0.25
    with pytest.raises(ValueError, match=r"frame 2: its recipe differs from frame 1's in handles\[0\] \(radius\)"):
        Track.from_recipes(moved, SHA)


def test_errors_name_the_frame_and_the_handle_with_the_recipes_message():
    data = track_dict(frames=(12, 13))
    data["frames"][1]["handles"][1]["rotate"] = {"axis": [0, 0, 0], "degrees": 3}
    assert error_of(data) == "walk.track.json: frames[1] (frame 13).handles[1].rotate.axis: must not be zero"
    data = track_dict()
    data["frames"][0]["handles"][0]["scale"] = [1, -1, 1]
    # the recipe's own check and message, behind the frame's place
    with pytest.raises(ValueError) as recipe_error:
        arap_gs.validate_recipe({"handles": [{"kind": "drag", "center": [0, 0, 0], "radius": 1, "scale": [1, -1, 1]}]})
    where, recipe_message = str(recipe_error.value).split(": ", 1)
    assert where == "recipe.handles[0].scale"
    assert error_of(data) == f"walk.track.json: frames[0] (frame 1).handles[0].scale: {recipe_message}"
    data = track_dict()
    data["frames"][1]["handles"][0]["translate"] = [0, "up", 0]
    assert error_of(data).startswith("walk.track.json: frames[1] (frame 2).handles[0].translate[1]: must be a number")


@pytest.mark.parametrize("change, message", [
    (lambda d: d["frames"][0]["handles"].pop(), "walk.track.json: frames[0] (frame 1).handles: lists 1 handles; the "
                                                "edit has 2 drag handles ('head', handles[2]), one entry each"),
    (lambda d: d["frames"][1].update(frame=1), "walk.track.json: frames[1]: frame 1 is listed twice (also frames[0])"),
    (lambda d: d["frames"][0].update(frame=2.5), "walk.track.json: frames[0].frame: must be an integer, got '2.5'"),
    (lambda d: d["frames"][0].update(frame=2 ** 40), "walk.track.json: frames[0].frame: must be in -1048574..1048574"),
    (lambda d: d["frames"][0]["handles"][0].update(name="tail"), "walk.track.json: frames[0] (frame 1).handles[0].name: "
                                                                 "is 'tail' but the edit's drag handle 0 is 'head'"),
    (lambda d: d["frames"][0]["handles"][0].update(radius=2), "walk.track.json: frames[0] (frame 1).handles[0]: unknown "
                                                              "key 'radius' (known: name, rotate, scale, translate)"),
    (lambda d: d["edit"]["handles"][1].update(translate=[0, 1, 0]), "walk.track.json: edit.handles[1].translate: a "
                                                                    "handle's motion belongs to each frame"),
    (lambda d: d["edit"]["handles"][0].update(radius=-1), "walk.track.json: edit.handles[0].radius: must be >= 0"),
    (lambda d: d["edit"].update(k=0), "walk.track.json: edit.k: must be in 1..256, got 0"),
    (lambda d: d["edit"].update(handles=d["edit"]["handles"][:1]), "walk.track.json: edit.handles: has no drag handle"),
    (lambda d: d.update(frames=[]), "walk.track.json: frames: must be a non-empty array"),
    (lambda d: d.update(version=2), "walk.track.json: version: is 2: the track was written by a newer ARAP-GS"),
    (lambda d: d.update(format="arap_gs.recipe"), "walk.track.json: format: must be \"arap_gs.track\""),
    (lambda d: d["scene"].update(sha256="12ab"), "walk.track.json: scene.sha256: must be 64 hexadecimal digits"),
    (lambda d: d.pop("scene"), "walk.track.json: needs 'scene'"),
    (lambda d: d.update(speed=2), "walk.track.json: unknown key 'speed'"),
])
def test_bad_tracks(change, message):
    data = track_dict()
    change(data)
    assert error_of(data).startswith(message)


def test_nesting_is_bounded_and_bad_files_are_named(tmp_path):
    deep = '{"format": "arap_gs.track", "frames": ' + "[" * 300 + "]" * 300 + "}"
    assert "nested more than 256 levels" in error_of(deep)
    assert error_of("{not json").startswith("walk.track.json: not valid JSON")
    missing = tmp_path / "none.json"
    with pytest.raises(ValueError, match=r"none.json: track not found"):
        Track.load(missing)
    with pytest.raises(ValueError, match=r"a folder, not a track"):
        Track.load(tmp_path)
    binary = tmp_path / "binary.json"
    binary.write_bytes(b"\xff\xfe{}")
    with pytest.raises(ValueError, match=r"binary.json: the track is not UTF-8 text"):
        Track.load(binary)


def test_a_track_without_names_or_count():
    data = track_dict()
    for h in data["edit"]["handles"]:
        h.pop("name", None)
    data["frames"] = [{"frame": 7, "handles": [{}, {}]}]  # identity motion
    del data["scene"]["count"]
    track = parse(data)
    assert track.scene_count is None and track.handle_names == ["", "", ""]
    assert json.loads(track.recipe_json(7))["handles"][1]["translate"] == [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match=r"has no frame 8"):
        track.recipe(8)
