"""Whether an image file is whole: Blender loads a PNG or JPEG cut short without a word and fills what is missing,
so a damaged download or a half-copied file would grade or project partly black. No bpy here."""

from __future__ import annotations

import os
import struct

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
JPEG_START, JPEG_END = b"\xff\xd8", b"\xff\xd9"
JPEG_TAIL = 1 << 16  # bytes at a JPEG's end searched for its end marker (writers may append a little after it)


def ends_early(path: str) -> str:
    """Why the PNG or JPEG at ``path`` is not whole ("" when it is, or is another format, left to Blender): a PNG
    must run chunk by chunk to its IEND chunk, a JPEG must hold its end-of-image marker near its end."""
    with open(path, "rb") as fh:
        head = fh.read(len(PNG_SIGNATURE))
        if head == PNG_SIGNATURE:
            return _png(fh, os.fstat(fh.fileno()).st_size)
        if head.startswith(JPEG_START):
            size = os.fstat(fh.fileno()).st_size
            fh.seek(max(size - JPEG_TAIL, 0))
            return "" if JPEG_END in fh.read() else "it ends early: the JPEG has no end-of-image marker"
    return ""


def _png(fh, size: int) -> str:
    offset = len(PNG_SIGNATURE)
    while True:
        header = fh.read(8)
        if len(header) < 8:
            return f"it ends early: the PNG stops at byte {offset} of {size}, before its IEND chunk"
        length, kind = struct.unpack(">I4s", header)
        if offset == len(PNG_SIGNATURE) and kind != b"IHDR":
            return ""  # not a PNG's chunks after the signature: no image cut short, Blender says it cannot read it
        offset += 12 + length  # length, type, data, CRC
        if offset > size:
            return f"it ends early: the PNG's {kind.decode('latin-1')!r} chunk runs past the file's {size} bytes"
        if kind == b"IEND":
            return ""
        fh.seek(offset)
