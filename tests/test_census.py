"""The census: strategy measures on constructed runs, the labelling rules, and `selfcause census`."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from selfcause.analysis.strategies import (
    StrategyMeasures,
    below_threshold_share,
    lights_reached,
    mean_psi,
    orbit_counts,
    strategy_measures,
)
from selfcause.census import (
    CENSUS_COLUMNS,
    LABELS,
    label_counts,
    labels_for,
    read_census,
)
from selfcause.census.runs import census_rows
from selfcause.evolution.evolve import EvolveConfig, evolve
from selfcause.genomes.files import load_genome, load_population
from selfcause.genomes.types import Genome
from selfcause.kernels import RECORD_COLUMNS
from selfcause.library import Library
from selfcause.library.exhibits import exhibits, write_exhibits
from selfcause.model.sim import Condition, Trajectories, simulate

ROOT = Path(__file__).resolve().parent.parent
ANCESTOR = ROOT / "data" / "populations" / "ancestor.json"

pytestmark = pytest.mark.slow  # its fixture evolves and censuses a small sweep (about 15 s in all)


def constructed_run(motor_left, motor_right, psi_left=None, psi_right=None, *, t_end=50.0, final=None):
    """A Trajectories of n lights whose recorded motors and ψ are the given (n, samples) arrays."""
    motor_left, motor_right = np.atleast_2d(motor_left), np.atleast_2d(motor_right)
    n, samples = motor_left.shape
    data = np.zeros((n, samples, len(RECORD_COLUMNS)))
    data[:, :, 0] = np.linspace(0.0, t_end, samples)
    col = RECORD_COLUMNS.index
    data[:, :, col("motor_left")] = motor_left
    data[:, :, col("motor_right")] = motor_right
    if psi_left is not None:
        data[:, :, col("psi_left")] = psi_left
        data[:, :, col("psi_right")] = psi_right
    lights = np.zeros((n, 2))
    final = np.zeros((n, 3)) if final is None else np.asarray(final, dtype=float)
    return Trajectories(
        Condition("sigmoid", 0.5, t_end), lights, np.arange(1, n + 1), data, np.zeros(n), final
    )


# --- measures on constructed runs ---------------------------------------------------------------


def test_below_threshold_share_counts_only_the_window_and_the_side():
    t = np.linspace(0, 50, 5001)
    # |m_L| = 0.3 (below) from t = 35 on, 0.9 before; the window 20..50 holds 1501 + 1500 samples
    left = np.where(t >= 35, -0.3, 0.9)
    right = np.full_like(t, 0.49)
    run = constructed_run([left, left], [right, right])
    inside = (t >= 20 - 1e-9) & (t <= 50 + 1e-9)
    expected = np.mean(np.abs(left[inside]) < 0.5)
    assert below_threshold_share(run, "left") == pytest.approx(expected)
    assert 0.49 < expected < 0.51
    assert below_threshold_share(run, "right") == 1.0
    assert below_threshold_share(run, "left", window=(40, 50)) == 1.0


def test_exactly_the_threshold_is_not_below_it():
    run = constructed_run(np.full(101, 0.5), np.full(101, -0.5))
    assert below_threshold_share(run, "left") == 0.0
    assert below_threshold_share(run, "right") == 0.0


def test_mean_psi_pools_lights_within_the_window():
    t = np.linspace(0, 50, 501)
    psi_a = np.where(t >= 20, 1.0, 7.0)  # outside the window it must not count
    psi_b = np.where(t >= 20, 0.0, 7.0)
    run = constructed_run(np.zeros((2, 501)), np.zeros((2, 501)), [psi_a, psi_b], [psi_b, psi_b])
    assert mean_psi(run, "left") == pytest.approx(0.5)
    assert mean_psi(run, "right") == pytest.approx(0.0)


def test_a_window_after_the_run_is_refused():
    run = constructed_run(np.zeros(11), np.zeros(11), t_end=10.0)
    with pytest.raises(ValueError, match="window"):
        below_threshold_share(run, "left")


def test_lights_reached_counts_final_distances_below_half():
    final = [[0.49, 0, 0], [0, 0.5, 0], [3, 0, 0]]  # distances 0.49, 0.5, 3 from the origin lights
    run = constructed_run(np.zeros((3, 5)), np.zeros((3, 5)), final=final)
    assert lights_reached(run) == 1


def test_orbit_counts_follow_the_classifier():
    n = 400
    forward, backward = np.full(n, 0.3), np.full(n, -0.3)
    mixed = np.where(np.arange(n) % 2 == 0, 0.3, -0.3)
    # motors: m_L = m_R = value/2, so m_L + m_R is the speed; robot at the origin, the light there too
    run = constructed_run(np.stack([forward, backward, mixed]) / 2, np.stack([forward, backward, mixed]) / 2)
    assert orbit_counts(run) == (0, 1, 1, 1)


def test_a_genome_with_no_weights_stands_still_and_avoids_on_both_sides():
    """All weights 0: every state stays 0, so m = o(0) = 0 on both sides, the robot never moves."""
    still = Genome.from_arrays(np.ones(10), np.zeros(10), np.zeros((10, 10)))
    m = strategy_measures(still, Condition("sigmoid", 0.5, 10.0))
    assert (m.reached, m.reached_without_left, m.reached_without_right) == (0, 0, 0)
    assert m.below_threshold_left == 1.0
    assert m.below_threshold_right == 1.0
    # ψ = 1/(1 + e^(−50(0 − 0.5))) = 1/(1 + e^25) at m = 0
    assert m.psi_left == pytest.approx(1 / (1 + np.exp(25)), rel=1e-9)
    assert m.orbits == (12, 0, 0, 0)
    assert (m.bias_0, m.bias_1) == (0.0, 0.0)
    assert labels_for(m, (0.0, 0.0)) == ["avoids-left", "avoids-right"]


def test_measures_of_the_shipped_squared_solution_match_its_lesion_runs():

    genome = load_genome(ROOT / "data" / "populations" / "squared.json")
    condition = Condition("squared", 0.5, 20.0)
    m = strategy_measures(genome, condition)
    no_left = simulate(genome, "clock", condition.with_(lesions=frozenset({"interference-left"})))
    assert m.reached_without_left == int(np.sum(no_left.final_distance < 0.5))
    assert m.fitness == pytest.approx(simulate(genome, "clock", condition).mean_fitness, abs=1e-12)


# --- the rules ------------------------------------------------------------------------------------


def measures(**changes) -> StrategyMeasures:
    base = dict(
        fitness=1.0,
        reached=12,
        reached_without_left=12,
        reached_without_right=12,
        below_threshold_left=0.5,
        below_threshold_right=0.5,
        psi_left=0.5,
        psi_right=0.5,
        orbits=(0, 12, 0, 0),
        bias_0=-3.0,
        bias_1=-3.0,
    )
    return StrategyMeasures(**{**base, **changes})


@pytest.mark.parametrize(
    ("changes", "expected"),
    [
        ({}, []),
        ({"below_threshold_left": 0.99}, ["avoids-left"]),
        ({"below_threshold_left": 0.9899}, []),
        ({"below_threshold_right": 1.0}, ["avoids-right"]),
        ({"reached_without_left": 6}, ["needs-interference-left"]),
        ({"reached_without_left": 7}, []),
        ({"reached": 10, "reached_without_right": 0}, ["needs-interference-right"]),
        ({"reached": 9, "reached_without_right": 0}, []),
        ({"bias_0": -2.0, "bias_1": -2.0}, ["raised-input-biases"]),
        ({"bias_0": -2.0, "bias_1": -2.0001}, []),
        ({"orbits": (8, 2, 2, 0)}, ["two-orbit-types"]),
        ({"orbits": (0, 2, 0, 10)}, ["two-orbit-types"]),
        ({"orbits": (9, 1, 2, 0)}, []),
        ({"orbits": (2, 10, 0, 0)}, []),  # "no orbit" is not an orbit class
        ({"reached_without_left": 6, "reached_mean_left": 10},
         ["needs-interference-left", "needs-only-mean-left"]),
        ({"reached_without_left": 6, "reached_mean_left": 9}, ["needs-interference-left"]),
        ({"reached_without_left": 7, "reached_mean_left": 12}, []),  # needs-only-mean needs needs-...
        ({"reached_without_left": 0, "reached_without_right": 0, "reached_mean_left": 12,
          "reached_mean_right": 11}, ["needs-interference-left", "needs-interference-right",
                                      "needs-only-mean-left", "needs-only-mean-right"]),
    ],
)
def test_labels_follow_the_readme_rules(changes, expected):
    assert labels_for(measures(**changes), ancestor_bias=(-3.0, -3.0)) == expected


def test_raised_biases_need_an_ancestor():
    assert labels_for(measures(bias_0=5.0, bias_1=5.0), ancestor_bias=None) == []


# --- census of real runs, and the command ----------------------------------------------------------


@pytest.fixture(scope="module")
def small_sweep(tmp_path_factory):
    """A sweep-shaped folder of three short runs: two from the shipped ancestor, one from random."""
    root = tmp_path_factory.mktemp("sweep")
    configs = [
        EvolveConfig("sigmoid", 0.5, 1.0, 3, seed=1, start=ANCESTOR),
        EvolveConfig("squared", 0.5, 2.0, 3, seed=2, start=ANCESTOR),
        EvolveConfig("none", 0.0, 1.0, 2, seed=3),
    ]
    for c in configs:
        evolve(c, root / "runs" / f"{c.interference}-lam{c.lam:g}-T{c.duration:g}-s{c.seed}")
    (root / "runs" / "unfinished").mkdir()
    return root


def run_cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "selfcause.cli", "census", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_census_command_classifies_each_run_in_its_own_condition(small_sweep, tmp_path):
    out, genomes, shown = tmp_path / "census.csv", tmp_path / "genomes.json", tmp_path / "exhibits"
    report = tmp_path / "findings.md"
    result = run_cli(
        small_sweep, "--out", out, "--genomes", genomes, "--exhibits", shown, "--findings", report
    )
    assert result.returncode == 0, result.stderr
    assert "3 runs" in result.stderr
    assert "skipped 1 unfinished" in result.stderr
    with Path(out).open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == CENSUS_COLUMNS
    assert [r["run"] for r in rows] == [
        f"{small_sweep.name}/{r}" for r in ("none-lam0-T1-s3", "sigmoid-lam0.5-T1-s1", "squared-lam0.5-T2-s2")
    ]
    assert [r["condition"] for r in rows] == ["ancestor", "sigmoid", "squared"]
    assert [r["ancestor"] for r in rows] == ["random", "ancestor", "ancestor"]
    ancestor_bias = tuple(load_genome(ANCESTOR).bias[:2])
    population = load_population(genomes)
    for i, row in enumerate(rows):
        run = small_sweep / "runs" / row["run"].split("/")[1]
        best = load_genome(run / "best.json")
        assert row["genome_file"] == "genomes.json"
        assert int(row["genome_index"]) == i
        np.testing.assert_array_equal(population[i].weights, best.weights)
        condition = Condition(row["interference"], float(row["lam"]), float(row["duration"]))
        m = strategy_measures(best, condition)
        assert float(row["fitness"]) == m.fitness
        assert int(row["reached"]) == m.reached
        assert float(row["below_threshold_left"]) == m.below_threshold_left
        bias = None if row["ancestor"] == "random" else ancestor_bias
        assert row["labels"] == ";".join(labels_for(m, bias))
        _check_mean_columns(row, best, condition, bias)
    # the exhibits are library solutions, in their own condition
    frame = read_census(out)
    text = report.read_text()
    assert "| sigmoid | 1 |" in text
    assert "| squared | 1 |" in text
    assert "the ancestor reaches all 12 lights" in text
    assert sorted(p.stem for p in shown.glob("*.json")) == sorted(
        f"{e['condition']}-{e['label']}" for e in exhibits(frame)
    )


def _check_mean_columns(row, best, condition, ancestor_bias):
    """The mean-replay columns recomputed here from their definitions (README, 'What evolution finds')."""
    from selfcause.analysis.strategies import motor_profile
    from selfcause.model.sim import Replay

    for side in ("left", "right"):
        run = simulate(best, "clock", condition.with_(replays=(Replay(side, "mean"),)))
        assert int(row[f"reached_mean_{side}"]) == int((run.final_distance < 0.5).sum())
    intact = simulate(best, "clock", condition)
    for i, side in enumerate(("left", "right")):
        expected = -condition.lam * 5.0 * intact.column(f"psi_{side}").mean()
        assert float(row[f"expected_shift_{i}"]) == pytest.approx(expected, abs=1e-12)
        if ancestor_bias is None:
            assert row[f"bias_shift_{i}"] == ""
        else:
            assert float(row[f"bias_shift_{i}"]) == pytest.approx(best.bias[i] - ancestor_bias[i], abs=1e-12)
        long = simulate(best, "clock", condition.with_(duration=50.0))
        motor = np.abs(long.column(f"motor_{side}")[:, 2000:5001]) >= 0.5
        crossings = np.mean([np.count_nonzero(np.diff(light.astype(int))) for light in motor]) / 30.0
        assert float(row[f"crossings_{side}"]) == pytest.approx(crossings, abs=1e-12)
    if ancestor_bias is None:
        assert row["ancestor_crossings_left"] == ""
    else:
        profile = motor_profile(load_genome(ANCESTOR))
        assert float(row["ancestor_crossings_left"]) == profile.crossings_left
        assert float(row["ancestor_below_threshold_right"]) == profile.below_threshold_right


def test_census_parquet_equals_csv(small_sweep, tmp_path):
    assert run_cli(small_sweep, "--out", tmp_path / "c.csv").returncode == 0
    assert run_cli(small_sweep, "--out", tmp_path / "c.parquet").returncode == 0
    a, b = read_census(tmp_path / "c.csv"), read_census(tmp_path / "c.parquet")
    assert list(a.columns) == list(b.columns) == list(CENSUS_COLUMNS)
    np.testing.assert_allclose(a["fitness"], b["fitness"], rtol=0, atol=0)
    # without --genomes, genome_file points at each run's best.json, relative to the table
    assert (tmp_path / a["genome_file"][1]).resolve() == (
        small_sweep / "runs" / a["run"][1].split("/")[1] / "best.json"
    )


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["{missing}", "--out", "{tmp}/c.csv"], "no such folder"),
        (["{unfinished}", "--out", "{tmp}/c.csv"], "neither a run folder"),
        (["{sweep}", "--out", "{tmp}/c.txt"], "expected a .csv or .parquet"),
        (["{sweep}", "--out", "{tmp}/nowhere/c.csv"], "does not exist"),
        (["{sweep}", "--out", "{tmp}/c.csv", "--ancestor", "{other}"], "matches no --ancestor"),
        (["{sweep}", "--out", "{tmp}/c.csv", "--ancestor", "{missing}"], "--ancestor"),
    ],
)
def test_bad_census_input_is_one_line_and_writes_nothing(small_sweep, tmp_path, args, says):
    other = ROOT / "data" / "populations" / "squared.json"
    fill = {
        "missing": tmp_path / "missing",
        "tmp": tmp_path,
        "sweep": small_sweep,
        "unfinished": small_sweep / "runs" / "unfinished",
        "other": other,
    }
    result = run_cli(*[a.format(**fill) for a in args])
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert says in lines[0]
    assert "Traceback" not in result.stderr
    assert not list(tmp_path.glob("*.csv"))


def test_label_counts_list_every_label_for_every_condition(small_sweep):
    runs = sorted((small_sweep / "runs").glob("*-s*"))
    rows, _ = census_rows(runs, [ANCESTOR])
    import pandas as pd

    counts = label_counts(pd.DataFrame(rows))
    assert {c["condition"] for c in counts} == {"ancestor", "sigmoid", "squared"}
    assert len(counts) == 3 * len(LABELS)
    assert all(c["total"] == 1 for c in counts)


def test_census_runs_and_exhibits_open_through_the_library(small_sweep, tmp_path, monkeypatch):
    home = tmp_path / "home"
    sweep = home / "sweeps" / "mine"
    sweep.mkdir(parents=True)
    # the sweep's runs lie elsewhere: their genomes go beside the table (a census opens genomes only there)
    made = run_cli(small_sweep, "--out", sweep / "census.csv", "--genomes", sweep / "genomes.json")
    assert made.returncode == 0, made.stderr
    data = tmp_path / "data"
    (data / "populations").mkdir(parents=True)
    assert (
        run_cli(
            small_sweep, "--out", tmp_path / "c.csv", "--exhibits", data / "census" / "exhibits"
        ).returncode
        == 0
    )
    lib = Library(data / "populations", home)
    solution = lib.get("census.mine.1")
    assert solution.condition == {"interference": "sigmoid", "lam": 0.5, "duration": 1.0}
    np.testing.assert_array_equal(
        lib.genome(solution).bias,
        load_genome(small_sweep / "runs" / "sigmoid-lam0.5-T1-s1" / "best.json").bias,
    )
    for bad in ("census.mine.99", "census.nope.0", "census.mine"):
        with pytest.raises(LookupError, match="census"):
            lib.get(bad)
    listed = [s for s in lib.solutions() if s.path.startswith(str(data / "census"))]
    assert listed
    assert all("(seed" in s.name for s in listed)


def test_findings_of_a_census_from_another_ancestor_describe_its_own_groups():
    """A sweep from another ancestor and mutation: the main census is its runs, not an empty table."""
    from selfcause.census.report import findings, main_group

    shipped = read_census(ROOT / "data" / "census" / "census.csv")
    runs = shipped[(shipped["ancestor"] == "ancestor") & np.isclose(shipped["mutation"], 0.04)]
    frame = runs.groupby("condition").head(2).copy()
    frame["ancestor"] = "my-start"
    frame["mutation"] = 0.1
    frame.loc[frame["condition"] == "control", "generations"] = 300
    assert main_group(frame) == ("my-start", 0.1)
    text = findings(frame)
    assert "none generations" not in text
    assert text.startswith("Label counts in the main census: runs from the ancestor my-start with "
                           "mutation 0.1 (300, 4000 generations):")
    assert "ancestors from random" not in text
    table = [line for line in text.splitlines() if line.startswith("| ") and "runs" not in line]
    assert [line.split(" | ")[0][2:] for line in table] == ["control", "sigmoid", "squared", "sinusoidal"]
    assert all(line.split(" | ")[1] == "2" for line in table)
    assert "- **the ancestor reaches all 12 lights**: no ancestor runs in this census." in text
    assert "of 2 runs" in text or "(0 of 2)" in text
    assert "by mutation size" not in text
    assert "by ancestor" not in text

    studies = frame.copy()
    studies.loc[studies.index[studies["condition"] == "squared"][:1], "mutation"] = 0.2
    text = findings(studies)
    assert "Squared by mutation size (from the ancestor my-start):" in text
    assert "Sigmoid by mutation size" not in text


PSI = "0.5*(1 + tanh(20*(abs(m) - 0.3)))"


def test_a_custom_psi_run_is_censused_in_its_own_condition(tmp_path):
    """A run under a typed ψ(m): its row records the expression, its measures use it, its exhibit
    file has a safe name and the exhibit opens in the same custom condition."""
    runs = tmp_path / "custom-sweep"
    config = EvolveConfig("custom", 0.5, 1.0, 3, seed=4, start=ANCESTOR, psi=PSI)
    evolve(config, runs / "runs" / "custom-s4")
    out, shown = tmp_path / "census.csv", tmp_path / "exhibits"
    result = run_cli(runs, "--out", out, "--exhibits", shown, "--findings", tmp_path / "f.md")
    assert result.returncode == 0, result.stderr
    frame = read_census(out)
    (row,) = frame.to_dict("records")
    assert row["interference"] == "custom"
    assert row["psi"] == PSI
    assert row["condition"] == f"custom: {PSI}"
    best = load_genome(runs / "runs" / "custom-s4" / "best.json")
    m = strategy_measures(best, Condition("custom", 0.5, 1.0, psi=PSI))
    assert row["fitness"] == m.fitness
    assert row["psi_left"] == m.psi_left
    built_in = strategy_measures(best, Condition("sigmoid", 0.5, 1.0))
    assert row["psi_left"] != built_in.psi_left  # the expression, not a built-in ψ, was used
    # its exhibit (a label set by hand here: three generations earn none) has a file-safe name
    frame.loc[0, "labels"] = "two-orbit-types"
    files = write_exhibits(frame, tmp_path, shown)
    assert [p.parent for p in files] == [shown]
    assert files[0].name.startswith("custom-")
    exhibit = load_population(files[0])
    assert exhibit.meta["condition"] == {"interference": "custom", "lam": 0.5, "duration": 1.0, "psi": PSI}


def test_a_table_written_before_custom_psi_reads_with_an_empty_psi(tmp_path):
    shipped = (ROOT / "data" / "census" / "census.csv").read_text().splitlines()
    header = shipped[0].split(",")
    i = header.index("psi")
    old = ["," .join(line.split(",")[:i] + line.split(",")[i + 1:]) for line in shipped[:4]]
    path = tmp_path / "old.csv"
    path.write_text("\n".join(old) + "\n")
    frame = read_census(path)
    assert list(frame.columns) == list(CENSUS_COLUMNS)
    assert set(frame["psi"]) == {""}


def test_a_census_recomputed_from_its_own_table_is_the_same_table(small_sweep, tmp_path):
    """--recompute measures every row again from its genome: a fresh census comes out identical."""
    first, genomes = tmp_path / "census.csv", tmp_path / "genomes.json"
    assert run_cli(small_sweep, "--out", first, "--genomes", genomes).returncode == 0
    again = tmp_path / "again.csv"
    result = run_cli("--recompute", first, "--out", again)
    assert result.returncode == 0, result.stderr
    assert "3 of 3 keeping every column they had" in result.stderr
    assert again.read_text() == first.read_text()
    # a table whose row names an ancestor nobody gave: one line, nothing written
    frame = read_census(first)
    frame.loc[1, "ancestor"] = "somebody-else"
    frame.to_csv(tmp_path / "other.csv", index=False)
    bad = run_cli("--recompute", tmp_path / "other.csv", "--out", tmp_path / "never.csv")
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1
    assert "'somebody-else' is none of the --ancestor files" in bad.stderr
    assert not (tmp_path / "never.csv").exists()
    frame = read_census(first)
    frame.loc[0, "genome_file"] = "../../etc/genomes.json"
    frame.to_csv(tmp_path / "escape.csv", index=False)
    bad = run_cli("--recompute", tmp_path / "escape.csv", "--out", tmp_path / "never.csv")
    assert bad.returncode == 2
    assert "is not inside" in bad.stderr
