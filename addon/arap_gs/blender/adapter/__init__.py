"""The only code that reads or writes Blender data (meshes, objects, empties,
cameras, node trees). Operators, panels, the render engine and the scripting
API go through these functions: Blender data <-> numpy arrays <-> arap_gs.Scene.
"""
