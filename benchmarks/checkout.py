"""This checkout, first on ``sys.path``: the benchmarks time this tree's code, whatever else is installed.

A benchmark is run as a script from the repository root (``python benchmarks/bench_x.py``), which
puts benchmarks/ on the path but not the root: ``import checkout`` (before any ``selfcause`` or
``pages`` import) adds the root, so ``import selfcause`` and ``import pages`` mean the files beside
this folder. The tests get the same from pytest's ``pythonpath`` setting.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
