"""A study file's TOML read value by value: each checked, a bad one a StudyError naming its line.

:func:`key_lines` finds the line of every key; :class:`Where` checks a value (a number, an integer,
a text, a name, seeds, a start file) and returns it, or raises the error naming the file, the line
and the key. :mod:`selfcause.study.design` builds a design with them.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

SLUG = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")
"""A cell key, a study name and a hypothesis key: a folder name on every filesystem."""
MAX_SEEDS = 1000


class StudyError(ValueError):
    """A study that cannot run as written (one line: the file, the line and the key); nothing ran."""


# --- where a key is written -------------------------------------------------------------------

_HEADER = re.compile(r"^\s*\[\[?\s*([^\]]+?)\s*\]\]?\s*(#.*)?$")
_KEY = re.compile(r"""^\s*("[^"]*"|'[^']*'|[A-Za-z0-9_.-]+)\s*=""")


def _unquote(part: str) -> str:
    part = part.strip()
    return part[1:-1] if len(part) >= 2 and part[0] == part[-1] and part[0] in "\"'" else part


def _split_dotted(text: str) -> tuple[str, ...]:
    return tuple(_unquote(p) for p in re.findall(r'"[^"]*"|\'[^\']*\'|[^.]+', text))


def key_lines(text: str) -> dict[tuple[str, ...], int]:
    """{(table, ..., key): line number} of every ``key =`` and ``[table]`` in a TOML text (1-based).

    Enough to name the line of a key that does not pass; a value spanning lines is named by its first.
    """
    lines, table = {}, ()
    for number, line in enumerate(text.splitlines(), start=1):
        header = _HEADER.match(line)
        if header and not _KEY.match(line):
            table = _split_dotted(header.group(1))
            lines.setdefault(table, number)
            continue
        key = _KEY.match(line)
        if key:
            lines.setdefault((*table, *_split_dotted(key.group(1))), number)
    return lines


class Where:
    """A study file's values checked one by one, each refused with a StudyError naming the file, its
    line and the key."""

    def __init__(self, path: Path, text: str):
        self.path, self.lines = path, key_lines(text)

    def error(self, where: tuple[str, ...], detail: str) -> StudyError:
        line = None
        for n in range(len(where), 0, -1):
            if where[:n] in self.lines:
                line = self.lines[where[:n]]
                break
        at = f"{self.path.name}:{line}" if line else self.path.name
        return StudyError(f"{at}: {'.'.join(where)}: {detail}")

    def number(self, at, value, lo=None, hi=None) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
            raise self.error(at, f"expected a number, got {value!r}")
        value = float(value)
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise self.error(at, f"must be between {lo:g} and {hi:g}, got {value:g}")
        return value

    def integer(self, at, value, lo: int, hi: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise self.error(at, f"expected an integer from {lo} to {hi}, got {value!r}")
        return value

    def text(self, at, value, limit: int = 300) -> str:
        if not isinstance(value, str) or len(value) > limit:
            raise self.error(at, f"expected a text of at most {limit} characters, got {str(value)[:40]!r}")
        return value

    def slug(self, at, value) -> str:
        if not isinstance(value, str) or not SLUG.match(value):
            raise self.error(at, f"expected a name of letters, digits, '.', '_' and '-' (at most 64), "
                                 f"got {str(value)[:40]!r}")
        return value

    def names(self, at, value) -> tuple[str, ...]:
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.error(at, f"expected a list of names, got {str(value)[:60]!r}")
        return tuple(value)

    def seeds(self, at, value) -> tuple[int, ...]:
        if isinstance(value, list):
            seeds = value
        elif isinstance(value, str):
            text = value.strip()
            try:
                if ".." in text:
                    first, last = (int(p) for p in text.split(".."))
                    if last - first >= MAX_SEEDS:
                        raise self.error(at, f"at most {MAX_SEEDS} seeds, got {text!r}")
                    seeds = list(range(first, last + 1))
                else:
                    seeds = [int(p) for p in text.split(",") if p.strip()]
            except ValueError:
                raise self.error(at, f"expected A..B, 'A,B,C' or a list of integers, "
                                     f"got {text[:40]!r}") from None
        else:
            raise self.error(at, f"expected A..B, 'A,B,C' or a list of integers, got {value!r}")
        if not seeds or len(seeds) > MAX_SEEDS:
            raise self.error(at, f"give from 1 to {MAX_SEEDS} seeds")
        for seed in seeds:
            self.integer(at, seed, 0, 2**63 - 1)
        if len(set(seeds)) != len(seeds):
            raise self.error(at, "a seed is given twice")
        return tuple(seeds)

    def start(self, at, value, base: Path) -> str | None:
        text = self.text(at, value, 1000)
        if text == "random":
            return None
        path = (base / text).resolve()
        if not path.is_file():
            raise self.error(at, f"{text}: no such file (relative to {base})")
        return str(path)
