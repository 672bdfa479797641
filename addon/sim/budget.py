"""What a bake will cost before it starts: bytes (exactly what ``bakefile`` writes) and a rough time, and the
limit a bake must stay under, with no ``bpy`` import (the CLI checks its arguments with it before Blender does
any work; the bake checks the job it is about to start).

The limit is one value: ``DEFAULT_LIMIT_GB``, the default of the add-on's Bake Limit preference
(addon/preferences.py) and of the CLI's ``--bake-limit`` (scripts/bake.py, scripts/render.py).
"""

from __future__ import annotations

from dataclasses import dataclass

from . import bakefile

# The largest bake the add-on starts unless the user raises the limit: 4 GB takes ParticleFun's default bake
# (1,000,000 particles x 100 frames, 1.6 GB) and up to 249 frames at that count; a flock of the default 1000 boids
# meets MAX_FRAMES first (100,000 frames, 2.4 GB).
DEFAULT_LIMIT_GB = 4.0
LIMIT_RANGE_GB = (0.001, 100_000.0)  # what the preference and --bake-limit accept (1 MB to 100 TB)
# The most frames one bake holds: 100,000 frames is over an hour at 24 fps and 200,000 files in its folder; a
# longer simulation is a mistake (a frame number for a frame range), not a shot.
MAX_FRAMES = 100_000
# Rough cost of a bake: seconds a point a frame and a frame (the simulation process: compiled kernels, frames
# written to a local disk) and to start and finish (the process, numba's cached kernels, Blender taking the bake
# in), measured through applying.run_bake on a busy 2-core Linux machine (1,000,000 particles x 3 frames took
# 10 s, 1000 boids x 250 frames 45 s, 2000 skinned boids x 20 frames 14 s). The estimate says "about": a guide.
SECONDS_PER_POINT = {"particles": 8e-8, "flock": 2.4e-5}
SECONDS_PER_FRAME = {"particles": 0.002, "flock": 0.12}
SECONDS_TO_START = 8.0


# The most the poses of a skinned flock's own bird may hold (docs/simulations.md, "Your own bird"): 12 bytes of
# position per vertex per pose, sampled into a mesh of points the .blend keeps, and each boid's bird reads two
# poses of it a frame. A bird of 50,000 vertices takes 128 poses (a clip of 5.3 s at 24 fps), 76.8 MB.
POSE_LIMIT = (50_000, 128)
POSE_BYTES = 12


class BakeTooLarge(ValueError):
    """A bake beyond the limit or past MAX_FRAMES: refused before anything is made (the message says why)."""


@dataclass(frozen=True)
class Estimate:
    kind: str  # "particles" or "flock" (the worker's job kinds)
    count: int  # points a frame
    frames: int
    frame_bytes: int  # the bytes of the first frame (blob and meta)
    bytes: int  # every frame's
    seconds: float

    def describe(self) -> str:
        what = ("particle" if self.kind == "particles" else "boid") + ("s" if self.count != 1 else "")
        return (f"{self.count:,} {what} x {self.frames:,} frames x {size(self.frame_bytes)} a frame = "
                f"{size(self.bytes)}, about {duration(self.seconds)}")


def size(n: float) -> str:
    """Bytes as a user reads them (decimal units, as file managers and the limit's GB)."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{int(n)} bytes"


def duration(seconds: float) -> str:
    for unit, scale in (("days", 86400), ("hours", 3600), ("minutes", 60)):
        if seconds >= 2 * scale:
            return f"{seconds / scale:.0f} {unit}"
    return f"{max(seconds, 1):.0f} s"


def attributes(kind: str, names: dict, skinned: bool = False) -> list:
    """[(name, type)] each frame of a job holds, in the order written (the worker writes exactly these)."""
    if kind == "particles":
        return [("position", "FLOAT_VECTOR"), (names["life"], "FLOAT")]
    out = [("position", "FLOAT_VECTOR"), (names["heading"], "FLOAT_VECTOR")]
    return out + [(names["frame"], "FLOAT")] if skinned else out


def estimate(kind: str, count: int, first: int, last: int, names: dict, skinned: bool = False,
             layout: dict | None = None) -> Estimate:
    """The bake of frames ``first``..``last`` of ``count`` points: its bytes as ``bakefile.write_frame`` writes
    them (blob and meta file per frame), and about how long it takes."""
    attrs = attributes(kind, names, skinned)
    frames = max(0, last - first + 1)
    total, start = 0, first
    while start <= last:  # frame names widen past 99999: the meta's size steps with the digits
        end = min(last, 10 ** max(5, len(str(start))) - 1)
        meta, blob = bakefile.describe(start, count, attrs, layout=layout)
        total += (end - start + 1) * (blob + len(meta.encode("utf-8")))
        start = end + 1
    meta, blob = bakefile.describe(first, count, attrs, layout=layout)
    seconds = SECONDS_TO_START + frames * (count * SECONDS_PER_POINT[kind] + SECONDS_PER_FRAME[kind])
    return Estimate(kind, int(count), frames, blob + len(meta.encode("utf-8")), total, seconds)


def check_limit(gb: float, name: str = "--bake-limit") -> float:
    """``gb`` if it is a limit the preference could hold, else a ValueError saying the range."""
    low, high = LIMIT_RANGE_GB
    if not (low <= gb <= high):  # NaN fails too
        raise ValueError(f"{name} must be between {low:g} and {high:g} GB, not {gb}")
    return gb


def check_frames(first: int, last: int, what: str = "") -> None:
    """Refuse a bake of more than MAX_FRAMES frames (``what``: the estimate, for the message)."""
    frames = last - first + 1
    if frames > MAX_FRAMES:
        raise BakeTooLarge(f"A bake of frames {first}-{last} ({frames:,} frames{', ' + what if what else ''}) is "
                           f"past the {MAX_FRAMES:,} frames a bake can hold: bake a shorter frame range")


def check(est: Estimate, limit_gb: float, how_to_raise: str, first: int = 1) -> None:
    """Refuse a bake past MAX_FRAMES or over ``limit_gb``, the estimate in the message; ``how_to_raise`` says
    where this caller's limit comes from."""
    check_frames(first, first + est.frames - 1, est.describe())
    if est.bytes > limit_gb * 1e9:
        raise BakeTooLarge(f"The bake would write {size(est.bytes)} ({est.describe()}), over the bake limit of "
                           f"{size(limit_gb * 1e9)}: bake fewer frames or points, or raise the limit "
                           f"({how_to_raise})")


def pose_bytes(vertices: int, poses: int) -> int:
    """The bytes of a bird's poses: a position per vertex per pose."""
    return int(vertices) * int(poses) * POSE_BYTES


def check_poses(vertices: int, poses: int) -> None:
    """Refuse poses past POSE_LIMIT's bytes (before any is sampled), the estimate in the message."""
    limit = pose_bytes(*POSE_LIMIT)
    need = pose_bytes(vertices, poses)
    if need > limit:
        raise BakeTooLarge(f"its poses would take {size(need)} ({vertices:,} vertices x {poses:,} poses x "
                           f"{POSE_BYTES} bytes), over the {size(limit)} a bird's poses may hold "
                           f"({POSE_LIMIT[0]:,} vertices x {POSE_LIMIT[1]} poses): use a mesh of fewer vertices "
                           f"or a shorter clip")


# Live mode (docs/simulations.md, "Live mode"): a jump forward simulates the frames in between in one go. It is
# bounded as a bake of those frames is (the Bake Limit, MAX_FRAMES: whatever Live shows, a bake can freeze) and
# by time: a jump estimated past LIVE_JUMP_SECONDS is refused (bake those frames instead, with progress and Esc).
LIVE_JUMP_SECONDS = 300.0


def live_seconds(kind: str, count: int, steps: int) -> float:
    """About how long ``steps`` live steps take: a bake's per-point and per-frame cost, with no start."""
    return steps * (count * SECONDS_PER_POINT[kind] + SECONDS_PER_FRAME[kind])


def check_jump(kind: str, count: int, first: int, last: int, names: dict, skinned: bool, limit_gb: float,
               how_to_raise: str, layout: dict | None = None) -> Estimate:
    """Refuse a live jump simulating frames ``first``..``last`` past MAX_FRAMES, over ``limit_gb`` (what a bake of
    those frames would write) or over LIVE_JUMP_SECONDS, the estimate in the message; returns the estimate."""
    est = estimate(kind, count, first, last, names, skinned=skinned, layout=layout)
    seconds = live_seconds(kind, count, est.frames)
    est = Estimate(est.kind, est.count, est.frames, est.frame_bytes, est.bytes, seconds)
    what = f"frame {last}: simulating frames {first}-{last} live ({est.describe()})"
    if est.frames > MAX_FRAMES:
        raise BakeTooLarge(f"Refused {what} goes past the {MAX_FRAMES:,} frames a bake can hold; go to a nearer frame")
    if est.bytes > limit_gb * 1e9:
        raise BakeTooLarge(f"Refused {what} is over the bake limit of {size(limit_gb * 1e9)}; "
                           f"go to a nearer frame, or raise the limit ({how_to_raise})")
    if seconds > LIVE_JUMP_SECONDS:
        raise BakeTooLarge(f"Refused {what} takes over the {duration(LIVE_JUMP_SECONDS)} a jump may; step nearer "
                           f"or bake the frames (Bake shows progress, Esc cancels)")
    return est
