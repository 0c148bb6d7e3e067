"""Operators: each copies its properties into plain settings and calls
:mod:`arap_gs.blender.api`; errors come back as ``self.report``."""
