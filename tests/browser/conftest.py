"""Browser tests: the real app (``python app.py``) in a subprocess, driven by headless Chromium.

Headless is on without any flag. Chromium and its driver are Debian's
(/usr/bin/chromium, /usr/bin/chromedriver); benchmarks/chromium.py points
Selenium and dash.testing at them (set $SE_CHROMEDRIVER and
$DASH_TEST_CHROMEPATH yourself to use others). The app is started the one
way of benchmarks/running_app.py.
The app (``server``, ``br``) gets its own shipped-data folder and user store
in a temporary folder, so the tests never touch data/ or var/; the analysis
pages' tests use ``shipped_server`` / ``sbr``, which serves the repository's
data/populations read only (those pages exist to show the shipped solutions).
"""

from __future__ import annotations

import pytest
from chromium import headless_chromium
from conftest import random_genome
from running_app import ROOT, running_app


@pytest.fixture(scope="session")
def app_dirs(tmp_path_factory):
    """A shipped folder with an 'ancestor' and a 'squared' population, and an empty user store."""
    from selfcause.genomes.files import save_population
    from selfcause.genomes.types import Population

    data = tmp_path_factory.mktemp("populations")
    for name, cond, seed in (("ancestor", ("none", 0.0, 10.0), 1), ("squared", ("squared", 0.5, 20.0), 2)):
        meta = {"condition": dict(zip(("interference", "lam", "duration"), cond, strict=True)),
                "seed": seed, "generations": 0, "fitness": [1.0, 2.0]}
        members = [random_genome(s, name=None, centred=True) for s in (seed, seed + 10)]
        save_population(data / f"{name}.json", Population(members, meta=meta))
    return {"data": data, "home": tmp_path_factory.mktemp("home")}


@pytest.fixture(scope="session")
def server(app_dirs):
    """The app as a user starts it, on a free port; yields its base URL."""
    with running_app(app_dirs["home"], data=app_dirs["data"]) as (url, _app):
        yield url


@pytest.fixture(scope="session")
def shipped_server(tmp_path_factory):
    """The app serving the repository's own shipped solutions (data/populations, read only), its own store."""
    home = tmp_path_factory.mktemp("shipped-home")
    with running_app(home, data=ROOT / "data" / "populations") as (url, _app):
        yield url


@pytest.fixture(scope="session")
def browser(tmp_path_factory):
    """One headless Chromium for the session (dash.testing's Browser, without Percy)."""
    with headless_chromium(download_path=str(tmp_path_factory.mktemp("downloads"))) as br:
        yield br


def _fresh(browser, base: str):
    """The browser on a blank page, its console log reset, ``browser.base`` the app's URL."""
    browser.driver.get("about:blank")
    browser.reset_log_timestamp()
    browser.base = base
    return browser


@pytest.fixture
def br(browser, server):
    """The browser, its console log reset, and ``br.base`` the app's URL."""
    return _fresh(browser, server)


@pytest.fixture
def sbr(browser, shipped_server):
    """The browser, its console log reset, and ``sbr.base`` the URL of the app with the shipped solutions."""
    return _fresh(browser, shipped_server)


@pytest.fixture
def upload_genome_file(tmp_path):
    """A valid genome file, as a user would upload it."""
    from selfcause.genomes.files import save_genome

    path = tmp_path / "my-robot.json"
    save_genome(path, random_genome(99, name=None, centred=True))
    return path
