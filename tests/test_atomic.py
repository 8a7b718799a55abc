"""The one atomic write: whole or nothing, the target's permissions kept, errors naming the target."""

from __future__ import annotations

from pathlib import Path

import pytest

from selfcause.core.atomic import replace_atomically, write_bytes_atomic, write_text_atomic


def test_a_new_file_is_written_whole(tmp_path):
    target = tmp_path / "a.json"
    write_text_atomic(target, "{\"x\": 1}\n")
    assert target.read_text() == "{\"x\": 1}\n"
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


def test_an_existing_file_keeps_its_permissions(tmp_path):
    target = tmp_path / "a.bin"
    target.write_bytes(b"old")
    target.chmod(0o600)
    write_bytes_atomic(target, b"new")
    assert target.read_bytes() == b"new"
    assert target.stat().st_mode & 0o777 == 0o600


def test_a_failing_writer_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "a.csv"
    target.write_text("old")

    def half_then_fail(tmp: str) -> None:
        with Path(tmp).open("w") as fh:
            fh.write("half")
        raise RuntimeError("disk on fire")

    with pytest.raises(RuntimeError, match="disk on fire"):
        replace_atomically(target, half_then_fail)
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["a.csv"]


def test_a_missing_folder_is_an_oserror_naming_the_target(tmp_path):
    target = tmp_path / "nowhere" / "a.json"
    with pytest.raises(FileNotFoundError) as info:
        write_text_atomic(target, "x")
    assert info.value.filename == str(target)
