"""Replayed interference and neuron lesions (issue 14, parts 1 and 2), against the reference."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest
from conftest import random_genome
from reference import reference_trajectory

from selfcause import kernels
from selfcause.analysis.paper import neuron_lesion_table, replay_table
from selfcause.cli import main
from selfcause.core.params import INTERFERENCE_KINDS
from selfcause.model.sim import (
    Condition,
    NeuronLesion,
    Replay,
    fitness_table,
    neuron_outputs,
    simulate,
    trace,
)

LIGHT = (1.0, 2.5)
BOTH_OWN = (Replay("left", "own"), Replay("right", "own"))


def _reference(genome, kind, lam, duration, **kw):
    return reference_trajectory(genome.tau.tolist(), genome.bias.tolist(), genome.weights.tolist(), LIGHT,
                                kind, lam, duration, **kw)


def _same_as_reference(run, ref, atol=1e-7):
    for name in kernels.RECORD_COLUMNS:
        np.testing.assert_allclose(run.column(name)[0], ref[name], rtol=0, atol=atol, err_msg=name)


@pytest.mark.parametrize("kind", INTERFERENCE_KINDS)
def test_own_replay_reproduces_the_intact_run(kind):
    genome = random_genome(31)
    cond = Condition(kind, 0.5, 20.0)
    intact = simulate(genome, "clock", cond)
    for replays in (BOTH_OWN, BOTH_OWN[:1], BOTH_OWN[1:]):
        replayed = simulate(genome, "clock", cond.with_(replays=replays))
        np.testing.assert_allclose(replayed.data, intact.data, rtol=0, atol=1e-12)
        np.testing.assert_allclose(replayed.fitness, intact.fitness, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", ["squared", "sinusoidal"])
@pytest.mark.parametrize("how", ["yoked:3", "delayed:0.5"])
def test_yoked_and_delayed_replays_match_the_reference(kind, how):
    """The reference is given the replayed ψ built by hand from its own intact recordings."""
    genome = random_genome(32)
    lights = [LIGHT, (-2.0, 1.0), (0.5, -3.0)]
    cond = Condition(kind, 0.5, 4.0, replays=(Replay.parse("left," + how),))
    run = simulate(genome, [LIGHT], cond) if how.startswith("delayed") else simulate(genome, lights, cond)
    if how.startswith("yoked"):
        source = reference_trajectory(genome.tau.tolist(), genome.bias.tolist(), genome.weights.tolist(),
                                      lights[2], kind, 0.5, 4.0)["psi_left"]
    else:
        own = _reference(genome, kind, 0.5, 4.0)["psi_left"]
        source = [own[0]] * 50 + own[:-50]  # ψ(max(0, t − 0.5)), 50 steps
    ref = _reference(genome, kind, 0.5, 4.0, replay={"left": source})
    _same_as_reference(run, ref)
    np.testing.assert_allclose(run.column("psi_left")[0], source, rtol=0, atol=1e-7)
    own_psi = simulate(genome, [LIGHT], cond.with_(replays=())).column("psi_left")[0]
    assert np.abs(run.column("psi_left")[0] - own_psi).max() > 1e-3  # a different stimulation


@pytest.mark.parametrize("kind", ["sigmoid", "squared", "sinusoidal"])
def test_mean_and_constant_replays_match_the_reference(kind):
    """mean: each light's own ψ averaged over its K + 1 samples, held for the whole trial; constant:V: V."""
    genome = random_genome(37)
    lights = [LIGHT, (-2.0, 1.0)]
    cond = Condition(kind, 0.5, 4.0, replays=(Replay.parse("left,mean"), Replay.parse("right,constant:0.3")))
    run = simulate(genome, lights, cond)
    for i, light in enumerate(lights):
        own = reference_trajectory(genome.tau.tolist(), genome.bias.tolist(), genome.weights.tolist(), light,
                                   kind, 0.5, 4.0)
        mean = sum(own["psi_left"]) / len(own["psi_left"])
        ref = reference_trajectory(genome.tau.tolist(), genome.bias.tolist(), genome.weights.tolist(), light,
                                   kind, 0.5, 4.0, replay={"left": [mean] * 401, "right": [0.3] * 401})
        for name in kernels.RECORD_COLUMNS:
            np.testing.assert_allclose(run.column(name)[i], ref[name], rtol=0, atol=1e-7, err_msg=name)
        assert np.all(run.column("psi_left")[i] == run.column("psi_left")[i][0])
        assert run.column("psi_left")[i][0] == pytest.approx(mean, abs=1e-12)
        assert np.all(run.column("psi_right")[i] == 0.3)
    means = run.column("psi_left")[:, 0]
    assert abs(means[0] - means[1]) > 1e-6  # each light its own mean


def test_a_mean_replay_is_the_mean_of_its_own_light_under_the_conditions_lesions():
    genome = random_genome(38)
    cond = Condition("squared", 0.5, 3.0, lesions=frozenset({"environment-right"}))
    source = simulate(genome, "clock", cond)
    run = simulate(genome, "clock", cond.with_(replays=(Replay.parse("right,mean"),)))
    np.testing.assert_allclose(run.column("psi_right")[:, 0], source.column("psi_right").mean(axis=1),
                               rtol=0, atol=1e-14)
    np.testing.assert_array_equal(run.column("env_right"), 0.0)
    lesioned = simulate(genome, "clock", cond.with_(lesions=cond.lesions | {"interference-right"},
                                                     replays=(Replay.parse("right,mean"),)))
    assert np.all(lesioned.column("psi_right") == 0)


def test_constant_zero_is_the_interference_lesion():
    genome = random_genome(39)
    cond = Condition("sinusoidal", 0.5, 3.0)
    zero = simulate(genome, "clock", cond.with_(replays=(Replay.parse("left,constant:0"),)))
    lesion = simulate(genome, "clock", cond.with_(lesions=frozenset({"interference-left"})))
    np.testing.assert_array_equal(zero.data, lesion.data)


@pytest.mark.parametrize(("text", "words"), [
    ("left,mean:2", "takes no value"), ("left,constant", "give the value"), ("left,constant:1.5", "[0, 1]"),
    ("left,constant:-0.1", "[0, 1]"), ("left,constant:nan", "finite"), ("left,average", "mean or constant:V"),
])
def test_bad_mean_and_constant_replays_are_refused(text, words):
    with pytest.raises(ValueError, match=re.escape(words)):
        Replay.parse(text)


def test_an_interference_lesion_still_zeroes_a_replayed_side():
    genome = random_genome(33)
    cond = Condition("squared", 0.5, 3.0, lesions=frozenset({"interference-left"}),
                     replays=(Replay.parse("left,yoked:+1"),))
    run = simulate(genome, "clock", cond)
    assert np.all(run.column("psi_left") == 0)


@pytest.mark.parametrize(("value", "onset"), [(0.0, 0.0), (0.7, 1.5), ("mean", 0.0), ("mean", 2.0)])
def test_clamped_neurons_match_the_reference_and_send_a_constant(value, onset):
    genome = random_genome(34)
    spelled = value if value == "mean" else f"{value:g}"
    lesions = frozenset({f"neuron:3={spelled}@{onset:g}", f"neuron:8={spelled}@{onset:g}",
                         "environment-left"})
    cond = Condition("sigmoid", 0.5, 4.0, lesions=lesions)
    run = simulate(genome, [LIGHT], cond)
    if value == "mean":
        intact = simulate(genome, [LIGHT], cond.without_extensions())
        sigma = neuron_outputs(genome, intact)[0]
        clamps = {3: sigma[:, 3].mean(), 8: sigma[:, 8].mean()}
    else:
        clamps = {3: value, 8: value}
    ref = _reference(genome, "sigmoid", 0.5, 4.0, lesions=("environment-left",), clamps=clamps,
                     clamp_from=onset)
    _same_as_reference(run, ref)
    start = round(onset / 0.01)
    for i, v in clamps.items():
        sent = np.array(ref[f"o{i}"][start:])
        assert np.all(sent == v)
        assert 0.0 <= v <= 1.0
    assert np.ptp(ref["o4"][start:]) > 0  # the others still vary


def test_a_clamp_changes_the_run_only_from_its_onset():
    genome = random_genome(35)
    cond = Condition("squared", 0.5, 5.0)
    intact = simulate(genome, "clock", cond)
    clamped = simulate(genome, "clock", cond.with_(lesions=frozenset({"neuron:5=0@2"})))
    k = 200  # the state at t_k is set by the outputs of steps < k
    np.testing.assert_array_equal(clamped.data[:, :k + 1], intact.data[:, :k + 1])
    assert np.abs(clamped.data[:, k + 2:] - intact.data[:, k + 2:]).max() > 1e-6


@pytest.mark.parametrize(("text", "words"), [
    ("neuron:10=0", "0..9"), ("neuron:x=0", "0..9"), ("neuron:2", "neuron:I=mean"),
    ("neuron:2=-0.1", "[0, 1]"), ("neuron:2=nan", "finite"), ("neuron:2=0@-1", "onset"),
])
def test_bad_neuron_lesions_are_refused(text, words):
    with pytest.raises(ValueError, match=re.escape(words)):
        Condition(lesions=frozenset({text}))


def test_lesion_and_replay_texts_round_trip():
    for text in ("neuron:0=mean", "neuron:9=0.25@5"):
        assert NeuronLesion.parse(text).text() == text
    for text in ("left,own", "right,yoked:4", "left,yoked:+6", "right,delayed:0.1", "left,mean",
                 "right,constant:0.25"):
        assert Replay.parse(text).text() == text
    with pytest.raises(ValueError, match="one replay per side"):
        Condition(replays=(Replay("left", "own"), Replay("left", "delayed", delay=1)))
    with pytest.raises(ValueError, match="same time"):
        Condition(lesions=frozenset({"neuron:1=0@1", "neuron:2=0@2"}))


def test_fast_paths_refuse_what_only_the_record_kernel_does():
    genome = random_genome(36)
    for cond in (Condition(replays=BOTH_OWN), Condition(lesions=frozenset({"neuron:4=mean"}))):
        with pytest.raises(ValueError, match="simulate"):
            trace(genome, "clock", cond)
        with pytest.raises(ValueError, match="simulate"):
            fitness_table(genome, "clock", cond)


def test_replay_and_neuron_tables_on_the_shipped_squared_solution():
    from selfcause import load_genome

    genome = load_genome("data/populations/squared.json")
    cond = Condition("squared", 0.5, 20.0)
    rows = {r["replay"]: r for r in replay_table(genome, cond)}
    assert list(rows) == ["intact", "own", "yoked +6", "delayed 0.1", "delayed 0.5", "delayed 1", "mean",
                          "removed"]
    assert {**rows["own"], "replay": "intact"} == rows["intact"]
    assert rows["intact"]["reached"] == 12
    assert rows["yoked +6"]["reached"] < rows["intact"]["reached"]
    neurons = neuron_lesion_table(genome, cond, value=0.0)
    assert [r["neuron"] for r in neurons] == ["intact", *range(10)]
    assert neurons[0] == {"neuron": "intact", **{k: rows["intact"][k] for k in ("reached", "lights",
                                                                                 "fitness")}}
    assert min(r["reached"] for r in neurons[1:]) < 12  # some neuron carries the light seeking


def test_cli_simulate_with_replay_and_neuron_lesions(tmp_path, genome_file):
    out = tmp_path / "replay.csv"
    args = ["simulate", "--genome", str(genome_file), "--light", "1,2", "--interference", "squared",
            "--lam", "0.5", "--duration", "2", "--out"]
    assert main([*args, str(tmp_path / "intact.csv"), "--lesion", "interference-left"]) == 0
    assert main([*args, str(out), "--replay", "left,own", "--replay", "right,delayed:0.3",
                 "--lesion", "neuron:4=mean", "--lesion", "interference-left"]) == 0
    frame, intact = pd.read_csv(out), pd.read_csv(tmp_path / "intact.csv")
    assert (frame["psi_left"] == 0).all()
    # the recording is the run without replays and neuron lesions: here, with interference-left
    np.testing.assert_array_equal(frame["psi_right"].to_numpy()[30:], intact["psi_right"].to_numpy()[:-30])


def test_cli_simulate_with_mean_and_constant_replays(tmp_path, genome_file, capsys):
    args = ["simulate", "--genome", str(genome_file), "--light", "1,2", "--interference", "squared",
            "--lam", "0.5", "--duration", "2", "--out"]
    assert main([*args, str(tmp_path / "intact.csv")]) == 0
    assert main([*args, str(tmp_path / "mean.csv"), "--replay", "left,mean", "--replay",
                 "right,constant:0.2"]) == 0
    frame, intact = pd.read_csv(tmp_path / "mean.csv"), pd.read_csv(tmp_path / "intact.csv")
    assert frame["psi_left"].nunique() == 1
    assert frame["psi_left"].iloc[0] == pytest.approx(intact["psi_left"].mean(), abs=1e-12)
    assert (frame["psi_right"] == 0.2).all()
    capsys.readouterr()
    assert main([*args, str(tmp_path / "bad.csv"), "--replay", "left,constant:7"]) == 2
    assert capsys.readouterr().err.strip().endswith("replay constant: ψ lies in [0, 1], got 7")
    assert not (tmp_path / "bad.csv").exists()
