"""The Strategies story (the paper's claims against the main census) is computed once per version of
the census file: a load reads it from memory, and a census written anew is read anew."""

from __future__ import annotations

import shutil

import pandas as pd
from pages_app import _app, text_of

from selfcause.core.paths import shipped_census_dir


def _views():
    _app()
    from pages import _strategies_views

    return _strategies_views


def test_the_story_is_computed_once_per_version_of_the_census_file(tmp_path):
    views = _views()
    census = tmp_path / "census.csv"
    shutil.copy(shipped_census_dir() / "census.csv", census)
    tables = {"shipped": census}
    first = text_of(html_div(views.story(tables)))
    hits = views._claims_of.cache_info().hits
    assert text_of(html_div(views.story(tables))) == first
    assert views._claims_of.cache_info().hits == hits + 1  # the second load computed nothing
    frame = pd.read_csv(census)
    frame[frame["condition"] != "squared"].to_csv(census, index=False)  # the census written anew
    again = text_of(html_div(views.story(tables)))
    assert again != first
    assert "of 0" in again  # the squared claim now has no runs to count


def html_div(children):
    from dash import html

    return html.Div(children)


def test_the_app_warms_the_story_before_the_first_visit():
    import app as shell
    from selfcause.library import default_library
    from selfcause.library.exhibits import census_tables

    views = _views()
    views._claims_of.cache_clear()
    views._verdicts_of.cache_clear()
    shell.warm_pages()  # what create_app(warm_up=True) does before it serves
    hits = views._claims_of.cache_info().hits, views._verdicts_of.cache_info().hits
    views.story(census_tables(default_library().home))  # the first visit's layout
    assert views._claims_of.cache_info().hits == hits[0] + 1
    assert views._verdicts_of.cache_info().hits == hits[1] + 1
