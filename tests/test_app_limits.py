"""The real app under load and oversize requests: bounded work in flight, bounded memory, a message."""

from __future__ import annotations

import threading
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor

import pytest
from running_app import callback_output, dash_post, rss_tree, running_app

pytestmark = pytest.mark.slow

SOLUTIONS = ["ancestor", "control", "sigmoid", "squared", "sinusoidal", "control-r1", "sigmoid-r1",
             "squared-r1"]
GB = 1 << 30


def rainclouds_inputs(k: int, t1: float) -> dict:
    """A Rainclouds view of eight solutions; k varies λ so that no two requests share cached runs."""
    return {"rc-solutions.value": SOLUTIONS, "rc-t0.value": 0, "rc-t1.value": t1, "rc-psi.value": False,
            "rc-interference.value": "squared", "rc-lam.value": round(0.3 + 0.01 * k, 2)}


def text_of(reply) -> str:
    return str(reply)


def test_concurrent_heavy_requests_are_bounded_and_the_rest_told_to_try_again(tmp_path, monkeypatch):
    monkeypatch.setenv("SELFCAUSE_HEAVY_SLOTS", "1")
    monkeypatch.setenv("SELFCAUSE_HEAVY_WAITING", "2")
    with running_app(tmp_path / "home", "--no-worker") as (url, app):
        output = callback_output(url, "rc-graph.figure")
        peak, pages, done = [0], [], threading.Event()

        def watch():
            while not done.is_set():
                peak[0] = max(peak[0], rss_tree(app.pid))
                with urllib.request.urlopen(url + "/rainclouds", timeout=60) as page:
                    pages.append(page.status)
                done.wait(0.05)

        watcher = threading.Thread(target=watch)
        watcher.start()
        try:
            with ThreadPoolExecutor(12) as pool:
                replies = list(pool.map(lambda k: dash_post(url, output, rainclouds_inputs(k, 50.0)),
                                        range(12)))
        finally:
            done.set()
            watcher.join()
    assert all(status == 200 for status, _ in replies), replies
    busy = [r for _, r in replies if "server is busy" in text_of(r)]
    drawn = [r for _, r in replies if "rc-graph" in r["response"]]
    assert busy
    assert drawn
    assert len(busy) + len(drawn) == 12
    assert pages
    assert all(status == 200 for status in pages)
    assert peak[0] < 2 * GB, peak


def test_an_oversize_upload_is_refused_with_a_message_before_it_is_read(tmp_path):
    with running_app(tmp_path / "home", "--no-worker") as (url, app):
        output = callback_output(url, "lib-upload-message.children")
        before = rss_tree(app.pid)
        huge = "data:application/json;base64," + "A" * 60_000_000
        status, reply = dash_post(url, output, {"lib-upload.contents": huge},
                                  {"lib-upload.filename": "big.json"})
        assert status == 200, reply
        assert "file too large" in text_of(reply), reply
        assert rss_tree(app.pid) - before < 40_000_000  # never read into memory
        with urllib.request.urlopen(url + "/library", timeout=30) as page:
            assert page.status == 200
        request = urllib.request.Request(url + "/", data=b"x" * 30_000_000, method="POST")
        with pytest.raises(urllib.error.HTTPError) as refused:
            urllib.request.urlopen(request, timeout=60)
        assert refused.value.code == 413
        refused.value.close()
