"""Files the add-on writes: one rule for every output path (a recipe's output parameter such as the terrain's
``export``, Export LUT, Export Heightmap, the CLI's ``--out``), whether two paths are one file, and writing through
a temporary file so a failed write (a full disk) keeps the file that was there.

No bpy: the CLI checks its arguments with it before Blender does any work. Callers inside Blender pass the open
.blend file (``bpy.data.filepath``) in ``protect``, with ``OPEN_BLEND`` as its label.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from typing import Iterable

OPEN_BLEND = "the open .blend file"  # the label of bpy.data.filepath in ``protect``
# Blender keeps a path in FILE_MAX (1024) bytes with its terminator, and a render's output path loses more to the
# frame number and extension it may add: a longer --out was found cut at 1,013 characters, landing on another
# file. 1000 bytes leaves that room; a file name is at most NAME_MAX bytes on the file systems Blender runs on.
PATH_MAX_BYTES, NAME_MAX_BYTES = 1000, 255


class PathError(ValueError):
    """An output path that cannot be written; the message says which and why."""


def same_file(a: str, b: str) -> bool:
    """Whether paths ``a`` and ``b`` name one file: resolved (links, ``..``, case on case-blind systems), and by
    device and inode where both exist (hard links), whatever their extensions."""
    if not a or not b:
        return False
    try:
        if os.path.exists(a) and os.path.exists(b) and os.path.samefile(a, b):
            return True
    except OSError:
        pass
    return os.path.normcase(os.path.realpath(a)) == os.path.normcase(os.path.realpath(b))


def os_error(exc: OSError, path: str | None = None) -> str:
    """One line for an OSError (disk full, not a folder, permission): 'cannot write PATH: reason'."""
    where = path or exc.filename or ""
    reason = exc.strerror or str(exc) or type(exc).__name__
    return f"cannot write {where}: {reason}" if where else f"cannot write it: {reason}"


def output_file(value, what: str, *, extensions: Iterable[str] = (), base_dir: str | None = None,
                protect: Iterable[tuple[str, str]] = ()) -> str:
    """The absolute path ``value`` names, checked for writing (a new file, or one replaced), or PathError.

    ``what`` starts each message (a parameter id, an operator's name, ``--out``). ``//`` is relative to the .blend
    file's folder ``base_dir`` (refused while the file is unsaved); ``~`` is the home folder. The name must end in
    one of ``extensions`` (lower case, with the dot); the folder must exist and be writable; the target must not
    be a folder or anything but a plain file, nor one of the files in ``protect`` ((path, label) pairs: the open
    .blend file, the --blend input, a conversion's source), compared as resolved paths.
    """
    if not isinstance(value, str):
        raise PathError(f"{what} must be a file path, not {value!r}")
    text = value.strip()
    if not text:
        raise PathError(f"{what} needs a file name")
    if any(ord(ch) < 32 for ch in text):
        raise PathError(f"{what} must be a path on one line, not {value!r}")
    if text.startswith("//"):  # Blender's relative-to-the-.blend convention
        if not base_dir:
            raise PathError(f"{what} {text!r} is relative to the .blend file, which is not saved: save the file "
                            "first or give a full path")
        text = os.path.join(base_dir, text[2:])
    path = os.path.abspath(os.path.expanduser(text))
    length = len(os.fsencode(path))
    if length > PATH_MAX_BYTES:
        raise PathError(f"{what}: the path is {length} bytes long, and Blender would cut it at its limit and write "
                        f"another file: give one of at most {PATH_MAX_BYTES} bytes")
    long_name = next((part for part in path.split(os.sep) if len(os.fsencode(part)) > NAME_MAX_BYTES), None)
    if long_name:
        raise PathError(f"{what}: the name {long_name[:32]}... is {len(os.fsencode(long_name))} bytes long; file "
                        f"systems take at most {NAME_MAX_BYTES}")
    extensions = tuple(extensions)
    if extensions and not path.lower().endswith(extensions):
        raise PathError(f"{what}: {os.path.basename(path) or path!r} must be a {' or '.join(extensions)} file")
    if os.path.isdir(path):
        raise PathError(f"{what}: {path} is a folder; give a file name in it, such as "
                        f"{os.path.join(path, 'out' + (extensions[0] if extensions else ''))}")
    if os.path.lexists(path) and not os.path.isfile(path):
        raise PathError(f"{what}: {path} is not a plain file (a device, pipe or broken link)")
    folder = os.path.dirname(path)
    if not os.path.isdir(folder):
        found = folder
        while found and not os.path.exists(found) and os.path.dirname(found) != found:
            found = os.path.dirname(found)
        if os.path.exists(found) and not os.path.isdir(found):
            raise PathError(f"{what}: cannot write {path}: {found} is a file, not a folder")
        raise PathError(f"{what}: cannot write {path}: no folder {folder}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise PathError(f"{what}: cannot write {path}: no permission to write in {folder}")
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise PathError(f"{what}: cannot write {path}: the file is read-only")
    for other, label in protect:
        if other and same_file(path, other):
            raise PathError(f"{what}: {path} is {label}; writing it there would destroy it: choose another file")
    return path


@contextlib.contextmanager
def replacing(path: str):
    """Write ``path`` through a temporary file beside it (same extension, so writers that go by it still do):
    yields the temporary path; the file is moved over ``path`` only when the block ends without an error, so a
    failed write (a full disk, a writer's error) leaves the old file, and no partial one.

    OSError from making or moving the file comes out as it is (callers report it with ``os_error``)."""
    folder, name = os.path.split(os.path.abspath(path))
    stem, ext = os.path.splitext(name)
    fd, temp = tempfile.mkstemp(prefix=f".{stem}.", suffix=ext, dir=folder)
    os.close(fd)
    try:
        yield temp
        if os.path.exists(path):
            mode = os.stat(path).st_mode & 0o7777
        else:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(temp, mode)
        os.replace(temp, path)
    finally:
        if os.path.exists(temp):
            os.remove(temp)
