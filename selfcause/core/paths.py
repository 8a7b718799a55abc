"""Where selfcause finds its app, its shipped data and the user's state: the one place that decides.

Two ways to run selfcause, one rule each:

* **A source checkout** (``selfcause/`` beside ``pyproject.toml`` and ``app.py``: a clone, with
  ``pip install -e .`` or ``PYTHONPATH``): the app, pages and assets are the checkout's own
  top-level ``app.py``, ``pages/``, ``assets/``; shipped populations are ``data/populations``;
  user state is ``var/`` in the checkout (ignored by git), so a clone keeps its work beside it.
* **An installed wheel**: the same folders travel inside the package (``pyproject.toml`` maps
  ``app.py``, ``pages/``, ``assets/`` to ``selfcause/web`` and ``data/`` to ``selfcause/data``) and
  are found through :mod:`importlib.resources`; user state goes to the platform's per-user data
  folder (:func:`platformdirs.user_data_dir`, e.g. ``~/.local/share/selfcause`` on Linux).

``$SELFCAUSE_DATA`` (shipped populations) and ``$SELFCAUSE_HOME`` (user state: ``library/`` and
``jobs/``) override both, read at each call.
"""

from __future__ import annotations

import os
from functools import cache
from importlib import resources
from pathlib import Path

__all__ = ["absolute", "app_dir", "home_dir", "plotly_bundle", "shipped_census_dir", "shipped_data_dir",
           "source_checkout"]


def absolute(path: str | os.PathLike) -> Path:
    """``path`` made absolute and normalised as :func:`os.path.abspath` does (``a/../b`` is ``b``), symlinks
    kept: what a message or record shows of a path the user gave. (:meth:`Path.resolve` would follow
    symlinks; :meth:`Path.absolute` alone keeps ``..``.)"""
    return Path(os.path.normpath(Path(path).absolute()))


@cache
def source_checkout() -> Path | None:
    """The checkout's root when this package runs from a source tree, else None (an installed wheel)."""
    root = Path(__file__).resolve().parents[2]  # selfcause/core/paths.py -> the checkout
    if (root / "pyproject.toml").is_file() and (root / "app.py").is_file() and (root / "pages").is_dir():
        return root
    return None


def _packaged(*parts: str) -> Path:
    # The wheel installs as plain files, which Dash needs anyway (it walks the pages folder).
    return Path(str(resources.files("selfcause").joinpath(*parts)))


def app_dir() -> Path:
    """The folder holding ``app.py``, ``pages/`` and ``assets/``."""
    checkout = source_checkout()
    return checkout if checkout is not None else _packaged("web")


PLOTLY_BUNDLE = "plotly-selfcause-4.1.1.min.js"
"""plotly.js built with only the traces selfcause draws (scatter, bar, box, heatmap; recipe and reasons in
assets/plotly-build/): 1.2 MB, not the full bundle's 4.8 MB, and parsed and run in about a ninth of the
time. The app's figures draw with it and the lesson's handout carries it inside."""


def plotly_bundle() -> Path:
    """The plotly.js file the app's pages and the handout draw with (see :data:`PLOTLY_BUNDLE`)."""
    return app_dir() / "assets" / PLOTLY_BUNDLE


def shipped_data_dir() -> Path:
    """The shipped populations: ``$SELFCAUSE_DATA``, else ``data/populations`` of the checkout or wheel."""
    if os.environ.get("SELFCAUSE_DATA"):
        return Path(os.environ["SELFCAUSE_DATA"])
    checkout = source_checkout()
    return checkout / "data" / "populations" if checkout is not None else _packaged("data", "populations")


def shipped_census_dir() -> Path:
    """The shipped census (``census.csv``, ``genomes.json``, ``exhibits/``): beside the shipped
    populations, ``data/census`` (or ``$SELFCAUSE_DATA/../census``)."""
    return shipped_data_dir().parent / "census"


def shipped_studies_dir() -> Path:
    """The shipped studies (``NAME/study.toml``, ``study.csv``, ``genomes.json``, findings): beside the
    shipped populations, ``data/studies`` (or ``$SELFCAUSE_DATA/../studies``)."""
    return shipped_data_dir().parent / "studies"


def home_dir() -> Path:
    """User state (``library/``, ``jobs/``): ``$SELFCAUSE_HOME``, else ``var/`` in a checkout,
    else the platform's per-user data folder."""
    if os.environ.get("SELFCAUSE_HOME"):
        return Path(os.environ["SELFCAUSE_HOME"])
    checkout = source_checkout()
    if checkout is not None:
        return checkout / "var"
    import platformdirs

    return Path(platformdirs.user_data_dir("selfcause", appauthor=False))
