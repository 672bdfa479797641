"""Write simulation frames in Blender's own geometry-nodes bake format, with no ``bpy`` import.

A Bake node in Animation mode reads a folder holding ``meta/FFFFF_00000.json`` (what each frame holds) and
``blobs/FFFFF_00000.blob`` (the raw little-endian arrays it points into) per frame. Frames written here are
read by Blender itself: the baked file renders without the add-on, any frame in any order, from the folder
(a bake "next to the .blend") or packed into the .blend by Blender's Pack operator. Format version 3 is the one
Blender 5.0 writes; ``FORMAT_VERSION`` says which this module writes.
"""

from __future__ import annotations

import json
import os

FORMAT_VERSION = 3
# numpy dtype and components of each attribute type written here (Blender's type names).
TYPES = {"FLOAT": ("<f4", 1), "FLOAT_VECTOR": ("<f4", 3), "INT": ("<i4", 1), "FLOAT_COLOR": ("<f4", 4)}


def frame_name(frame: int) -> str:
    return f"{frame:05d}_00000"


def write_frame(directory: str, frame: int, count: int, attributes, item: str = "Geometry") -> int:
    """One frame of a point cloud of ``count`` points: ``attributes`` is [(name, type, array)], each array
    (count,) or (count, components) of the type's dtype. Returns the bytes written."""
    import numpy as np

    os.makedirs(os.path.join(directory, "meta"), exist_ok=True)
    os.makedirs(os.path.join(directory, "blobs"), exist_ok=True)
    name = frame_name(frame)
    blob = name + ".blob"
    described, offset = [], 0
    with open(os.path.join(directory, "blobs", blob), "wb") as out:
        for attr, kind, array in attributes:
            dtype, components = TYPES[kind]
            data = np.ascontiguousarray(array, dtype=dtype)
            if data.size != count * components:
                raise ValueError(f"attribute {attr!r}: {data.size} values for {count} points of {kind}")
            out.write(memoryview(data).cast("B"))
            described.append({"name": attr, "domain": "POINT", "type": kind,
                              "data": {"name": blob, "start": offset, "size": data.nbytes}})
            offset += data.nbytes
    meta = {"version": FORMAT_VERSION, "items": {"0": {"name": item, "type": "GEOMETRY", "data": {
        "pointcloud": {"num_points": int(count), "materials": [], "attributes": described}}}}}
    with open(os.path.join(directory, "meta", name + ".json"), "w", encoding="utf-8") as out:
        json.dump(meta, out)
    return offset

