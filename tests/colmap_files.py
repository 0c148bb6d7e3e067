"""Independent COLMAP model reading/writing for the tests (plain Python + struct).

Parses the text format and writes the text and binary formats as COLMAP defines
them (src/colmap/scene/reconstruction_io.cc), so the engine's readers can be
checked against files this module made.
"""

import pathlib
import struct

MODEL_IDS = {"SIMPLE_PINHOLE": (0, 3), "PINHOLE": (1, 4), "SIMPLE_RADIAL": (2, 4), "RADIAL": (3, 5),
             "OPENCV": (4, 8), "OPENCV_FISHEYE": (5, 8), "FULL_OPENCV": (6, 12), "FOV": (7, 5)}


def read_text_model(folder):
    """{'cameras': [...], 'images': [...], 'points': [...]} from a COLMAP text model."""
    folder = pathlib.Path(folder)

    def data_lines(name):
        return [line for line in (folder / name).read_text().splitlines()]

    cameras = []
    for line in data_lines("cameras.txt"):
        if line.strip() and not line.startswith("#"):
            t = line.split()
            cameras.append({"id": int(t[0]), "model": t[1], "width": int(t[2]), "height": int(t[3]),
                            "params": [float(v) for v in t[4:]]})
    images = []
    lines = data_lines("images.txt")
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        if not line or line.startswith("#"):
            continue
        t = line.split()
        points_line = lines[i].split() if i < len(lines) else []
        i += 1
        xy = [(float(points_line[k]), float(points_line[k + 1])) for k in range(0, len(points_line), 3)]
        ids = [int(points_line[k + 2]) for k in range(0, len(points_line), 3)]
        images.append({"id": int(t[0]), "qvec": [float(v) for v in t[1:5]], "tvec": [float(v) for v in t[5:8]],
                       "camera_id": int(t[8]), "name": t[9], "xy": xy, "point3d_ids": ids})
    points = []
    for line in data_lines("points3D.txt"):
        if line.strip() and not line.startswith("#"):
            t = line.split()
            track = [(int(t[k]), int(t[k + 1])) for k in range(8, len(t), 2)]
            points.append({"id": int(t[0]), "xyz": [float(v) for v in t[1:4]], "rgb": [int(v) for v in t[4:7]],
                           "error": float(t[7]), "track": track})
    return {"cameras": cameras, "images": images, "points": points}


def write_text_model(folder, model):
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "cameras.txt", "w") as f:
        f.write("# Camera list with one line of data per camera:\n")
        for c in model["cameras"]:
            f.write(" ".join([str(c["id"]), c["model"], str(c["width"]), str(c["height"])] +
                             [repr(float(p)) for p in c["params"]]) + "\n")
    with open(folder / "images.txt", "w") as f:
        f.write("# IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n")
        for im in model["images"]:
            f.write(" ".join([str(im["id"])] + [repr(float(v)) for v in list(im["qvec"]) + list(im["tvec"])] +
                             [str(im["camera_id"]), im["name"]]) + "\n")
            f.write(" ".join(f"{x!r} {y!r} {pid}" for (x, y), pid in zip(im["xy"], im["point3d_ids"])) + "\n")
    with open(folder / "points3D.txt", "w") as f:
        f.write("# POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[]\n")
        for p in model["points"]:
            f.write(" ".join([str(p["id"])] + [repr(float(v)) for v in p["xyz"]] + [str(v) for v in p["rgb"]] +
                             [repr(float(p["error"]))] + [f"{a} {b}" for a, b in p["track"]]) + "\n")


def write_binary_model(folder, model):
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / "cameras.bin", "wb") as f:
        f.write(struct.pack("<Q", len(model["cameras"])))
        for c in model["cameras"]:
            model_id, n = MODEL_IDS[c["model"]]
            assert len(c["params"]) == n
            f.write(struct.pack("<iiQQ", c["id"], model_id, c["width"], c["height"]))
            f.write(struct.pack(f"<{n}d", *c["params"]))
    with open(folder / "images.bin", "wb") as f:
        f.write(struct.pack("<Q", len(model["images"])))
        for im in model["images"]:
            f.write(struct.pack("<i7di", im["id"], *im["qvec"], *im["tvec"], im["camera_id"]))
            f.write(im["name"].encode() + b"\0")
            f.write(struct.pack("<Q", len(im["xy"])))
            for (x, y), pid in zip(im["xy"], im["point3d_ids"]):
                f.write(struct.pack("<ddq", x, y, pid))
    with open(folder / "points3D.bin", "wb") as f:
        f.write(struct.pack("<Q", len(model["points"])))
        for p in model["points"]:
            f.write(struct.pack("<Q3d3Bd", p["id"], *p["xyz"], *p["rgb"], p["error"]))
            f.write(struct.pack("<Q", len(p["track"])))
            for image_id, idx in p["track"]:
                f.write(struct.pack("<ii", image_id, idx))


def text_model_to_binary(src, dst):
    """Converts a COLMAP text model folder into a binary one; returns the parsed model."""
    model = read_text_model(src)
    write_binary_model(dst, model)
    return model
