"""The Strategies page's state (Dash-free): from the URL, from the controls, back to the URL."""

from __future__ import annotations

from urllib.parse import parse_qs, urlsplit

import pandas as pd
import pytest

from pages._strategies_state import ANY, StrategiesState, explore_href, from_query, from_values, selected

TABLES = {"shipped": "data/census/census.csv", "my-sweep": "var/sweeps/my-sweep/census.csv"}


def test_the_default_state_writes_an_empty_query_but_the_census():
    state, problems = from_query({}, TABLES)
    assert problems == []
    assert state == StrategiesState("shipped")
    assert state.to_query() == "?census=shipped"


def test_a_url_round_trips():
    state, problems = from_query(
        {"census": "my-sweep", "conditions": "sigmoid,squared", "label": "avoids-left", "side": "left"},
        TABLES,
    )
    assert problems == []
    assert state == StrategiesState("my-sweep", ("sigmoid", "squared"), "avoids-left", "left")
    again, _ = from_query(dict(p.split("=") for p in state.to_query()[1:].split("&")), TABLES)
    assert again == state


@pytest.mark.parametrize(
    ("key", "value", "says"),
    [
        ("census", "nope", "no census called"),
        ("label", "avoids-everything", "label"),
        ("side", "up", "side"),
    ],
)
def test_bad_url_values_keep_the_default_with_a_message(key, value, says):
    state, problems = from_query({key: value}, TABLES)
    assert state == StrategiesState("shipped")
    assert len(problems) == 1
    assert says in problems[0]
    assert f"URL {key}=" in problems[0]


def test_selection_filters_conditions_and_labels_keeping_row_numbers():
    frame = pd.DataFrame(
        {
            "condition": ["sigmoid", "squared", "sigmoid"],
            "labels": ["avoids-left", "needs-interference-left;avoids-left", ""],
        }
    )
    assert list(selected(frame, from_values("shipped", ["sigmoid"], ANY, "larger", TABLES)).index) == [0, 2]
    assert list(selected(frame, from_values("shipped", [], "avoids-left", "larger", TABLES)).index) == [0, 1]
    assert list(selected(frame, from_values("shipped", "squared", "avoids-left", "left", TABLES)).index) == [
        1
    ]


def test_explore_links_open_the_run_in_its_own_condition():
    frame = pd.DataFrame({"interference": ["none", "squared"], "lam": [0.5, 0.5], "duration": [10.0, 20.0]})
    href = explore_href(StrategiesState("my-sweep"), frame, 1)
    assert href == "/explore?solution=census.my-sweep.1&interference=squared&lam=0.5&duration=20"


def test_a_custom_psi_run_opens_on_explore_with_its_expression():
    psi = "0.5*(1 + tanh(20*(abs(m) - 0.3)))"
    frame = pd.DataFrame({"interference": ["squared", "custom"], "lam": [0.5, 0.5], "duration": [20.0, 10.0],
                          "psi": ["", psi]})
    assert "psi=" not in explore_href(StrategiesState("s"), frame, 0)
    href = explore_href(StrategiesState("s"), frame, 1)
    query = parse_qs(urlsplit(href).query)
    assert query["interference"] == ["custom"]
    assert query["psi"] == [psi]
