"""The Beyond page's state: URL in, checked, back to the same URL; runs through the library cache."""

from __future__ import annotations

import pytest

from pages import _beyond_state as st
from selfcause.library import Library


@pytest.fixture
def library(tmp_path):
    return Library("data/populations", tmp_path / "home")


def test_a_url_round_trips(library):
    query = {"view": "replay", "solution": "sigmoid", "mode": "delayed", "sides": "left", "delay": "0.25",
             "duration": "30", "interference": "squared", "lam": "0.3"}
    state, problems = st.beyond_from_query(query, library)
    assert problems == []
    again, _ = st.beyond_from_query(dict(p.split("=") for p in state.to_query()[1:].split("&")), library)
    assert again == state and state.replays()[0].text() == "left,delayed:0.25"


@pytest.mark.parametrize("key, value", [("view", "x"), ("mode", "echo"), ("sides", "up"), ("yoked", "+12"),
                                        ("yoked", "13"), ("delay", "0"), ("duration", "500"), ("clamp", "1"),
                                        ("lam", "2"), ("solution", "nobody")])
def test_bad_url_values_fall_back_with_one_message_each(library, key, value):
    state, problems = st.beyond_from_query({key: value}, library)
    assert len(problems) == 1 and key in problems[0]
    assert getattr(state, key) == getattr(st.BeyondState(solution=state.solution), key)


def test_build_replay_reproduces_intact_with_own_and_counts_every_replay(library):
    view = st.build_replay("squared", "own", ["left", "right"], "+6", 0.5, 20, "own", 0.5, library=library)
    assert view.replayed.final.tolist() == view.intact.final.tolist()
    assert [r["replay"] for r in view.rows] == ["intact", "own", "yoked +6", "delayed 0.1", "delayed 0.5",
                                               "delayed 1", "Replayed: own, both sides"]
    with pytest.raises(ValueError, match="sides"):
        st.build_replay("squared", "own", [], "+6", 0.5, 20, "own", 0.5, library=library)


def test_build_neurons_has_a_row_per_neuron(library):
    view = st.build_neurons("squared", 20, "own", 0.5, "0", library=library)
    assert [r["neuron"] for r in view.rows] == ["intact", *range(10)]
