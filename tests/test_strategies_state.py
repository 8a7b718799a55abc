"""The Strategies page's state (Dash-free): from the URL, from the controls, back to the URL."""

from __future__ import annotations

from pathlib import Path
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
    assert state == StrategiesState("my-sweep", ("sigmoid", "squared"), "avoids-left", "left", group="all")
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
    def rows(*values):
        return list(selected(frame, from_values(*values, TABLES, group="all")).index)

    assert rows("shipped", ["sigmoid"], ANY, "larger") == [0, 2]
    assert rows("shipped", [], "avoids-left", "larger") == [0, 1]
    assert rows("shipped", "squared", "avoids-left", "left") == [1]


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


# --- the study selector, the plain-number filters and the README's tables --------------------------

SHIPPED = {"shipped": "data/census/census.csv"}


def _shipped():
    from selfcause.census import read_census

    return read_census("data/census/census.csv")


def test_filters_take_plain_numbers_and_go_to_the_url():
    state, problems = from_query({"view": "census", "seed": "17", "mutation": "0.04", "lam": "=0.5",
                                  "reached": "10"}, SHIPPED)
    assert problems == []
    assert (state.seed, state.mutation, state.lam, state.reached) == (17, 0.04, 0.5, 10)
    query = parse_qs(urlsplit(state.to_query()).query)
    assert query["seed"] == ["17"]
    assert query["mutation"] == ["0.04"]
    shown = selected(_shipped(), state)
    assert len(shown) >= 1
    assert set(shown["seed"]) == {17}
    assert (shown["reached"] >= 10).all()


@pytest.mark.parametrize(("key", "value", "says"), [
    ("seed", "1.5", "whole number"), ("mutation", "x", "number"), ("reached", "13", "0..12"),
    ("view", "sideways", "view"), ("group", "everything", "group")])
def test_a_bad_filter_in_the_url_is_refused_with_a_message(key, value, says):
    state, problems = from_query({key: value}, SHIPPED)
    assert len(problems) == 1
    assert says in problems[0]
    assert state == StrategiesState("shipped")


def test_the_study_selector_counts_are_the_readmes_tables():
    """The main group's k/N per condition and label are the README's main-census table."""
    import re

    from pages._strategies_state import group_rows
    from selfcause.census import LABELS

    readme = Path("README.md").read_text(encoding="utf-8")
    block = readme.split("<!-- census findings: start -->")[1].split("The paper's claims")[0]
    main = group_rows(_shipped(), "main")
    names = r"\| (ancestor|control|sigmoid|squared|sinusoidal) \|"
    rows = [line for line in block.splitlines() if re.match(names, line)]
    assert len(rows) == 5
    for line in rows:
        cells = [c.strip() for c in line.strip("|").split("|")]
        part = main[main["condition"] == cells[0]]
        assert int(cells[1]) == len(part)
        for label, count in zip(LABELS, cells[2:], strict=True):
            assert int(count) == sum(label in str(t).split(";") for t in part["labels"]), (cells[0], label)
    mutation = group_rows(_shipped(), "mutation")
    assert sorted(set(mutation["mutation"])) == [0.01, 0.02, 0.04]
    assert set(mutation["condition"]) == {"sigmoid"}
    ancestors = group_rows(_shipped(), "ancestors")
    assert len(set(ancestors["ancestor"])) == 4


def test_the_ancestors_table_gives_each_ancestors_profile_and_its_descendants():
    from pages._strategies_state import ancestor_profiles, group_rows

    found = {r["ancestor"]: r for r in ancestor_profiles(group_rows(_shipped(), "ancestors"))}
    assert set(found) == {"ancestor", "none-lam0-T10-seed3", "none-lam0-T10-seed4", "none-lam0-T10-seed5"}
    assert found["ancestor"]["crossings_left"] < 0.1  # the shipped ancestor's left motor hardly crosses 0.5
    assert all(found[a]["crossings_left"] > 1 for a in found if a != "ancestor")
    assert found["ancestor"]["sigmoid_runs"] == 20
