"""The one Dash app of a test process and what the page tests share: finding a component in a
layout and its text (the per-test store of solutions is conftest's ``store`` fixture).

A page module needs an app before it is imported (it registers its callbacks on it), so
:func:`_app` builds the shell's create_app() once per process, as the running app loads pages/.
"""

from __future__ import annotations

import sys


def _app():
    import app as shell

    if "pages.explore" not in sys.modules:  # one app per process: page modules register callbacks
        shell.create_app(warm_up=False)
    from pages import _explore_state, explore, library, model

    return explore, library, model, _explore_state


def find(component, component_id):
    """The component with this id inside a layout tree."""
    if getattr(component, "id", None) == component_id:
        return component
    children = getattr(component, "children", None)
    for child in children if isinstance(children, (list, tuple)) else [children]:
        if hasattr(child, "to_plotly_json"):
            found = find(child, component_id)
            if found is not None:
                return found
    return None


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
