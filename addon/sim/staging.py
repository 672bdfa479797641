"""A bake's staging folders, with no ``bpy`` import: each named for its host and process, moved in as the bake, and
removed once the bake that made it is gone (its process ended; another machine's folder unchanged for a day)."""

from __future__ import annotations

import os
import shutil
import socket
import tempfile
import time

# A staging folder's name says whose it is: "<prefix><host>-<pid>-<random>". Staging left by a bake that was
# killed (its process gone) is removed by the next bake; another machine's (a farm's shared folder) once it has
# not changed for STALE_AFTER seconds.
PREFIX = {"DISK": ".staging-", "TEMP": "urp_bake_staging-"}
STALE_AFTER = 24 * 3600
PREVIOUS = ".previous"  # a bake folder's copy of the bake it replaces, kept while the new one moves in


def alive(host: str, pid: int, path: str) -> bool:
    """Whether the bake that made a staging folder may still run: its process on this machine, else the folder
    changed in the last STALE_AFTER seconds."""
    if host == socket.gethostname() and os.name != "nt":  # Windows' os.kill(pid, 0) would end the process
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except OSError:  # another user's process: alive
            return True
        return True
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
