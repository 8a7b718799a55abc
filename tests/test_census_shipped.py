"""The shipped census (data/census) recomputed from its genomes by the README's rules (tests/census_rules.py),
and the README's findings held to the table."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from census_rules import labels, recompute

from selfcause.genomes.files import load_genome, load_population
from selfcause.model.sim import Condition, simulate

ROOT = Path(__file__).resolve().parent.parent
CENSUS = ROOT / "data" / "census"
MAYBE_EMPTY = ("ancestor_bias_0", "ancestor_bias_1", "bias_shift_0", "bias_shift_1",
               "ancestor_below_threshold_left", "ancestor_below_threshold_right", "ancestor_crossings_left",
               "ancestor_crossings_right")
TABLE = pd.read_csv(CENSUS / "census.csv", dtype={"labels": str}, keep_default_na=False,
                    na_values={c: [""] for c in MAYBE_EMPTY})


def test_the_census_is_big_enough_and_every_genome_is_shipped():
    main = TABLE[np.isclose(TABLE["mutation"], 0.04) & (TABLE["ancestor"] == "ancestor")]
    for condition in ("control", "sigmoid", "squared", "sinusoidal"):
        part = main[main["condition"] == condition]
        assert len(part) >= 20, condition
        assert set(part["generations"]) == {4000}
        assert set(part["lam"]) == {0.5}
    for row in TABLE.itertuples():
        assert (CENSUS / row.genome_file).is_file()
    sizes = [p.stat().st_size for p in CENSUS.rglob("*") if p.is_file()]
    assert sum(sizes) < 3_000_000, "data/census stays small (best genomes and the table)"


@pytest.mark.parametrize("index", range(len(TABLE)))
def test_each_row_recomputes_from_its_genome(index):
    row = TABLE.iloc[index]
    m = recompute(row, CENSUS)
    for key, value in m.items():
        assert float(row[key]) == pytest.approx(value, rel=1e-9, abs=1e-12), key
    ancestor = None if row["ancestor"] == "random" else (row["ancestor_bias_0"], row["ancestor_bias_1"])
    assert row["labels"] == ";".join(labels(m, ancestor))
    for i in (0, 1):
        if ancestor is None:
            assert np.isnan(row[f"bias_shift_{i}"])
        else:
            assert row[f"bias_shift_{i}"] == pytest.approx(row[f"bias_{i}"] - ancestor[i], abs=1e-12)


def test_the_ancestor_biases_are_those_of_the_start_populations():
    shipped = load_population(ROOT / "data" / "populations" / "ancestor.json")[0]
    from_shipped = TABLE[TABLE["ancestor"] == "ancestor"]
    assert np.allclose(from_shipped["ancestor_bias_0"], shipped.bias[0], rtol=0, atol=0)
    assert np.allclose(from_shipped["ancestor_bias_1"], shipped.bias[1], rtol=0, atol=0)


def test_every_row_records_its_ancestors_orbit_profile():
    """The ancestor's profile: member 0 of its population on the 12 clock lights, none with λ 0,
    20 ≤ t ≤ 50."""
    starts = {"ancestor": load_population(ROOT / "data" / "populations" / "ancestor.json")[0]}
    for row in TABLE[TABLE["condition"] == "ancestor"].itertuples():
        starts[f"none-lam0-T10-seed{row.seed}"] = load_genome(CENSUS / row.genome_file, int(row.genome_index))
    for name, genome in starts.items():
        rows = TABLE[TABLE["ancestor"] == name]
        if rows.empty:
            continue
        run = simulate(genome, "clock", Condition("none", 0.0, 50.0))
        window = (run.t >= 20 - 1e-9) & (run.t <= 50 + 1e-9)
        for side in ("left", "right"):
            motor = np.abs(run.column(f"motor_{side}")[:, window])
            below = float(np.mean(motor < 0.5))
            crossings = float(np.mean(np.sum((motor[:, 1:] >= 0.5) != (motor[:, :-1] >= 0.5), axis=1)) / 30)
            assert np.allclose(rows[f"ancestor_below_threshold_{side}"], below, rtol=0, atol=1e-15), name
            assert np.allclose(rows[f"ancestor_crossings_{side}"], crossings, rtol=0, atol=1e-12), name
    assert TABLE[TABLE["ancestor"] == "random"]["ancestor_crossings_left"].isna().all()


def test_every_earned_label_has_its_fittest_run_as_an_exhibit():
    files = {p.stem: load_population(p) for p in (CENSUS / "exhibits").glob("*.json")}
    expected = set()
    for condition, part in TABLE.groupby("condition"):
        for label in ("avoids-left", "avoids-right", "needs-interference-left", "needs-interference-right",
                      "needs-only-mean-left", "needs-only-mean-right", "raised-input-biases",
                      "two-orbit-types"):
            earning = part[part["labels"].map(lambda t, lab=label: lab in t.split(";"))]
            if earning.empty:
                continue
            stem = f"{condition}-{label}"
            expected.add(stem)
            best = earning.sort_values(["fitness", "seed"], kind="stable").iloc[0]
            exhibit = files[stem]
            assert exhibit.meta["run"] == best["run"]
            assert exhibit.meta["label"] == label
            assert f"(seed {int(best['seed'])}" in exhibit[0].name
            genome = load_genome(CENSUS / best["genome_file"], int(best["genome_index"]))
            np.testing.assert_array_equal(exhibit[0].weights, genome.weights)
            assert exhibit.meta["condition"] == {"interference": best["interference"], "lam": best["lam"],
                                                 "duration": best["duration"]}
    assert set(files) == expected


def test_the_readme_findings_are_those_of_the_shipped_table():
    from selfcause.census import read_census
    from selfcause.census.report import findings

    readme = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- census findings: start -->\n(.*?)<!-- census findings: end -->", readme, re.S)
    assert block, "README.md has the census findings block"
    assert block.group(1) == findings(read_census(CENSUS / "census.csv"))
