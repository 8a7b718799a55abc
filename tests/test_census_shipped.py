"""The shipped census (data/census) recomputed from its genomes by the README's rules, written out
here again rather than taken from selfcause.census, and the README's findings held to the table."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from selfcause.analysis import orbit_types
from selfcause.genome import load_genome, load_population
from selfcause.sim import Condition, simulate

ROOT = Path(__file__).resolve().parent.parent
CENSUS = ROOT / "data" / "census"
TABLE = pd.read_csv(CENSUS / "census.csv", dtype={"labels": str}, keep_default_na=False,
                    na_values={"ancestor_bias_0": [""], "ancestor_bias_1": [""]})


def recompute(row) -> dict:
    """Every measure of one row from its genome, from the README's definitions."""
    genome = load_genome(CENSUS / row["genome_file"], int(row["genome_index"]))
    own = Condition(row["interference"], float(row["lam"]), float(row["duration"]))

    def reached(lesions=()):
        run = simulate(genome, "clock", own.with_(lesions=frozenset(lesions)))
        return int(np.sum(run.final_distance < 0.5)), run.mean_fitness

    intact, fitness = reached()
    long = simulate(genome, "clock", own.with_(duration=50.0))
    window = (long.t >= 20 - 1e-9) & (long.t <= 50 + 1e-9)
    out = {"fitness": fitness, "reached": intact,
           "reached_without_left": reached(["interference-left"])[0],
           "reached_without_right": reached(["interference-right"])[0],
           "bias_0": float(genome.bias[0]), "bias_1": float(genome.bias[1])}
    for side in ("left", "right"):
        out[f"below_threshold_{side}"] = float(np.mean(np.abs(long.column(f"motor_{side}")[:, window]) < 0.5))
        out[f"psi_{side}"] = float(long.column(f"psi_{side}")[:, window].mean())
    types = orbit_types(long)
    for code, name in enumerate(("orbit_none", "orbit_type1", "orbit_type2", "orbit_backwards")):
        out[name] = int(np.sum(types == code))
    return out


def labels(m: dict, ancestor_bias) -> list[str]:
    out = [f"avoids-{s}" for s in ("left", "right") if m[f"below_threshold_{s}"] >= 0.99]
    out += [f"needs-interference-{s}" for s in ("left", "right")
            if m["reached"] >= 10 and m[f"reached_without_{s}"] <= 6]
    raised = ancestor_bias is not None and all(m[f"bias_{i}"] >= ancestor_bias[i] + 1.0 for i in (0, 1))
    if raised:
        out.append("raised-input-biases")
    if sum(m[c] >= 2 for c in ("orbit_type1", "orbit_type2", "orbit_backwards")) >= 2:
        out.append("two-orbit-types")
    return out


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
    m = recompute(row)
    for key, value in m.items():
        assert float(row[key]) == pytest.approx(value, rel=1e-9, abs=1e-12), key
    ancestor = None if row["ancestor"] == "random" else (row["ancestor_bias_0"], row["ancestor_bias_1"])
    assert row["labels"] == ";".join(labels(m, ancestor))


def test_the_ancestor_biases_are_those_of_the_start_populations():
    shipped = load_population(ROOT / "data" / "populations" / "ancestor.json")[0]
    from_shipped = TABLE[TABLE["ancestor"] == "ancestor"]
    assert np.allclose(from_shipped["ancestor_bias_0"], shipped.bias[0], rtol=0, atol=0)
    assert np.allclose(from_shipped["ancestor_bias_1"], shipped.bias[1], rtol=0, atol=0)


def test_every_earned_label_has_its_fittest_run_as_an_exhibit():
    files = {p.stem: load_population(p) for p in (CENSUS / "exhibits").glob("*.json")}
    expected = set()
    for condition, part in TABLE.groupby("condition"):
        for label in ("avoids-left", "avoids-right", "needs-interference-left", "needs-interference-right",
                      "raised-input-biases", "two-orbit-types"):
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
    from selfcause.census_report import findings

    readme = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- census findings: start -->\n(.*?)<!-- census findings: end -->", readme, re.S)
    assert block, "README.md has the census findings block"
    assert block.group(1) == findings(read_census(CENSUS / "census.csv"))
