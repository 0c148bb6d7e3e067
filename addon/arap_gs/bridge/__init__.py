"""Pure logic between Blender data and the engine (never imports ``bpy``).

The Blender side (``arap_gs.blender``) moves arrays in and out of Blender data;
everything that only computes — how PLY properties map to point attributes,
what the viewport displays, how a handle empty becomes a recipe handle, how a
Blender camera becomes an OpenCV :class:`arap_gs.Camera` — lives here, where plain
pytest can check it without Blender.
"""
