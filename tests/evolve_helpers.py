"""What the evolve tests share: the files a finished run leaves, and comparing two runs byte for byte."""

from __future__ import annotations

from pathlib import Path

OUTPUTS = ("population.json", "history.csv", "best.json")


def read(folder, name) -> bytes:
    return (Path(folder) / name).read_bytes()


def same_outputs(a, b) -> bool:
    return all(read(a, name) == read(b, name) for name in OUTPUTS)
