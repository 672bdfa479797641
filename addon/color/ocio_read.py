"""Read one LUT file with OpenColorIO and write its sampled table to stdout: run by ``ocio.read`` in a child Python.

    python ocio_read.py SITE_PACKAGES_OR_EMPTY PATH DEFAULT_SIZE MIN_SIZE MAX_SIZE

A child, because OpenColorIO's parsers are not safe against every malformed file: a .csp whose END METADATA line
is damaged makes its parser loop forever, and a huge declared size allocates without bound. The parent gives the
child a time limit and (where the platform has one) a memory limit, so a hostile file costs an error message, not
a hung or killed Blender.

Output: one line of JSON, ``{"size": N}`` followed by N³ x 3 float32 values (the lattice ``table[r, g, b]``, blue
fastest), or ``{"error": message}``. Imports nothing of the add-on and no numpy, so it starts in tens of ms.
"""

import array
import json
import os
import sys

MEMORY_LIMIT = 2 << 30  # bytes of address space: far above what a 65³ LUT needs


def _limit_memory():
    try:
        import resource
    except ImportError:  # Windows: the time limit still holds
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    limit = MEMORY_LIMIT if hard == resource.RLIM_INFINITY else min(MEMORY_LIMIT, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


def _lattice(size: int) -> array.array:
    step = 1.0 / (size - 1)
    values = array.array("f")
    for r in range(size):
        for g in range(size):
            for b in range(size):
                values.extend((r * step, g * step, b * step))
    return values


def main(argv) -> dict:
    site, path, default, low, high = argv[1], argv[2], int(argv[3]), int(argv[4]), int(argv[5])
    if site:
        sys.path.insert(0, site)
    import PyOpenColorIO as ocio

    _limit_memory()
    transform = ocio.FileTransform(src=os.path.abspath(path), interpolation=ocio.INTERP_LINEAR,
                                   direction=ocio.TRANSFORM_DIR_FORWARD)
    try:
        processor = ocio.Config.CreateRaw().getProcessor(transform)
    except Exception as exc:  # OCIO's own Exception type, with the parser's message
        return {"error": str(exc)}
    except MemoryError:
        return {"error": "the file declares a LUT too large to read"}
    grids = [t.getGridSize() for t in processor.createGroupTransform()
             if t.getTransformType() == ocio.TRANSFORM_TYPE_LUT3D]
    size = min(max(max(grids) if grids else default, low), high)
    values = _lattice(size)
    processor.getDefaultCPUProcessor().applyRGB(values)
    return {"size": size, "values": values}


if __name__ == "__main__":
    result = main(sys.argv)
    values = result.pop("values", None)
    out = sys.stdout.buffer
    out.write(json.dumps(result).encode() + b"\n")
    if values is not None:
        out.write(values.tobytes())
    out.flush()
