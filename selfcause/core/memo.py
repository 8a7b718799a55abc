"""What is computed from one run, remembered with the run for as long as it lives.

:func:`derived` serves the figures (the samples they keep of each line) and the pages (a run's
orbit types), so that drawing a run again recomputes none of it. It imports nothing of the model, so
the figures can use it without depending on what makes the runs (:mod:`selfcause.library.run_cache`).
"""

from __future__ import annotations

import threading
import weakref
from collections.abc import Callable, Hashable
from typing import Any

__all__ = ["derived"]

_DERIVED: dict[int, dict] = {}
_DERIVED_LOCK = threading.Lock()


def derived(run, key: Hashable, make: Callable[[], Any]):
    """``make()``, remembered with ``run`` under ``key`` for as long as the run lives.

    For what depends on the run alone (the samples a figure keeps of each line, its orbit types):
    a page that draws a cached run again (λ set back to a value it had) then recomputes none of it.
    What ``make`` returns is shared by every caller, so nobody may change it. Keyed by the run
    object (runs are frozen): its entry goes when the run is collected.
    """
    with _DERIVED_LOCK:
        memo = _DERIVED.get(id(run))
        if memo is None:
            memo = _DERIVED[id(run)] = {}
            weakref.finalize(run, _DERIVED.pop, id(run), None)
        if key in memo:
            return memo[key]
    value = make()  # outside the lock: two threads may both make it, and either value is right
    with _DERIVED_LOCK:
        return memo.setdefault(key, value)
