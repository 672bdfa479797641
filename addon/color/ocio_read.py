"""Read one LUT file with OpenColorIO and write its sampled table to stdout: run by ``ocio.read`` in a child Python.

    python ocio_read.py SITE_PACKAGES_OR_EMPTY PATH DEFAULT_SIZE MIN_SIZE MAX_SIZE

A child, because OpenColorIO's parsers are not safe against every malformed file: a .csp whose END METADATA line
is damaged makes its parser loop forever, and a huge declared size allocates without bound. The parent gives the
child a time limit and (where the platform has one) a memory limit, so a hostile file costs an error message, not
a hung or killed Blender.

Output: one line of JSON, ``{"size": N}`` followed by N³ x 3 float32 values (the lattice ``table[r, g, b]``, blue
fastest), or ``{"error": message}``. Imports nothing of the add-on and no numpy, so it starts in tens of ms.

    python ocio_read.py SITE_PACKAGES_OR_EMPTY PATH parts MAX_SIZE < POINTS

The parts of the file's transform (docs/recipes.md, LUT files): its ops split into the per-channel part before the
first op that mixes channels (1D LUTs, shapers, CDL slope/offset/power, gammas, logs, diagonal matrices) and the
rest (a 3D LUT and what follows it, a CDL's saturation, a full matrix). The first part is sampled on a few 1D
grids, the rest on a few 3D lattices; the parent (``ocio.read_parts``) keeps the pair that agrees best with the
whole transform applied by OpenColorIO to POINTS (float32 RGB triples on stdin), whose results come back too.
Output: a line of JSON describing the blocks of float32 values that follow it.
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


# 1D grids tried for the per-channel part: (texels, power), texel i at x = (i / (texels - 1)) ** (1 / power); a
# power below 1 puts more texels near black, where gammas and logs are steep.
SHAPER_GRIDS = ((4096, 1.0), (4096, 0.5), (4096, 0.25), (16384, 1.0), (16384, 0.5), (16384, 0.25))
SHAPER_MAX = 16384  # texels: a 1D image wider than a GPU texture may be is not sampled on the GPU compositor
LATTICES = (2, 17, 33, 65)  # lattices tried for a part that mixes channels and is not one 3D LUT


def _name(transform) -> str:
    name = type(transform).__name__.removesuffix("Transform")
    style = getattr(transform, "getStyle", None)
    return f"{name} ({style()})" if name == "FixedFunction" and style else name


def _ops(ocio, processor) -> list:
    """The processor's ops, a CDL with saturation split into its slope/offset/power and its saturation (the first
    acts per channel, the second mixes them; ASC CDL v1.2 applies them in that order)."""
    ops = []
    for op in processor.createGroupTransform():
        if op.getTransformType() != ocio.TRANSFORM_TYPE_CDL or op.getSat() == 1.0:
            ops.append(op)
            continue
        sop = ocio.CDLTransform(slope=op.getSlope(), offset=op.getOffset(), power=op.getPower(), sat=1.0,
                                direction=op.getDirection())
        sat = ocio.CDLTransform(sat=op.getSat(), direction=op.getDirection())
        for part in (sop, sat):
            part.setStyle(op.getStyle())
        ops.extend([sop, sat] if op.getDirection() == ocio.TRANSFORM_DIR_FORWARD else [sat, sop])
    return ops


def _cpu(ocio, ops):
    group = ocio.GroupTransform()
    for op in ops:
        group.appendTransform(op)
    return ocio.Config.CreateRaw().getProcessor(group).getDefaultCPUProcessor()


def _same(a, b) -> bool:
    return a == b or (a != a and b != b) or abs(a - b) <= 1e-5 * max(1.0, abs(a), abs(b))


def _per_channel(ocio, op) -> bool:
    """Whether each output channel of ``op`` depends on its own input channel alone (tried on a few colours)."""
    cpu = _cpu(ocio, [op])
    base = [0.03, 0.41, 0.87, 0.66, 0.12, 0.29, 0.95, 0.5, 0.0, 1.0, 0.2, 0.7]
    for shift in (0.37, 0.71):
        for channel in range(3):
            moved = array.array("f", base)
            for i in range(len(moved)):
                if i % 3 != channel:
                    moved[i] = (moved[i] + shift) % 1.0
            a, b = array.array("f", base), moved
            cpu.applyRGB(a)
            cpu.applyRGB(b)
            if not all(_same(a[i], b[i]) for i in range(channel, len(a), 3)):
                return False
    return True


def _ramp(texels: int, power: float) -> array.array:
    values = array.array("f")
    for i in range(texels):
        x = (i / (texels - 1)) ** (1.0 / power)
        values.extend((x, x, x))
    return values


def _grid(size: int, lo, hi) -> array.array:
    axes = [[lo[c] + (hi[c] - lo[c]) * i / (size - 1) for i in range(size)] for c in range(3)]
    values = array.array("f")
    for r in axes[0]:
        for g in axes[1]:
            for b in axes[2]:
                values.extend((r, g, b))
    return values


def parts(argv) -> dict:
    site, path, max_size = argv[1], argv[2], int(argv[4])
    if site:
        sys.path.insert(0, site)
    import PyOpenColorIO as ocio

    points = array.array("f")
    points.frombytes(sys.stdin.buffer.read())
    _limit_memory()
    transform = ocio.FileTransform(src=os.path.abspath(path), interpolation=ocio.INTERP_LINEAR,
                                   direction=ocio.TRANSFORM_DIR_FORWARD)
    try:
        processor = ocio.Config.CreateRaw().getProcessor(transform)
        ops = _ops(ocio, processor)
        mixing = [i for i, op in enumerate(ops) if not _per_channel(ocio, op)]
    except Exception as exc:
        return {"error": str(exc)}
    except MemoryError:
        return {"error": "the file declares a LUT too large to read"}
    first = mixing[0] if mixing else len(ops)
    pre, rest = ops[:first], ops[first:]
    blocks = []
    reference = array.array("f", points)
    processor.getDefaultCPUProcessor().applyRGB(reference)
    blocks.append(("reference", {}, reference))
    grids = list(SHAPER_GRIDS) if pre else [(2, 1.0)]
    if len(pre) == 1 and pre[0].getTransformType() == ocio.TRANSFORM_TYPE_LUT1D and not pre[0].getInputHalfDomain() \
            and pre[0].getDirection() == ocio.TRANSFORM_DIR_FORWARD and 2 <= pre[0].getLength() <= SHAPER_MAX:
        grids.insert(0, (pre[0].getLength(), 1.0))  # its own texels: its linear interpolation, exactly
    cpu = _cpu(ocio, pre)
    lo, hi = [float("inf")] * 3, [-float("inf")] * 3
    for texels, power in grids:
        values = _ramp(texels, power)
        cpu.applyRGB(values)
        for i, v in enumerate(values):
            if v == v and abs(v) != float("inf"):
                lo[i % 3], hi[i % 3] = min(lo[i % 3], v), max(hi[i % 3], v)
        blocks.append(("shaper", {"texels": texels, "power": power}, values))
    lo = [v if v != float("inf") else 0.0 for v in lo]
    hi = [max(h, l + 1.0) if h - l < 1e-6 else h for l, h in zip(lo, hi)]  # a constant channel: any domain holds it
    lattices = []
    if rest and rest[0].getTransformType() == ocio.TRANSFORM_TYPE_LUT3D \
            and rest[0].getDirection() == ocio.TRANSFORM_DIR_FORWARD and rest[0].getGridSize() <= max_size:
        lattices.append((rest[0].getGridSize(), [0.0] * 3, [1.0] * 3))  # its own texels, on its own domain
    if rest and not (lattices and len(rest) == 1):
        lattices += [(n, lo, hi) for n in LATTICES if n <= max_size]
    else:
        lattices.append((2, lo, hi))  # no 3D part: the identity, over what the 1D part gives
    cpu = _cpu(ocio, rest)
    for size, low, high in lattices:
        values = _grid(size, low, high)
        cpu.applyRGB(values)
        blocks.append(("lattice", {"size": size, "lo": low, "hi": high}, values))
    return {"ops": [_name(op) for op in ops], "first_mixing": first,
            "blocks": [dict(kind=kind, count=len(values), **info) for kind, info, values in blocks],
            "values": [values for _kind, _info, values in blocks]}


if __name__ == "__main__" and sys.argv[3:4] == ["parts"]:
    result = parts(sys.argv)
    values = result.pop("values", [])
    out = sys.stdout.buffer
    out.write(json.dumps(result).encode() + b"\n")
    for block in values:
        out.write(block.tobytes())
    out.flush()
elif __name__ == "__main__":
    result = main(sys.argv)
    values = result.pop("values", None)
    out = sys.stdout.buffer
    out.write(json.dumps(result).encode() + b"\n")
    if values is not None:
        out.write(values.tobytes())
    out.flush()
