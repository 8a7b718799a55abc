"""One writer per run folder: a second `selfcause evolve` on a folder in use is refused in one line that
names the holder, and writes nothing; a holder that dies releases the folder (real processes)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import pytest
from evolve_helpers import OUTPUTS, read, same_outputs

from selfcause.core.folder_lock import LOCK_FILE, FolderInUse, folder_lock, holder_of
from selfcause.evolution.evolve import EvolveConfig, evolve

SMALL = dict(interference="none", lam=0.0, duration=1.0, generations=120, seed=6, population_size=10)
PAUSE_AT = 60
"""The generation at which the holding process waits (after its checkpoint at 50)."""

HOLDER = textwrap.dedent("""
    import pathlib, sys, time
    from selfcause.evolution.evolve import EvolveConfig, evolve
    out, pause_at = sys.argv[1], int(sys.argv[2])
    paused, go = pathlib.Path(out + ".paused"), pathlib.Path(out + ".go")

    def hook(stats, state):
        if stats.generation == pause_at:
            paused.touch()
            while not go.exists():
                time.sleep(0.01)
        return True

    evolve(EvolveConfig(**{settings}), out, resume=(sys.argv[3] == "resume"), hook=hook)
""").format(settings=repr(SMALL))


def cli(*args):
    return subprocess.run([sys.executable, "-m", "selfcause.cli", *args], capture_output=True, text=True,
                          timeout=300)


def wait_for_file(path: Path, process: subprocess.Popen, timeout=120.0):
    import time

    deadline = time.monotonic() + timeout
    while not path.exists():
        assert process.poll() is None, process.communicate()[1]
        assert time.monotonic() < deadline, f"timed out waiting for {path}"
        time.sleep(0.01)


def paused_holder(out: Path, resume: bool = False) -> subprocess.Popen:
    """A process evolving into ``out`` that holds it, paused at generation PAUSE_AT until out.go exists."""
    argv = [sys.executable, "-c", HOLDER, str(out), str(PAUSE_AT), "resume" if resume else "new"]
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_file(Path(f"{out}.paused"), process)
    return process


def snapshot(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def assert_names_the_holder(result, holder: subprocess.Popen, *fragments):
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    line = lines[0]
    for fragment in ("in use by", f"pid {holder.pid}", f"on {socket.gethostname()}", "since", *fragments):
        assert fragment in line, line
    assert result.stdout == ""


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    """The run never stopped: what the folder must end as."""
    out = tmp_path_factory.mktemp("straight") / "run"
    evolve(EvolveConfig(**SMALL), out)
    return out


def test_a_second_evolve_on_a_run_in_progress_is_refused_naming_the_holder_and_writes_nothing(
        tmp_path, straight):
    out = tmp_path / "run"
    holder = paused_holder(out)
    try:
        before = snapshot(out)
        assert LOCK_FILE in before
        resume = cli("evolve", str(out), "--resume")
        assert_names_the_holder(resume, holder, "python -c")
        new = cli("evolve", "--interference", "none", "--lam", "0", "--duration", "1", "--generations", "5",
                  "--seed", "1", "--population-size", "10", "--out", str(out))
        assert new.returncode == 2, new.stderr
        assert snapshot(out) == before  # neither wrote a byte
        Path(f"{out}.go").touch()
        _, stderr = holder.communicate(timeout=300)
    finally:
        Path(f"{out}.go").touch()
        holder.wait(timeout=300)
    assert holder.returncode == 0, stderr
    assert same_outputs(straight, out)
    assert read(straight, "checkpoint.json") == read(out, "checkpoint.json")
    assert sorted(p.name for p in out.iterdir()) == sorted([*OUTPUTS, "checkpoint.json"])  # the lock is gone


def test_two_resumes_of_one_stopped_run_the_second_is_refused_and_the_run_ends_as_if_never_stopped(
        tmp_path, straight):
    out = tmp_path / "run"
    evolve(EvolveConfig(**SMALL), out, hook=lambda stats, state: stats.generation < 20)
    holder = paused_holder(out, resume=True)
    try:
        before = snapshot(out)
        second = cli("evolve", str(out), "--resume", "--generations", str(SMALL["generations"]))
        assert_names_the_holder(second, holder)
        assert snapshot(out) == before
        Path(f"{out}.go").touch()
        _, stderr = holder.communicate(timeout=300)
    finally:
        Path(f"{out}.go").touch()
        holder.wait(timeout=300)
    assert holder.returncode == 0, stderr
    assert same_outputs(straight, out)  # every history row once: the run can be extended
    extended = cli("evolve", str(out), "--resume", "--generations", str(SMALL["generations"] + 10))
    assert extended.returncode == 0, extended.stderr


def test_a_holder_killed_mid_run_releases_the_folder_and_the_resume_ends_identical(tmp_path, straight):
    out = tmp_path / "run"
    holder = paused_holder(out)
    holder.send_signal(signal.SIGKILL)
    holder.communicate(timeout=60)
    assert (out / LOCK_FILE).exists()  # left behind: the OS released the lock, not the file
    assert holder_of(out) is None
    resumed = cli("evolve", str(out), "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert same_outputs(straight, out)
    assert not (out / LOCK_FILE).exists()


# --- the lock itself --------------------------------------------------------------------------


def test_a_thread_may_nest_its_own_lock_but_another_thread_is_refused(tmp_path):
    folder = tmp_path / "f"
    folder.mkdir()
    refused = []

    def other():
        try:
            with folder_lock(folder, "the other thread"):
                refused.append(False)
        except FolderInUse as exc:
            refused.append(str(exc))

    with folder_lock(folder, "this test"):
        with folder_lock(folder, "nested"):
            assert holder_of(folder)["command"] == "this test"
        thread = threading.Thread(target=other)
        thread.start()
        thread.join()
        assert holder_of(folder)["pid"] == os.getpid()  # still held after the nested block
    [message] = refused
    assert message
    assert "this test" in message
    assert f"pid {os.getpid()}" in message
    assert list(folder.iterdir()) == []
    assert holder_of(folder) is None


def test_a_folder_the_lock_made_is_removed_again_if_the_block_fails_and_leaves_it_empty(tmp_path):
    folder = tmp_path / "a" / "b"
    made = []

    def fail_inside():
        with folder_lock(folder, "test", create=True):
            made.append(folder.is_dir())
            raise RuntimeError("no")

    with pytest.raises(RuntimeError):
        fail_inside()
    assert made == [True]
    assert not folder.exists()
    with pytest.raises(FileNotFoundError), folder_lock(tmp_path / "missing", "test"):
        pass
