"""The app computes each page's first view before it serves (app.warm_pages): a first visit to
Explore, Rainclouds, Lesions, Probes or Beyond finds its runs in the run cache instead of simulating
them."""

from __future__ import annotations

from pages_app import _app


def test_warm_pages_leaves_every_first_views_runs_in_the_run_cache():
    _app()
    import app as shell
    from pages import beyond, explore, lesions, paper, probes, rainclouds
    from pages._common import default_values, find_component
    from selfcause.library import run_cache

    run_cache.clear_run_cache()
    shell.warm_pages()  # what create_app(warm_up=True) does before it serves
    warmed = len(run_cache._RUNS)
    # Explore's run, Rainclouds' five solutions, Lesions' intact and lesioned, Beyond's seven replays,
    # Probes' conditions A and B
    assert warmed >= 1 + 5 + 2 + 7 + 2
    first_visits = {
        "rainclouds": rainclouds.update(*default_values(rainclouds.layout(), rainclouds.CONTROLS)),
        "lesions": lesions.update(*default_values(lesions.layout(), (*lesions.CONTROLS, lesions.ID.psi,
                                                                     lesions.ID.light))),
        "explore": explore.view_outputs(*default_values(explore.layout(), (
            *explore.CONTROLS, explore.ID.time, explore.ID.psi, *explore.EXTRA_CONTROLS)), None),
        "beyond": beyond.update(*default_values(beyond.layout(), (*beyond.CONTROLS, beyond.ID.psi,
                                                                  beyond.ID.constant))),
        "probes": probes.update(*default_values(probes.layout(), probes.CONTROLS)),
    }
    paper_page = paper.layout()  # its first card's graph is in the layout
    assert find_component(paper_page, {"type": paper.ID.graph, "index": "1-arena"}) is not None
    assert len(run_cache._RUNS) == warmed  # nothing simulated anew
    for page, out in first_visits.items():
        assert out["message"] is None, (page, out["message"])
        assert out.get("figure", out.get("arena", out.get("intact"))) is not None, page


def test_default_values_reads_a_layouts_values_by_id():
    from dash import dcc, html

    from pages._common import default_values

    tree = html.Div([dcc.Input(id="a", value=3), html.Div([dcc.Dropdown(id="b", value=["x"])])])
    assert default_values(tree, ("b", "a", "missing")) == [["x"], 3, None]


def test_a_page_whose_warm_up_fails_is_named_in_the_log_and_the_app_still_starts(monkeypatch, caplog):
    _app()
    import app as shell
    from pages import rainclouds

    def broken():
        raise OSError("the shipped folder is gone")

    monkeypatch.setattr(rainclouds, "warm_up", broken)
    with caplog.at_level("WARNING", logger="selfcause"):
        shell.warm_pages()
    assert "warming /rainclouds failed (the shipped folder is gone)" in caplog.text


def test_no_pages_warm_up_is_decorated():
    """A warm_up written under a callback's decorator takes that callback's place (Lesions once lost
    its 'picking a solution sets T' that way)."""
    import ast
    from pathlib import Path

    found = 0
    for path in sorted(Path("pages").glob("*.py")):
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef) and node.name == "warm_up":
                found += 1
                assert node.decorator_list == [], path
    assert found == 7  # Explore, Rainclouds, Lesions, Probes, Paper figures, Strategies, Beyond
