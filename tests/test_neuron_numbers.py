"""One numbering of the neurons where people read them: the paper's 1..10 (pickers, words, tables, URLs,
figure labels), the index 0..9 only in files and lesion syntax, and older URLs (an index) still open."""

from __future__ import annotations

from pathlib import Path

import pytest
from pages_app import _app, find, text_of

ROOT = Path(__file__).resolve().parent.parent

_app()
from pages import _explore_state as es  # noqa: E402
from pages import _lesions_state as las  # noqa: E402
from pages import beyond, explore, lesions  # noqa: E402
from selfcause import figures  # noqa: E402
from selfcause.genomes.files import load_genome  # noqa: E402


@pytest.fixture(autouse=True)
def shipped(tmp_path, monkeypatch):
    monkeypatch.setenv("SELFCAUSE_DATA", str(ROOT / "data" / "populations"))
    monkeypatch.setenv("SELFCAUSE_HOME", str(tmp_path / "home"))


def test_the_neuron_picker_names_the_papers_neurons_1_to_10():
    picker = find(lesions.layout(), "le-neuron")
    labels = [o["label"] for o in picker.options]
    assert labels == ["none", "1 (left input)", "2 (right input)",
                      *(f"{n} (interneuron)" for n in range(3, 9)), "9 (left motor)", "10 (right motor)"]
    assert find(explore.layout(), "ex-neuron").options == picker.options


def test_lesions_says_and_writes_the_papers_number():
    out = lesions.update("squared", [], 20, 0.5, "own", 0.5, "4", "0", 0)  # the picker's index 4
    assert out["lesioned_title"].startswith("Neuron 5 clamped to 0:")
    assert "lesioned: neuron 5 clamped to 0" in out["condition"]
    assert "clamp_neuron=5&" in out["query"]
    assert "&neuron=" not in out["query"]
    state, problems = las.lesions_from_query(dict(p.split("=") for p in out["query"][1:].split("&")))
    assert problems == []
    assert state.neuron == 4  # the URL reloads the same neuron
    _, name = lesions._frame("squared", [], 20, 0.5, "own", 0.5, "4", "0", 0)
    assert "neuron5-0" in name


def test_explore_says_and_writes_the_papers_number():
    out = explore.view_outputs("ancestor", "none", 0.0, 20.0, "clock", 1.5, 1.5, 12, 0.0, "", [], "9",
                               "mean", 0, "none", "right", 8, 0.5, 1, "none", ["left", "right"], 0.5)
    assert "neuron 10 clamped to its mean" in text_of(out["summary"])
    assert "clamp_neuron=10&clamp=mean" in out["query"]
    got, problems = es.from_query(dict(p.split("=") for p in out["query"][1:].split("&")))
    assert problems == []
    assert got.extras.neuron == 9
    assert es.Extras(neuron=9).file_part() == "-neuron10mean"


@pytest.mark.parametrize(("query", "index"), [({"neuron": "6"}, 6), ({"clamp_neuron": "7"}, 6),
                                              ({"neuron": "2", "clamp_neuron": "7"}, 6)])
def test_an_older_url_with_the_index_opens_the_same_neuron(query, index):
    """URLs written before the pages numbered neurons 1..10 said neuron=I, the index: they still open."""
    state, problems = las.lesions_from_query({"lesions": "intact", **query})
    assert problems == []
    assert state.neuron == index
    explored, problems = es.from_query(query)
    assert problems == []
    assert explored.extras.neuron == index


@pytest.mark.parametrize(("query", "words"), [
    ({"clamp_neuron": "0"}, "URL clamp_neuron=0: clamp_neuron: expected a neuron 1..10 or none"),
    ({"clamp_neuron": "11"}, "URL clamp_neuron=11: clamp_neuron: expected a neuron 1..10 or none"),
    ({"neuron": "10"},
     "neuron: expected a neuron index 0..9 (the files' numbering: the paper's neuron 1 is 0)"),
])
def test_a_bad_neuron_in_a_url_is_named_in_its_own_numbering(query, words):
    _, problems = las.lesions_from_query({"lesions": "intact", **query})
    assert any(words in p for p in problems), problems
    _, problems = es.from_query(query)
    assert any(words in p for p in problems), problems


def test_beyonds_neuron_table_names_the_papers_neurons():
    out = beyond.update("neurons", "squared", "own", 0.5, 20, "yoked", ["left", "right"], "+6", 0.5, "mean")
    rows = [r.children[0].children for r in out["table"].children[1].children]
    assert rows == ["intact", "1 (left input) clamped", "2 (right input) clamped",
                    *(f"{n} (interneuron) clamped" for n in range(3, 9)), "9 (left motor) clamped",
                    "10 (right motor) clamped"]
    assert "neurons 1 and 2 are the inputs, 9 and 10 the motors" in out["explain"]


def test_the_genome_figure_labels_every_neuron_of_its_three_charts():
    """The weights, τ and β are read across one row per neuron: each chart names its rows 1..10."""
    figure = figures.genome_figure(load_genome(ROOT / "data" / "populations" / "squared.json"))
    layout = figure.layout
    names = [figures.neuron_label(i) for i in range(10)]
    assert list(figure.data[0].y) == names
    assert layout.yaxis.showticklabels is not False  # the heatmap's rows: "1 L in" .. "10 R motor"
    assert [t.y for t in figure.data[1:]] == [tuple(names), tuple(names)]
    for axis in (layout.yaxis2, layout.yaxis3):  # τ and β: their rows numbered 1..10 beside them
        assert axis.showticklabels is not False
        assert list(axis.tickvals) == names
        assert list(axis.ticktext) == [str(n) for n in range(1, 11)]


def test_a_neuron_lesion_message_says_both_numberings():
    from selfcause.model.sim import Condition

    words = r"neuron index must be 0\.\.9 \(the paper's neurons 1\.\.10\), got 10"
    with pytest.raises(ValueError, match=words):
        Condition(lesions=frozenset({"neuron:10=mean"}))
