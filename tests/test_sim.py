"""The Python front: checked conditions, light parsing, result tables."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from conftest import random_genome

from selfcause.model.lights import clock_lights, square_lights
from selfcause.model.sim import MAX_DURATION, Condition, Probe, evaluate, parse_lights, simulate


@pytest.mark.parametrize(("changes", "field"), [
    ({"interference": "cubic"}, "interference"),
    ({"lam": 1.5}, "lam"), ({"lam": -0.1}, "lam"), ({"lam": float("nan")}, "lam"),
    ({"lam": "a lot"}, "lam"),
    ({"duration": 0}, "duration"), ({"duration": MAX_DURATION * 2}, "duration"),
    ({"duration": float("inf")}, "duration"), ({"duration": 0.001}, "duration"),
    ({"lesions": frozenset({"brain-left"})}, "lesion"),
])
def test_bad_conditions_are_refused_with_a_message_naming_the_field(changes, field):
    with pytest.raises(ValueError, match=f"^{re.escape(field)}") as info:
        Condition(**changes)
    message = str(info.value)
    assert "\n" not in message


@pytest.mark.parametrize(("text", "field"), [
    ("up,spike,1,1,1", "probe side"), ("left,zap,1,1,1", "probe kind"),
    ("left,spike,1,0,1", "probe duration"), ("left,spike,-1,1,1", "probe onset"),
    ("left,spike,1,1,nan", "probe amplitude"), ("left,spike,1,1", "probe"),
])
def test_bad_probes_are_refused(text, field):
    with pytest.raises(ValueError, match=f"^{field}"):
        Probe.parse(text)


def test_probe_shapes():
    t = np.arange(0, 5, 0.5)
    square = Probe("left", "square", 1.0, 2.0, 3.0).values(t)
    np.testing.assert_array_equal(square, np.where((t >= 1) & (t < 3), 3.0, 0.0))
    plateau = Probe("left", "plateau", 1.0, 2.0, 3.0).values(t)
    assert plateau[t < 1].max() == 0
    assert plateau[-1] == 3.0
    assert plateau[3] == pytest.approx(0.75)
    spike = Probe("left", "spike", 1.0, 0.5, 2.0).values(t)
    assert spike[2] == 2.0
    assert spike[3] == pytest.approx(2 * math.exp(-1))
    both = Probe("left", "spike-and-plateau", 1.0, 0.5, 2.0).values(t)
    assert both[2] == 2.0
    assert both[-1] == pytest.approx(1.0, abs=1e-3)


def test_condition_gains_follow_lesions_and_the_light():
    c = Condition(lesions=frozenset({"environment-right", "interference-left"}))
    np.testing.assert_array_equal(c.env_gain(), [1, 0])
    np.testing.assert_array_equal(c.psi_gain(), [0, 1])
    np.testing.assert_array_equal(Condition(light_on=False).env_gain(), [0, 0])


def test_clock_lights_are_numbered_like_a_clock():
    lights = clock_lights()
    np.testing.assert_allclose(lights[11], [0, 3], atol=1e-12)
    np.testing.assert_allclose(lights[2], [3, 0], atol=1e-12)
    np.testing.assert_allclose(lights[5], [0, -3], atol=1e-12)
    np.testing.assert_allclose(lights[8], [-3, 0], atol=1e-12)


def test_square_lights_form_a_square_of_radius_three():
    lights = square_lights(0.3)
    np.testing.assert_allclose(np.hypot(*lights.T), 3.0)
    np.testing.assert_allclose(lights[0], -lights[2])
    np.testing.assert_allclose(lights[1], -lights[3])


def test_negative_and_bad_light_texts():
    assert parse_lights(["-1.5,2", "3,-0"]) == [(-1.5, 2.0), (3.0, -0.0)]
    for bad in ("1", "1,2,3", "a,b", "nan,1", "1,inf"):
        with pytest.raises(ValueError, match=r"^light"):
            parse_lights([bad])


def test_simulate_frame_has_the_contract_columns():
    run = simulate(random_genome(3), "clock", interference="squared", lam=0.5, duration=1)
    frame = run.to_frame()
    required = ["light", "light_x", "light_y", "t", "x", "y", "alpha", "env_left", "env_right",
                "psi_left", "psi_right", "input_left", "input_right", "motor_left", "motor_right",
                *[f"n{i}" for i in range(10)]]
    assert set(required) <= set(frame.columns)
    assert len(frame) == 12 * 101
    assert list(frame["light"].unique()) == list(range(1, 13))
    assert frame["t"].iloc[-1] == pytest.approx(1.0)
    np.testing.assert_allclose(run.final_distance, run.distance()[:, -1])


def test_input_is_the_documented_mix_of_interference_and_environment():
    run = simulate(random_genome(6), [(1, 2)], interference="sigmoid", lam=0.3, duration=2,
                   probes=(Probe("left", "square", 0.5, 1, 0.7),))
    np.testing.assert_allclose(
        run.column("input_left"),
        0.3 * run.column("psi_left") + 0.7 * (run.column("env_left") + run.column("probe_left")))


def test_evaluate_is_the_mean_over_lights_of_simulate():
    genomes = [random_genome(s) for s in (1, 2)]
    from selfcause.genomes.types import Population

    scores = evaluate(Population(tuple(genomes)), "clock", interference="sigmoid", lam=0.5, duration=3)
    for genome, score in zip(genomes, scores, strict=True):
        run = simulate(genome, "clock", interference="sigmoid", lam=0.5, duration=3)
        assert score == pytest.approx(run.mean_fitness, rel=1e-9)


def test_bad_lights_are_refused():
    for bad in ([], [(0, float("nan"))], "square", [("a", 1)]):
        with pytest.raises(ValueError, match=r"^lights"):
            simulate(random_genome(1), bad, duration=1)


def test_warm_up_compiles_everything_a_user_click_needs():
    """After warm_up, simulating, tracing, scoring real genomes and drawing a run compile nothing new."""
    import subprocess
    import sys

    code = """
from selfcause import figures, kernels
from selfcause.kernels import thinning
from selfcause.model import sim
from selfcause.evolution.evolve import condition_score
from selfcause.evolution.ga import random_state, step
from selfcause.genomes.types import Genome, Population
import numpy as np
sim.warm_up()
before = (len(kernels._record_kernel.signatures), len(kernels._run_blocks.signatures),
          len(thinning._keep.signatures))
w = np.zeros((10, 10)); w[8, 3] = 1.0
g = Genome.from_arrays(np.full(10, 0.5), np.zeros(10), w)
sim.simulate(g, "clock", interference="squared", lam=0.5, duration=0.5)
sim.simulate(g, [(1.0, -2.0)], interference="sigmoid", lam=0.5, duration=0.5, record_every=5,
             probes=(sim.Probe("left", "spike", 0.1, 0.1, 1.0),), light_on=False)
sim.trace(g, "clock", interference="sinusoidal", lam=0.5, duration=0.5)
sim.evaluate(Population((g, g)), "clock", duration=0.5)
step(random_state(1, 10), condition_score(sim.Condition(duration=0.5)))
run = sim.simulate(g, "clock", duration=0.5)
figures.arena_figure(run, as_dict=True); figures.timeseries_figure(run, 0, as_dict=True)
after = (len(kernels._record_kernel.signatures), len(kernels._run_blocks.signatures),
         len(thinning._keep.signatures))
print(before == after, before, after)
"""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.startswith("True"), result.stdout


def test_finite_is_the_one_checked_number_parser():
    """selfcause.core.checked.finite: sim's messages by default, the pages' (40 characters shown) with
    clip."""
    from selfcause.core.checked import finite
    from selfcause.model.sim import finite as from_sim

    assert from_sim is finite
    assert finite("lam", "0.25") == 0.25
    with pytest.raises(ValueError, match=r"^lam: expected a number, got 'x'$"):
        finite("lam", "x")
    with pytest.raises(ValueError, match=r"^lam: expected a finite number, got nan$"):
        finite("lam", float("nan"))
    with pytest.raises(ValueError, match=r"^lam: expected a number, got None$"):
        finite("lam", None)
    with pytest.raises(ValueError, match=r"^T: expected a number, got 'aaaaa'$"):
        finite("T", "a" * 50, clip=5)
    with pytest.raises(ValueError, match=r"^T: expected a finite number, got 'inf'$"):
        finite("T", float("inf"), clip=40)
    assert finite("T", "5", 0, 10, lo_open=True) == 5.0
    with pytest.raises(ValueError, match=r"^T: must be > 0 and <= 10, got 0$"):
        finite("T", 0, 0, 10, lo_open=True)
    with pytest.raises(ValueError, match=r"^T: must be >= 1 and <= 10, got 11$"):
        finite("T", 11, 1, 10)
    with pytest.raises(ValueError, match=r"^T: must be >= 1, got 0.5$"):
        finite("T", 0.5, 1)
