"""Headless Chromium at 1280×800, as the browser tests and the browser benchmark drive it.

Chromium and its driver are Debian's (/usr/bin/chromium, /usr/bin/chromedriver) unless
$DASH_TEST_CHROMEPATH and $SE_CHROMEDRIVER say otherwise (without them Selenium would try
to download a driver). dash.testing's Browser, without Percy.
"""

from __future__ import annotations

import contextlib
import os
import tempfile

os.environ.setdefault("SE_CHROMEDRIVER", "/usr/bin/chromedriver")
os.environ.setdefault("DASH_TEST_CHROMEPATH", "/usr/bin/chromium")

WINDOW = (1280, 800)


@contextlib.contextmanager
def headless_chromium(download_path: str | None = None, wait_timeout: float = 15):
    """Yield a dash.testing Browser: headless Chromium with a WINDOW-sized viewport; quit it afterwards."""
    from dash.testing.browser import Browser
    from selenium.webdriver.chrome.options import Options

    options = Options()
    for arg in (f"--window-size={WINDOW[0]},{WINDOW[1]}", "--disable-background-networking",
                "--disable-extensions", "--hide-scrollbars"):
        options.add_argument(arg)
    with contextlib.ExitStack() as stack:
        if download_path is None:
            download_path = stack.enter_context(tempfile.TemporaryDirectory())
        br = stack.enter_context(Browser("chrome", headless=True, options=[options], percy_run=False,
                                         wait_timeout=wait_timeout, download_path=download_path))
        br.driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                                  {"width": WINDOW[0], "height": WINDOW[1], "deviceScaleFactor": 1,
                                   "mobile": False})
        yield br
