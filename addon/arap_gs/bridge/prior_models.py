"""Where the add-on finds an image prior's model files, and what it tells the artist when it
finds none (pure Python).

The default prior, ESRGAN slim (UpscalerJS ``@upscalerjs/esrgan-slim`` 1.0.0, MIT licence, 0.9 MB
for the x2 model the engine reads), is carried inside the add-on zip under ``arap_gs/models/``
(scripts/make_addon_zip.py copies it from the model cache and checks it against
:data:`BUNDLED`), so Refine works from the zip alone. The other priors' models are fetched by
``scripts/setup.sh`` in a source tree; an artist points *Model Cache* (the add-on preferences)
at a folder holding them. A model cache is a folder laid out as the engine expects
(``native/refine/priors/make_prior.cpp``): ``esrgan-<size>/models/x2/model.json`` with its weight
shards, ``realesrgan/<stem>.param`` and ``.bin``.
"""

import os

PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUNDLED_DIR = os.path.join(PACKAGE, "models")

# The spec each shorthand stands for (as the engine reads them).
CANONICAL = {"esrgan": "esrgan:slim", "realesrgan": "realesrgan:general"}

# Files a spec needs in a model cache, relative to it (specs naming a path need none).
MODEL_FILES = {
    "esrgan:slim": ("esrgan-slim/models/x2/model.json", "esrgan-slim/models/x2/group1-shard1of1.bin"),
    "esrgan:medium": ("esrgan-medium/models/x2/model.json",),
    "esrgan:thick": ("esrgan-thick/models/x2/model.json",),
    "realesrgan:general": ("realesrgan/realesr-general-x4v3.param", "realesrgan/realesr-general-x4v3.bin"),
    "realesrgan:x4plus": ("realesrgan/realesrgan-x4plus.param", "realesrgan/realesrgan-x4plus.bin"),
}

# What the add-on zip carries: relative path -> sha256 (the files of @upscalerjs/esrgan-slim 1.0.0).
BUNDLED = {
    "esrgan-slim/models/x2/model.json": "8efb488c2caed0196a6163e3f06798f9245e92623ffd50654a26c372e09150ea",
    "esrgan-slim/models/x2/group1-shard1of1.bin": "5cb464ae4d390ce0a771afd5feaf60fbfcdb18ab48a56db98cdf6b88202369de",
    "esrgan-slim/LICENSE": "cea5198cf6e5c9deabd816d665d9d952ab8e367e6c04daead05c102bdb6feee4",
}

# The names the preferences show, and where each model comes from (for the message).
LABELS = {"esrgan:slim": "ESRGAN (slim)", "esrgan:medium": "ESRGAN (medium)", "esrgan:thick": "ESRGAN (thick)",
          "realesrgan:general": "Real-ESRGAN (general x4v3)", "realesrgan:x4plus": "Real-ESRGAN (x4plus)"}
SOURCES = {
    "esrgan:medium": "the npm package @upscalerjs/esrgan-medium 1.0.0 (MIT), unpacked into a folder named "
                     "esrgan-medium",
    "esrgan:thick": "the npm package @upscalerjs/esrgan-thick 1.0.0 (MIT), unpacked into a folder named esrgan-thick",
    "realesrgan:general": "Real-ESRGAN's realesr-general-x4v3 ncnn files (.param and .bin) in a folder named "
                          "realesrgan",
    "realesrgan:x4plus": "Real-ESRGAN's realesrgan-x4plus ncnn files (.param and .bin) in a folder named realesrgan",
}


class PriorModelMissing(ValueError):
    """No model cache holds the prior's files. ``short`` fits the status bar; ``str()`` says
    where the add-on looked and what to do in Blender."""

    def __init__(self, message, short):
        super().__init__(message)
        self.short = short


def canonical(spec):
    return CANONICAL.get(spec, spec)


def model_files(spec):
    """The files ``spec`` needs in a model cache, or None when it needs no cache (none, paths, commands)."""
    return MODEL_FILES.get(canonical(spec))


def holds(folder, spec):
    files = model_files(spec)
    return bool(folder) and files is not None and all(os.path.isfile(os.path.join(folder, f)) for f in files)


def find_model_cache(spec, folders):
    """The first of ``folders`` that holds every file ``spec`` needs; None when none does, and also
    when the spec needs no model cache (the engine then needs no folder either)."""
    for folder in folders:
        if holds(folder, spec):
            return os.fspath(folder)
    return None


def search_folders(preference=None, environment=None, source_tree=None):
    """Where the add-on looks, in order: the preferences' Model Cache, ``$ARAPGS_MODEL_CACHE``, the
    models the add-on carries, the source tree's cache (``.cache/models``, where setup.sh puts them)."""
    folders = []
    for folder in (preference, environment, BUNDLED_DIR, source_tree):
        if folder and os.fspath(folder) not in folders:
            folders.append(os.fspath(folder))
    return folders


def missing_model(spec, folders):
    """The PriorModelMissing error for ``spec`` after looking in ``folders``."""
    spec = canonical(spec)
    label = LABELS.get(spec, spec)
    needed = model_files(spec)[0]
    looked = "; ".join(folders) or "(no folder)"
    if spec in BUNDLED_SPECS:
        what = ("The add-on zip carries this model, but it is missing from the installed add-on: install the "
                "add-on zip again (Edit > Preferences > Add-ons), or choose Image Prior: None there.")
    else:
        what = (f"In Blender: Edit > Preferences > Add-ons > ARAP-GS > Image Prior: choose ESRGAN (slim), which "
                f"the add-on carries, or None.\nOr get {SOURCES[spec]}, and set Model Cache there to the folder "
                f"that holds it.")
    message = (f"Refine: the image prior {label} needs {needed}, which no folder the add-on looks in holds.\n"
               f"{what}\nLooked in: {looked}.")
    return PriorModelMissing(message, f"Refine: {label} model not found (details: Info editor)")


BUNDLED_SPECS = {spec for spec, files in MODEL_FILES.items() if all(f in BUNDLED for f in files)}
