"""This process's memory in MB, its own (no numpy, no bpy): the simulation process's progress lines and the
gallery's log read it."""

from __future__ import annotations

import sys


def peak_mb() -> float | None:
    """This process's peak resident memory so far in MB (None where the platform does not say: Windows).

    On Linux it is /proc/self/status's VmHWM, the peak of this program alone: getrusage's ru_maxrss there carries
    the parent's peak over fork and exec (Linux keeps the old memory map's high-water mark), so a simulation
    process Blender starts reported Blender's own peak, 3.7 GB from its first frame in the gallery, where it held
    about 160 MB. Elsewhere getrusage's ru_maxrss (bytes on macOS)."""
    peak = _status_mb("VmHWM")
    if peak is not None:
        return peak
    try:
        import resource
    except ImportError:
        return None
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 2**10  # bytes on macOS, KiB on Linux


def resident_mb() -> float | None:
    """This process's resident memory now in MB: /proc/self/status's VmRSS on Linux (None elsewhere)."""
    return _status_mb("VmRSS")


def _status_mb(field: str) -> float | None:
    """A field of /proc/self/status (given there in kB) in MB; None where there is no such file (not Linux)."""
    try:
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith(field + ":"):
                    return int(line.split()[1]) / 2**10
    except OSError:
        pass
    return None
