"""The lesson's steps (no browser): every number in their words recomputed here from the shipped files."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from selfcause.lesson.handout import lesson_html
from selfcause.lesson.steps import build_step, step_count
from selfcause.model.sim import Condition, Replay, simulate

ROOT = Path(__file__).resolve().parent.parent
POP = ROOT / "data" / "populations"


def reached(name, condition) -> int:
    from selfcause.genomes.files import load_genome

    run = simulate(load_genome(POP / f"{name}.json"), "clock", condition)
    return int(np.sum(run.final_distance < 0.5))


def words(number) -> str:
    s = build_step(number)
    return " ".join((s.title, *s.text, s.question, *s.answer))


def test_the_lesson_has_its_steps_each_with_a_figure_a_guess_and_a_full_page():
    assert step_count() >= 8
    keys = [build_step(n).key for n in range(1, step_count() + 1)]
    assert keys[:7] == ["robot", "ancestor", "dilemma", "paper", "census", "lesion", "replays"]
    assert keys[-1] == "next"
    for n in range(1, step_count() + 1):
        s = build_step(n)
        assert s.figure.data, n
        assert s.question.endswith("?")
        assert s.answer
        assert s.href.startswith("/")
    with pytest.raises(ValueError, match=r"step: expected 1\.\."):
        build_step(step_count() + 1)


def test_the_ancestor_and_lesion_steps_say_what_the_runs_do():
    by_ten = reached("ancestor", Condition("none", 0.0, 10.0))
    assert f"It reaches {by_ten} of 12 lights by t = 10" in words(2)
    squared = Condition("squared", 0.5, 20.0)
    intact = reached("squared", squared)
    no_left = reached("squared", squared.with_(lesions=frozenset({"interference-left"})))
    assert f"Worse: {no_left} of 12 instead of {intact}" in words(6)
    assert no_left < intact
    dilemma = reached("ancestor", Condition("squared", 0.5, 20.0))
    assert f"it reaches {dilemma} of 12 lights by t = 20" in words(3)


def test_the_replay_step_counts_the_mean_replay():
    squared = Condition("squared", 0.5, 20.0)
    both = (Replay("left", "mean"), Replay("right", "mean"))
    mean = reached("squared", squared.with_(replays=both))
    sigmoid = reached("sigmoid", Condition("sigmoid", 0.5, 10.0, replays=both))
    assert f"It still reaches {mean} of 12" in words(7)
    assert f"The sigmoid solution does not: {sigmoid} of 12 with the mean" in words(7)


def test_the_census_step_counts_k_of_n_from_the_shipped_table():
    table = pd.read_csv(ROOT / "data" / "census" / "census.csv", keep_default_na=False, dtype={"labels": str})
    main = table[(table["ancestor"] == "ancestor") & np.isclose(table["mutation"], 0.04)]
    sigmoid = main[main["condition"] == "sigmoid"]
    avoid = sum(bool({"avoids-left", "avoids-right"} & set(t.split(";"))) for t in sigmoid["labels"])
    assert f"Sigmoid avoidance: {avoid} of {len(sigmoid)}" in words(5)
    squared = main[main["condition"] == "squared"]
    needs = sum(bool({"needs-interference-left", "needs-interference-right"} & set(t.split(";")))
                for t in squared["labels"])
    assert f"Squared needs its interference in {needs} of {len(squared)}" in words(5)


def test_the_handout_is_one_file_that_needs_no_network():
    text = lesson_html()
    assert text.count("<section") == step_count()
    assert text.count('type="application/json"') == step_count()
    assert "Plotly.newPlot" in text
    outside_plotly = re.sub(r"<script>.*?</script>", "", text, count=1, flags=re.S)
    assert not re.search(r"""(src|href)=["']https?://""", outside_plotly)  # nothing to fetch
    assert len(text.encode()) < 8_000_000


def test_the_five_panel_step_gets_the_room_it_needs_on_the_page_and_in_the_handout():
    """In the lesson's usual 470 px the study's five panels crowded into each other's labels."""
    from pages_app import _app

    _app()
    from pages import lesson
    from pages._common import find_component

    tall = {n: build_step(n).height for n in range(1, step_count() + 1) if build_step(n).height}
    assert list(tall.values()) == [900]
    number = next(iter(tall))
    assert build_step(number).key == "why"
    assert build_step(number).figure.layout.height is None  # it fills that box, in the app and the handout
    graph = find_component(lesson.layout(step=str(number)), "ls-graph")
    assert graph.style == {"--figure-height": "900px"}
    assert find_component(lesson.layout(step="1"), "ls-graph").style is None
    assert f'<div class="figure" id="plot-{number}" style="height: 900px"></div>' in lesson_html()
