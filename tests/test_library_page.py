"""The Library page's callbacks, called directly (no browser): the round trip, duplicates, rename, delete."""

from __future__ import annotations

import json

import pytest
from conftest import served_genome as random_genome
from dash import no_update
from pages_app import _app, find, text_of, upload_contents

from selfcause.genomes.files import parse_population_text, save_population
from selfcause.genomes.types import Population
from selfcause.library import default_library

pytestmark = pytest.mark.usefixtures("store")  # every test: its own shipped folder and user store

_, library_page, _, _ = _app()


def _population_bytes(tmp_path, name="class run", size=4, seed=80, condition=("squared", 0.5, 20.0)):
    meta = {"name": name, "seed": seed, "generations": 12, "fitness": [1.0 + i for i in range(size)]}
    if condition:
        meta["condition"] = dict(zip(("interference", "lam", "duration"), condition, strict=True))
    population = Population([random_genome(seed + i) for i in range(size)], meta=meta)
    save_population(tmp_path / "up.json", population)
    return (tmp_path / "up.json").read_bytes(), population


def test_an_uploaded_population_is_picked_marked_and_downloads_whole(tmp_path):
    content, population = _population_bytes(tmp_path)
    out = library_page.upload(upload_contents(content), "up.json")
    sid = out["value"]
    assert f"Stored up.json (4 genomes, named class run) as {sid}." in text_of(out["message"])
    selected = [row for row in out["table"].children[1].children if "selected" in (row.className or "")]
    assert len(selected) == 1
    assert text_of(selected[0].children[0]) == f"class run {sid}"
    shown = library_page.show_genome(sid)
    assert shown["download_label"] == "Download the population (4 genomes)"
    assert shown["edit_hidden"] is False
    assert shown["rename_value"] == "class run"
    assert "a population of 4" in text_of(shown["details"])
    data, _ = library_page.download_genome(1, sid)
    assert data["filename"] == "class-run.json"
    assert parse_population_text(data["content"]) == population


def test_a_second_upload_of_the_same_file_names_the_entry_and_stores_nothing(tmp_path, store):
    content, _ = _population_bytes(tmp_path)
    first = library_page.upload(upload_contents(content), "up.json")
    again = library_page.upload(upload_contents(content), "up again.json")
    assert again["value"] == first["value"]
    text = text_of(again["message"])
    assert "already in the library as class run" in text
    assert "nothing stored" in text
    assert len(list(store.glob("uploaded-*.json"))) == 1


def test_rename_and_delete_from_the_page(tmp_path):
    content, _ = _population_bytes(tmp_path)
    sid = library_page.upload(upload_contents(content), "up.json")["value"]
    out = library_page.rename(1, None, sid, "  Maya's squared  ")
    assert "Renamed" in text_of(out["message"])
    assert out["confirm"].startswith(f"Delete Maya's squared ({sid})")  # the question says the new name
    assert "Maya's squared" in text_of(out["table"])
    assert {"label": f"Maya's squared ({sid})", "value": sid} in out["options"]
    question = library_page.show_genome(sid)["confirm"]  # what the browser asks before deleting
    assert question.startswith(f"Delete Maya's squared ({sid}) from the library? Its file and its ")
    assert question.endswith("this cannot be undone.")
    refused = library_page.rename(1, None, sid, " ")
    assert "Not renamed: name: give a name" in text_of(refused["message"])
    assert refused["table"] is no_update
    gone = library_page.delete(1, sid)
    assert gone["value"] == "ancestor"
    assert sid not in text_of(gone["table"])
    assert "Deleted Maya's squared" in text_of(gone["message"])
    shown = library_page.show_genome("ancestor", gone["notice"])  # the picker moved: the note stays
    assert "Deleted Maya's squared" in text_of(shown["message"])
    assert shown["notice"] is None


def test_shipped_solutions_cannot_be_renamed_or_deleted():
    assert library_page.show_genome("squared")["edit_hidden"] is True
    assert "shipped" in text_of(library_page.delete(1, "squared")["message"])
    assert "shipped" in text_of(library_page.rename(1, None, "squared", "mine")["message"])


def test_every_fitness_names_its_lights_and_its_t():
    page = library_page.layout()
    table = text_of(find(page, "lib-table"))
    assert "fitness F on the 12 clock lights" in table
    assert "2.000 at T = 20" in table
    details = text_of(library_page.show_genome("squared")["details"])
    assert "the mean on the 12 clock lights at T = 20" in details


def test_a_genome_without_a_condition_says_so(tmp_path):
    genome = random_genome(91)
    out = library_page.upload(upload_contents(json.dumps(genome.to_json_dict()).encode()), "bare.json")
    shown = library_page.show_genome(out["value"])
    assert "not recorded" in text_of(shown["details"])
    assert "set the condition" in text_of(shown["details"])
    assert "explore (condition unknown)" in text_of(out["table"])
    assert shown["download_label"] == "Download the genome"


def test_a_genome_without_a_condition_is_given_one_on_the_page():
    bare = random_genome(4)
    sid = library_page.upload(upload_contents(json.dumps(bare.to_json_dict()).encode()), "bare.json")["value"]
    shown = library_page.show_genome(sid)
    assert (shown["cond_interference"], shown["cond_lam"], shown["cond_duration"]) == ("none", 0, 10.0)
    assert "unknown" in text_of(shown["table"])
    refused = library_page.set_condition(1, sid, "squared", 1.5, 20)
    assert "Condition not set: lam: must be between 0 and 1, got 1.5" in text_of(refused["message"])
    assert default_library().get(sid).condition is None  # nothing written
    out = library_page.set_condition(1, sid, "squared", 0.5, 20)
    assert "now recorded as evolved under squared, λ = 0.5, T = 20" in text_of(out["message"])
    assert out["explore_href"] == f"/explore?solution={sid}&interference=squared&lam=0.5"
    solution = default_library().get(sid)
    assert solution.condition == {"interference": "squared", "lam": 0.5, "duration": 20.0}
    assert solution.evolution_duration == 20.0
    again = library_page.show_genome(sid)  # the form shows what is recorded
    assert (again["cond_interference"], again["cond_lam"], again["cond_duration"]) == ("squared", 0.5, 20.0)
    from selfcause.library import Library  # a new instance: nothing cached

    fresh = Library(default_library().data_dir, default_library().home)  # kept in the file and index
    assert fresh.get(sid).condition["interference"] == "squared"
    assert fresh.genome(sid).tau.tolist() == bare.tau.tolist()
    assert "shipped" in text_of(library_page.set_condition(1, "squared", "none", 0, 10)["message"])
