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
    assert again == state
    assert state.replays()[0].text() == "left,delayed:0.25"


@pytest.mark.parametrize(("key", "value"), [("view", "x"), ("mode", "echo"), ("sides", "up"),
                                            ("yoked", "+12"), ("yoked", "13"), ("delay", "0"),
                                            ("duration", "500"), ("clamp", "1"), ("lam", "2"),
                                            ("constant", "2"),
                                            ("solution", "nobody")])
def test_bad_url_values_fall_back_with_one_message_each(library, key, value):
    state, problems = st.beyond_from_query({key: value}, library)
    assert len(problems) == 1
    assert key in problems[0]
    assert getattr(state, key) == getattr(st.BeyondState(solution=state.solution), key)


def test_build_replay_reproduces_intact_with_own_and_counts_every_replay(library):
    view = st.build_replay("squared", "own", ["left", "right"], "+6", 0.5, 20, "own", 0.5, library=library)
    assert view.replayed.final.tolist() == view.intact.final.tolist()
    assert [r["replay"] for r in view.rows] == ["intact", "own", "yoked +6", "delayed 0.1", "delayed 0.5",
                                               "delayed 1", "mean", "removed", "Replayed: own, both sides"]
    with pytest.raises(ValueError, match="sides"):
        st.build_replay("squared", "own", [], "+6", 0.5, 20, "own", 0.5, library=library)


def test_a_mean_replay_on_the_page_reads_whether_the_mean_is_enough(library):
    """The shipped squared solution needs only its interference's mean (12 of 12 with the mean, 3 with
    ψ removed); the shipped sigmoid one does not (2 of 12 with the mean)."""
    view = st.build_replay("squared", "mean", ["left", "right"], "+6", 0.5, 20, "own", 0.5, library=library)
    rows = {r["replay"]: r["reached"] for r in view.rows}
    assert rows["mean"] == rows["Replayed: its mean, both sides"] == 12
    assert rows["removed"] == 3
    assert view.reading.startswith("Needs only its mean: yes.")
    assert "mode=mean" in view.state.to_query()
    sigmoid = st.build_replay("sigmoid", "constant", ["left"], "+6", 0.5, 10, "own", 0.5, library=library,
                              constant=0.25)
    assert sigmoid.reading.startswith("Needs only its mean: no.")
    assert "constant=0.25" in sigmoid.state.to_query()
    assert sigmoid.replayed.column("psi_left").min() == sigmoid.replayed.column("psi_left").max() == 0.25
    state, problems = st.beyond_from_query({"mode": "constant", "constant": "0.25"}, library)
    assert (state.mode, state.constant, problems) == ("constant", 0.25, [])
    with pytest.raises(ValueError, match="constant"):
        st.build_replay("squared", "constant", ["left"], "+6", 0.5, 20, "own", 0.5, library=library,
                        constant=1.5)


def test_build_neurons_has_a_row_per_neuron(library):
    view = st.build_neurons("squared", 20, "own", 0.5, "0", library=library)
    assert [r["neuron"] for r in view.rows] == ["intact", *range(10)]


def test_lesions_page_clamps_a_neuron_alone_or_with_other_lesions():
    from pages_app import _app  # the one app of this process, before any page module

    _app()
    from pages import _lesions_state as las
    from pages import lesions as page

    view = las.build_lesions("squared", [], 20, 0.5, "own", 0.5, "4", "0", 0)
    assert view.lesioned_condition.lesions == frozenset({"neuron:4=0"})
    assert int(view.comparison.reached_lesioned.sum()) == 0  # neuron 4 carries the squared solution
    both = las.build_lesions("squared", ["interference-left"], 20, 0.5, "own", 0.5, "6", "mean", 5)
    assert both.lesioned_condition.lesions == frozenset({"interference-left", "neuron:6=mean@5"})
    assert "clamp_neuron=7" in both.state.to_query()  # index 6: the paper's neuron 7
    assert "clamp_from=5" in both.state.to_query()
    state, problems = las.lesions_from_query({"lesions": "intact", "neuron": "6", "clamp": "mean",
                                              "clamp_from": "5"})
    assert problems == []
    assert state.neuron == 6
    assert state.clamp_from == 5
    _, problems = las.lesions_from_query({"neuron": "12", "clamp": "half"})
    assert len(problems) == 2
    out = page.update("squared", [], 20, 0.5, "own", 0.5, "4", "0", 0)
    assert out["lesioned_title"] == "Neuron 5 clamped to 0: 0 of 12 lights reached"  # index 4: the paper's 5
    assert out["message"] is None
    out = page.update("squared", [], 20, 0.5, "own", 0.5, "none", "mean", 0)
    assert "pick at least one lesion (or a neuron)" in str(out["message"])


def test_build_robustness_runs_each_solution_in_its_own_condition(library):
    view = st.build_robustness(["squared", "ancestor"], 10, "own", 0.5, library=library)
    assert list(view.curves) == ["squared", "ancestor"]
    assert view.conditions["squared"].interference == "squared"
    assert view.conditions["ancestor"].interference == "none"
    lams, fitness, reached = view.curves["squared"]
    assert len(lams) == len(fitness) == len(reached) == 21
    assert "solutions=squared,ancestor" in view.state.to_query()
    assert "lam=" not in view.state.to_query()
    with pytest.raises(ValueError, match="solutions"):
        st.build_robustness([], 10, "own", 0.5, library=library)


def test_the_beyond_views_run_in_a_custom_psi(library):
    psi = "0.5*(1 + tanh(20*(abs(m) - 0.3)))"
    view = st.build_replay("squared", "own", ["left", "right"], "+6", 0.5, 10, "custom", 0.5, library=library,
                           psi=psi)
    assert view.condition.psi == psi
    assert "psi=" in view.state.to_query()
    assert view.replayed.final.tolist() == view.intact.final.tolist()  # own replay, custom ψ
    rb = st.build_robustness(["squared"], 10, "custom", 0.5, library=library, psi=psi)
    assert rb.conditions["squared"].psi == psi
    state, problems = st.beyond_from_query({"interference": "custom", "psi": psi}, library)
    assert problems == []
    assert state.psi == psi
    _, problems = st.beyond_from_query({"psi": "m.real"}, library)
    assert len(problems) == 1
    assert "attribute" in problems[0]
    with pytest.raises(ValueError, match="psi"):
        st.build_replay("squared", "own", ["left"], "+6", 0.5, 10, "custom", 0.5, library=library, psi="x")
