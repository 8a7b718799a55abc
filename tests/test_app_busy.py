"""Every heavy path of the app goes through its busy slots (pages/_common.heavy_slot), so at most
HEAVY_SLOTS views are computed at once and a request beyond that is told the server is busy.

Each test holds every slot from other threads (the slots are per thread and re-entrant), asks a
page for the heavy thing, and checks that it answers "busy" without computing it; the same
request with free slots computes (the control, so the test is about the slots). The heavy
things: tabulating a new custom ψ (URL parse of Explore, Lesions, Beyond and Model, Model's ψ
box, the Evolve form, the library's and Explore's uploads), the Beyond page's three views, and
the Evolve page's drawing of a job's best genome.
"""

from __future__ import annotations

import itertools
import json
import threading

import pytest
from conftest import served_genome
from dash import no_update
from pages_app import _app, text_of, upload_contents

_app()
from pages import _common, beyond, evolve, explore, lesions, model  # noqa: E402
from pages import library as library_page  # noqa: E402
from selfcause.genomes.types import Population  # noqa: E402
from selfcause.model import psi  # noqa: E402
from selfcause.queue.jobs import JobStore  # noqa: E402
from selfcause.queue.records import JobSpec  # noqa: E402

pytestmark = pytest.mark.usefixtures("store")

BUSY = "server is busy"
_serial = itertools.count(1)


def fresh_psi() -> str:
    """A ψ no earlier test tabulated (its verdict, not a cached one, is the work)."""
    return f"0.5*(1 + tanh(20*(abs(m) - 0.3)))*{1 - next(_serial) * 1e-9!r}"


@pytest.fixture
def tabulated(monkeypatch):
    """The expressions selfcause.model.psi tabulates during the test, in order."""
    calls = []
    real = psi.tabulate

    def counting(text):
        calls.append(text)
        return real(text)

    monkeypatch.setattr(psi, "tabulate", counting)
    return calls


@pytest.fixture(params=[False, True], ids=["free", "busy"])
def busy(request, monkeypatch):
    """True: every heavy slot held by another thread and no waiting, so a request for one is told
    the server is busy at once. False: the slots are free (the control)."""
    if not request.param:
        yield False
        return
    monkeypatch.setattr(_common, "HEAVY_WAITING", 0)
    release, held = threading.Event(), threading.Semaphore(0)

    def hold():
        with _common.heavy_slot():
            held.release()
            release.wait(120)

    threads = [threading.Thread(target=hold) for _ in range(_common.HEAVY_SLOTS)]
    for thread in threads:
        thread.start()
    for _ in threads:
        assert held.acquire(timeout=30)
    yield True
    release.set()
    for thread in threads:
        thread.join()


def _answers(busy: bool, shown: str, tabulated: list, text: str | None = None) -> None:
    """Busy: the page says so and tabulated nothing. Free: it did the work and said nothing of the kind."""
    if busy:
        assert BUSY in shown, shown
        assert tabulated == []
    else:
        assert BUSY not in shown, shown
        if text is not None:
            assert tabulated == [text]


# --- the URL parse of the pages with a psi parameter ------------------------------------------------

@pytest.mark.parametrize("page", [explore, lesions, beyond], ids=["explore", "lesions", "beyond"])
def test_a_url_with_a_new_psi_is_parsed_inside_a_slot(busy, tabulated, page):
    """Busy: the page says so (reload later), rather than dropping the URL's ψ for the default."""
    text = fresh_psi()
    shown = text_of(page.layout(interference="custom", psi=text))
    _answers(busy, shown, tabulated, text)
    assert "could not be shown" not in shown


def test_the_model_page_url_psi_is_plotted_inside_a_slot(busy, tabulated):
    text = fresh_psi()
    _answers(busy, text_of(model.layout(psi=text)), tabulated, text)


def test_the_model_pages_psi_box_is_plotted_inside_a_slot(busy, tabulated):
    text = fresh_psi()
    out = model.update_psi(0.5, 0.0, text)
    _answers(busy, text_of(out["message"]), tabulated, text)
    assert (out["figure"] is no_update) == busy


def test_the_evolve_form_checks_its_psi_inside_a_slot(busy, tabulated, tmp_path):
    text = fresh_psi()
    note, _ = evolve.submit(1, "custom", 0.5, 2, 5, 3, "random", 10, text)
    _answers(busy, text_of(note), tabulated, text)
    queue = JobStore(tmp_path / "home")
    try:
        assert len(queue.list()) == (0 if busy else 1)
    finally:
        queue.close()
    evolve._STORES.clear()


def _custom_population(text: str) -> bytes:
    meta = {"condition": {"interference": "custom", "lam": 0.5, "duration": 10.0, "psi": text}}
    population = Population([served_genome(40 + next(_serial)), served_genome(41)], meta=meta)
    return json.dumps(population.to_json_dict()).encode()


def test_the_library_pages_upload_checks_its_condition_inside_a_slot(busy, tabulated):
    from selfcause.library import default_library

    text = fresh_psi()
    before = len(default_library().solutions())
    out = library_page.upload(upload_contents(_custom_population(text)), "mine.json")
    _answers(busy, text_of(out["message"]), tabulated, text)
    assert len(default_library().solutions()) == before + (0 if busy else 1)


def test_the_explore_pages_upload_checks_its_condition_inside_a_slot(busy, tabulated):
    from selfcause.library import default_library

    text = fresh_psi()
    before = len(default_library().solutions())
    out = explore.upload(upload_contents(_custom_population(text)), "mine.json")
    _answers(busy, text_of(out[-2]), tabulated, text)
    assert len(default_library().solutions()) == before + (0 if busy else 1)


# --- the Beyond page's views --------------------------------------------------------------------------

@pytest.mark.parametrize("view", ["replay", "neurons", "robustness"])
def test_the_beyond_views_are_computed_inside_a_slot(busy, tabulated, view):
    from selfcause.library import clear_run_cache

    clear_run_cache()
    out = beyond.update(view, "squared", "own", 0.5, 2.0, "yoked", ["left", "right"], "+6", 0.5, "mean",
                        ["ancestor", "squared"], "")
    _answers(busy, text_of(out["message"]), tabulated)
    assert (out["table"] is no_update) == busy


# --- the Evolve page's best genome ------------------------------------------------------------------

def test_the_evolve_page_draws_a_jobs_best_genome_inside_a_slot(busy, tmp_path):
    """A running job's best genome is drawn on the 12 clock lights (a simulation as long as the
    job's T). Busy: the queue still refreshes, the drawing waits for a later tick."""
    from selfcause.library import clear_run_cache

    clear_run_cache()
    queue = evolve.store()
    job = queue.submit(JobSpec("squared", 0.5, 3.0 + next(_serial) * 0.01, 5, 3, 10))
    worker = {"host": "test", "pid": 1}
    queue.claim(worker)
    best = {"generation": 2, "fitness": 1.5, "lights": "square", "genome": served_genome(7).to_json_dict()}
    queue.heartbeat(job, worker, [], None, best)
    out = evolve.refresh(0, job)
    assert job in str(out["table"])
    if busy:
        assert BUSY in out["best_caption"]
        assert out["best"] is no_update
        assert out["shown"] is no_update  # so the next tick tries again
    else:
        assert "generation 2, F = 1.500" in out["best_caption"]
        assert len([t for t in out["best"].data if t.mode == "lines"]) == 12
    evolve._STORES.clear()
    queue.close()


# --- a number too large in a URL: a message, not "could not be shown" --------------------------------

BIG = "1" + "0" * 309 + "*m*0 + 0.5"


@pytest.mark.parametrize("page", [explore, lesions, beyond, model],
                         ids=["explore", "lesions", "beyond", "model"])
def test_a_url_psi_with_a_number_too_large_gets_a_message(page):
    shown = text_of(page.layout(interference="custom", psi=BIG))
    assert "could not be shown" not in shown
    assert "psi: number too large: 1000000000" in shown
