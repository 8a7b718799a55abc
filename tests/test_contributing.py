"""CONTRIBUTING.md points newcomers at real files and real names: it must not drift from the code."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TEXT = (ROOT / "CONTRIBUTING.md").read_text(encoding="utf-8")


def test_every_file_it_names_exists():
    named = set(re.findall(r"`((?:selfcause|pages|tests|benchmarks|assets)/[\w/.]+\.(?:py|css|md))`", TEXT))
    assert len(named) >= 10
    missing = sorted(p for p in named if not (ROOT / p).is_file())
    assert missing == []


def test_the_page_to_copy_uses_the_protocol_it_describes():
    model = (ROOT / "pages" / "model.py").read_text(encoding="utf-8")
    for name in ("Ids(", "UrlSync(", "PageState", "Field(", "outputs("):
        assert name in model, name
    protocol = (ROOT / "pages" / "_protocol.py").read_text(encoding="utf-8")
    for name in ("class Field", "class PageState", "class Ids", "def outputs", "class UrlSync",
                 "def frame_download", "def download_callback", "def from_query", "def from_controls",
                 "def to_query"):
        assert name in protocol, name


def test_the_one_place_table_names_modules_that_define_what_it_says():
    from selfcause.core import atomic, paths
    from selfcause.evolution import run_folder, runspec

    assert hasattr(runspec, "RunSpec")
    assert hasattr(atomic, "write_bytes_atomic")
    assert hasattr(paths, "home_dir")
    assert hasattr(run_folder, "read_checkpoint")


def test_every_selfcause_name_it_cites_exists():
    """`module.Name` of a selfcause module, named from the package down (as `figures.style.PlainArray`),
    names something real."""
    import importlib
    import pkgutil

    import selfcause

    found = pkgutil.walk_packages(selfcause.__path__, "selfcause.")
    modules = {m.name.removeprefix("selfcause.") for m in found if not m.name.endswith("__main__")}
    cited = [(m, n) for m, n in re.findall(r"`([\w.]+)\.(\w+)`", TEXT) if m in modules]
    assert ("figures.style", "PlainArray") in cited
    for module, name in cited:
        assert hasattr(importlib.import_module(f"selfcause.{module}"), name), f"{module}.{name}"
