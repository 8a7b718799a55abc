"""The Evolve page's callbacks, called directly against a real job store (no browser)."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

from pages_app import _app  # noqa: E402  (the one app; conftest's `store` sets up the data folders)

_app()
from pages import evolve  # noqa: E402
from selfcause.queue.jobs import JobStore  # noqa: E402

FORM = dict(interference="squared", lam=0.5, duration=2, generations=5, seed=3, start="random", size=10)


@pytest.fixture(autouse=True)
def home(tmp_path, monkeypatch, store):  # `store` (conftest) makes the data folders
    monkeypatch.setenv("SELFCAUSE_HOME", str(tmp_path / "home"))
    evolve._STORES.clear()
    yield tmp_path / "home"
    for queue in evolve._STORES.values():
        queue.close()
    evolve._STORES.clear()


def _text(component) -> str:
    if component is None:
        return ""
    if isinstance(component, str):
        return component
    children = getattr(component, "children", None)
    if isinstance(children, (list, tuple)):
        return " ".join(_text(c) for c in children)
    return _text(children)


def test_submitting_the_form_queues_the_run(home):
    note, selected = evolve.submit(1, *FORM.values())
    assert "Queued job-0001" in _text(note)
    assert selected == "job-0001"
    queue = JobStore(home)
    record = queue.get("job-0001")
    queue.close()
    assert record["state"] == "queued"
    assert record["spec"]["population_size"] == 10


def test_the_optimizer_dropdown_is_kept_in_the_job_record_and_shown(home):
    evolve.submit(1, *dict(FORM, psi="", optimizer="cmaes").values())
    evolve.submit(1, *FORM.values())
    queue = JobStore(home)
    cmaes, ga = queue.get("job-0001")["spec"], queue.get("job-0002")["spec"]
    queue.close()
    assert cmaes["optimizer"] == "cmaes"
    assert "optimizer" not in ga  # GA job records as they were
    assert "CMA-ES" in evolve.refresh(0, "job-0001")["details"]
    assert "CMA-ES" not in evolve.refresh(0, "job-0002")["details"]
    note, _ = evolve.submit(1, *dict(FORM, psi="", optimizer="nelder-mead").values())
    assert "Not queued: optimizer: unknown optimizer 'nelder-mead'" in _text(note)


def test_starting_from_a_shipped_population_uses_its_file_and_size(home):
    form = dict(FORM, start="ancestor", size=50)
    evolve.submit(1, *form.values())
    queue = JobStore(home)
    spec = queue.get("job-0001")["spec"]
    queue.close()
    assert spec["population_size"] == 2
    assert spec["start_name"] == "ancestor"


@pytest.mark.parametrize(("changes", "words"), [
    ({"interference": "cubic"}, "interference"), ({"lam": 1.5}, "lam"), ({"lam": None}, "lam"),
    ({"generations": 0}, "generations"), ({"generations": 2.5}, "generations"),
    ({"size": 7}, "population size"), ({"duration": 0}, "duration"), ({"start": "nowhere"}, "nowhere"),
])
def test_bad_submissions_get_a_message_and_nothing_is_queued(home, changes, words):
    note, selected = evolve.submit(1, *dict(FORM, **changes).values())
    assert "Not queued" in _text(note)
    assert words in _text(note)
    assert selected is evolve.no_update
    queue = JobStore(home)
    assert queue.list() == []
    queue.close()


def test_refresh_shows_the_queue_and_the_selected_jobs_curve(home):
    evolve.submit(1, *FORM.values())
    evolve.submit(1, *dict(FORM, seed=4).values())
    out = evolve.refresh(0, "job-0001")
    table, figure, title, details = out["table"], out["curve"], out["title"], out["details"]
    cancel_disabled, style = out["cancel_disabled"], out["explore_style"]
    error, query = out["message"], out["query"]
    assert "job-0001" in str(table)
    assert "job-0002" in str(table)
    assert title == "Fitness of job-0001"
    assert "queued" in details
    assert query == "?job=job-0001"
    assert cancel_disabled is False
    assert style == {"display": "none"}
    assert error is None
    assert list(figure.data) == []  # no generation yet: the chart says what will appear, no axes
    assert "appear here when a run starts" in figure.layout.annotations[0].text
    assert figure.layout.xaxis.visible is False
    assert out["continue_hidden"] is True
    assert "appear here while a run goes" in \
        out["best"].layout.annotations[0].text


def test_cancel_button_cancels_the_shown_job(home):
    evolve.submit(1, *FORM.values())
    note = evolve.cancel(1, "job-0001", "?job=job-0001")
    assert "cancelled" in _text(note)
    cancel_disabled = evolve.refresh(0, "job-0001")["cancel_disabled"]
    assert cancel_disabled is True


def test_a_done_job_links_to_explore_in_its_own_condition():
    record = {"spec": {"interference": "sigmoid", "lam": 0.5, "duration": 10},
              "result": {"solution_id": "evolved-1234"}}
    expected = "/explore?solution=evolved-1234&interference=sigmoid&lam=0.5&duration=50"
    assert evolve.explore_href(record) == expected
    assert evolve.explore_href({"spec": {}, "result": None}) is None


def test_a_long_runs_curve_is_sent_thinned_and_not_at_all_when_nothing_changed(home):
    from selfcause.queue.curve import CURVE_POINTS

    evolve.submit(1, *dict(FORM, generations=200_000).values())
    queue = JobStore(home)
    rows = [{"generation": g, "best": 1.0 + 1 / g, "median": 2.0, "mean": 2.0, "diversity": 0.1}
            for g in range(1, 200_001)]
    queue.set_progress("job-0001", rows)
    queue.close()
    outputs = evolve.refresh(0, "job-0001", None)
    figure, shown = outputs["curve"], outputs["shown"]
    best = figure.data[0]
    assert 100 < len(best.x) <= CURVE_POINTS + 1
    assert best.x[-1] == 200_000
    again = evolve.refresh(1, "job-0001", shown)
    # nothing changed: nothing sent
    assert again["table"] is evolve.no_update
    assert again["curve"] is evolve.no_update
    assert evolve.refresh(2, "job-0001", None)["curve"] is not evolve.no_update  # a new page draws it


def test_an_unknown_job_in_the_url_gets_a_message_not_another_job(home):
    evolve.submit(1, *FORM.values())
    outputs = evolve.refresh(0, "job-0404", None)
    assert "No job 'job-0404'" in _text(outputs["message"])
    assert outputs["title"] == "Fitness"
    assert outputs["query"] == "?job=job-0404"


def _library():
    from selfcause.library import default_library

    return default_library()


def test_the_start_picker_lists_every_library_population(home):
    from conftest import random_genome

    from selfcause.genomes.types import Population

    library = _library()
    uploaded = library.add_population(Population([random_genome(i) for i in range(4)], meta={"name": "mine"}),
                                      "uploaded", "test")
    evolved = library.add_population(Population([random_genome(i + 9) for i in range(6)]), "evolved", "job",
                                     name="job-0009 best")
    single = library.add_solution(random_genome(30), "uploaded", "one genome")
    values = {o["value"]: o["label"] for o in evolve.start_options()}
    assert values["ancestor"] == "ancestor (shipped, 2 genomes)"
    assert values[uploaded] == "mine (uploaded, 4 genomes)"
    assert values[evolved].startswith("job-0009 best (evolved")
    assert single not in values  # one genome is no population to start a GA from
    note, _ = evolve.submit(1, *dict(FORM, start=uploaded).values())
    assert "Queued job-0001" in _text(note)
    queue = JobStore(home)
    spec = queue.get("job-0001")["spec"]
    queue.close()
    assert spec["population_size"] == 4
    assert spec["start_name"] == f"mine ({uploaded})"
    note, _ = evolve.submit(1, *dict(FORM, start=single).values())
    assert "Not queued" in _text(note)
    assert "even number" in _text(note)


def test_best_f_names_its_lights_and_t_and_the_curve_too(home):
    queue = JobStore(home)
    evolve.submit(1, *FORM.values())
    rows = [{"generation": g, "best": 3.0 - g / 10, "median": 4.0, "mean": 4.0, "diversity": 0.2}
            for g in range(1, 4)]
    queue.set_progress("job-0001", rows)
    record = queue.get("job-0001")
    record.update(best=2.7, generation=3)
    queue._put(record)
    queue.close()
    out = evolve.refresh(0, "job-0001", None)
    table = str(out["table"])
    assert "best F on its generation's 4 lights" in table
    assert "2.700 at T = 2" in table
    assert out["curve"].layout.yaxis.title.text.startswith("F on that generation's 4 lights, T = 2")


def test_the_running_best_genome_is_drawn_on_the_clock_lights(home):
    from conftest import random_genome

    genome = random_genome(5, name=None, centred=True)
    record = {"spec": dict(FORM, generations=50, psi=""), "state": "running", "generation": 7, "result": None}
    posted = {"generation": 7, "fitness": 1.234, "lights": "square", "genome": genome.to_json_dict()}
    figure, caption = evolve.best_view(record, posted)
    assert "generation 7, F = 1.234 on that generation's 4 lights" in caption
    assert "12 clock lights at squared, λ = 0.5, T = 2" in caption
    lines = [t for t in figure.data if t.mode == "lines"]
    assert len(lines) == 12
    empty, none = evolve.best_view(dict(record, state="queued"), None)
    assert none is None
    assert "appear here while a run goes" in empty.layout.annotations[0].text


def test_a_done_job_can_be_continued_from_the_page(home):
    evolve.submit(1, *FORM.values())
    queue = JobStore(home)
    record = queue.get("job-0001")
    record.update(state="done", generation=5, result={"solution_id": "evolved-x", "clock_fitness": 2.0})
    queue._put(record)
    queue.close()
    shown = evolve.refresh(0, "job-0001", None)
    assert shown["continue_hidden"] is False
    assert "evolved-x is no longer in the library" in shown["best_caption"]  # deleted: said, not an error
    note = evolve.extend(1, "job-0001", "?job=job-0001", 20)
    assert "job-0001 continues to 25 generations" in _text(note)
    queue = JobStore(home)
    again = queue.get("job-0001")
    queue.close()
    assert again["state"] == "queued"
    assert again["spec"]["generations"] == 25
    assert "only a finished" in _text(evolve.extend(1, "job-0001", None, 20))
    assert "Not continued: more generations" in _text(evolve.extend(1, "job-0001", None, None))


def test_a_failed_job_can_be_retried_from_the_page(home):
    evolve.submit(1, *FORM.values())
    assert evolve.refresh(0, "job-0001", None)["retry_hidden"] is True  # queued: nothing to retry
    assert "Not retried: job-0001: only a failed or cancelled job" in _text(evolve.retry(1, "job-0001", None))
    queue = JobStore(home)
    record = queue.get("job-0001")
    record.update(state="failed", error="job-0001/ga/checkpoint.json: cannot write: No space left on device")
    queue._put(record)
    queue.close()
    shown = evolve.refresh(0, "job-0001", None)
    assert shown["retry_hidden"] is False
    assert "No space left on device" in _text(shown["message"])
    note = evolve.retry(1, None, "?job=job-0001")
    assert "job-0001 is queued again" in _text(note)
    queue = JobStore(home)
    again = queue.get("job-0001")
    queue.close()
    assert again["state"] == "queued"
    assert again["error"] is None


def test_a_result_deleted_from_the_library_is_said_not_linked(home):
    from conftest import served_genome

    from selfcause.library import default_library

    kept = default_library().add_solution(served_genome(2), "evolved", "job-0001",
                                          condition={"interference": "squared", "lam": 0.5})
    evolve.submit(1, *FORM.values())
    queue = JobStore(home)
    record = queue.get("job-0001")
    record.update(state="done", generation=5, result={"solution_id": kept, "clock_fitness": 2.0})
    queue._put(record)
    queue.close()
    shown = evolve.refresh(0, "job-0001", None)
    assert shown["explore_href"].startswith(f"/explore?solution={kept}")
    assert shown["explore_style"] == {}
    assert "explore ›" in str(shown["table"])
    default_library().remove(kept)
    gone = evolve.refresh(1, "job-0001", shown["shown"])  # the deletion alone changes what is shown
    assert gone["explore_style"] == {"display": "none"}
    assert f"Its result, {kept}, was deleted from the library." in _text(gone["message"])
    assert "result deleted" in _text(gone["table"])
    assert "explore ›" not in _text(gone["table"])


def test_an_empty_queue_offers_no_cancel_button(home):
    out = evolve.refresh(0, None, None)
    assert out["cancel_hidden"] is True
    evolve.submit(1, *FORM.values())
    assert evolve.refresh(1, "job-0001", None)["cancel_hidden"] is False


@pytest.mark.parametrize(("changes", "lines"), [
    ({"generations": 0}, ["generations: must be a whole number from 1 to 1,000,000, got 0"]),
    ({"generations": None}, ["generations: enter a whole number from 1 to 1,000,000"]),
    ({"duration": -3}, ["duration: must be > 0 and <= 10000, got -3"]),
    ({"duration": None}, ["duration: enter a number > 0 and <= 10000"]),
    ({"lam": 1.5}, ["lam: must be >= 0 and <= 1, got 1.5"]),
    ({"seed": -1}, ["seed: must be a whole number >= 0, got -1"]),
    ({"size": 7}, ["population size: must be even (members are paired), got 7"]),
    ({"lam": None, "duration": -3, "generations": 2.5, "seed": None, "size": 0},
     ["lam: enter a number between 0 and 1", "duration: must be > 0 and <= 10000, got -3",
      "generations: must be a whole number from 1 to 1,000,000, got 2.5",
      "seed: enter a whole number >= 0", "population size: must be a whole number from 2 to 1,000, got 0"]),
], ids=["generations-0", "generations-empty", "T-negative", "T-empty", "lambda", "seed", "size-odd",
        "five-at-once"])
def test_each_bad_field_gets_its_own_message_with_its_range(home, changes, lines):
    """Each bad field is named with the range it takes, on a line of its own; nothing is queued."""
    note, selected = evolve.submit(1, *dict(FORM, **changes).values())
    assert [_text(line) for line in note.children] == [f"Not queued: {line}" for line in lines]
    assert selected is evolve.no_update
    queue = JobStore(home)
    assert queue.list() == []
    queue.close()


@pytest.mark.parametrize("state", ["done", "failed", "cancelled"])
def test_a_finished_job_offers_no_cancel(home, state):
    evolve.submit(1, *FORM.values())
    queue = JobStore(home)
    record = queue.get("job-0001")
    record.update(state=state, generation=5)
    queue._put(record)
    queue.close()
    shown = evolve.refresh(0, "job-0001", None)
    assert shown["cancel_hidden"] is True
    assert shown["cancel_disabled"] is True
