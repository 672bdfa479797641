"""A bake's staging folders (addon/sim/staging.py, no bpy) on real folders and real processes: a folder is named
for its host and process, a killed bake's is removed and a running one's kept, another machine's is judged by its
age, and a bake folder's ".previous" left by a kill is dropped or put back."""

import importlib
import os
import socket
import subprocess
import sys

import pytest

from conftest import source_package

HOST = socket.gethostname()
TWO_DAYS = 2 * 86400


@pytest.fixture(scope="module")
def staging():
    return importlib.import_module(f"{source_package().__name__}.addon.sim.staging")


def _ended_pid() -> int:
    """The id of a process that has ended (a child that printed its id and exited)."""
    run = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True,
                         check=True)
    return int(run.stdout)


def _folder(path, age=0.0):
    """A staging folder with a frame in it, its folders last changed ``age`` seconds ago."""
    (path / "meta").mkdir(parents=True)
    (path / "meta" / "00001_00000.json").write_text("{}")
    if age:
        when = os.path.getmtime(path) - age
        for changed in (path, path / "meta"):
            os.utime(changed, (when, when))
    return path


@pytest.fixture
def sleeper():
    process = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    yield process
    process.kill()
    process.wait()


def test_a_new_staging_folder_is_named_for_this_host_and_process(staging, tmp_path):
    parent = tmp_path / "urp_bake"  # made when missing
    made = staging.make(str(parent), staging.PREFIX["DISK"])
    assert os.path.isdir(made) and os.path.dirname(made) == str(parent)
    assert os.path.basename(made).startswith(f".staging-{HOST}-{os.getpid()}-")
    again = staging.make(str(parent), staging.PREFIX["DISK"])
    assert again != made and sorted(os.listdir(parent)) == sorted([os.path.basename(made), os.path.basename(again)])


def test_a_parent_that_cannot_be_made_raises_oserror(staging, tmp_path):
    (tmp_path / "file").write_text("not a folder")
    with pytest.raises(OSError):
        staging.make(str(tmp_path / "file" / "urp_bake"), staging.PREFIX["DISK"])


@pytest.mark.skipif(os.name == "nt", reason="Windows: a process on this machine is judged by its folder's age")
def test_a_process_on_this_machine_is_alive_while_it_runs(staging, tmp_path, sleeper):
    folder = str(_folder(tmp_path / "old", age=TWO_DAYS))  # its age does not count on this machine
    assert staging.alive(HOST, os.getpid(), folder)
    assert staging.alive(HOST, sleeper.pid, folder)
    assert not staging.alive(HOST, _ended_pid(), str(tmp_path / "fresh"))
    sleeper.kill()
    sleeper.wait()
    assert not staging.alive(HOST, sleeper.pid, folder)


@pytest.mark.skipif(os.name == "nt", reason="no os.kill(pid, 0) on Windows")
def test_another_users_process_counts_as_alive(staging, tmp_path):
    assert staging.alive(HOST, 1, str(tmp_path))  # init: not ours to signal (or root's, and running)


def test_another_machines_folder_is_alive_until_it_has_not_changed_for_a_day(staging, tmp_path):
    assert staging.alive("farm-node-7", 77, str(_folder(tmp_path / "fresh")))
    assert not staging.alive("farm-node-7", 77, str(_folder(tmp_path / "old", age=TWO_DAYS)))
    assert staging.alive("farm-node-7", 77, str(_folder(tmp_path / "edge", age=staging.STALE_AFTER - 600)))
    assert not staging.alive("farm-node-7", 77, str(tmp_path / "gone"))  # nothing there to wait for


@pytest.mark.skipif(os.name == "nt", reason="Windows: a process on this machine is judged by its folder's age")
def test_staging_that_killed_bakes_left_is_removed_and_the_rest_kept(staging, tmp_path, sleeper):
    prefix = staging.PREFIX["DISK"]
    killed = _folder(tmp_path / f"{prefix}{HOST}-{_ended_pid()}-abc123")
    running = _folder(tmp_path / f"{prefix}{HOST}-{sleeper.pid}-def456")
    ours = _folder(tmp_path / f"{prefix}{HOST}-{os.getpid()}-xyz000")
    elsewhere = _folder(tmp_path / f"{prefix}farm-node-7-77-ghi789", age=TWO_DAYS)
    fresh_elsewhere = _folder(tmp_path / f"{prefix}farm-node-7-78-jkl012")
    unnamed = _folder(tmp_path / f"{prefix}no-pid-here")  # not a name a bake gives: left alone
    other = _folder(tmp_path / f"{staging.PREFIX['TEMP']}{HOST}-{_ended_pid()}-mno345")  # another prefix's
    stray = tmp_path / f"{prefix}{HOST}-{_ended_pid()}-file"  # a file, not a folder: left alone
    stray.write_text("")
    removed = staging.remove_stale(str(tmp_path), prefix)
    assert sorted(removed) == sorted([killed.name, elsewhere.name])
    kept = [running, ours, fresh_elsewhere, unnamed, other, stray]
    assert sorted(os.listdir(tmp_path)) == sorted(p.name for p in kept)


def test_a_previous_bake_left_by_a_kill_is_dropped_or_put_back(staging, tmp_path):
    prefix = staging.PREFIX["DISK"]
    _folder(tmp_path / "URP_Particles")
    _folder(tmp_path / "URP_Particles.previous")  # the swap finished: the old bake goes
    _folder(tmp_path / "URP_Flock.previous")  # killed between the two moves: the old bake comes back
    assert sorted(staging.remove_stale(str(tmp_path), prefix)) == ["URP_Flock.previous", "URP_Particles.previous"]
    assert sorted(os.listdir(tmp_path)) == ["URP_Flock", "URP_Particles"]
    assert os.listdir(tmp_path / "URP_Flock" / "meta") == ["00001_00000.json"]


def test_the_temporary_folder_keeps_what_is_not_staging(staging, tmp_path):
    _folder(tmp_path / "someone.previous")  # the temporary folder is shared: only staging folders are ours there
    assert staging.remove_stale(str(tmp_path), staging.PREFIX["TEMP"]) == []
    assert os.listdir(tmp_path) == ["someone.previous"]
    assert staging.remove_stale(str(tmp_path / "missing"), staging.PREFIX["TEMP"]) == []


def test_staged_frames_move_in_over_the_previous_bake(staging, tmp_path):
    final = tmp_path / "URP_Particles"
    staged = _folder(tmp_path / ".staging-x")
    staging.move_in(str(staged), str(final))  # no bake there yet
    assert sorted(os.listdir(tmp_path)) == ["URP_Particles"]
    newer = _folder(tmp_path / ".staging-y")
    (newer / "meta" / "00002_00000.json").write_text("{}")
    staging.move_in(str(newer), str(final))
    assert sorted(os.listdir(tmp_path)) == ["URP_Particles"]
    assert sorted(os.listdir(final / "meta")) == ["00001_00000.json", "00002_00000.json"]


def test_an_empty_bake_folder_is_removed_and_a_full_one_kept(staging, tmp_path):
    (tmp_path / "empty").mkdir()
    full = _folder(tmp_path / "full")
    staging.drop_empty(str(tmp_path / "empty"))
    staging.drop_empty(str(full))
    staging.drop_empty(str(tmp_path / "missing"))
    assert os.listdir(tmp_path) == ["full"]
