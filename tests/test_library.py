"""Tests of selfcause.library: the shipped list, the persistent user store, the run cache."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from functools import partial

import numpy as np
import pytest
from conftest import random_genome as shared_random_genome

from selfcause import library as library_module
from selfcause.core import memo
from selfcause.genomes.checks import GenomeFileError
from selfcause.genomes.files import (
    load_genome,
    parse_genome_text,
    parse_population_text,
    save_genome,
    save_population,
)
from selfcause.genomes.types import Genome, Population
from selfcause.library import (
    Library,
    add_solution,
    cached_simulate,
    default_library,
    genome_digest,
    run_cache,
)
from selfcause.model.sim import Condition

random_genome = partial(shared_random_genome, name=None, centred=True)  # unnamed: names would show


def write_population(path, interference="none", lam=0.0, duration=10.0, size=3, seed=0, fitness=True):
    meta = {"condition": {"interference": interference, "lam": lam, "duration": duration},
            "seed": seed, "generations": 7}
    if fitness:
        meta["fitness"] = [0.5 + i for i in range(size)]
    population = Population([random_genome(seed + i) for i in range(size)], meta=meta)
    save_population(path, population)
    return population


@pytest.fixture
def data_dir(tmp_path):
    folder = tmp_path / "populations"
    folder.mkdir()
    write_population(folder / "squared.json", "squared", 0.5, 20.0, seed=10)
    write_population(folder / "ancestor.json", seed=0)
    write_population(folder / "zeta.json", "sigmoid", 0.5, 10.0, seed=20, fitness=False)
    return folder


@pytest.fixture
def lib(data_dir, tmp_path):
    return Library(data_dir, tmp_path / "home")


def test_shipped_solutions_are_the_first_members_in_paper_order(lib, data_dir):
    solutions = lib.solutions()
    assert [s.id for s in solutions] == ["ancestor", "squared", "zeta"]
    ancestor = solutions[0]
    assert ancestor.source == "shipped"
    assert ancestor.condition == {"interference": "none", "lam": 0.0, "duration": 10.0}
    assert ancestor.fitness == 0.5
    assert "seed 0" in ancestor.provenance
    assert "generations 7" in ancestor.provenance
    assert lib.genome("ancestor") == load_genome(data_dir / "ancestor.json", 0)
    assert lib.get("squared").evolution_duration == 20.0
    assert lib.get("zeta").fitness is None


def test_replicates_follow_their_experiment(lib, data_dir):
    for name in ("squared-r2", "squared-r10", "ancestor-r1", "control"):
        write_population(data_dir / f"{name}.json", seed=3)
    assert [s.id for s in lib.solutions()] == ["ancestor", "ancestor-r1", "control", "squared", "squared-r2",
                                               "squared-r10", "zeta"]


def test_unknown_condition_defaults_to_the_paper_duration(lib, data_dir):
    save_population(data_dir / "bare.json", Population([random_genome(3)]))
    bare = lib.get("bare")
    assert bare.condition is None
    assert bare.evolution_duration == 10.0
    assert bare.condition_text() == "unknown"


def test_a_bad_shipped_file_is_skipped_and_reported(lib, data_dir):
    (data_dir / "broken.json").write_text('{"format": "selfcause.population/1", "genomes": [')
    ids = [s.id for s in lib.solutions()]
    assert "broken" not in ids
    assert "ancestor" in ids
    assert len(lib.problems) == 1
    assert "broken.json" in lib.problems[0]


def test_the_shipped_list_follows_its_files_between_listings(lib, data_dir):
    """The list is kept between calls (Explore asks for it several times per change) but a file
    added, rewritten or removed is seen at the next call."""
    first = lib.solutions()
    assert lib.solutions() == first
    write_population(data_dir / "beta.json", "squared", 0.3, 20.0, seed=40)
    assert "beta" in [s.id for s in lib.solutions()]
    before = lib.get("zeta").condition
    write_population(data_dir / "zeta.json", "squared", 0.25, 20.0, seed=20, size=4)
    assert lib.get("zeta").condition != before
    assert lib.get("zeta").condition["lam"] == 0.25
    (data_dir / "beta.json").unlink()
    assert "beta" not in [s.id for s in lib.solutions()]
    (data_dir / "ancestor.json").write_text("{ not json")
    assert "ancestor" not in [s.id for s in lib.solutions()]
    assert lib.problems


def test_unknown_id_is_a_lookup_error_with_one_line():
    with pytest.raises(LookupError, match="no solution called 'nope'"):
        Library("/nonexistent", "/nonexistent-home").get("nope")


def test_added_solution_survives_a_restart(lib, data_dir, tmp_path):
    genome = random_genome(42, name="mine")
    sid = lib.add_solution(genome, source="evolved", provenance={"job": "j-1", "seed": 9},
                           condition={"interference": "squared", "lam": 0.5, "duration": 20}, fitness=1.25)
    assert sid.startswith("evolved-")
    again = Library(data_dir, tmp_path / "home")  # a new process would build a new one
    solution = again.get(sid)
    assert (solution.name, solution.source, solution.fitness) == ("mine", "evolved", 1.25)
    assert solution.condition == {"interference": "squared", "lam": 0.5, "duration": 20.0}
    assert "job j-1" in solution.provenance
    stored = again.genome(sid)
    assert np.array_equal(stored.weights, genome.weights)
    assert np.array_equal(stored.tau, genome.tau)
    index = json.loads((tmp_path / "home" / "library" / "index.json").read_text())
    assert index["format"] == library_module.INDEX_FORMAT
    assert [r["id"] for r in index["solutions"]] == [sid]
    # shipped first, then user solutions
    assert [s.id for s in again.solutions()][-1] == sid


def test_a_lost_or_damaged_index_is_rebuilt_from_the_files(lib, tmp_path):
    first = lib.add_solution(random_genome(1), source="uploaded", provenance="by hand")
    second = lib.add_solution(random_genome(2), source="evolved")
    index = tmp_path / "home" / "library" / "index.json"
    index.write_text("{not json")
    assert {first, second} <= {s.id for s in lib.solutions()}
    index.unlink()
    assert {first, second} <= {s.id for s in lib.solutions()}
    assert index.exists()


def test_a_bad_upload_names_the_problem_and_stores_nothing(lib, tmp_path):
    bad = json.dumps({"format": "selfcause.genome/1", "tau": [1.0] * 9, "bias": [0.0] * 10,
                      "weights": [[0.0] * 10] * 10})
    with pytest.raises(GenomeFileError, match=r"bad\.json: tau: expected a list of 10 numbers"):
        lib.add_upload(bad.encode(), "bad.json")
    with pytest.raises(GenomeFileError, match="not valid JSON"):
        lib.add_upload(b"\x00\x01", "junk.json")
    with pytest.raises(GenomeFileError, match="too large"):
        lib.add_upload(b" " * (library_module.MAX_UPLOAD_BYTES + 1), "big.json")
    store = tmp_path / "home" / "library"
    assert not list(store.glob("*.json")) if store.exists() else True
    assert all(s.source == "shipped" for s in lib.solutions())


def test_an_uploaded_population_is_stored_whole_under_its_file_name(lib, tmp_path):
    population = write_population(tmp_path / "pop.json", "sinusoidal", 0.5, 20.0, size=4, seed=5)
    sid = lib.add_upload((tmp_path / "pop.json").read_bytes(), "pop.json")
    solution = lib.get(sid)
    assert solution.source == "uploaded"
    assert solution.name == "pop"
    assert solution.members == 4
    assert solution.kind == "population"
    assert solution.condition["interference"] == "sinusoidal"
    assert solution.fitness == 0.5
    assert "uploaded as pop.json" in solution.provenance
    assert np.array_equal(lib.genome(sid).weights, population[0].weights)
    assert np.array_equal(lib.genome(sid, member=3).weights, population[3].weights)
    assert np.array_equal(lib.population(sid).arrays()[2], population.arrays()[2])


def test_a_population_is_listed_under_its_own_name(lib, tmp_path):
    meta = {"name": "my squared run", "condition": {"interference": "squared", "lam": 0.5, "duration": 20.0}}
    save_population(tmp_path / "p.json", Population([random_genome(1, name="first"), random_genome(2)],
                                                    meta=meta))
    sid = lib.add_upload((tmp_path / "p.json").read_bytes(), "p.json")
    assert lib.get(sid).name == "my squared run"  # not member 0's name "first"


def test_upload_then_download_gives_back_the_same_population(lib, tmp_path):
    """Every member, their names, and the file's metadata survive the round trip; the download is named."""
    meta = {"name": "classroom run", "condition": {"interference": "squared", "lam": 0.5, "duration": 20.0},
            "seed": 3, "generations": 40, "note": "made in class", "fitness": [1.5, 2.5, 3.5, 4.5]}
    original = Population([random_genome(20 + i, name=f"kid-{i}") for i in range(4)], meta=meta)
    save_population(tmp_path / "in.json", original)
    sid = lib.add_upload((tmp_path / "in.json").read_bytes(), "in.json")
    name, text = lib.export(sid)
    assert name == "classroom-run.json"
    back = parse_population_text(text)
    assert back == original
    assert back.meta == original.meta
    assert [g.name for g in back] == [f"kid-{i}" for i in range(4)]


def test_a_genome_file_round_trips_as_a_genome_file(lib, tmp_path):
    base = random_genome(31)
    genome = Genome.from_arrays(base.tau, base.bias, base.weights, name="solo",
                                meta={"condition": {"interference": "sigmoid", "lam": 0.5, "duration": 10.0}})
    text = json.dumps(genome.to_json_dict())
    sid = lib.add_upload(text.encode(), "solo.json")
    solution = lib.get(sid)
    assert solution.kind == "genome"
    assert solution.members == 1
    assert solution.name == "solo"
    assert solution.condition["interference"] == "sigmoid"
    name, out = lib.export(sid)
    assert name == "solo.json"
    assert json.loads(out)["format"] == "selfcause.genome/1"
    assert np.array_equal(parse_genome_text(out).weights, genome.weights)


def test_the_same_content_uploaded_twice_is_one_entry(lib, tmp_path):
    write_population(tmp_path / "pop.json", "squared", 0.5, 20.0, size=2, seed=40)
    first = lib.store_upload((tmp_path / "pop.json").read_bytes(), "pop.json")
    again = lib.store_upload((tmp_path / "pop.json").read_bytes(), "copy of pop.json")
    assert first.added
    assert not again.added
    assert again.id == first.id
    assert again.name == "pop"
    assert [s.id for s in lib.solutions()].count(first.id) == 1
    assert len([s for s in lib.solutions() if s.source == "uploaded"]) == 1
    shipped = lib.store_upload((lib.data_dir / "squared.json").read_bytes(), "squared.json")
    assert not shipped.added
    assert shipped.id == "squared"
    assert shipped.source == "shipped"


def test_uploads_can_be_renamed_and_deleted_and_shipped_ones_cannot(lib, tmp_path):
    write_population(tmp_path / "pop.json", size=2, seed=50)
    sid = lib.add_upload((tmp_path / "pop.json").read_bytes(), "pop.json")
    renamed = lib.rename(sid, "  the  best   one ")
    assert renamed.name == "the best one"
    assert renamed.id == sid
    assert lib.export(sid)[0] == "the-best-one.json"
    assert parse_population_text(lib.export(sid)[1]).meta["name"] == "the best one"
    (lib.store_dir / "index.json").unlink()  # the name is in the file too: a rebuilt index keeps it
    assert Library(lib.data_dir, lib.home).get(sid).name == "the best one"
    with pytest.raises(ValueError, match="name: give a name"):
        lib.rename(sid, "   ")
    with pytest.raises(ValueError, match="at most 80"):
        lib.rename(sid, "x" * 81)
    with pytest.raises(ValueError, match="shipped"):
        lib.rename("squared", "mine now")
    lib.remove(sid)
    assert sid not in {s.id for s in lib.solutions()}
    assert not (lib.store_dir / f"{sid}.json").exists()
    with pytest.raises(LookupError):
        lib.rename(sid, "gone")


def test_an_index_written_before_still_reads(lib, tmp_path):
    """A user's library from before (genome files, records without members/kind/digest) keeps working."""
    genome = random_genome(60)
    store = tmp_path / "home" / "library"
    store.mkdir(parents=True)
    record = {"id": "uploaded-0123abcd", "name": "old one", "source": "uploaded",
              "condition": {"interference": "squared", "lam": 0.5, "duration": 20.0}, "fitness": 1.25,
              "provenance": "uploaded as old.json on 2025-01-01", "added": "2025-01-01T00:00:00Z"}
    old_file = Genome.from_arrays(genome.tau, genome.bias, genome.weights, name="old one",
                                  meta={"library": record})
    save_genome(store / "uploaded-0123abcd.json", old_file)
    index = {"format": "selfcause.library/1", "solutions": [dict(record, file="uploaded-0123abcd.json")]}
    (store / "index.json").write_text(json.dumps(index))
    old = lib.get("uploaded-0123abcd")
    assert old.name == "old one"
    assert old.members == 1
    assert old.kind == "genome"
    assert old.condition["interference"] == "squared"
    assert old.fitness == 1.25
    assert np.array_equal(lib.genome(old).weights, genome.weights)
    assert lib.digest(old) == library_module.content_digest(genome)
    assert lib.store_upload(json.dumps(genome.to_json_dict()).encode(), "again.json").id == old.id
    assert lib.rename(old.id, "renamed old").name == "renamed old"


def test_a_member_download_keeps_the_populations_condition(lib, tmp_path):
    write_population(tmp_path / "pop.json", "squared", 0.5, 20.0, size=2, seed=70)
    sid = lib.add_upload((tmp_path / "pop.json").read_bytes(), "pop.json")
    member = json.loads(lib.genome_json(sid))
    assert member["condition"] == {"interference": "squared", "lam": 0.5, "duration": 20.0}


def test_download_text_is_a_valid_genome_file(lib):
    text = lib.genome_json("squared")
    genome = parse_genome_text(text)
    assert genome.name == "squared"
    assert json.loads(text)["condition"]["interference"] == "squared"
    assert np.array_equal(genome.weights, lib.genome("squared").weights)


def test_remove_deletes_user_solutions_only(lib):
    sid = lib.add_solution(random_genome(3))
    lib.remove(sid)
    assert sid not in {s.id for s in lib.solutions()}
    with pytest.raises(ValueError, match="shipped"):
        lib.remove("ancestor")


def test_concurrent_adds_all_land_in_the_index(lib):
    ids: list[str] = []
    threads = [threading.Thread(target=lambda i=i: ids.append(lib.add_solution(random_genome(i))))
               for i in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(set(ids)) == 6
    assert set(ids) <= {s.id for s in lib.solutions()}


def test_bad_arguments_to_add_solution_are_refused(lib):
    with pytest.raises(GenomeFileError):
        lib.add_solution("not a genome")
    with pytest.raises(ValueError, match="source"):
        lib.add_solution(random_genome(1), source="shipped")


def test_default_library_follows_the_environment(monkeypatch, data_dir, tmp_path):
    monkeypatch.setenv("SELFCAUSE_DATA", str(data_dir))
    monkeypatch.setenv("SELFCAUSE_HOME", str(tmp_path / "elsewhere"))
    lib = default_library()
    assert lib.data_dir == data_dir
    assert lib.home == tmp_path / "elsewhere"
    sid = add_solution(random_genome(8), source="evolved", provenance="job 3")
    assert (tmp_path / "elsewhere" / "library" / f"{sid}.json").is_file()
    monkeypatch.delenv("SELFCAUSE_HOME")
    assert default_library().home == library_module.repo_root() / "var"


def test_cached_simulate_remembers_runs(lib):
    genome = lib.genome("ancestor")
    condition = Condition("squared", 0.5, 2.0)
    library_module.clear_run_cache()
    first = cached_simulate(genome, "clock", condition)
    assert cached_simulate(genome, "clock", condition) is first
    assert cached_simulate(genome, "clock", condition.with_(lam=0.25)) is not first
    assert cached_simulate(genome, [(1.0, 2.0)], condition).lights.shape == (1, 2)
    assert genome_digest(genome) == genome_digest(Genome.from_arrays(genome.tau, genome.bias, genome.weights))


def test_the_run_cache_is_bounded(monkeypatch, lib):
    monkeypatch.setattr(run_cache, "RUN_CACHE_ENTRIES", 2)
    library_module.clear_run_cache()
    genome = lib.genome("ancestor")
    for lam in (0.1, 0.2, 0.3):
        cached_simulate(genome, [(1.0, 1.0)], Condition("none", lam, 0.5))
    assert len(run_cache._RUNS) == 2


def test_what_is_derived_from_a_run_is_remembered_with_it_and_goes_with_it(lib):
    import gc

    from selfcause import figures

    library_module.clear_run_cache()
    genome = lib.genome("squared")
    run = cached_simulate(genome, "clock", Condition("squared", 0.5, 3.0))
    calls = []
    assert memo.derived(run, "k", lambda: calls.append(1) or 7) == 7
    assert memo.derived(run, "k", lambda: calls.append(1) or 8) == 7
    assert calls == [1]
    # figures of the same run share their lines, and they cannot be changed in place
    first = figures.arena_figure(run, focus=0, t=1.0, as_dict=True)
    again = figures.arena_figure(run, focus=3, t=2.5, as_dict=True)
    assert again["data"][0]["x"] is first["data"][0]["x"]
    assert again["data"][0]["line"]["width"] != first["data"][0]["line"]["width"]  # the focus still counts
    with pytest.raises(ValueError, match="read-only"):
        first["data"][0]["x"][0] = 99.0
    # another run (λ changed) has lines of its own, equal to the lines drawn without any memory
    other = cached_simulate(genome, "clock", Condition("squared", 0.25, 3.0))
    fresh = figures.arena_figure(other, as_dict=True)
    memo._DERIVED.pop(id(other))
    remade = figures.arena_figure(other, as_dict=True)
    np.testing.assert_array_equal(fresh["data"][5]["y"], remade["data"][5]["y"])
    assert fresh["layout"]["images"] == remade["layout"]["images"]
    # the memory goes with the run
    key = id(run)
    library_module.clear_run_cache()
    del run, first, again
    gc.collect()
    assert key not in memo._DERIVED


def test_library_and_figures_never_import_dash():
    code = "import sys, selfcause.library, selfcause.figures; sys.exit('dash' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_a_study_exhibit_is_listed_first_for_teaching(tmp_path):
    """A study's avoider that reaches 10 or more lights (data/studies/NAME/exhibits) comes before all."""
    import shutil

    from selfcause.genomes.files import load_population, save_population
    from selfcause.genomes.types import Population
    from selfcause.library import Library

    root = tmp_path / "data"
    shutil.copytree("data/populations", root / "populations")
    (root / "studies" / "mine" / "exhibits").mkdir(parents=True)
    genome = load_population("data/populations/sigmoid.json")[0]
    meta = {"name": "sigmoid avoids-left, lam=0.95 (seed 3)", "study_exhibit": True, "teaching": True,
            "experiment": "study exhibit", "fitness": [1.0],
            "condition": {"interference": "sigmoid", "lam": 0.95, "duration": 10.0}}
    save_population(root / "studies" / "mine" / "exhibits" / "sigmoid-lam0.95-avoids.json",
                    Population([genome], meta))
    solutions = Library(root / "populations", tmp_path / "home").solutions()
    assert solutions[0].name == "sigmoid avoids-left, lam=0.95 (seed 3)"
    assert "mine/exhibits/sigmoid-lam0.95-avoids.json" in solutions[0].provenance
    assert solutions[1].id == "ancestor"
