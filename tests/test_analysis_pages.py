"""The analysis pages (Rainclouds, Lesions, Probes, Paper figures) and Explore's orbit types, no browser.

Callbacks are called directly and their figures checked as objects, against
the shipped solutions in data/populations (the pages exist to show those).
"""

from __future__ import annotations

from pathlib import Path
from urllib.parse import parse_qsl, urlparse

import numpy as np
import pytest
from dash import no_update

ROOT = Path(__file__).resolve().parent.parent

from pages_app import _app, find, text_of  # noqa: E402  (the one app of this process)

_app()
from pages import (  # noqa: E402
    _analysis_common,
    _analysis_paper,
    _lesions_state,
    _probes_state,
    _rainclouds_state,
    explore,
    lesions,
    paper,
    probes,
    rainclouds,
)
from selfcause.analysis.paper import motor_samples, orbit_types  # noqa: E402
from selfcause.library import default_library  # noqa: E402
from selfcause.model.sim import Condition, Probe, simulate  # noqa: E402

FIVE = ["ancestor", "control", "sigmoid", "squared", "sinusoidal"]


@pytest.fixture(autouse=True)
def shipped(tmp_path, monkeypatch):
    """The repository's shipped solutions, and a user store of this test's own."""
    monkeypatch.setenv("SELFCAUSE_DATA", str(ROOT / "data" / "populations"))
    monkeypatch.setenv("SELFCAUSE_HOME", str(tmp_path / "home"))


def query_of(url: str) -> dict:
    return dict(parse_qsl(urlparse(url).query))


def ctx(monkeypatch, module, triggered):
    monkeypatch.setattr(module.dash, "ctx", type("Ctx", (), {"triggered_id": triggered})())


# --- Rainclouds ------------------------------------------------------------------------------


def test_rainclouds_layout_defaults_to_the_papers_five_solutions():
    page = rainclouds.layout()
    assert find(page, "rc-solutions").value == FIVE
    assert (find(page, "rc-t0").value, find(page, "rc-t1").value) == (20.0, 50.0)
    assert find(page, "rc-psi").value == 0
    assert find(page, "rc-interference").value == "own"
    assert find(page, "rc-lam").disabled
    assert text_of(find(page, "rc-url-message")) == ""


def test_rainclouds_layout_reads_the_url():
    page = rainclouds.layout(solutions="ancestor,sigmoid", t0="10", t1="30", psi="1", interference="squared",
                             lam="0.3")
    assert find(page, "rc-solutions").value == ["ancestor", "sigmoid"]
    assert (find(page, "rc-t0").value, find(page, "rc-t1").value, find(page, "rc-psi").value) == (10, 30, 1)
    assert find(page, "rc-interference").value == "squared"
    assert find(page, "rc-lam").value == 0.3
    assert not find(page, "rc-lam").disabled


@pytest.mark.parametrize(("query", "fragment"), [
    ({"solutions": "ancestor,nope"}, "no solution called 'nope'"),
    ({"t0": "-1"}, "t0: must be >= 0"),
    ({"t1": "500"}, "t1: must be > 0 and <= 200"),
    ({"t0": "40", "t1": "30"}, "must start before it ends"),
    ({"psi": "yes"}, "psi: expected 0"),
    ({"interference": "cubic"}, "unknown kind 'cubic'"),
    ({"lam": "nan"}, "lam: expected a finite number"),
])
def test_bad_raincloud_urls_show_a_message_and_fall_back(query, fragment):
    shown = text_of(find(rainclouds.layout(**query), "rc-url-message"))
    assert fragment in shown
    assert "using" in shown
    got, _ = _rainclouds_state.rainclouds_from_query(query)
    assert got == _rainclouds_state.rainclouds_from_query({})[0]


def test_raincloud_state_round_trips_through_the_url():
    wanted = _rainclouds_state.RaincloudState(("squared", "ancestor"), 5.0, 25.5, True, "sigmoid", 0.25)
    got, problems = _rainclouds_state.rainclouds_from_query(query_of(wanted.to_query()))
    assert problems == []
    assert got == wanted


def _boxes(fig):
    return [t for t in fig.data if t.type == "box"]


def test_raincloud_boxes_are_numpys_quartiles_of_each_solution_in_its_own_condition():
    out = rainclouds.update(FIVE, 20, 50, 0, "own", 0.5)
    fig, table, note, msg = out["figure"], out["table"], out["conditions"], out["message"]
    query, lam_disabled = out["query"], out["lam_disabled"]
    assert msg is None
    assert lam_disabled
    assert query == ("?solutions=ancestor,control,sigmoid,squared,sinusoidal&t0=20&t1=50&psi=0"
                     "&interference=own")
    assert "sigmoid in sigmoid, λ = 0.5" in note
    assert "ancestor in none, λ = 0" in note
    boxes = _boxes(fig)
    assert [b.name for b in boxes] == FIVE * 2  # left panel, then right
    library = default_library()
    for name in ("ancestor", "sigmoid"):
        solution = library.get(name)
        c = solution.condition
        run = simulate(library.genome(solution), "clock", Condition(c["interference"], c["lam"], 50))
        pair = (boxes[FIVE.index(name)], boxes[5 + FIVE.index(name)])
        for motor, box in zip(("motor_left", "motor_right"), pair, strict=True):
            v = motor_samples(run, (20, 50))[motor]
            q1, median, q3 = np.percentile(v, [25, 50, 75])
            assert (box.q1[0], box.median[0], box.q3[0]) == (q1, median, q3)
            assert box.mean[0] == pytest.approx(v.mean(), rel=1e-12)
    rows = find(table, "rc-stats").children[1].children
    assert len(rows) == 10
    assert text_of(rows[0]).startswith("ancestor left m_L 36012")


def test_the_psi_switch_squares_the_same_motor_activity():
    plain = rainclouds.update(["squared"], 20, 50, 0, "own", 0.5)["figure"]
    squared = rainclouds.update(["squared"], 20, 50, 1, "own", 0.5)["figure"]
    assert squared.layout.yaxis.title.text == "interference ψ = m²"
    cloud = next(t for t in plain.data if t.name == "squared samples")
    cloud2 = next(t for t in squared.data if t.name == "squared samples")
    np.testing.assert_allclose(np.asarray(cloud2.y), np.asarray(cloud.y) ** 2, rtol=1e-6)


def test_the_own_psi_view_applies_each_solutions_own_function():
    out = rainclouds.update(["control", "sigmoid", "sinusoidal"], 20, 50, "own", "own", 0.5)
    fig = out["figure"]
    assert out["message"] is None
    assert "psi=own" in out["query"]
    assert fig.layout.annotations[0].text == "ψ(m<sub>L</sub>) under each<br>solution's own function"
    assert fig.layout.yaxis.title.text == "interference ψ"
    assert [t.split("<br>")[1] for t in fig.layout.xaxis.ticktext] == [
        "<span style='font-size:12px'>ψ: none</span>", "<span style='font-size:12px'>ψ: sigmoid</span>",
        "<span style='font-size:12px'>ψ: sinusoidal</span>"]
    view = _rainclouds_state.build_rainclouds(["control", "sigmoid", "sinusoidal"], 20, 50, "own", "own", 0.5)
    assert np.all(view.samples["control"]["motor_left"] == 0)  # no interference: ψ = 0
    sig = view.runs["sigmoid"]
    m = motor_samples(sig, (20, 50))["motor_left"]
    p, k = sig.condition.params.sigmoid_p, sig.condition.params.sigmoid_k
    np.testing.assert_allclose(view.samples["sigmoid"]["motor_left"], 1 / (1 + np.exp(-k * (np.abs(m) - p))),
                               atol=1e-9)
    assert not np.allclose(view.samples["sigmoid"]["motor_left"], m * m)
    assert "motor (ψ)" in text_of(out["table"])
    chosen = rainclouds.update(["ancestor"], 20, 50, "own", "sigmoid", 0.5)["figure"]
    assert chosen.layout.annotations[1].text == "ψ(m<sub>R</sub>) under sigmoid"


def test_the_figure_8_view_keeps_its_url_and_says_it_squares_every_solution():
    fig = rainclouds.update(["ancestor", "squared"], 20, 50, 1, "own", 0.5)["figure"]
    assert fig.layout.annotations[0].text == "ψ(m<sub>L</sub>) = m<sub>L</sub>²<br>for every solution"
    assert _rainclouds_state.rainclouds_from_query({"psi": "1"})[0].psi is True
    state, problems = _rainclouds_state.rainclouds_from_query({"psi": "own"})
    assert problems == []
    assert state.own_psi
    assert "psi=own" in state.to_query()


def test_sigmoid_rainclouds_mark_the_threshold_and_agree_with_the_census():
    from selfcause.analysis.strategies import strategy_measures
    from selfcause.core.params import DEFAULT_PARAMS

    p = DEFAULT_PARAMS.sigmoid_p
    out = rainclouds.update(["ancestor", "sigmoid"], 20, 50, 0, "own", 0.5)
    shapes = out["figure"].layout.shapes
    assert len(shapes) == 4
    assert sorted({s.y0 for s in shapes}) == [-p, p]
    assert all(s.x0 > 0.5 for s in shapes)  # across the sigmoid's cloud only, not the ancestor's
    library = default_library()
    solution = library.get("sigmoid")
    c = solution.condition
    own = Condition(c["interference"], c["lam"], c["duration"])
    census = strategy_measures(library.genome(solution), own)
    words = text_of(out["shares"])
    left, right = 100 * census.below_threshold_left, 100 * census.below_threshold_right
    assert (f"sigmoid (sigmoid): |m_L| < 0.5 for {left:.0f} % and |m_R| < 0.5 for {right:.0f} % "
            "of 20 ≤ t ≤ 50") in words
    assert rainclouds.update(["ancestor"], 20, 50, 0, "own", 0.5)["shares"] == []
    assert not rainclouds.update(["sigmoid"], 20, 50, 1, "own", 0.5)["figure"].layout.shapes  # ψ view


def test_one_chosen_condition_for_all_changes_the_clouds():
    own = _boxes(rainclouds.update(["ancestor"], 20, 50, 0, "own", 0.5)["figure"])[0]
    out = rainclouds.update(["ancestor"], 20, 50, 0, "squared", 0.5)
    assert "All solutions run in squared, λ = 0.5" in out["conditions"]
    assert out["lam_disabled"] is False
    assert out["query"].endswith("interference=squared&lam=0.5")
    assert _boxes(out["figure"])[0].median[0] != own.median[0]


@pytest.mark.parametrize(("values", "fragment"), [
    (([], 20, 50, 0, "own", 0.5), "solutions: pick at least one"),
    ((["ancestor"], 50, 20, 0, "own", 0.5), "start 50 must be before the end 20"),
    ((["ancestor"], None, 50, 0, "own", 0.5), "window start t0: enter a number"),
    ((["ancestor"], 20, 300, 0, "own", 0.5), "window end t1: must be > 0 and <= 200"),
    ((["ancestor"], 20, 50, 0, "squared", None), "lam: enter a number"),
    ((["gone"], 20, 50, 0, "own", 0.5), "no solution called 'gone'"),
])
def test_bad_raincloud_values_are_messages(values, fragment):
    out = rainclouds.update(*values)
    assert out["figure"] is no_update
    assert fragment in text_of(out["message"])
    assert "message-error" in out["message"].className


def test_raincloud_download_has_every_sample_of_the_window(monkeypatch):
    ctx(monkeypatch, rainclouds, "rc-download-csv")
    data, msg = rainclouds.download(1, None, ["ancestor", "squared"], 20, 21, 1, "own", 0.5)
    assert msg is no_update
    assert data["filename"] == "selfcause-rainclouds-psi-t20-21.csv"
    header, *rows = data["content"].strip().splitlines()
    assert header.split(",") == ["solution", "light", "t", "motor_left", "motor_right", "psi_left",
                                 "psi_right"]
    assert len(rows) == 2 * 12 * 101
    ctx(monkeypatch, rainclouds, "rc-download-parquet")
    data, _ = rainclouds.download(None, 1, ["ancestor"], 20, 21, 0, "own", 0.5)
    assert data["filename"].endswith(".parquet")
    assert data["base64"] is True


# --- Lesions ---------------------------------------------------------------------------------


def test_lesions_layout_defaults_and_url():
    page = lesions.layout()
    assert find(page, "le-solution").value == "squared"
    assert find(page, "le-lesions").value == ["interference-left"]
    # T defaults to the solution's own evolution T: 20 for squared, where 6 of 12 lights are lost
    assert (find(page, "le-duration").value, find(page, "le-threshold").value) == (20.0, 0.5)
    assert find(page, "le-light").value == 1
    assert find(lesions.layout(solution="sigmoid"), "le-duration").value == 10.0
    page = lesions.layout(solution="sigmoid", lesions="interference-right,environment-left", duration="1000",
                          threshold="0.3", light="7")
    assert find(page, "le-solution").value == "sigmoid"
    assert find(page, "le-lesions").value == ["interference-right", "environment-left"]
    assert (find(page, "le-duration").value, find(page, "le-threshold").value) == (1000.0, 0.3)
    assert find(page, "le-duration-slider").max >= 1000
    assert find(page, "le-light").value == 7


def test_the_lesion_state_defaults_to_the_evolution_t_and_keeps_the_urls():
    state, problems = _lesions_state.lesions_from_query({})
    assert problems == []
    assert (state.solution, state.duration, state.light) == ("squared", 20.0, 1)
    assert _lesions_state.lesions_from_query({"solution": "sinusoidal"})[0].duration == 20.0
    assert _lesions_state.lesions_from_query({"solution": "ancestor"})[0].duration == 10.0
    query = {"solution": "squared", "duration": "50", "light": "4"}
    state, problems = _lesions_state.lesions_from_query(query)
    assert problems == []
    assert (state.duration, state.light) == (50.0, 4)
    assert "light=4" in state.to_query()
    assert "duration=50" in state.to_query()
    _, problems = _lesions_state.lesions_from_query({"light": "13"})
    assert problems
    assert "light" in problems[0]
    assert "using the default" in problems[0]


def test_picking_a_solution_sets_t_to_its_evolution_t():
    assert lesions.own_duration("sigmoid") == 10.0
    assert lesions.own_duration("squared") == 20.0
    assert lesions.own_duration("gone") is no_update
    assert probes.own_duration("sigmoid") == 10.0
    assert probes.own_duration("sinusoidal") == 20.0


@pytest.mark.slow  # 12 lights simulated intact and lesioned for every series (about 15 s)
def test_lesions_show_the_picked_lights_series_intact_and_lesioned():
    out = lesions.update("squared", ["interference-left"], 20, 0.5, "own", 0.5, light=5)
    intact, lesioned = out["series_intact"], out["series_lesioned"]
    assert out["message"] is None
    assert "light=5" in out["query"]
    assert out["series_title"] == "Time series of clock light 5, 0 ≤ t ≤ 20"
    assert out["series_lesioned_title"] == "No left interference: light 5"

    def named(fig, name):
        return next(np.asarray(t.y, dtype=float) for t in fig.data if t.name == name and t.yaxis == "y")

    # the left sensor's ψ is gone in the lesioned run, and the motors then differ
    assert named(intact, "ψ (interference)").max() > 0.1
    assert np.all(named(lesioned, "ψ (interference)") == 0)
    view = _lesions_state.build_lesions("squared", ["interference-left"], 20, 0.5, "own", 0.5, light=5)
    # the recorded light is the arenas' light 5: the same motors as the fast trace run (to rounding)
    np.testing.assert_allclose(view.series["intact"].column("motor_left")[0],
                               view.comparison.intact.column("motor_left")[4], atol=1e-3)
    assert not np.allclose(view.series["intact"].column("motor_left")[0],
                           view.series["lesioned"].column("motor_left")[0])
    assert out["shares"] == []
    assert len(intact.layout.shapes) == 1


def test_lesions_of_a_sigmoid_solution_mark_the_threshold_and_say_the_shares():
    from selfcause.analysis.paper import below_threshold_share
    from selfcause.core.params import DEFAULT_PARAMS

    p = DEFAULT_PARAMS.sigmoid_p
    out = lesions.update("sigmoid", ["interference-left"], 10, 0.5, "own", 0.5, light=3)
    shapes = out["series_intact"].layout.shapes[1:]
    assert sorted(s.y0 for s in shapes) == [-p, p]
    assert all(s.yref == "y3" for s in shapes)
    view = _lesions_state.build_lesions("sigmoid", ["interference-left"], 10, 0.5, "own", 0.5, light=3)
    words = text_of(out["shares"])
    share = below_threshold_share(view.comparison.intact, "left", (0, 10), p)
    assert f"all 12 lights, |m_L| < {p:g} for {100 * share:.0f} %" in words
    assert words.startswith("Intact: light 3, |m_L| < 0.5 for")
    assert "of 0 ≤ t ≤ 10" in words


def test_a_bad_series_light_is_a_message():
    out = lesions.update("squared", ["interference-left"], 20, 0.5, "own", 0.5, light=13)
    assert out["series_intact"] is no_update
    assert "light: must be >= 1 and <= 12" in text_of(out["message"])


@pytest.mark.parametrize(("query", "fragment"), [
    ({"lesions": "brain"}, "unknown 'brain'"),
    ({"lesions": "intact"}, "pick at least one lesion"),
    ({"duration": "5000"}, "duration: must be >= 10 and <= 1000"),
    ({"threshold": "0"}, "threshold: must be > 0"),
    ({"solution": "nope"}, "no solution called 'nope'"),
])
def test_bad_lesion_urls_show_a_message_and_fall_back(query, fragment):
    shown = text_of(find(lesions.layout(**query), "le-url-message"))
    assert fragment in shown
    assert "using" in shown


def _lines(fig):
    return [t for t in fig.data if t.type == "scatter" and t.mode == "lines"]


def test_removing_the_squared_solutions_left_interference_loses_half_the_lights():
    """data/populations/README.md: intact 12 of 12 within 0.5 at t = 20, without left interference 6 of 12."""
    out = lesions.update("squared", ["interference-left"], 20, 0.5, "own", 0.5)
    intact, lesioned, title_a, title_b, table, _key, note, msg, query = (out[name] for name in (
        "intact", "lesioned", "intact_title", "lesioned_title", "table", "key", "condition", "message",
        "query"))
    assert msg is None
    assert title_a == "Intact: 12 of 12 lights reached"
    assert title_b == "No left interference: 6 of 12 lights reached"
    assert len(_lines(intact)) == 12
    assert len(_lines(lesioned)) == 12
    a, b = _lines(intact)[11], _lines(lesioned)[11]  # light 12 ends elsewhere (a line keeps its last sample)
    assert not np.allclose([a.x[-1], a.y[-1]], [b.x[-1], b.y[-1]])
    assert "squared in squared, λ = 0.5 (its evolution condition), T = 20" in note
    assert query == ("?solution=squared&lesions=interference-left&duration=20&threshold=0.5&interference=own"
                     "&light=1")
    cells = text_of(find(table, "le-lights-table"))
    assert cells.count("✓") == 18
    assert "T1" in cells


def test_a_lesion_of_interference_changes_nothing_when_lambda_is_zero():
    out = lesions.update("squared", ["interference-left", "interference-right"], 30, 0.5, "squared", 0.0)
    for a, b in zip(_lines(out["intact"]), _lines(out["lesioned"]), strict=True):
        np.testing.assert_array_equal(np.asarray(a.x), np.asarray(b.x))
    assert out["intact_title"].split(":")[1] == out["lesioned_title"].split(":")[1]


def test_long_lesion_runs_use_the_thin_trace_and_classify_orbits():
    view = _lesions_state.build_lesions("sigmoid", ["interference-left"], 1000, 0.5, "own", 0.5)
    run = view.comparison.intact
    assert run.columns == ("t", "x", "y", "alpha", "motor_left", "motor_right")
    assert run.t[-1] == 1000
    assert run.t.size <= _lesions_state.TRACE_SAMPLES + 2
    np.testing.assert_array_equal(view.intact_types, orbit_types(run))
    assert set(view.intact_types) == {1}  # the shipped sigmoid solution orbits in Type 1 on every light
    out = lesions.update("sigmoid", ["interference-left"], 1000, 0.5, "own", 0.5)
    assert "Type 1 on lights 1-12" in text_of(out["key"])
    assert out["message"] is None


@pytest.mark.parametrize(("values", "fragment"), [
    (("squared", [], 20, 0.5, "own", 0.5), "pick at least one lesion"),
    (("squared", ["interference-left"], 1001, 0.5, "own", 0.5), "duration: must be >= 10 and <= 1000"),
    (("squared", ["interference-left"], 20, -1, "own", 0.5), "threshold: must be > 0"),
    (("squared", ["interference-left"], 20, None, "own", 0.5), "threshold: enter a number"),
    ((None, ["interference-left"], 20, 0.5, "own", 0.5), "solution: pick one"),
])
def test_bad_lesion_values_are_messages(values, fragment):
    out = lesions.update(*values)
    assert out["intact"] is no_update
    assert fragment in text_of(out["message"])


def test_lesion_download_has_both_runs(monkeypatch):
    ctx(monkeypatch, lesions, "le-download-csv")
    data, msg = lesions.download(1, None, "squared", ["interference-left"], 10, 0.5, "own", 0.5)
    assert msg is no_update
    assert data["filename"] == "selfcause-lesions-squared-interference-left-T10.csv"
    header, *rows = data["content"].strip().splitlines()
    assert header.split(",")[:5] == ["run", "light", "light_x", "light_y", "t"]
    assert len(rows) == 2 * 12 * 1001
    assert {r.split(",")[0] for r in rows} == {"intact", "lesioned"}


# --- Probes ----------------------------------------------------------------------------------

FIG11 = ("squared", "off", "right", "spike-and-plateau", 8, 0.5, 1, [], ["interference-left"], 20, "own", 0.5)


def test_probes_layout_defaults_to_the_papers_figure_11_and_reads_the_url():
    page = probes.layout()
    assert find(page, "pr-solution").value == "squared"
    assert find(page, "pr-light").value == "off"
    assert (find(page, "pr-side").value, find(page, "pr-kind").value) == ("right", "spike-and-plateau")
    assert (find(page, "pr-onset").value, find(page, "pr-probe-duration").value,
            find(page, "pr-amplitude").value) == (8, 0.5, 1)
    assert find(page, "pr-a").value == []
    assert find(page, "pr-b").value == ["interference-left"]
    page = probes.layout(solution="sinusoidal", light="3", probe="left,spike,28,1,2", a="no-probe",
                         b="interference-left,environment-right", duration="40")
    assert find(page, "pr-light").value == "3"
    assert find(page, "pr-kind").value == "spike"
    assert find(page, "pr-a").value == ["no-probe"]
    assert find(page, "pr-b").value == ["interference-left", "environment-right"]
    assert find(page, "pr-duration").value == 40
    # without a duration: the solution's own evolution T
    assert find(probes.layout(), "pr-duration").value == 20.0
    assert find(probes.layout(solution="sigmoid"), "pr-duration").value == 10.0
    assert _probes_state.probes_from_query({"solution": "ancestor"})[0].duration == 10.0


@pytest.mark.parametrize(("query", "fragment"), [
    ({"probe": "right,zap,8,1,1"}, "probe kind: expected one of"),
    ({"probe": "right,spike,8"}, "expected SIDE,KIND,ONSET,DURATION,AMPLITUDE"),
    ({"light": "13"}, "light: must be >= 1 and <= 12"),
    ({"a": "brain"}, "unknown 'brain'"),
    ({"duration": "0"}, "duration: must be > 0"),
    ({"probe": "right,spike,30,1,1"}, "after the end of the run"),
])
def test_bad_probe_urls_show_a_message_and_fall_back(query, fragment):
    shown = text_of(find(probes.layout(**query), "pr-url-message"))
    assert fragment in shown
    assert "using" in shown


def _trace(fig, name):
    return np.asarray(next(t for t in fig.data if t.name == name).y, dtype=float)


def test_removing_left_interference_weakens_the_response_to_a_right_probe():
    out = probes.update(*FIG11)
    fig, table, title, note = out["figure"], out["table"], out["table_title"], out["condition"]
    msg, query = out["message"], out["query"]
    assert msg is None
    assert "the light removed" in note
    assert "8 ≤ t ≤ 13" in title
    assert query == ("?solution=squared&light=off&probe=right,spike-and-plateau,8,0.5,1&a=intact"
                     "&b=interference-left&duration=20&interference=own")
    a_probe = _trace(fig, "A: intact: probe right")
    b_probe = _trace(fig, "B: no left interference: probe right")
    np.testing.assert_array_equal(a_probe, b_probe)  # the same stimulus...
    assert a_probe.max() == pytest.approx(1.0, abs=1e-3)
    assert np.all(_trace(fig, "B: no left interference: psi left") == 0)
    a_motor = _trace(fig, "A: intact: motor left")
    b_motor = _trace(fig, "B: no left interference: motor left")
    assert np.abs(a_motor - b_motor).max() > 0.3  # ...a different response
    rows = find(table, "pr-response").children[1].children
    peak_a, peak_b = (float(text_of(r.children[3])) for r in rows)
    assert peak_a > peak_b


def test_probes_under_the_sigmoid_mark_its_threshold_on_the_motors_row():
    from selfcause.core.params import DEFAULT_PARAMS

    values = list(FIG11)
    values[0] = "sigmoid"
    values[9] = 10
    fig = probes.update(*values)["figure"]
    p = DEFAULT_PARAMS.sigmoid_p
    shapes = fig.layout.shapes
    assert sorted(s.y0 for s in shapes) == [-p, p]
    assert {s.yref for s in shapes} == {"y3"}
    assert not probes.update(*FIG11)["figure"].layout.shapes  # squared: none


def test_a_lesion_changes_no_probe_response_when_lambda_is_zero():
    values = list(FIG11)
    values[-2:] = ["squared", 0.0]
    fig = probes.update(*values)["figure"]
    np.testing.assert_array_equal(_trace(fig, "A: intact: motor right"),
                                  _trace(fig, "B: no left interference: motor right"))


def test_the_baseline_without_a_probe_and_the_light_on():
    values = list(FIG11)
    values[1], values[7], values[8] = "3", ["no-probe"], []
    out = probes.update(*values)
    fig, msg, query = out["figure"], out["message"], out["query"]
    assert msg is None
    assert "light=3" in query
    assert "a=no-probe" in query
    assert "b=intact" in query
    assert np.all(_trace(fig, "A: intact, no probe: probe right") == 0)
    assert _trace(fig, "B: intact: env right").max() > 0.1  # the light is seen
    assert fig.layout.annotations[0].text.startswith("stimulus: probe p (thick) and light s")
    view = _probes_state.build_probes(*values)
    assert view.light_index == 2
    assert len(view.runs["B: intact"].labels) == 12


@pytest.mark.parametrize(("change", "fragment"), [
    ({4: 30}, "probe onset: 30 is not before the end of the run (T = 20)"),
    ({5: 0}, "probe duration: must be > 0"),
    ({6: None}, "probe amplitude: enter a number"),
    ({3: "zap"}, "probe kind: expected one of"),
    ({9: 500}, "duration: must be > 0 and <= 200"),
    ({1: "13"}, "light: must be >= 1 and <= 12"),
])
def test_bad_probe_values_are_messages(change, fragment):
    values = list(FIG11)
    for index, value in change.items():
        values[index] = value
    out = probes.update(*values)
    assert out["figure"] is no_update
    assert fragment in text_of(out["message"])


def test_probe_download_has_the_shown_light_under_both_conditions(monkeypatch):
    ctx(monkeypatch, probes, "pr-download-csv")
    values = list(FIG11)
    values[1], values[9] = "12", 5
    values[4] = 2
    data, msg = probes.download(1, None, *values)
    assert msg is no_update
    assert data["filename"] == "selfcause-probes-squared-right-spike-and-plateau-T5.csv"
    header, *rows = data["content"].strip().splitlines()
    assert header.split(",")[:3] == ["run", "light", "light_x"]
    assert "probe_right" in header
    assert len(rows) == 2 * 501
    assert {r.split(",")[1] for r in rows} == {"12"}


# --- Paper figures ---------------------------------------------------------------------------


def test_the_paper_page_lists_figures_1_to_13_with_links():
    page = paper.layout()
    assert [f.number for f in _analysis_paper.FIGURES] == list(range(1, 14))
    for fig in _analysis_paper.FIGURES:
        card = find(page, f"figure-{fig.number}")
        assert f"Figure {fig.number}." in text_of(card)
        assert fig.status in text_of(card)
        assert find(page, f"pf-link-{fig.number}").href == fig.href
    assert "no such figure" in text_of(paper.layout(figure="14"))


LINKED_CONTROLS = {
    "explore": (explore, {"solution": "ex-solution", "interference": "ex-interference", "lam": "ex-lam",
                          "duration": "ex-duration", "focus": "ex-focus", "t": "ex-time"}),
    "rainclouds": (rainclouds, {"solutions": "rc-solutions", "t0": "rc-t0", "t1": "rc-t1", "psi": "rc-psi",
                                "interference": "rc-interference"}),
    "lesions": (lesions, {"solution": "le-solution", "lesions": "le-lesions", "duration": "le-duration",
                          "threshold": "le-threshold", "interference": "le-interference"}),
    "probes": (probes, {"solution": "pr-solution", "light": "pr-light", "b": "pr-b",
                        "duration": "pr-duration"}),
}


def _as_url_text(value):
    if isinstance(value, list):
        return ",".join(value) or "intact"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


@pytest.mark.parametrize("number", range(1, 14))
def test_each_paper_link_opens_that_view_with_its_values_in_the_controls(number):
    fig = _analysis_paper.BY_NUMBER[number]
    if fig.page == "model":
        assert fig.href == "/?lam=0.5&s=0"
        return
    module, controls = LINKED_CONTROLS[fig.page]
    page = module.layout(**query_of(fig.href))
    prefix = {"explore": "ex", "rainclouds": "rc", "lesions": "le", "probes": "pr"}[fig.page]
    warning = find(page, f"{prefix}-url-message")
    assert text_of(warning) == ""
    for key, control in controls.items():
        assert _as_url_text(find(page, control).value) == fig.query[key], (key, control)


@pytest.mark.parametrize("number", range(1, 14))
def test_each_paper_figure_is_drawn_live(number):
    fig = _analysis_paper.BY_NUMBER[number]
    for part in fig.parts:
        drawn, note = paper.draw(1, {"type": "pf-holder", "index": f"{number}-{part}"})
        assert drawn is not no_update, text_of(note)
        assert drawn.id == {"type": "pf-graph", "index": f"{number}-{part}"}  # the graph, drawn once
        assert len(drawn.figure.data) > 0, text_of(note)


@pytest.mark.parametrize(("number", "columns", "rows"), [
    (4, ["m", "psi_sigmoid", "psi_squared"], 401),
    (2, ["light", "light_x", "light_y", "t"], 12 * 2001),
    (8, ["solution", "light", "t", "motor_left", "motor_right", "psi_left", "psi_right"], 3 * 12 * 3001),
    (9, ["run", "light", "light_x", "light_y", "t"], 2 * 12 * 2001),
    (13, ["run", "light", "light_x", "light_y", "t"], 2 * 4001),
])
def test_each_paper_figure_downloads_its_data(number, columns, rows):
    data, msg = paper.download(1, {"type": "pf-download-csv", "index": number})
    assert msg is None
    assert data["filename"] == f"selfcause-paper-figure-{number}.csv"
    header, *lines = data["content"].strip().splitlines()
    assert header.split(",")[:len(columns)] == columns
    assert len(lines) == rows
    assert "message-error" in paper.download(1, {"type": "pf-download-csv", "index": 99})[1].className


def test_the_live_notes_state_what_the_shipped_solutions_do():
    _, note = paper.draw(1, {"type": "pf-holder", "index": "9-main"})
    assert "reaches 3 of 12 lights, intact 12 of 12" in note
    _, note = paper.draw(1, {"type": "pf-holder", "index": "1-arena"})
    assert "circling backwards on lights 1-12" in note
    _, note = paper.draw(1, {"type": "pf-holder", "index": "99-main"})
    assert "message-error" in note.className


# --- Explore's orbit types and the shared helpers ------------------------------------------------


def test_explore_shows_the_orbit_type_of_every_light():
    out = explore.view_outputs("sigmoid", "sigmoid", 0.5, 50.0, "clock", 1.5, 1.5, 12, 10.0)
    chips = text_of(out["orbits"])
    assert chips.startswith("Orbit type (t ≥ 25):")
    assert chips.count("T1") == 12
    out = explore.view_outputs("ancestor", "none", 0.0, 50.0, "clock", 1.5, 1.5, 12, 10.0)
    assert text_of(out["orbits"]).count(" B") == 12
    assert "circling backwards" in text_of(explore.layout())


def test_the_trace_cache_returns_the_same_run_and_can_be_cleared():
    library = default_library()
    genome = library.genome("ancestor")
    condition = Condition(duration=10.0)
    first = _analysis_common.cached_trace(genome, "clock", condition, 10)
    assert _analysis_common.cached_trace(genome, "clock", condition, 10) is first
    _analysis_common.clear_trace_cache()
    assert _analysis_common.cached_trace(genome, "clock", condition, 10) is not first


def test_lesion_and_probe_condition_texts_round_trip():
    for text in ("intact", "interference-left", "interference-left,environment-right"):
        assert _analysis_common.lesion_text(_analysis_common.parse_lesions(text)) == text
    tokens = _probes_state.parse_probe_condition("environment-left,no-probe")
    assert _probes_state.probe_condition_text(tokens) == "environment-left,no-probe"
    assert _probes_state.probe_condition_words(tokens) == "left sensor blind to the light, no probe"
    assert _probes_state.probe_text(Probe("left", "spike", 28, 1, 2)) == "left,spike,28,1,2"
