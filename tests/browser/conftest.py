"""Browser tests: the real app (``python app.py``) in a subprocess, driven by headless Chromium.

Headless is on without any flag. Chromium and its driver are Debian's
(/usr/bin/chromium, /usr/bin/chromedriver); the environment variables below
point Selenium and dash.testing at them (set them yourself to use others).
The app (``server``, ``br``) gets its own shipped-data folder and user store
in a temporary folder, so the tests never touch data/ or var/; the analysis
pages' tests use ``shipped_server`` / ``sbr``, which serves the repository's
data/populations read only (those pages exist to show the shipped solutions).
"""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("SE_CHROMEDRIVER", "/usr/bin/chromedriver")
os.environ.setdefault("DASH_TEST_CHROMEPATH", "/usr/bin/chromium")

ROOT = Path(__file__).resolve().parents[2]
WINDOW = (1280, 800)


def _genome(seed: int):
    from selfcause.genome import Genome
    from selfcause.params import INPUT_NEURONS

    rng = np.random.default_rng(seed)
    weights = rng.uniform(-5, 5, (10, 10))
    weights[list(INPUT_NEURONS)] = 0.0
    return Genome.from_arrays(rng.uniform(0.2, 3, 10), np.clip(-0.5 * weights.sum(1), -5, 5), weights)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def app_dirs(tmp_path_factory):
    """A shipped folder with an 'ancestor' and a 'squared' population, and an empty user store."""
    from selfcause.genome import Population, save_population

    data = tmp_path_factory.mktemp("populations")
    for name, cond, seed in (("ancestor", ("none", 0.0, 10.0), 1), ("squared", ("squared", 0.5, 20.0), 2)):
        meta = {"condition": dict(zip(("interference", "lam", "duration"), cond, strict=True)),
                "seed": seed, "generations": 0, "fitness": [1.0, 2.0]}
        save_population(data / f"{name}.json", Population([_genome(seed), _genome(seed + 10)], meta=meta))
    return {"data": data, "home": tmp_path_factory.mktemp("home")}


@contextlib.contextmanager
def _running_app(data, home):
    """``python app.py`` on a free port with this shipped folder and user store; yields its base URL."""
    port = _free_port()
    env = dict(os.environ, SELFCAUSE_DATA=str(data), SELFCAUSE_HOME=str(home), PYTHONUNBUFFERED="1")
    log = open(home / "server.log", "w")  # noqa: SIM115 - closed below
    proc = subprocess.Popen([sys.executable, str(ROOT / "app.py"), "--port", str(port)], cwd=ROOT, env=env,
                            stdout=log, stderr=subprocess.STDOUT)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        try:
            with urllib.request.urlopen(url + "/", timeout=2) as response:
                if response.status == 200:
                    break
        except OSError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            log.close()
            pytest.fail("the app did not start:\n" + (home / "server.log").read_text()[-3000:])
        time.sleep(0.2)
    try:
        yield url
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        log.close()


@pytest.fixture(scope="session")
def server(app_dirs):
    """The app as a user starts it, on a free port; yields its base URL."""
    with _running_app(app_dirs["data"], app_dirs["home"]) as url:
        yield url


@pytest.fixture(scope="session")
def shipped_server(tmp_path_factory):
    """The app serving the repository's own shipped solutions (data/populations, read only), its own store."""
    with _running_app(ROOT / "data" / "populations", tmp_path_factory.mktemp("shipped-home")) as url:
        yield url


@pytest.fixture(scope="session")
def browser(tmp_path_factory):
    """One headless Chromium for the session (dash.testing's Browser, without Percy)."""
    from dash.testing.browser import Browser
    from selenium.webdriver.chrome.options import Options

    options = Options()
    for arg in (f"--window-size={WINDOW[0]},{WINDOW[1]}", "--disable-background-networking",
                "--disable-extensions", "--hide-scrollbars"):
        options.add_argument(arg)
    with Browser("chrome", headless=True, options=[options], percy_run=False, wait_timeout=15,
                 download_path=str(tmp_path_factory.mktemp("downloads"))) as br:
        br.driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                                  {"width": WINDOW[0], "height": WINDOW[1], "deviceScaleFactor": 1,
                                   "mobile": False})
        yield br


@pytest.fixture
def br(browser, server):
    """The browser, its console log reset, and ``br.base`` the app's URL."""
    browser.driver.get("about:blank")
    browser.reset_log_timestamp()
    browser.base = server
    yield browser


@pytest.fixture
def sbr(browser, shipped_server):
    """The browser, its console log reset, and ``sbr.base`` the URL of the app with the shipped solutions."""
    browser.driver.get("about:blank")
    browser.reset_log_timestamp()
    browser.base = shipped_server
    yield browser


@pytest.fixture
def upload_genome_file(tmp_path):
    """A valid genome file, as a user would upload it."""
    from selfcause.genome import save_genome

    path = tmp_path / "my-robot.json"
    save_genome(path, _genome(99))
    return path
