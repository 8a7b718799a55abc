"""The one Dash app of a test process and what the page tests share: finding a component in a
layout and its text (the per-test store of solutions is conftest's ``store`` fixture).

A page module needs an app before it is imported (it registers its callbacks on it), so
:func:`_app` builds the shell's create_app() once per process, as the running app loads pages/.
"""

from __future__ import annotations

import sys

from pages._common import find_component as find  # noqa: F401 (the page tests' name for it)


def _app():
    import app as shell

    if "pages.explore" not in sys.modules:  # one app per process: page modules register callbacks
        shell.create_app(warm_up=False)
    from pages import _explore_state, explore, library, model

    return explore, library, model, _explore_state


def text_of(component) -> str:
    if component is None:
        return ""
    if isinstance(component, (str, int, float)):
        return str(component)
    if isinstance(component, (list, tuple)):
        return " ".join(text_of(c) for c in component)
    return text_of(getattr(component, "children", None))


def upload_contents(data: bytes) -> str:
    """``data`` as a dcc.Upload hands it to a callback (a base64 data URL)."""
    import base64

    return "data:application/json;base64," + base64.b64encode(data).decode()


_DTYPES = {"f4": "<f4", "f8": "<f8", "i1": "i1", "i2": "<i2", "i4": "<i4", "u1": "u1", "u2": "<u2",
           "u4": "<u4"}


def _decoded(value):
    """``value`` with every plotly.js typed array in it ({"dtype", "bdata"[, "shape"]}) as a NumPy array."""
    import base64

    import numpy as np

    if isinstance(value, dict):
        if set(value) <= {"dtype", "bdata", "shape"} and "bdata" in value:
            array = np.frombuffer(base64.b64decode(value["bdata"]), dtype=_DTYPES[value["dtype"]])
            if "shape" in value:
                array = array.reshape([int(n) for n in value["shape"].split(",")])
            return array
        return {k: _decoded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_decoded(v) for v in value]
    return value


def figure_of(value):
    """A page's figure output as a plotly Figure (pages send figures as the dicts plotly.js draws);
    anything else (a Patch, no_update, a Figure) as it is."""
    import plotly.graph_objects as go

    if isinstance(value, dict) and "data" in value and "layout" in value:
        return go.Figure(_decoded(value))
    return value


def with_figures(out: dict, *names: str) -> dict:
    """A callback's outputs with its figure outputs ``names`` as Figures (:func:`figure_of`)."""
    return {k: figure_of(v) if k in names else v for k, v in out.items()}
