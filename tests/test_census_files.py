"""What a census reads and writes beside itself: exhibits replace only their own files, a row's genome
opens only from beside its table, and a bad row or a damaged run costs that row or run, not the rest."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from selfcause.census import CensusError, read_census
from selfcause.genomes.files import load_genome
from selfcause.library import Library
from selfcause.library.exhibits import census_solution, write_exhibits

ROOT = Path(__file__).resolve().parent.parent
CENSUS = ROOT / "data" / "census"
SHIPPED_EXHIBITS = CENSUS / "exhibits"


def shipped_bytes() -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(SHIPPED_EXHIBITS.glob("*.json"))}


# --- exhibits write and replace only their own files ---------------------------------------------------


def a_run_folders_files(folder: Path) -> dict[str, bytes]:
    """What a run folder and a user keep beside exhibits: none of it is a census exhibit."""
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "data" / "populations" / "squared.json", folder / "population.json")
    best = json.loads((ROOT / "data" / "populations" / "squared.json").read_text())["genomes"][0]
    (folder / "best.json").write_text(json.dumps(best))
    (folder / "checkpoint.json").write_text('{"format": "selfcause.checkpoint/1", "generation": 3}\n')
    (folder / "notes.json").write_text('{"mine": "do not delete"}\n')
    (folder / "broken.json").write_text("{not json")
    return {p.name: p.read_bytes() for p in folder.iterdir()}


def test_regenerated_exhibits_are_the_shipped_files_byte_for_byte(tmp_path):
    written = write_exhibits(read_census(CENSUS / "census.csv"), CENSUS, tmp_path / "exhibits")
    assert sorted(p.name for p in written) == sorted(shipped_bytes())
    assert {p.name: p.read_bytes() for p in written} == shipped_bytes()


def test_exhibits_leave_every_other_json_file_in_the_folder_alone(tmp_path):
    folder = tmp_path / "run"
    others = a_run_folders_files(folder)
    written = write_exhibits(read_census(CENSUS / "census.csv"), CENSUS, folder)
    assert {p.name: p.read_bytes() for p in written} == shipped_bytes()
    for name, data in others.items():
        assert (folder / name).read_bytes() == data, name


def test_exhibits_replace_the_stale_exhibits_of_an_earlier_census(tmp_path):
    folder = tmp_path / "exhibits"
    shutil.copytree(SHIPPED_EXHIBITS, folder)
    stale = folder / "sinusoidal-avoids-left.json"  # an exhibit of an earlier census, not earned now
    shutil.copy(folder / "sigmoid-avoids-right.json", stale)
    notes = folder / "notes.json"
    notes.write_text('{"mine": 1}\n')
    write_exhibits(read_census(CENSUS / "census.csv"), CENSUS, folder)
    assert not stale.exists()
    assert notes.read_text() == '{"mine": 1}\n'
    assert {p.name: p.read_bytes() for p in folder.glob("*.json") if p != notes} == shipped_bytes()


def test_an_exhibits_name_held_by_another_file_is_refused_before_anything_is_written(tmp_path):
    folder = tmp_path / "exhibits"
    folder.mkdir()
    mine = folder / "sigmoid-avoids-right.json"
    mine.write_text('{"mine": "not an exhibit"}\n')
    with pytest.raises(CensusError, match=r"sigmoid-avoids-right\.json: exists and is not a census exhibit"):
        write_exhibits(read_census(CENSUS / "census.csv"), CENSUS, folder)
    assert [p.name for p in folder.iterdir()] == [mine.name]
    assert mine.read_text() == '{"mine": "not an exhibit"}\n'


# --- a census row's genome opens only beside its table -------------------------------------------------


def sweep_census(home: Path, rows: int = 3, **changes) -> Path:
    """$SELFCAUSE_HOME/sweeps/x/census.csv: the shipped census's first rows (genomes.json copied
    beside it), with ``changes`` {(row, column): text} written into the CSV as they are."""
    folder = home / "sweeps" / "x"
    folder.mkdir(parents=True)
    shutil.copy(CENSUS / "genomes.json", folder / "genomes.json")
    lines = (CENSUS / "census.csv").read_text().splitlines()[: rows + 1]
    header = lines[0].split(",")
    table = [line.split(",") for line in lines]
    for (row, column), text in changes.get("cells", {}).items():
        table[row + 1][header.index(column)] = text
    (folder / "census.csv").write_text("\n".join(",".join(r) for r in table) + "\n")
    return folder


@pytest.fixture
def library(tmp_path):
    return Library(ROOT / "data" / "populations", tmp_path / "home")


def test_a_row_beside_its_table_opens(library, tmp_path):
    folder = sweep_census(tmp_path / "home")
    (folder / "sub").mkdir()
    shutil.copy(folder / "genomes.json", folder / "sub" / "g.json")
    sweep_census_row(folder, 1, "genome_file", "sub/g.json")
    solution = library.get("census.x.1")
    assert Path(solution.path) == (folder / "sub" / "g.json").resolve()
    expected = load_genome(CENSUS / "genomes.json", 1)
    assert library.genome(solution).weights.tolist() == expected.weights.tolist()


def sweep_census_row(folder: Path, row: int, column: str, text: str) -> None:
    lines = (folder / "census.csv").read_text().splitlines()
    header = lines[0].split(",")
    cells = lines[row + 1].split(",")
    cells[header.index(column)] = text
    lines[row + 1] = ",".join(cells)
    (folder / "census.csv").write_text("\n".join(lines) + "\n")


def outside_genome(tmp_path: Path) -> Path:
    """A genome file outside the census folder: what a hostile table would point at."""
    secret = tmp_path / "elsewhere" / "secret.json"
    secret.parent.mkdir()
    shutil.copy(CENSUS / "genomes.json", secret)
    return secret


@pytest.mark.parametrize("how", ["absolute", "dotdot", "symlink", "symlinked-folder", "missing", "folder"])
def test_a_row_whose_genome_is_not_beside_its_table_is_refused_in_one_line(library, tmp_path, how):
    folder = sweep_census(tmp_path / "home")
    secret = outside_genome(tmp_path)
    name = {"absolute": str(secret), "dotdot": "../../../elsewhere/secret.json", "symlink": "link.json",
            "symlinked-folder": "out/secret.json", "missing": "nothing.json", "folder": "sub"}[how]
    (folder / "link.json").symlink_to(secret)
    (folder / "out").symlink_to(secret.parent, target_is_directory=True)
    (folder / "sub").mkdir()
    sweep_census_row(folder, 2, "genome_file", name)
    with pytest.raises(LookupError) as raised:
        library.get("census.x.2")
    text = str(raised.value)
    assert "\n" not in text
    assert "census x, row 2" in text
    assert "genome_file" in text
    assert library.get("census.x.1").path.endswith("genomes.json")  # the other rows still open


def test_write_exhibits_refuses_a_genome_outside_the_census_folder(tmp_path):
    folder = sweep_census(tmp_path / "home")
    secret = outside_genome(tmp_path)
    frame = read_census(folder / "census.csv")
    frame["genome_file"] = str(secret)
    with pytest.raises(CensusError, match="genome_file"):
        write_exhibits(frame, folder, tmp_path / "exhibits")
    assert not (tmp_path / "exhibits").exists() or not list((tmp_path / "exhibits").iterdir())


def test_census_solution_refuses_a_genome_outside_the_census_folder(library, tmp_path):
    folder = sweep_census(tmp_path / "home")
    sweep_census_row(folder, 0, "genome_file", str(outside_genome(tmp_path)))
    with pytest.raises(LookupError, match="census x, row 0: genome_file"):
        census_solution("census.x.0", library)


# --- a bad row costs that row -------------------------------------------------------------------------


@pytest.mark.parametrize(("column", "text"), [
    ("seed", "nan"), ("genome_index", "nan"), ("lam", "nan"), ("mutation", "inf"), ("duration", "-3"),
    ("genome_index", "999")])
def test_a_bad_census_row_is_a_one_line_lookup_error_naming_the_row(library, tmp_path, column, text):
    folder = sweep_census(tmp_path / "home")
    sweep_census_row(folder, 0, column, text)
    with pytest.raises(LookupError) as raised:
        library.get("census.x.0")
    assert "census x, row 0" in str(raised.value)
    assert "\n" not in str(raised.value)
    assert library.get("census.x.1").condition == {"interference": "none", "lam": 0.5, "duration": 10.0}


@pytest.fixture
def pages(tmp_path, monkeypatch):
    """The Lesions page over the shipped solutions and a sweep census of this test's own."""
    monkeypatch.setenv("SELFCAUSE_DATA", str(ROOT / "data" / "populations"))
    monkeypatch.setenv("SELFCAUSE_HOME", str(tmp_path / "home"))
    from pages_app import _app

    _app()
    from pages import lesions

    return lesions, sweep_census(tmp_path / "home")


@pytest.mark.parametrize(("column", "text"), [("seed", "nan"), ("genome_index", "nan"), ("lam", "nan")])
def test_the_lesions_page_shows_a_message_for_a_bad_census_row_and_keeps_working(pages, column, text):
    from pages_app import find, text_of

    lesions, folder = pages
    sweep_census_row(folder, 0, column, text)
    page = lesions.layout(solution="census.x.0")
    assert "could not be shown" not in text_of(page)
    warning = text_of(find(page, "le-url-message"))
    assert "census x, row 0" in warning
    assert find(page, "le-solution").value == "squared"  # the page opens on its default instead
    out = lesions.update("census.x.0", ["interference-left"], 10, 0.5, "own", 0.5)
    assert "census x, row 0" in text_of(out["message"])
    good = lesions.update("census.x.1", ["interference-left"], 10, 0.5, "own", 0.5)
    assert good["message"] is None
    assert "census.x.1" in good["query"]


@pytest.mark.parametrize(("column", "text"), [("seed", "nan"), ("reached", "3.5"), ("fitness", "inf")])
def test_the_strategies_page_leaves_out_a_bad_census_row_and_shows_the_others(pages, column, text):
    from pages_app import text_of

    from pages import strategies

    _, folder = pages
    sweep_census_row(folder, 0, column, text)
    out = strategies.update("x", [], "any", "larger", "census")
    assert "census row 0" in text_of(out["message"])
    assert column in text_of(out["message"])
    assert [row["row"] for row in out["table"]] == [1, 2]


def test_the_strategies_story_view_leaves_the_hidden_charts_undrawn_and_still_writes_the_url(pages):
    """The census view's charts and tables are drawn when that view is shown, not while hidden."""
    from dash import no_update

    from pages import strategies

    story = strategies.update("x", [], "any", "larger", "story")
    assert all(story[k] is no_update for k in ("counts", "scatter", "table", "profiles"))
    assert story["census_hidden"] is True
    assert story["query"] is not no_update
    shown = strategies.update("x", [], "any", "larger", "census")
    assert shown["counts"] is not no_update
    assert [row["row"] for row in shown["table"]] == [0, 1, 2]


def test_the_lesions_page_never_opens_a_genome_outside_the_census_folder(pages, tmp_path):
    from pages_app import find, text_of

    lesions, folder = pages
    sweep_census_row(folder, 0, "genome_file", str(outside_genome(tmp_path)))
    page = lesions.layout(solution="census.x.0")
    assert "genome_file" in text_of(find(page, "le-url-message"))
    out = lesions.update("census.x.0", ["interference-left"], 10, 0.5, "own", 0.5)
    assert "genome_file" in text_of(out["message"])


# --- selfcause census over damaged runs ---------------------------------------------------------------


def census_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "selfcause.cli", "census", *map(str, args)],
                          capture_output=True, text=True, timeout=600, cwd=cwd)


@pytest.fixture(scope="module")
def sweep_with_damage(tmp_path_factory):
    """A sweep of four short runs from the shipped ancestor: two sound, one whose best.json is cut
    short, one whose checkpoint records λ = NaN."""
    from selfcause.evolution.evolve import EvolveConfig, evolve

    root = tmp_path_factory.mktemp("censused") / "sweep"
    ancestor = ROOT / "data" / "populations" / "ancestor.json"
    for seed in (1, 2, 3, 4):
        evolve(EvolveConfig("sigmoid", 0.5, 1.0, 2, seed=seed, start=ancestor), root / "runs" / f"s{seed}")
    best = root / "runs" / "s2" / "best.json"
    best.write_bytes(best.read_bytes()[:100])
    checkpoint = root / "runs" / "s3" / "checkpoint.json"
    checkpoint.write_text(checkpoint.read_text().replace('"lam":0.5', '"lam":NaN', 1))
    return root


def test_a_census_over_damaged_runs_writes_the_others_and_names_each_damaged_run(sweep_with_damage, tmp_path):
    out = sweep_with_damage / "census.csv"
    result = census_cli(sweep_with_damage, "--out", out, "--exhibits", tmp_path / "exhibits")
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    damaged = [line for line in lines if "damaged run" in line]
    assert len(damaged) == 2
    assert any("s2" in line and "best.json" in line for line in damaged)
    assert any("s3" in line and "lam" in line for line in damaged)
    frame = read_census(out)
    assert list(frame["run"]) == ["sweep/s1", "sweep/s4"]
    assert list(frame["genome_file"]) == ["runs/s1/best.json", "runs/s4/best.json"]
    assert load_genome(sweep_with_damage / frame["genome_file"][1]).tau.shape == (10,)


def test_a_census_of_damaged_runs_only_writes_nothing(sweep_with_damage, tmp_path):
    runs = sweep_with_damage / "runs"
    result = census_cli(runs / "s2", runs / "s3", "--out", tmp_path / "c.csv")
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    assert len([line for line in result.stderr.splitlines() if "damaged run" in line]) == 2
    assert not (tmp_path / "c.csv").exists()


def test_genomes_of_a_census_with_damaged_runs_count_the_written_rows(sweep_with_damage, tmp_path):
    out, genomes = tmp_path / "c.csv", tmp_path / "g.json"
    result = census_cli(sweep_with_damage, "--out", out, "--genomes", genomes)
    assert result.returncode == 1
    frame = read_census(out)
    assert list(frame["genome_index"]) == [0, 1]
    best = load_genome(sweep_with_damage / "runs" / "s4" / "best.json")
    assert load_genome(genomes, 1).weights.tolist() == best.weights.tolist()


def test_a_table_written_away_from_its_runs_says_the_app_cannot_open_them(sweep_with_damage, tmp_path):
    result = census_cli(sweep_with_damage / "runs" / "s1", "--out", tmp_path / "c.csv")
    assert result.returncode == 0, result.stderr
    assert "note: 1 rows' genome_file lie outside" in result.stderr
    assert "--genomes" in result.stderr
