"""Stopping a bake from outside: SIGTERM (a farm cancelling a task, a timeout, ``kill``) or SIGINT (Ctrl-C) becomes
``Terminated`` raised where the process is, so every ``finally`` on the way out runs (the bake's staging folder is
removed, the simulation process is stopped, a half-made apply is undone) and the process exits 128 + the signal's
number: 143 for SIGTERM, 130 for SIGINT (what a shell reports).

``on_signals()`` is for processes this add-on runs on its own (scripts/bake.py, scripts/render.py, the simulation
process): inside Blender's user interface Blender keeps its own signal handling. ``critical()`` marks the few
steps that must not stop half way (the moves that put a finished bake in place): a signal during one takes
effect when it ends. No ``bpy`` here.
"""

from __future__ import annotations

import signal
from contextlib import contextmanager

SIGNALS = (signal.SIGTERM, signal.SIGINT)
EXIT_CODE = 128 + signal.SIGTERM  # SIGTERM's; ``Terminated.exit_code`` is the one of the signal that came
_STATE = {"critical": 0, "pending": None}


class Terminated(BaseException):
    """SIGTERM or SIGINT arrived. A BaseException, as KeyboardInterrupt is: ``except Exception`` does not swallow
    it."""

    def __init__(self, signum: int = signal.SIGTERM):
        self.signum = int(signum)
        super().__init__(f"terminated by {self.name}")

    @property
    def name(self) -> str:
        """SIGTERM, or "SIGINT (Ctrl-C)"."""
        name = signal.Signals(self.signum).name
        return f"{name} (Ctrl-C)" if self.signum == signal.SIGINT else name

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def _handler(signum, frame):
    if _STATE["critical"]:
        _STATE["pending"] = signum
        return
    raise Terminated(signum)


def on_signals() -> dict:
    """Raise ``Terminated`` in this process's main thread when SIGTERM or SIGINT arrives (call it from the main
    thread). Returns the handlers it replaced, for ``restore``."""
    return {s: signal.signal(s, _handler) for s in SIGNALS}


def restore(previous: dict) -> None:
    """Put back the handlers ``on_signals`` replaced (a caller that runs a script's main in its own process)."""
    for signum, handler in previous.items():
        signal.signal(signum, handler if handler is not None else signal.SIG_DFL)


@contextmanager
def critical():
    """A step that finishes even if a stop signal arrives during it; the stop happens just after."""
    _STATE["critical"] += 1
    try:
        yield
    finally:
        _STATE["critical"] -= 1
        if not _STATE["critical"] and _STATE["pending"] is not None:
            signum, _STATE["pending"] = _STATE["pending"], None
            raise Terminated(signum)
