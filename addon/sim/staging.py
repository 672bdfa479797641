"""A bake's folders, with no ``bpy`` import: staging folders, each named for its host and process, moved in as the
bake, and removed once the bake that made it is gone (its process ended; another machine's folder unchanged for a
day); the name of a system's bake folder; and the scratch folder of a run that does not save the file.

A run that will not save the .blend (``render.py``, ``bake.py --no-save``) must not touch what the file owns on disk:
inside ``scratch()`` every bake is staged and kept in a temporary folder removed when the block ends, and the file's
own bake folders (urp_bake/ next to it) are read, never replaced or removed.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import socket
import tempfile
import time
import zlib

# A staging folder's name says whose it is: "<prefix><host>-<pid>-<random>". Staging left by a bake that was
# killed (its process gone) is removed by the next bake; another machine's (a farm's shared folder) once it has
# not changed for STALE_AFTER seconds.
PREFIX = {"DISK": ".staging-", "TEMP": "urp_bake_staging-"}
STALE_AFTER = 24 * 3600
PREVIOUS = ".previous"  # a bake folder's copy of the bake it replaces, kept while the new one moves in
SCRATCH_PREFIX = "urp_scratch_bakes-"
_SCRATCH: list[str] = []  # the scratch folder while scratch() is on


def folder_name(name: str) -> str:
    """The bake folder of the system (object) named ``name``: the name with what a file system may not take
    replaced, and a checksum of the exact name, so two systems never share one ("URP Particles" and
    "URP_Particles"; "Birds" and "birds" on a case-blind disk)."""
    safe = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)
    return f"{safe}-{zlib.crc32(name.encode('utf-8')):08x}"


@contextlib.contextmanager
def scratch():
    """Bakes of a run that does not save the file go into a temporary folder (yielded), removed when the block
    ends however it ends; nested blocks share the outer one's folder."""
    if _SCRATCH:
        yield _SCRATCH[0]
        return
    folder = tempfile.mkdtemp(prefix=SCRATCH_PREFIX)
    _SCRATCH.append(folder)
    try:
        yield folder
    finally:
        _SCRATCH.clear()
        shutil.rmtree(folder, ignore_errors=True)


def scratch_folder() -> str:
    """The scratch folder while ``scratch()`` is on, else ""."""
    return _SCRATCH[0] if _SCRATCH else ""


def process_alive(pid: int) -> bool | None:
    """Whether process ``pid`` of this machine runs: True, False, or None where that cannot be asked (Windows, whose
    os.kill(pid, 0) would end the process). Another user's process runs."""
    if os.name == "nt":
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process: alive
        return True
    return True


def alive(host: str, pid: int, path: str) -> bool:
    """Whether the bake that made a staging folder may still run: its process on this machine, else the folder
    changed in the last STALE_AFTER seconds."""
    running = process_alive(pid) if host == socket.gethostname() else None
    if running is not None:
        return running
    try:
        changed = max(os.stat(os.path.join(path, d)).st_mtime for d in ("", "meta")
                      if os.path.isdir(os.path.join(path, d)))
    except (OSError, ValueError):
        return False
    return time.time() - changed < STALE_AFTER


def remove_stale(parent: str, prefix: str) -> list:
    """Remove what killed bakes left in ``parent``: their staging folders, and a bake folder's ".previous" copy
    (the bake it replaces, kept during the swap: put back where the swap did not finish). Returns what went."""
    removed = []
    try:
        names = os.listdir(parent)
    except OSError:
        return removed
    for name in names:
        path = os.path.join(parent, name)
        if name.startswith(prefix) and os.path.isdir(path):
            host, _, rest = name[len(prefix):].rpartition("-")[0].rpartition("-")
            try:
                pid = int(rest)
            except ValueError:
                continue
            if not alive(host, pid, path):
                shutil.rmtree(path, ignore_errors=True)
                removed.append(name)
        elif prefix == PREFIX["DISK"] and name.endswith(PREVIOUS) and os.path.isdir(path):
            final = path[: -len(PREVIOUS)]
            if os.path.isdir(final):
                shutil.rmtree(path, ignore_errors=True)
            else:
                os.replace(path, final)
            removed.append(name)
    return removed


def make(parent: str, prefix: str) -> str:
    """A new staging folder in ``parent`` (made if missing), named for this process, once what killed bakes left
    there is removed. OSError where ``parent`` cannot be written."""
    os.makedirs(parent, exist_ok=True)
    remove_stale(parent, prefix)
    return tempfile.mkdtemp(prefix=f"{prefix}{socket.gethostname()}-{os.getpid()}-", dir=parent)


def move_in(staged: str, final: str) -> None:
    """The staged folder becomes ``final``, the bake folder it replaces kept beside it (PREVIOUS) until it is in."""
    old = final + PREVIOUS
    shutil.rmtree(old, ignore_errors=True)
    if os.path.isdir(final):
        os.replace(final, old)
    os.replace(staged, final)
    shutil.rmtree(old, ignore_errors=True)


def drop_empty(parent: str) -> None:
    """Remove ``parent`` (urp_bake/ next to the .blend) when a packed bake leaves it empty."""
    try:
        os.rmdir(parent)
    except OSError:
        pass
