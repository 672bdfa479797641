"""Simulation kernels of the "Compute shaders" chapter, with no ``bpy`` import: seeded, deterministic, numpy
arrays in and out. Each has a numpy path and, where numba is importable, a compiled one giving the same result.
Nothing here but ``budget`` and ``stop`` (no numpy) is imported when the add-on is enabled: the recipes load
the rest on the first simulation.
"""
