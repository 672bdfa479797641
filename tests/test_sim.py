"""ParticleFun's kernel (addon/sim, no bpy): respawns land in the 0.8 disc around the target with life 4 and
no velocity, nothing turns NaN even on the target, the count holds, the colours follow the chapter, and the
compiled (numba) path gives the numpy path's result."""

import importlib
import pathlib

import numpy as np
import pytest

from conftest import source_package


@pytest.fixture(scope="module")
def sim():
    pkg = source_package()
    return (importlib.import_module(f"{pkg.__name__}.addon.sim.particles"),
            importlib.import_module(f"{pkg.__name__}.addon.sim.compiled"))


TARGET = (1.5, -0.5)
DT = 1.0 / 60.0


def _paths(sim):
    particles, compiled = sim
    paths = [("numpy", particles.step_numpy)]
    if compiled.available():
        paths.append(("numba", compiled.step_particles))
    return paths


@pytest.mark.parametrize("path", ["numpy", "numba"])
def test_expired_particles_respawn_in_the_disc_with_life_4(sim, path):
    particles, _compiled = sim
    step = dict(_paths(sim)).get(path)
    if step is None:
        pytest.skip("numba is not installed")
    s = particles.initial(20_000, seed=3)
    s.life[::3] = DT / 2  # a third of them run out during the step
    s.x[0], s.y[0], s.z[0] = TARGET[0], TARGET[1], 0.0  # one exactly on the target: normalize(0)
    expiring = s.life < DT
    step(s, TARGET, DT)
    assert s.count == 20_000
    r = np.hypot(s.x[expiring] - TARGET[0], s.y[expiring] - TARGET[1])
    print(f"{path}: {expiring.sum()} respawned, radius {r.min():.4f}..{r.max():.4f}")
    assert (r <= particles.RESPAWN_RADIUS + 1e-5).all() and r.max() > 0.7  # spread over the whole disc
    assert (s.z[expiring] == 0).all() and (s.life[expiring] == particles.RESPAWN_LIFE).all()
    assert (s.vx[expiring] == 0).all() and (s.vy[expiring] == 0).all() and (s.vz[expiring] == 0).all()
    assert (s.life[~expiring] < particles.START_LIFE[1]).all()
    for _ in range(600):  # ten seconds: every particle has respawned at least once
        step(s, TARGET, DT)
    values = np.concatenate([s.x, s.y, s.z, s.vx, s.vy, s.vz, s.life])
    assert np.isfinite(values).all() and s.count == 20_000


def test_a_particle_respawned_on_the_target_stays_finite(sim):
    """The chapter's seed (the index alone) puts particle 0 on the target forever; here it must not NaN."""
    particles, compiled = sim
    for _name, step in _paths(sim):
        s = particles.initial(4, seed=0)
        s.x[:], s.y[:], s.z[:] = TARGET[0], TARGET[1], 0.0
        s.life[:] = 0.0
        for _ in range(10):
            step(s, TARGET, DT)
        assert np.isfinite(np.concatenate([s.x, s.y, s.vx, s.vy, s.life])).all()


def test_compiled_and_numpy_paths_agree(sim):
    particles, compiled = sim
    if not compiled.available():
        pytest.skip("numba is not installed")
    a = particles.initial(50_000, seed=11)
    b = a.copy()
    for i in range(120):  # two seconds, with respawns, the target moving
        target = (np.cos(i / 20), np.sin(i / 20))
        particles.step_numpy(a, target, DT)
        compiled.step_particles(b, target, DT)
    worst = max(float(np.abs(getattr(a, k) - getattr(b, k)).max()) for k in ("x", "y", "z", "vx", "vy", "vz", "life"))
    print(f"largest difference after 120 steps: {worst:.2e}")
    assert worst < 1e-3 and np.array_equal(a.life, b.life)


def test_colours_follow_the_chapter(sim):
    particles, _compiled = sim
    life = np.array([4.0, 2.0, 0.0], np.float32)
    assert np.allclose(particles.colors(life), [[0.1, 1.1, 1, 1], [0.6, 0.6, 1, 0.5], [1.1, 0.1, 1, 0]])


def test_the_same_seed_gives_the_same_run(sim):
    particles, _compiled = sim
    runs = []
    for _ in range(2):
        s = particles.initial(1000, seed=5)
        for _ in range(200):
            particles.step_numpy(s, TARGET, DT)
        runs.append(np.concatenate([s.x, s.y, s.z, s.life]))
    assert np.array_equal(*runs)
    other = particles.initial(1000, seed=6)
    assert not np.array_equal(other.x, particles.initial(1000, seed=5).x)


@pytest.fixture(scope="module")
def flock_sim():
    pkg = source_package()
    return (importlib.import_module(f"{pkg.__name__}.addon.sim.flocking"),
            importlib.import_module(f"{pkg.__name__}.addon.sim.compiled"))


@pytest.mark.parametrize("spawn_radius", [6.0, 30.0])  # dense (the dense grid), spread thin (the hashed grid)
def test_grid_flocking_equals_brute_force(flock_sim, spawn_radius):
    flocking, compiled = flock_sim
    if not compiled.available():
        pytest.skip("numba is not installed")
    flock = flocking.initial(3000, seed=2, spawn_radius=spawn_radius)
    for a in (flock.px, flock.py, flock.pz):
        a[1:4] = a[0]  # a few boids on top of each other, in either case
    reference = flocking.sums_reference(flock)
    grid = compiled.flock_sums(flock)
    assert np.array_equal(reference[-1], grid[-1])  # the same neighbours for every boid
    worst = max(float(np.abs(a - b).max() / (np.abs(a).max() + 1e-9)) for a, b in zip(reference[:-1], grid[:-1]))
    print(f"neighbours per boid {reference[-1].mean() - 1:.1f}; largest relative difference {worst:.2e}")
    assert worst < 1e-5
    a, b = flock.copy(), flock.copy()
    flocking.step_reference(a, 1 / 60)
    compiled.step_flock(b, 1 / 60)
    assert max(float(np.abs(x - y).max()) for x, y in zip(a.arrays(), b.arrays())) < 1e-4


def test_numpy_grid_flocking_equals_brute_force(flock_sim):
    flocking, _compiled = flock_sim
    flock = flocking.initial(3000, seed=2, spawn_radius=6.0)
    reference, grid = flocking.sums_reference(flock), flocking.sums_grid(flock)
    assert np.array_equal(reference[-1], grid[-1])
    worst = max(float(np.abs(a - b).max() / (np.abs(a).max() + 1e-9)) for a, b in zip(reference[:-1], grid[:-1]))
    print(f"numpy grid: largest relative difference {worst:.2e}")
    assert worst < 1e-5


def test_flock_forms_and_stays_finite_even_when_boids_coincide(flock_sim):
    flocking, compiled = flock_sim
    step = compiled.step_flock if compiled.available() else flocking.step_numpy
    flock = flocking.initial(1000, seed=4)
    for a in (flock.px, flock.py, flock.pz):
        a[1:20] = a[0]  # twenty boids in one place
    start = flocking.local_polarisation(flock)
    history = []
    for i in range(1000):
        step(flock, 1 / 60)
        if i % 120 == 119:
            history.append(flocking.local_polarisation(flock))
    print("polarisation among neighbours every 2 s:", round(start, 3), [round(p, 3) for p in history])
    assert flock.count == 1000 and all(np.isfinite(a).all() for a in flock.arrays())
    # The e-book: after a few seconds the boids come together (and orbit the flock position, so the whole
    # flock's mean direction stays small: each boid flies with its neighbours).
    assert history[1] > start + 0.2 and history[-1] > start + 0.2


def test_the_same_seed_gives_the_same_flock(flock_sim):
    flocking, compiled = flock_sim
    step = compiled.step_flock if compiled.available() else flocking.step_numpy
    runs = []
    for _ in range(2):
        flock = flocking.initial(500, seed=9)
        for _ in range(100):
            step(flock, 1 / 60)
        runs.append(np.concatenate(flock.arrays()))
    assert np.array_equal(*runs)


def test_skinned_frames_are_a_power_of_two_and_wrap(flock_sim):
    flocking, _compiled = flock_sim
    assert [flocking.frame_count(24, s) for s in (1.0, 0.5, 1.4, 0.1)] == [32, 16, 32, 2]  # 24, 12, 33.6, 2.4
    assert flocking.frame_count(30, 1.0) == 32 and flocking.frame_count(60, 1.5) == 64  # 90: 64 is nearer
    frames = flocking.frame_count(24, 1.0)
    frame = np.array([0.0, 10.0, 31.5], np.float32)
    speed = np.array([6.0, 12.0, 6.0], np.float32)
    flocking.advance_frames(frame, speed, 1 / 60, 10.0, frames)  # 1 and 2 frames on
    assert np.allclose(frame, [1.0, 12.0, 0.5])  # the last one wrapped past frame 32
    for _ in range(10_000):
        flocking.advance_frames(frame, speed, 1 / 60, 10.0, frames)
    assert ((frame >= 0) & (frame < frames)).all()


def test_a_new_process_loads_the_compiled_kernels_from_the_cache(tmp_path):
    """numba compiles each kernel once: a second process finds every kernel in the cache (no compile)."""
    pytest.importorskip("numba")
    import os
    import subprocess
    import sys

    from conftest import ROOT

    script = f"""
import sys
sys.path.insert(0, {str(ROOT / "scripts")!r})
import _package
from importlib import import_module
pkg = _package.load()
compiled = import_module(pkg.__name__ + ".addon.sim.compiled")
flocking = import_module(pkg.__name__ + ".addon.sim.flocking")
particles = import_module(pkg.__name__ + ".addon.sim.particles")
kernels = import_module(pkg.__name__ + ".addon.sim.kernels")
compiled.step_flock(flocking.initial(3000, 0), 1 / 60)  # the dense grid
compiled.step_flock(flocking.initial(300, 0, spawn_radius=1000.0), 1 / 60)  # spread thin: the hashed grid
compiled.step_particles(particles.initial(300, 0), (0.0, 0.0), 1 / 60)
for name in ("particle_step", "hashed_sums", "dense_sums"):
    stats = getattr(kernels, name).stats
    print(name, sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))
"""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    runs = [subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, env=env)
            for _ in range(2)]
    for run in runs:
        assert run.returncode == 0, run.stderr[-2000:]
    first, second = (dict((line.split()[0], line.split()[1:]) for line in run.stdout.split("\n") if line)
                     for run in runs)
    assert all(misses != "0" for _hits, misses in first.values()), first
    assert all(hits != "0" and misses == "0" for hits, misses in second.values()), second


def _worker(job):
    """The simulation process as the add-on starts it (addon/sim/worker.py by path), ``job`` on its stdin."""
    import json
    import os
    import subprocess
    import sys
    import tempfile

    pkg = source_package()
    worker = importlib.import_module(f"{pkg.__name__}.addon.sim.worker")
    env = {**os.environ, "NUMBA_CACHE_DIR": os.path.join(tempfile.gettempdir(), "urp_test_numba_cache")}
    process = subprocess.Popen([sys.executable, "-c", worker.BOOT, str(pathlib.Path(worker.__file__).parent)],
                               stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=env)
    process.stdin.write(json.dumps(job))
    process.stdin.close()
    return process


def _long_job(staging):
    frames = list(range(1, 5001))
    return {"kind": "particles", "frames": frames, "dt": DT, "count": 20_000, "seed": 0, "staging": str(staging),
            "names": {"life": "life", "heading": "heading", "frame": "frame"}, "targets": [[0.0, 0.0]] * len(frames)}


def test_the_simulation_process_stopped_by_sigterm_removes_its_staging(tmp_path):
    import signal

    staging = tmp_path / ".staging-host-1-abc"
    process = _worker(_long_job(staging))
    for line in process.stdout:
        if line.startswith("FRAME 3 "):
            break
    assert (staging / "meta").is_dir()
    process.send_signal(signal.SIGTERM)
    process.stdout.read()
    assert process.wait(timeout=30) == 143, process.stderr.read()[-2000:]
    assert not staging.exists()


def test_the_simulation_process_whose_blender_is_gone_removes_its_staging(tmp_path):
    """Blender killed outright (SIGKILL: no cleanup of its own): its end of the progress pipe closes, and the
    simulation process stops at its next frame instead of writing on."""
    staging = tmp_path / ".staging-host-2-def"
    process = _worker(_long_job(staging))
    for line in process.stdout:
        if line.startswith("FRAME 3 "):
            break
    process.stdout.close()
    assert process.wait(timeout=30) == 1, process.stderr.read()[-2000:]
    assert not staging.exists()


def test_the_simulation_process_reports_its_own_peak_memory_not_blenders(tmp_path):
    """The peak on the progress lines is the simulation process's own: a parent that once held 1 GB (as Blender
    does, rendering) does not lend it its peak (Linux's ru_maxrss carries it over fork and exec)."""
    import re
    import resource
    import sys

    if not sys.platform.startswith("linux"):
        pytest.skip("the parent's peak is carried over by Linux")
    held = np.ones(2**30 // 8)  # 1 GB resident in this process, then freed: its peak stays
    del held
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss > 2**20  # kB: this process's peak is over 1 GB
    job = {**_long_job(tmp_path / "staging"), "count": 1000}
    job["frames"], job["targets"] = job["frames"][:3], job["targets"][:3]
    process = _worker(job)
    lines = process.stdout.read().splitlines()
    assert process.wait(timeout=120) == 0, process.stderr.read()[-2000:]
    peaks = [float(re.search(r"([\d.]+) MB peak$", line).group(1)) for line in lines if line.startswith("FRAME")]
    assert len(peaks) == 3 and 0 < peaks[0] <= peaks[-1] < 500, lines  # numba and its kernels: about 160 MB
