"""Follow Mouse's projection (docs/simulations.md, "Follow Mouse"): the point under the mouse on a plane.

The e-book's ParticleFun turns the mouse position into a world point (``Camera.ScreenToWorldPoint`` at the near
clip plane, its z dropped: the particles live on z = 0). Here the mouse's ray through the 3D View is met with a
plane: the system object's z = 0 plane for ParticleFun (its target's x and y in the system's space count), or the
plane through the flock's position facing the view for a flock. The ray is the one bpy_extras.view3d_utils's
``region_2d_to_origin_3d`` and ``region_2d_to_vector_3d`` return, worked out here from the region's size and the
view's matrices, so the projection runs (and is tested) with no 3D View. No bpy: numpy only; a matrix is anything
numpy reads as 4 x 4 rows (a mathutils.Matrix, nested lists)."""

from __future__ import annotations

import numpy as np

EPSILON = 1e-9  # a ray this close to parallel to the plane (|cos| of its angle to the normal) misses it


def _matrix(m) -> np.ndarray:
    out = np.array([list(row) for row in m], dtype=np.float64)
    if out.shape != (4, 4):
        raise ValueError(f"a 4 x 4 matrix is needed, not {out.shape}")
    return out


def ray(size, view_matrix, perspective_matrix, is_perspective: bool, coord, camera: bool = False):
    """(origin, unit direction) of the mouse's ray in world space, as ``region_2d_to_origin_3d`` (no clamp) and
    ``region_2d_to_vector_3d`` give them: ``size`` the region's (width, height), ``coord`` the mouse in region
    pixels (event.mouse_region_x, event.mouse_region_y); ``camera``: the view looks through the scene camera
    (rv3d.view_perspective == 'CAMERA': an orthographic camera's ray starts at the view's plane, not behind it)."""
    width, height = float(size[0]), float(size[1])
    if not (width > 0 and height > 0):
        raise ValueError(f"the region has no area ({width} x {height})")
    viewinv = np.linalg.inv(_matrix(view_matrix))
    persinv = np.linalg.inv(_matrix(perspective_matrix))
    dx, dy = 2.0 * float(coord[0]) / width - 1.0, 2.0 * float(coord[1]) / height - 1.0
    if is_perspective:
        origin = viewinv[:3, 3].copy()
        near = persinv @ np.array((dx, dy, -0.5, 1.0))
        direction = near[:3] / near[3] - origin
    else:
        origin = persinv[:3, 0] * dx + persinv[:3, 1] * dy + persinv[:3, 3]
        if not camera:
            origin = origin - persinv[:3, 2]  # back to the far clip's distance behind the view's plane
        direction = -viewinv[:3, 2]
    length = np.linalg.norm(direction)
    if not length > 0:
        raise ValueError("the view's matrices give no direction")
    return origin, direction / length


def hit(origin, direction, point, normal):
    """Where the ray meets the plane through ``point`` with ``normal``; None where it misses: parallel to the
    plane, or the plane behind the ray's origin."""
    origin, direction = np.asarray(origin, np.float64), np.asarray(direction, np.float64)
    point, normal = np.asarray(point, np.float64), np.asarray(normal, np.float64)
    n = np.linalg.norm(normal)
    d = np.linalg.norm(direction)
    if not (n > 0 and d > 0):
        return None
    normal, direction = normal / n, direction / d
    facing = float(direction @ normal)
    if abs(facing) < EPSILON:
        return None
    t = float((point - origin) @ normal) / facing
    if not np.isfinite(t) or t < 0.0:
        return None
    return origin + t * direction


def system_plane(matrix_world):
    """(point, normal) in world space of the system object's z = 0 plane (ParticleFun's particles' plane)."""
    m = _matrix(matrix_world)
    # A plane's normal goes by the inverse transpose (a system scaled unevenly keeps its z = 0 plane).
    normal = np.linalg.inv(m[:3, :3]).T @ np.array((0.0, 0.0, 1.0))
    return m[:3, 3].copy(), normal


def view_plane(point, view_matrix):
    """(point, normal) of the plane through ``point`` facing the view (the flock's plane)."""
    viewinv = np.linalg.inv(_matrix(view_matrix))
    return np.asarray(point, np.float64)[:3].copy(), viewinv[:3, 2].copy()


def project(region, rv3d, coord, plane):
    """The world point under ``coord`` on ``plane`` ((point, normal)), or None where the ray misses it.
    ``region`` has width and height, ``rv3d`` view_matrix, perspective_matrix, is_perspective (and
    view_perspective): a bpy Region and RegionView3D, or any object with those."""
    origin, direction = ray((region.width, region.height), rv3d.view_matrix, rv3d.perspective_matrix,
                            bool(rv3d.is_perspective), coord,
                            camera=getattr(rv3d, "view_perspective", "PERSP") == "CAMERA")
    return hit(origin, direction, *plane)


def to_region(region, rv3d, location):
    """The region pixel (x, y) a world point is drawn at (bpy_extras' ``location_3d_to_region_2d``), or None
    behind the view: the inverse of ``project`` for a point on the plane."""
    p = _matrix(rv3d.perspective_matrix) @ np.array((*np.asarray(location, np.float64)[:3], 1.0))
    if not p[3] > 0:
        return None
    return ((p[0] / p[3] + 1.0) * region.width / 2.0, (p[1] / p[3] + 1.0) * region.height / 2.0)
