"""`selfcause study` on a real Dask LocalCluster: cells of evolve runs, reuse, extension, chosen
ancestors, the census of every run, and findings that follow from the table (no mocks)."""

from __future__ import annotations

import csv
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from selfcause.genomes.files import load_genome, load_population, save_population
from selfcause.genomes.types import Population
from selfcause.model.sim import Condition, simulate
from selfcause.study.design import load_design
from selfcause.study.toml_values import StudyError, key_lines

pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parent.parent
RUN_FILES = ("checkpoint.json", "history.csv", "population.json", "best.json")
TIMEOUT = 900
EVOLVE = ["selfcause", "evolve", "--interference", "sigmoid", "--lam", "0.5", "--duration", "1"]

DESIGN = """\
[study]
name = "tiny"
title = "A tiny study"
reuse = ["prior"]

[defaults]
interference = "sigmoid"
lam = 0.5
duration = 1
generations = 3
seeds = "1..2"
from = "start/ancestor10.json"

[cells.base]
cell = "lam=0.5"
hypotheses = ["HA", "HB"]

[cells.high]
cell = "lam=0.9"
lam = 0.9
hypotheses = ["HA"]

[cells.longer]
cell = "generations=5"
extends = "base"
generations = 5
hypotheses = ["HB"]

[cells.ancestors]
cell = "ancestors"
interference = "none"
lam = 0
generations = 2
seeds = "1..3"
from = "random"

[cells.descendants]
cell = "ancestor={ancestor}"
from_cell = "ancestors"
choose = { by = "crossings_left", most = 1, fewest = 1 }
seeds = "1"
hypotheses = ["HC"]

[hypotheses.H1]
kind = "mean"
claim = "needs only the mean"
conditions = ["sigmoid"]

[hypotheses.HA]
claim = "a higher lambda"
label = "avoids"
condition = "sigmoid"
baseline = ["base"]
treatment = ["high"]

[hypotheses.HB]
claim = "longer"
label = "reaches-10"
condition = "sigmoid"
baseline = ["base"]
treatment = ["longer"]

[hypotheses.HC]
claim = "the ancestor"
label = "avoids"
condition = "sigmoid"
baseline = ["descendants:fewest"]
treatment = ["descendants:most"]
"""


def study_cli(*args, home):
    return subprocess.run(["selfcause", "study", *map(str, args)], capture_output=True, text=True,
                          timeout=TIMEOUT, env={**__import__("os").environ, "SELFCAUSE_HOME": str(home)})


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A tiny study run once: its design folder, its SELFCAUSE_HOME, the command's output."""
    root = tmp_path_factory.mktemp("study")
    (root / "design" / "start").mkdir(parents=True)
    start = root / "design" / "start" / "ancestor10.json"
    ancestor = load_population(ROOT / "data" / "populations" / "ancestor.json")
    save_population(start, Population(ancestor.genomes[:10], {"name": "ancestor10"}))
    (root / "design" / "study.toml").write_text(DESIGN)
    home = root / "home"
    prior = home / "sweeps" / "prior" / "runs" / "sigmoid-lam0.5-T1-s1"
    made = subprocess.run([*EVOLVE, "--generations", "3", "--seed", "1", "--from", str(start), "--out",
                           str(prior)],
                          capture_output=True, text=True, timeout=TIMEOUT)
    assert made.returncode == 0, made.stderr
    first = study_cli(root / "design" / "study.toml", "--workers", "2", home=home)
    assert first.returncode == 0, first.stderr
    return root, home, first


def rows_of(path):
    with Path(path).open(newline="") as fh:
        return list(csv.DictReader(fh))


def test_every_cell_runs_and_every_run_is_censused_with_its_cell(tiny):
    root, _, first = tiny
    rows = rows_of(root / "design" / "study.csv")
    keys = [r["cell_key"] for r in rows]
    assert keys[:6] == ["base", "base", "high", "high", "ancestors", "ancestors"]
    assert keys.count("ancestors") == 3
    assert keys.count("longer") == 2
    descendants = [r for r in rows if r["cell_key"].startswith("descendants-")]
    assert len(descendants) == 2
    assert sorted(r["group"] for r in descendants) == ["fewest", "most"]
    assert all(r["cell"] == f"ancestor={r['ancestor']}" for r in descendants)
    assert {r["cell"] for r in rows if r["cell_key"] == "high"} == {"lam=0.9"}
    assert {r["optimizer"] for r in rows} == {"microbial"}
    assert [int(r["genome_index"]) for r in rows] == list(range(len(rows)))
    genomes = load_population(root / "design" / "genomes.json")
    assert len(genomes) == len(rows)
    assert "cell base (lam=0.5): 2 runs, 1 reused, 0 done before, 1 to run" in first.stdout
    cells = {r["cell_key"]: r for r in rows_of(root / "design" / "cells.csv")}
    assert set(cells) == set(keys)
    assert (cells["base"]["runs"], cells["base"]["reused"], cells["longer"]["generations"]) == ("2", "1", "5")
    assert all(float(r["seconds"]) > 0 for r in cells.values())


def test_a_run_a_reuse_sweep_holds_is_used_where_it_is(tiny):
    root, home, _ = tiny
    rows = rows_of(root / "design" / "study.csv")
    base = [r for r in rows if r["cell_key"] == "base"]
    assert [r["run"] for r in base] == ["prior/sigmoid-lam0.5-T1-s1", "base/sigmoid-lam0.5-T1-s2"]
    runs = home / "studies" / "tiny" / "cells" / "base" / "runs"
    assert sorted(p.name for p in runs.iterdir()) == ["sigmoid-lam0.5-T1-s2"]
    prior = load_genome(home / "sweeps" / "prior" / "runs" / "sigmoid-lam0.5-T1-s1" / "best.json")
    np.testing.assert_array_equal(load_population(root / "design" / "genomes.json")[0].weights, prior.weights)


def test_an_extended_run_is_the_run_of_that_many_generations_file_for_file(tiny, tmp_path):
    root, home, _ = tiny
    straight = tmp_path / "straight"
    made = subprocess.run([*EVOLVE, "--generations", "5", "--seed", "2", "--from",
                           str(root / "design" / "start" / "ancestor10.json"), "--out", str(straight)],
                          capture_output=True, text=True, timeout=TIMEOUT)
    assert made.returncode == 0, made.stderr
    extended = home / "studies" / "tiny" / "cells" / "longer" / "runs" / "sigmoid-lam0.5-T1-s2"
    for name in RUN_FILES:
        assert (extended / name).read_bytes() == (straight / name).read_bytes(), name


def _crossings_left(genome) -> float:
    """Crossings of |m_L| = 0.5 per time unit over 20 <= t <= 50 on the clock lights, none with λ 0."""
    run = simulate(genome, "clock", Condition("none", 0.0, 50.0))
    window = (run.t >= 20 - 1e-9) & (run.t <= 50 + 1e-9)
    above = np.abs(run.column("motor_left")[:, window]) >= 0.5
    return float(np.mean(np.sum(above[:, 1:] != above[:, :-1], axis=1)) / 30.0)


def test_the_choose_rule_picks_the_ancestors_with_most_and_fewest_crossings(tiny):
    root, home, _ = tiny
    cells = home / "studies" / "tiny" / "cells"
    values = {}
    for seed in (1, 2, 3):
        folder = cells / "ancestors" / "runs" / f"none-lam0-T1-s{seed}"
        values[seed] = (_crossings_left(load_genome(folder / "best.json")), seed)
    most = min(values, key=lambda s: (-values[s][0], s))
    fewest = min((s for s in values if s != most), key=lambda s: values[s])
    rows = rows_of(root / "design" / "study.csv")
    chosen = {r["group"]: r["ancestor"] for r in rows if r["cell_key"].startswith("descendants-")}
    assert chosen == {"most": f"none-lam0-T1-seed{most}", "fewest": f"none-lam0-T1-seed{fewest}"}
    for group, seed in (("most", most), ("fewest", fewest)):
        started = load_population(cells / "ancestors" / "runs" / f"none-lam0-T1-s{seed}" / "population.json")
        row = next(r for r in rows if r["group"] == group)
        assert float(row["ancestor_bias_0"]) == started[0].bias[0]


def _wilson(k, n):
    z = 1.959963984540054
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def _earns(row, label):
    labels = set(row["labels"].split(";")) - {""}
    if label in ("avoids", "needs-interference", "needs-only-mean"):
        return bool({f"{label}-left", f"{label}-right"} & labels)
    if label == "reaches-10":
        return int(row["reached"]) >= 10
    if label == "avoids-and-reaches-10":
        return _earns(row, "avoids") and int(row["reached"]) >= 10
    return label in labels


def test_every_finding_follows_from_the_study_table(tiny):
    root, _, _ = tiny
    rows = rows_of(root / "design" / "study.csv")
    findings = rows_of(root / "design" / "findings.csv")
    assert list(findings[0]) == ["cell", "condition", "label", "k", "n", "share", "low", "high"]
    groups = {(r["cell"], r["condition"]) for r in rows}
    assert {(f["cell"], f["condition"]) for f in findings} == groups
    for f in findings:
        mine = [r for r in rows if (r["cell"], r["condition"]) == (f["cell"], f["condition"])]
        k = sum(_earns(r, f["label"]) for r in mine)
        assert (int(f["k"]), int(f["n"])) == (k, len(mine)), f
        low, high = _wilson(k, len(mine))
        assert float(f["low"]) == pytest.approx(low, abs=1e-12)
        assert float(f["high"]) == pytest.approx(high, abs=1e-12)
        assert float(f["share"]) == pytest.approx(k / len(mine), abs=1e-12)
    text = (root / "design" / "findings.md").read_text()
    for key in ("H1", "HA", "HB", "HC"):
        assert f"## {key}: **" in text
    assert (root / "design" / "findings.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "<svg" in (root / "design" / "findings.svg").read_text()[:500]


def test_running_it_again_runs_and_measures_nothing(tiny):
    root, home, _ = tiny
    names = ("study.csv", "findings.csv", "genomes.json")
    before = {name: (root / "design" / name).read_bytes() for name in names}
    again = study_cli(root / "design" / "study.toml", "--workers", "1", home=home)
    assert again.returncode == 0, again.stderr
    assert "to run" in again.stdout
    assert all(line.endswith(" 0 to run") for line in again.stdout.splitlines() if line.startswith("cell "))
    assert "census of" not in again.stdout
    for name, data in before.items():
        assert (root / "design" / name).read_bytes() == data, name
    plan = study_cli(root / "design" / "study.toml", "--plan", home=home)
    assert plan.returncode == 0, plan.stderr
    assert plan.stdout.splitlines()[-1].startswith("in all: 1 reused, 10 done, 0 to run")


@pytest.mark.parametrize(("change", "says"), [
    (("generations = 3", "generations = 0"), "study.toml:10: defaults.generations: expected an integer"),
    (("lam = 0.9", "lam = 1.5"), "study.toml:20: cells.high.lam: must be between 0 and 1"),
    (('extends = "base"', 'extends = "nobody"'), "study.toml:25: cells.longer.extends: no cell 'nobody'"),
    (('hypotheses = ["HA"]', 'hypothesis = ["HA"]'), "study.toml:21: cells.high.hypothesis: unknown"),
    (('by = "crossings_left"', 'by = "luck"'), "study.toml:40: cells.descendants.choose: by: expected"),
    (('treatment = ["high"]', 'treatment = ["low"]'), "study.toml:54: hypotheses.HA.treatment: 'low' is not"),
    (('seeds = "1..2"', 'seeds = "1..x"'), "study.toml:11: defaults.seeds: expected A..B"),
    (('from = "start/ancestor10.json"', 'from = "start/none.json"'), "start/none.json: no such file"),
    (("[cells.high]", "[cells.high"), "study.toml: not TOML"),
])
def test_a_bad_design_is_one_line_naming_the_key_and_line_and_nothing_runs(tmp_path, change, says):
    (tmp_path / "start").mkdir()
    save_population(tmp_path / "start" / "ancestor10.json",
                    load_population(ROOT / "data" / "populations" / "ancestor.json"))
    design = tmp_path / "study.toml"
    assert change[0] in DESIGN
    design.write_text(DESIGN.replace(change[0], change[1], 1))
    result = study_cli(design, home=tmp_path / "home")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1, result.stderr
    assert says in result.stderr
    assert not (tmp_path / "home").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["start", "study.toml"]


def test_key_lines_find_tables_keys_and_quoted_names():
    text = '[study]\nname = "x"\n\n[cells."a.b"]\nlam = 1 # c\n[cells.c]\nchoose = { by = 1 }\n'
    lines = key_lines(text)
    assert lines[("study", "name")] == 2
    assert lines[("cells", "a.b", "lam")] == 5
    assert lines[("cells", "c", "choose")] == 7


def test_a_dotted_cell_name_says_to_quote_it(tmp_path):
    design = tmp_path / "s.toml"
    design.write_text('[cells.sigmoid-lam0.5]\ncell = "x"\n')
    with pytest.raises(StudyError, match=r'quote the name: \[cells."sigmoid-lam0.5"\]'):
        load_design(design)
