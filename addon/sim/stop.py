"""Stopping a bake from outside: SIGTERM (a farm cancelling a task, a timeout, ``kill``) becomes ``Terminated``
raised where the process is, so every ``finally`` on the way out runs (the bake's staging folder is removed, the
simulation process is stopped, a half-made apply is undone) and the process exits 143 (128 + SIGTERM).

``on_sigterm()`` is for processes this add-on runs on its own (scripts/bake.py, scripts/render.py, the simulation
process): inside Blender's user interface Blender keeps its own signal handling. ``critical()`` marks the few
steps that must not stop half way (the moves that put a finished bake in place): a SIGTERM during one takes
effect when it ends. No ``bpy`` here.
"""

from __future__ import annotations

import signal
from contextlib import contextmanager

EXIT_CODE = 128 + 15
_STATE = {"critical": 0, "pending": False}


class Terminated(BaseException):
    """SIGTERM arrived. A BaseException, as KeyboardInterrupt is: ``except Exception`` does not swallow it."""


def _handler(signum, frame):
    if _STATE["critical"]:
        _STATE["pending"] = True
        return
    raise Terminated("terminated by SIGTERM")


def on_sigterm() -> None:
    """Raise ``Terminated`` in this process's main thread when SIGTERM arrives (call it from the main thread)."""
    signal.signal(signal.SIGTERM, _handler)


@contextmanager
def critical():
    """A step that finishes even if SIGTERM arrives during it; the stop happens just after."""
    _STATE["critical"] += 1
    try:
        yield
    finally:
        _STATE["critical"] -= 1
        if not _STATE["critical"] and _STATE["pending"]:
            _STATE["pending"] = False
            raise Terminated("terminated by SIGTERM")
