"""λ robustness (issue 14, part 3): one batch of the scoring kernel, per-trial λ."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from conftest import random_genome

from selfcause import Condition, Population, load_genome
from selfcause.analysis.paper import ROBUSTNESS_LAMS, robustness
from selfcause.cli import main
from selfcause.model.sim import fitness_table, simulate


def test_the_lams_are_0_to_1_in_steps_of_005():
    assert len(ROBUSTNESS_LAMS) == 21
    assert ROBUSTNESS_LAMS[0] == 0
    assert ROBUSTNESS_LAMS[-1] == 1
    assert np.allclose(np.diff(ROBUSTNESS_LAMS), 0.05)


@pytest.mark.parametrize("kind", ["sigmoid", "squared", "sinusoidal"])
def test_each_lambda_in_the_batch_equals_its_own_run_bit_for_bit(kind):
    genomes = Population((random_genome(41), load_genome("data/populations/squared.json")))
    cond = Condition(kind, 0.0, 5.0, lesions=frozenset({"interference-right"}))
    result = robustness(genomes, cond, lams=(0.0, 0.3, 0.5, 1.0))
    for i, lam in enumerate((0.0, 0.3, 0.5, 1.0)):
        single = fitness_table(genomes, "clock", cond.with_(lam=lam)).mean(axis=1)
        np.testing.assert_array_equal(result.fitness[:, i], single)
        for g in range(2):
            run = simulate(genomes[g], "clock", cond.with_(lam=lam), record_every=100)
            assert result.reached[g, i] == int((run.final_distance < 0.5).sum())


def test_the_shipped_squared_solution_is_tuned_to_its_own_lambda():
    result = robustness(load_genome("data/populations/squared.json"), Condition("squared", 0.5, 20.0))
    reached = dict(zip(result.lams.tolist(), result.reached[0].tolist(), strict=True))
    assert reached[0.5] == 12
    assert reached[0.0] < 12
    assert reached[1.0] == 0
    assert result.fitness[0].argmin() == 10  # best at λ = 0.5, the λ it evolved with


def test_bad_lambdas_and_conditions_are_refused():
    genome = random_genome(42)
    with pytest.raises(ValueError, match="lam"):
        robustness(genome, Condition("squared", 0.5, 2.0), lams=(0.5, 1.5))
    with pytest.raises(ValueError, match="lam"):
        robustness(genome, Condition("squared", 0.5, 2.0), lams=())
    with pytest.raises(ValueError, match="threshold"):
        robustness(genome, Condition("squared", 0.5, 2.0), threshold=0)


def test_cli_robustness_writes_one_row_per_genome_and_lambda(tmp_path):
    out = tmp_path / "rb.csv"
    assert main(["robustness", "--genome", "data/populations/squared.json", "--genome",
                 "data/populations/sigmoid.json", "--interference", "own", "--out", str(out)]) == 0
    frame = pd.read_csv(out)
    assert len(frame) == 42
    assert set(frame["solution"]) == {"squared", "sigmoid"}
    assert set(frame[frame.solution == "sigmoid"]["duration"]) == {10.0}
    best = frame.loc[frame[frame.solution == "squared"]["fitness"].idxmin()]
    assert best["lam"] == 0.5
    assert best["reached"] == 12
    assert main(["robustness", "--genome", "data/populations/squared.json", "--interference", "sigmoid",
                 "--duration", "5", "--out", str(tmp_path / "rb.json")]) == 0
    rows = json.loads((tmp_path / "rb.json").read_text())["rows"]
    assert len(rows) == 21
    assert {r["interference"] for r in rows} == {"sigmoid"}


@pytest.mark.parametrize(("args", "words"), [
    (["--interference", "cubic"], ["--interference", "cubic"]),
    (["--interference", "own", "--duration", "0"], ["duration"]),
    (["--interference", "own", "--out", "x.txt"], ["--out"]),
])
def test_bad_robustness_input_is_one_line_and_status_2(tmp_path, capsys, args, words):
    argv = ["robustness", "--genome", "data/populations/squared.json", "--out", str(tmp_path / "rb.csv"),
            *args]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert all(w in err[0] for w in words)
    assert not (tmp_path / "rb.csv").exists()


def test_robustness_in_a_custom_psi_matches_the_built_in_squared(tmp_path):
    out = tmp_path / "custom.json"
    assert main(["robustness", "--genome", "data/populations/squared.json", "--interference", "custom",
                 "--psi", "abs(m)**2", "--duration", "5", "--out", str(out)]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert {r["psi"] for r in rows} == {"abs(m)**2"}
    built_in = robustness(load_genome("data/populations/squared.json"), Condition("squared", 0.0, 5.0))
    np.testing.assert_allclose([r["fitness"] for r in rows], built_in.fitness[0], rtol=1e-4)
