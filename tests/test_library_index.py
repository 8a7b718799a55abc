"""The user store's index heals: whenever index.json and the store's files disagree the index is
rebuilt from the files (each carries its own record), and the temporary files of a writer that died
are removed, never those of a writer still at work. Real files, real processes, real SIGKILLs."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import random_genome

from selfcause.library import INDEX_FORMAT, Library

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def lib(tmp_path):
    return Library(ROOT / "data" / "populations", tmp_path / "home")


def user_ids(lib: Library) -> list[str]:
    return [s.id for s in lib.solutions() if s.source != "shipped"]


def index_of(lib: Library) -> dict:
    return json.loads((lib.store_dir / "index.json").read_text())


def three_uploads(lib: Library) -> list[str]:
    return [lib.add_solution(random_genome(seed), source="uploaded", name=f"upload {seed}")
            for seed in (1, 2, 3)]


def test_a_valid_but_empty_index_does_not_hide_the_uploads(lib):
    ids = three_uploads(lib)
    (lib.store_dir / "index.json").write_text(json.dumps({"format": INDEX_FORMAT, "solutions": []}))
    assert sorted(user_ids(lib)) == sorted(ids)  # the same Library, which had listed them before
    assert sorted(user_ids(Library(lib.data_dir, lib.home))) == sorted(ids)  # and a new process's
    assert sorted(r["id"] for r in index_of(lib)["solutions"]) == sorted(ids)  # the index is rebuilt


def test_a_file_the_index_does_not_name_is_listed_and_indexed(lib):
    ids = three_uploads(lib)
    index = index_of(lib)
    index["solutions"] = index["solutions"][:1]
    (lib.store_dir / "index.json").write_text(json.dumps(index))
    assert sorted(user_ids(Library(lib.data_dir, lib.home))) == sorted(ids)
    assert len(index_of(lib)["solutions"]) == 3


def test_an_index_naming_a_file_that_is_gone_is_rebuilt(lib):
    ids = three_uploads(lib)
    (lib.store_dir / f"{ids[1]}.json").unlink()
    assert sorted(user_ids(Library(lib.data_dir, lib.home))) == sorted([ids[0], ids[2]])
    assert sorted(r["id"] for r in index_of(lib)["solutions"]) == sorted([ids[0], ids[2]])


def test_an_index_that_disagrees_with_a_file_on_a_name_takes_the_files(lib):
    ids = three_uploads(lib)
    before = (lib.store_dir / "index.json").read_text()
    lib.rename(ids[0], "renamed")
    (lib.store_dir / "index.json").write_text(before)  # the file says "renamed", the index the old name
    assert Library(lib.data_dir, lib.home).get(ids[0]).name == "renamed"
    assert lib.get(ids[0]).name == "renamed"
    assert index_of(lib)["solutions"][[r["id"] for r in index_of(lib)["solutions"]].index(ids[0])]["name"] \
        == "renamed"


KILLED_AT_THE_INDEX = """
import os, signal, sys
import selfcause.core.atomic as atomic
import selfcause.library as library

replace = atomic.replace_atomically
lib = library.Library(sys.argv[1], sys.argv[2])
before, wrote = sorted(os.listdir(lib.store_dir)), []

def dies_at_the_index_after_a_file(path, write):  # a genome file written or deleted, not the index
    if os.path.basename(path) == "index.json" and (wrote or sorted(os.listdir(lib.store_dir)) != before):
        os.kill(os.getpid(), signal.SIGKILL)
    wrote.append(path)
    return replace(path, write)

atomic.replace_atomically = dies_at_the_index_after_a_file
getattr(lib, sys.argv[3])(*sys.argv[4:])
"""


def killed_while(lib: Library, *call: str) -> None:
    """Run ``lib.<call>`` in another process that is SIGKILLed between its file and its index write."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    command = [sys.executable, "-c", KILLED_AT_THE_INDEX, str(lib.data_dir), str(lib.home), *call]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == -signal.SIGKILL, done.stderr


def test_renames_killed_between_the_file_and_the_index_are_healed(lib):
    ids = three_uploads(lib)
    killed_while(lib, "rename", ids[0], "first renamed")
    killed_while(lib, "rename", ids[2], "third renamed")
    names = {s.id: s.name for s in Library(lib.data_dir, lib.home).solutions()}
    assert [names[sid] for sid in ids] == ["first renamed", "upload 2", "third renamed"]
    stored = {r["id"]: r["name"] for r in index_of(lib)["solutions"]}
    assert [stored[sid] for sid in ids] == ["first renamed", "upload 2", "third renamed"]


def test_a_remove_killed_before_its_index_is_written_is_finished_not_undone(lib):
    ids = three_uploads(lib)
    killed_while(lib, "remove", ids[1])
    assert sorted(user_ids(Library(lib.data_dir, lib.home))) == sorted([ids[0], ids[2]])
    assert not (lib.store_dir / f"{ids[1]}.json").exists()


# --- leftover temporary files ---------------------------------------------------------------------


def leftovers(store: Path, ids: list[str]) -> list[Path]:
    """What a SIGKILL during atomic writes leaves: the library's own temporaries (mkstemp names)."""
    paths = [store / f".{ids[0]}.json.k3j_x9ab.tmp", store / ".index.json.0a1b2c3d.tmp"]
    for path in paths:
        path.write_text('{"half": ')
    return paths


def test_leftover_temporary_files_are_removed_and_nothing_else(lib):
    ids = three_uploads(lib)
    store = lib.store_dir
    dead = leftovers(store, ids)
    others = [store / "notes.tmp", store / ".notes.tmp", store / "my.json.tmp", store / ".hidden.json"]
    for path in others:
        path.write_text("mine")
    assert sorted(user_ids(Library(lib.data_dir, lib.home))) == sorted(ids)
    assert [p.exists() for p in dead] == [False, False]
    assert [p.read_text() for p in others] == ["mine"] * 4


HOLDS_THE_LOCK = """
import fcntl, sys, time
from pathlib import Path
store = Path(sys.argv[1])
with (store / "index.lock").open("a+") as handle:
    fcntl.flock(handle, fcntl.LOCK_EX)   # a writer at work: it holds the store's lock ...
    (store / ".uploaded-0000beef.json.busy_123.tmp").write_text('{"being": "written"')  # ... and its file
    print("holding", flush=True)
    sys.stdin.readline()
"""


def test_a_writer_still_at_work_keeps_its_temporary_file(lib):
    three_uploads(lib)
    with subprocess.Popen([sys.executable, "-c", HOLDS_THE_LOCK, str(lib.store_dir)], stdin=subprocess.PIPE,
                          stdout=subprocess.PIPE, text=True) as writer:
        assert writer.stdout.readline().strip() == "holding"
        busy = lib.store_dir / ".uploaded-0000beef.json.busy_123.tmp"
        assert len(user_ids(Library(lib.data_dir, lib.home))) == 3  # a listing does not wait for the writer
        assert busy.exists()
        writer.stdin.write("done\n")
    assert writer.returncode == 0
    user_ids(Library(lib.data_dir, lib.home))  # the writer ended without renaming it: a leftover now
    assert not busy.exists()
