"""A user's ψ(m) (issue 14, part 4): parsed by a whitelist, never evaluated as Python, tabulated."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_genome
from reference import reference_trajectory

from selfcause import kernels
from selfcause.model.psi import TOLERANCE, PsiError, evaluate, interpolate, parse, tabulate
from selfcause.model.sim import Condition, fitness_table, simulate, trace

BIG_INTEGER = "1" + "0" * 309
"""An integer literal beyond the largest double (1.8e308): float() of it overflows."""
GOOD = ["0.5*(1 + tanh(20*(abs(m) - 0.3)))", "abs(m)**2", "1/(1 + exp(-50*(abs(m) - 0.5)))",
        "(sin(8*m) + 1)/2", "clip(abs(m), 0.2, 0.8)", "max(0, min(1, 2*abs(m) - 0.5))**2",
        "sqrt(2 + m)*0.5 - 0.3 + cos(m)*0.25", "log(2 + m)/log(3)", "-(-m)**2 + 1", "0.3"]


@pytest.mark.parametrize("text", GOOD)
def test_the_tabulated_psi_is_within_1e6_of_the_direct_evaluation(text):
    table = tabulate(text)
    rng = np.random.default_rng(7)
    m = np.concatenate([rng.uniform(-1, 1, 200_000), np.linspace(-1, 1, 100_001)])
    assert np.max(np.abs(interpolate(table, m) - evaluate(text, m))) < TOLERANCE


def test_the_walker_computes_what_the_expression_says():
    """Operation for operation, with selfcause.kernels.elementary's tanh (numpy's own differs by CPU)."""
    from selfcause.kernels import elementary

    m = np.linspace(-1, 1, 11)
    np.testing.assert_array_equal(evaluate("0.5*(1 + tanh(20*(abs(m) - 0.3)))", m),
                                  0.5 * (1 + elementary.apply("tanh", 20 * (np.abs(m) - 0.3))))
    np.testing.assert_allclose(evaluate("0.5*(1 + tanh(20*(abs(m) - 0.3)))", m),
                               0.5 * (1 + np.tanh(20 * (np.abs(m) - 0.3))), rtol=0, atol=4e-16)
    np.testing.assert_allclose(evaluate("clip(m, -0.5, 0.25) + max(m, 0, -1)**3 - min(m, 1)/2", m),
                               np.clip(m, -0.5, 0.25) + np.maximum(m, 0) ** 3 - np.minimum(m, 1) / 2)


@pytest.mark.parametrize(("text", "words"), [
    ("__import__('os').system('true')", ["__import__"]),
    ("m.real", ["attribute", "m.real"]),
    ("(lambda: 1)()", ["lambda"]),
    ("[m for m in (1, 2)]", ["comprehensions"]),
    ("sum(m for m in (1,))", ["sum"]),
    ("m[0]", ["subscripts", "m[0]"]),
    ("m**1000", ["huge powers"]),
    ("9**9**9", ["exponent"]),
    ("2**m", ["exponent"]),
    ("x + m", ["unknown name 'x'"]),
    ("open('f')", ["open"]),
    ("'m'", ["numbers"]),
    ("m if m else 0", ["if/else"]),
    ("m > 0", ["comparisons"]),
    ("exp(m, 2)", ["exp takes 1 argument"]),
    ("tanh(x=m)", ["keywords"]),
    ("m +", ["not a valid expression"]),
    ("", ["enter an expression"]),
    ("m", ["within [0, 1]", "-1"]),
    ("sqrt(abs(m))", ["too fast"]),
    ("log(m)", ["not finite"]),
    ("1/m", ["not finite"]),
    ("clip(20*m, 0, 1)", ["too fast"]),
    ("(" * 300 + "m" + ")" * 300, ["psi"]),
    ("m" + "+m" * 250, ["expression too long (501 characters; at most 400)"]),
    ("m*0" + "+m*0" * 60, ["expression too large (243 parts; at most 200)"]),
    ("0.5 + " + "-" * 120 + "m*0", ["nested too deeply (123 levels; at most 100)"]),
    (BIG_INTEGER + "*m*0 + 0.5", ["number too large: 1000000000", "at most 1.798e+308"]),
    ("1e400*m*0 + 0.5", ["number too large: 1e400"]),
    ("abs(m)**1e400", ["number too large: 1e400"]),
    ("0.5 + 0*m**" + BIG_INTEGER, ["number too large"]),
    ("0.5 + 0*sin(1e7*m)", ["sin of", "within ±1e+06"]),
])
def test_bad_expressions_are_refused_with_one_line_naming_the_part(text, words):
    with pytest.raises(PsiError) as err:
        tabulate(text)
    message = str(err.value)
    assert "\n" not in message
    assert message.startswith("psi:")
    for word in words:
        assert word in message, message


def test_nothing_is_evaluated_as_python(monkeypatch):
    """eval and exec are never called, and compile only to a syntax tree (what ast.parse does)."""
    import ast
    import builtins

    calls = []
    real_compile = builtins.compile

    def tree_only(source, filename, mode, flags=0, *args, **kwargs):
        calls.append(flags)
        if not flags & ast.PyCF_ONLY_AST:
            raise AssertionError("compiled to code")
        return real_compile(source, filename, mode, flags, *args, **kwargs)

    def refuse(*args, **kwargs):
        raise AssertionError("eval/exec called")

    monkeypatch.setattr(builtins, "eval", refuse)
    monkeypatch.setattr(builtins, "exec", refuse)
    monkeypatch.setattr(builtins, "compile", tree_only)
    parse.cache_clear()
    tabulate.cache_clear()
    table = tabulate("0.25*(1 + tanh(9*(abs(m) - 0.4)))")
    monkeypatch.undo()
    assert table.size > 1
    assert calls
    assert all(f & ast.PyCF_ONLY_AST for f in calls)


def test_custom_abs_m_squared_reproduces_the_built_in_squared_run():
    genome = random_genome(51)
    built_in = simulate(genome, "clock", Condition("squared", 0.5, 2.0))
    custom = simulate(genome, "clock", Condition("custom", 0.5, 2.0, psi="abs(m)**2"))
    # ψ of the custom run is m² of its own motor within the interpolation tolerance, every sample
    for side in ("left", "right"):
        assert np.max(np.abs(custom.column(f"psi_{side}") - custom.column(f"motor_{side}") ** 2)) < TOLERANCE
    for name in ("x", "y", "alpha", "motor_left", "motor_right", "psi_left", "psi_right"):
        np.testing.assert_allclose(custom.column(name), built_in.column(name), rtol=0, atol=1e-5,
                                   err_msg=name)
    long_a = fitness_table(genome, "clock", Condition("squared", 0.5, 20.0))
    long_b = fitness_table(genome, "clock", Condition("custom", 0.5, 20.0, psi="abs(m)**2"))
    np.testing.assert_allclose(long_b, long_a, rtol=1e-4)


def test_the_kernels_interpolate_exactly_as_the_reference_given_the_table():
    text = "0.5*(1 + tanh(20*(abs(m) - 0.3)))"
    table = tabulate(text)
    genome = random_genome(52)
    run = simulate(genome, [(1.0, 2.5)], Condition("custom", 0.5, 5.0, psi=text))
    ref = reference_trajectory(genome.tau.tolist(), genome.bias.tolist(), genome.weights.tolist(), (1.0, 2.5),
                               "custom", 0.5, 5.0, psi=lambda m: float(interpolate(table, m)))
    for name in kernels.RECORD_COLUMNS:
        np.testing.assert_allclose(run.column(name)[0], ref[name], rtol=0, atol=1e-7, err_msg=name)
    # the fast paths (batched scoring, trace) agree with the record kernel
    fast = trace(genome, [(1.0, 2.5)], Condition("custom", 0.5, 5.0, psi=text), record_every=1)
    np.testing.assert_allclose(fast.column("x"), run.column("x"), rtol=0, atol=1e-9)
    np.testing.assert_allclose(fitness_table(genome, [(1.0, 2.5)], run.condition)[0], run.fitness, rtol=1e-9)


def test_a_condition_records_its_expression():
    cond = Condition("custom", 0.5, 20.0, psi="  abs(m)**2 ")
    assert cond.psi == "abs(m)**2"
    assert cond.record() == {"interference": "custom", "lam": 0.5,
                                                          "duration": 20.0, "psi": "abs(m)**2"}
    assert Condition("squared", 0.5, 20.0).record() == {"interference": "squared", "lam": 0.5,
                                                         "duration": 20.0}
    assert cond != Condition("custom", 0.5, 20.0, psi="abs(m)**3")
    with pytest.raises(ValueError, match="needs interference 'custom'"):
        Condition("squared", psi="abs(m)")
    with pytest.raises(ValueError, match="enter an expression"):
        Condition("custom")


def test_cli_simulate_and_evaluate_take_a_custom_psi(tmp_path, genome_file, capsys):
    import json

    import pandas as pd

    from selfcause.cli import main

    psi = "0.5*(1 + tanh(20*(abs(m) - 0.3)))"
    out = tmp_path / "custom.csv"
    assert main(["simulate", "--genome", str(genome_file), "--light", "1,2", "--interference", "custom",
                 "--psi", psi, "--lam", "0.5", "--duration", "1", "--out", str(out)]) == 0
    frame = pd.read_csv(out)
    direct = evaluate(psi, frame["motor_left"].to_numpy())
    np.testing.assert_allclose(frame["psi_left"], direct, rtol=0, atol=TOLERANCE)
    report = tmp_path / "fitness.json"
    assert main(["evaluate", "--population", str(genome_file), "--clock", "--interference", "custom", "--psi",
                 psi, "--lam", "0.5", "--duration", "1", "--out", str(report)]) == 0
    assert json.loads(report.read_text())["psi"] == psi
    capsys.readouterr()
    for bad, words in (("__import__('os')", "__import__"), ("m.real", "attribute"),
                       ("", "enter an expression")):
        assert main(["simulate", "--genome", str(genome_file), "--clock", "--interference", "custom", "--psi",
                     bad, "--lam", "0.5", "--duration", "1", "--out", str(tmp_path / "bad.csv")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1
        assert words in err[0]
    assert not (tmp_path / "bad.csv").exists()


def test_an_evolution_with_a_custom_psi_records_it_in_every_file(tmp_path):
    import json

    from selfcause.evolution.evolve import EvolveConfig, evolve, read_checkpoint
    from selfcause.genomes.files import load_genome, load_population

    psi = "abs(m)**2"
    config = EvolveConfig("custom", 0.5, 1.0, 3, 5, 4, psi=psi)
    evolve(config, tmp_path / "run")
    population = load_population(tmp_path / "run" / "population.json")
    assert population.meta["condition"] == {"interference": "custom", "lam": 0.5, "duration": 1.0, "psi": psi}
    best = load_genome(tmp_path / "run" / "best.json")
    assert best.meta["provenance"]["condition"]["psi"] == psi
    assert read_checkpoint(tmp_path / "run")[0]["psi"] == psi
    again = json.loads((tmp_path / "run" / "population.json").read_text())
    # the population is scored in the custom condition, not another
    fitness = fitness_table(population, "clock", Condition("custom", 0.5, 1.0, psi=psi)).mean(axis=1)
    np.testing.assert_allclose(again["fitness"], fitness, rtol=1e-12)
    with pytest.raises(ValueError, match="--psi"):
        evolve(EvolveConfig("custom", 0.5, 1.0, 3, 5, 4, psi="abs(m)**3"), tmp_path / "run", resume=True)


def test_a_job_records_its_custom_psi(tmp_path):
    from selfcause.queue.errors import JobError
    from selfcause.queue.jobs import JobStore
    from selfcause.queue.records import JobSpec

    store = JobStore(tmp_path)
    try:
        job = store.submit(JobSpec("custom", 0.5, 1.0, 2, 1, 4, psi="abs(m)**2"))
        assert store.get(job)["spec"]["psi"] == "abs(m)**2"
        plain = store.submit(JobSpec("squared", 0.5, 1.0, 2, 1, 4))
        assert "psi" not in store.get(plain)["spec"]
        with pytest.raises(JobError, match="psi"):
            store.submit(JobSpec("custom", 0.5, 1.0, 2, 1, 4, psi="m.real"))
    finally:
        store.close()


# --- the cost of an expression is bounded --------------------------------------------------------------

KINKED = "clip(3*abs(m), 0.3, 0.9)"
"""Kinks off the grid: tabulated within 1e-6 only on the finest grid (2^21 intervals)."""


def _padded(text: str, parts: int) -> str:
    """text plus '+0*m' terms (4 parts each) up to about `parts` parts: the same ψ, a longer walk."""
    from selfcause.model.psi import _measure

    count = _measure(parse(text).body)[0]
    return text + "+0*m" * max(0, (parts - count) // 4)


def test_the_finest_grid_shrinks_with_the_length_of_the_expression():
    from selfcause.model.psi import MAX_GRID_PARTS, MAX_INTERVALS, finest_intervals

    assert finest_intervals(1) == MAX_INTERVALS
    assert finest_intervals(16) == MAX_INTERVALS
    assert finest_intervals(17) == MAX_INTERVALS // 2
    assert finest_intervals(200) == 2 ** 17
    assert all(finest_intervals(n) * n <= MAX_GRID_PARTS for n in range(1, 201))
    assert tabulate(KINKED).size == MAX_INTERVALS + 1  # a short kinked ψ still gets the finest grid


def test_a_long_expression_that_needs_a_finer_grid_than_its_size_allows_is_refused_in_one_line(monkeypatch):
    """The work of a tabulation (parts × points walked, over every grid tried) is bounded by
    8 × MAX_GRID_PARTS, whatever the expression; one that would need more is refused."""
    from selfcause.model import psi

    walked = []
    real_walk = psi._walk

    def counting(tree, m, text):
        walked.append(m.size * psi._measure(tree.body)[0])
        return real_walk(tree, m, text)

    monkeypatch.setattr(psi, "_walk", counting)
    text = _padded(KINKED, 150)
    tabulate.cache_clear()
    with pytest.raises(PsiError) as err:
        tabulate(text)
    message = str(err.value)
    assert "\n" not in message
    assert "changes too fast" in message
    assert "on 131072 intervals (the finest grid for an expression of 147 parts)" in message
    assert sum(walked) <= 8 * psi.MAX_GRID_PARTS


def test_a_tabulation_walks_the_grid_in_chunks_so_its_memory_stays_small():
    """Each level of a right-nested sum holds its left operand while the right one is computed: over
    the whole grid that was depth × grid numbers (140 MB here); in chunks it is depth × CHUNK."""
    import tracemalloc

    deep = "0*m+(" * 45 + "clip(abs(m), 0.2, 0.8)" + ")" * 45  # 187 parts, 92 levels, refused on 2^17
    tabulate.cache_clear()
    tracemalloc.start()
    try:
        with pytest.raises(PsiError, match="on 131072 intervals"):
            tabulate(deep)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 40 * 2 ** 20, peak


def test_a_refused_expression_is_refused_again_without_tabulating_it_again(monkeypatch):
    from selfcause.model import psi

    text = _padded(KINKED, 150) + "+0"
    with pytest.raises(PsiError):
        psi.check(text)
    monkeypatch.setattr(psi, "tabulate", lambda *_: pytest.fail("tabulated again"))
    with pytest.raises(PsiError, match="changes too fast"):
        psi.check(text)


CLI_COMMANDS = [
    ["simulate", "--genome", "data/populations/squared.json", "--clock", "--lam", "0.5", "--duration", "1",
     "--out", "{out}/x.csv"],
    ["evaluate", "--population", "data/populations/squared.json", "--clock", "--lam", "0.5", "--duration",
     "1", "--out", "{out}/x.json"],
    ["evolve", "--lam", "0.5", "--duration", "1", "--generations", "1", "--population", "4", "--seed", "1",
     "--out", "{out}/run"],
    ["robustness", "--genome", "data/populations/squared.json", "--duration", "1", "--out", "{out}/r.csv"],
    ["sweep", "--lam", "0.5", "--duration", "1", "--generations", "1", "--seeds", "1",
     "--out", "{out}/sweep"],
]


@pytest.mark.parametrize("command", CLI_COMMANDS, ids=[c[0] for c in CLI_COMMANDS])
@pytest.mark.parametrize("literal", [BIG_INTEGER, "1e400"], ids=["integer", "float"])
def test_every_command_refuses_a_number_too_large_in_one_line(tmp_path, capsys, command, literal):
    from selfcause.cli import main

    psi = ["--interference", "custom", "--psi", f"{literal}*m*0 + 0.5"]
    argv = [a.format(out=tmp_path) for a in command] + psi
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "psi: number too large" in err[0]
    assert list(tmp_path.iterdir()) == []


def test_the_command_exits_2_with_one_line_for_a_number_too_large(tmp_path):
    import subprocess
    import sys

    result = subprocess.run([sys.executable, "-m", "selfcause", "simulate", "--genome",
                             "data/populations/squared.json", "--clock", "--interference", "custom", "--psi",
                             BIG_INTEGER + "*m*0 + 0.5", "--lam", "0.5", "--duration", "1", "--out",
                             str(tmp_path / "x.csv")], capture_output=True, text=True)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "psi: number too large: 1000000000" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_condition_refuses_a_number_too_large_with_a_value_error():
    with pytest.raises(ValueError, match="psi: number too large: 1e400"):
        Condition("custom", 0.5, 1.0, psi="1e400*m*0 + 0.5")
    with pytest.raises(ValueError, match="psi: number too large: 10000"):
        Condition("custom", 0.5, 1.0, psi=BIG_INTEGER + "*m*0 + 0.5")


@pytest.mark.parametrize("unit", ["sin(3*", "tanh(10*", "exp(-abs(", "0.5*(1+tanh(10*(abs("])
def test_a_332_character_nested_expression_costs_a_bounded_walk_and_little_memory(monkeypatch, unit):
    """The attack measured 13-15 s and 3.4 GB for a 332-character nested expression: now each one is
    tabulated or refused in one line, its walk within 8 × MAX_GRID_PARTS and its memory small."""
    import tracemalloc

    from selfcause.model import psi

    closing = ")" * unit.count("(")
    depth = 1
    while len(unit * (depth + 1) + "m" + closing * (depth + 1)) <= 332:
        depth += 1
    text = (unit * depth + "m" + closing * depth).ljust(332, " ")
    assert len(text) == 332
    walked = []
    real_walk = psi._walk

    def counting(tree, m, expression):
        walked.append(m.size * psi._measure(tree.body)[0])
        return real_walk(tree, m, expression)

    monkeypatch.setattr(psi, "_walk", counting)
    tabulate.cache_clear()
    tracemalloc.start()
    refused = None
    try:
        try:
            tabulate(text)
        except PsiError as err:
            refused = str(err)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert refused is None or "\n" not in refused
    assert walked, "it was tabulated, not refused by its size alone"
    assert sum(walked) <= 8 * psi.MAX_GRID_PARTS
    assert peak < 40 * 2 ** 20, peak
