"""Analysis functions on constructed data and on small real runs."""

from __future__ import annotations

import re

import numpy as np
import pytest
from conftest import random_genome

from selfcause.analysis.paper import (
    ORBIT_LABELS,
    ORBIT_MEANINGS,
    ORBIT_NEAR,
    ORBIT_TYPE1_MIN,
    ORBIT_TYPE2_FORWARD,
    box_stats,
    classify_orbit,
    compare_lesion,
    density,
    describe_lights,
    motor_frame,
    motor_samples,
    orbit_rule,
    orbit_summary,
    orbit_types,
    probe_response,
    raincloud_rows,
    runs_frame,
)
from selfcause.model.sim import Condition, Trajectories, simulate


def test_box_stats_agree_with_numpy():
    values = np.random.default_rng(4).normal(0.2, 0.3, 5001)
    stats = box_stats(values)
    q1, med, q3 = np.percentile(values, [25, 50, 75])
    assert (stats.q1, stats.median, stats.q3) == (q1, med, q3)
    assert stats.mean == pytest.approx(values.mean())
    assert (stats.min, stats.max, stats.n) == (values.min(), values.max(), 5001)


def test_whiskers_stop_at_the_last_point_within_one_and_a_half_iqr():
    values = np.array([0.0, 1, 2, 3, 4, 5, 6, 7, 8, 100])
    stats = box_stats(values)
    iqr = stats.q3 - stats.q1
    assert stats.whisker_high == 8
    assert stats.q3 + 1.5 * iqr < 100
    assert stats.whisker_low == 0
    assert stats.max == 100


def test_box_stats_refuse_empty_or_nan():
    for bad in ([], [1.0, np.nan]):
        with pytest.raises(ValueError, match="values"):
            box_stats(bad)


def test_density_integrates_to_one_and_peaks_at_the_mode():
    values = np.random.default_rng(5).normal(-0.4, 0.05, 20000)
    grid, dens = density(values)
    assert np.trapezoid(dens, grid) == pytest.approx(1.0, abs=0.01)
    assert grid[np.argmax(dens)] == pytest.approx(-0.4, abs=0.02)


def _trace(speed_pattern, distance=0.5, n=2000):
    speed = np.resize(np.asarray(speed_pattern, dtype=float), n)
    return speed, np.full(n, distance)


def test_orbit_forward_circling_is_type_2():
    assert classify_orbit(*_trace([0.8, 0.9, 1.0])) == 2


def test_orbit_forward_and_backward_passes_are_type_1():
    assert classify_orbit(*_trace([0.6] * 30 + [-0.5] * 70)) == 1


def test_far_from_the_light_is_no_orbit_whatever_the_motors():
    assert classify_orbit(*_trace([0.8], distance=ORBIT_NEAR + 0.1)) == 0
    assert classify_orbit(*_trace([0.6] * 30 + [-0.5] * 70, distance=5.0)) == 0


def test_standing_still_near_the_light_is_no_orbit():
    assert classify_orbit(*_trace([0.0])) == 0


def test_only_the_orbit_phase_counts():
    """A backwards approach in the first half does not stop a forward orbit being Type 2."""
    speed = np.concatenate([np.full(1000, -0.7), np.full(1000, 0.7)])
    distance = np.concatenate([np.full(1000, 3.0), np.full(1000, 0.4)])
    assert classify_orbit(speed, distance) == 2


def test_orbit_input_is_checked():
    with pytest.raises(ValueError, match="speed and distance: two 1-D arrays of the same length"):
        classify_orbit(np.zeros(5), np.zeros(4))


def test_orbit_types_of_a_run_have_one_class_per_light():
    run = simulate(random_genome(2), "clock", interference="none", lam=0, duration=2)
    types = orbit_types(run)
    assert types.shape == (12,)
    assert set(types) <= set(ORBIT_LABELS)


def test_orbit_types_of_a_run_are_classify_orbit_of_each_light():
    """orbit_types reads only the window, for speed: the same classes as the whole rows give."""
    from selfcause.library import default_library

    library = default_library()
    for name, interference in (("ancestor", "none"), ("squared", "squared"), ("sigmoid", "sigmoid")):
        run = simulate(library.genome(name), "clock", interference=interference, lam=0.5,
                       duration=13.37)
        speed = run.column("motor_left") + run.column("motor_right")
        expected = [classify_orbit(speed[i], run.distance()[i]) for i in range(12)]
        assert orbit_types(run).tolist() == expected


def test_motor_samples_pool_the_window_and_square_on_request():
    run = simulate(random_genome(3), "clock", interference="squared", lam=0.5, duration=6)
    plain = motor_samples(run, window=(2, 5))
    squared = motor_samples(run, window=(2, 5), squared=True)
    assert plain["motor_left"].size == 12 * 301
    np.testing.assert_array_equal(squared["motor_right"], plain["motor_right"] ** 2)
    with pytest.raises(ValueError, match="window"):
        motor_samples(run, window=(20, 50))


def test_lesion_equals_intact_when_lambda_is_zero():
    comparison = compare_lesion(random_genome(4), Condition("sigmoid", 0.0, 5.0),
                                {"interference-left", "interference-right"})
    np.testing.assert_array_equal(comparison.intact.column("x"), comparison.lesioned.column("x"))
    np.testing.assert_array_equal(comparison.reached_intact, comparison.reached_lesioned)


def test_an_environment_lesion_changes_the_run():
    comparison = compare_lesion(random_genome(4), Condition("none", 0.0, 5.0), {"environment-left",
                                                                                "environment-right"})
    assert np.any(comparison.intact.column("x") != comparison.lesioned.column("x"))
    assert np.all(comparison.lesioned.column("env_left") == 0)


# --- additions for the analysis pages ---------------------------------------------------------


def test_orbit_circling_backwards_is_its_own_class():
    """The shipped ancestor's orbit: a small circle driven backwards all the time (not a paper type)."""
    assert classify_orbit(*_trace([-0.12, -0.13])) == 3
    assert ORBIT_LABELS[3] == "circling backwards"
    mostly_back = [-0.5] * 97 + [0.5] * 3  # 3 % forwards: below Type 1's minimum, above nothing
    assert classify_orbit(*_trace(mostly_back)) == 3
    assert classify_orbit(*_trace([-0.5] * 90 + [0.5] * 10)) == 1


def test_the_rule_in_words_names_the_thresholds_the_code_uses():
    text = " ".join(orbit_rule())
    assert f"{ORBIT_NEAR:g}" in text
    assert f"{round(100 * ORBIT_TYPE2_FORWARD)}%" in text
    assert f"{round(100 * ORBIT_TYPE1_MIN)}%" in text


def test_describe_lights_and_the_orbit_summary():
    assert describe_lights([5, 1, 2, 3, 7, 8, 12]) == "1-3, 5, 7-8, 12"
    assert describe_lights([]) == "none"
    summary = orbit_summary(np.arange(1, 13), np.array([1] * 6 + [0] * 5 + [2]))
    assert summary == "Type 1 on lights 1-6; Type 2 on light 12; no orbit on lights 7-11"


def test_raincloud_rows_agree_with_numpy():
    rng = np.random.default_rng(8)
    samples = {"a": {"motor_left": rng.normal(size=900), "motor_right": rng.uniform(-1, 1, 900)},
               "b": {"motor_left": rng.normal(1, 2, 500), "motor_right": rng.normal(size=500) ** 2}}
    rows = raincloud_rows(samples)
    assert [(r["solution"], r["motor"]) for r in rows] == [("a", "motor_left"), ("a", "motor_right"),
                                                          ("b", "motor_left"), ("b", "motor_right")]
    for row in rows:
        v = samples[row["solution"]][row["motor"]]
        q1, median, q3 = np.percentile(v, [25, 50, 75])
        assert (row["min"], row["q1"], row["median"], row["q3"]) == (v.min(), q1, median, q3)
        assert row["max"] == v.max()
        assert row["mean"] == pytest.approx(v.mean())
        assert row["n"] == v.size


def _constructed_run(columns: dict, duration: float = 10.0) -> Trajectories:
    """A Trajectories of one light from given columns (each sampled at t = 0, 0.01, ..., duration)."""
    t = np.arange(round(duration / 0.01) + 1) * 0.01
    names = ("t", *columns)
    data = np.stack([t, *(np.broadcast_to(np.asarray(v, dtype=float), t.shape) for v in columns.values())],
                    axis=-1)[None]
    return Trajectories(Condition(duration=duration), np.array([[0.0, 3.0]]), np.array([1]), data,
                        np.zeros(1), np.zeros((1, 3)), names)


def test_probe_response_reads_the_window_after_the_onset():
    t = np.arange(1001) * 0.01
    left = np.where((t >= 4) & (t < 6), 0.8, -0.6)  # drives forwards for 2 time units after t = 4
    run = _constructed_run({"motor_left": left, "motor_right": np.full(t.size, 0.3),
                            "psi_left": left ** 2, "psi_right": np.full(t.size, 0.09)})
    r = probe_response(run, onset=4.0, span=5.0)
    assert r["max_left"] == 0.8
    assert r["max_right"] == 0.3
    assert r["max_net"] == pytest.approx(1.1)
    assert r["forward_time"] == pytest.approx(2.0, abs=0.011)
    window = (t >= 4 - 1e-9) & (t <= 9 + 1e-9)
    assert r["mean_psi_left"] == pytest.approx((left[window] ** 2).mean())
    with pytest.raises(ValueError, match="after the end"):
        probe_response(run, onset=12.0)


def test_motor_frame_keeps_the_window_and_squares_on_request():
    run = simulate(random_genome(3), "clock", interference="squared", lam=0.5, duration=3)
    frame = motor_frame({"x": run}, window=(1, 2), squared=True)
    assert len(frame) == 12 * 101
    assert set(frame["solution"]) == {"x"}
    assert frame["t"].between(1 - 1e-9, 2 + 1e-9).all()
    np.testing.assert_array_equal(frame["psi_left"], frame["motor_left"] ** 2)
    pooled = motor_samples(run, (1, 2))["motor_right"]
    np.testing.assert_array_equal(np.sort(frame["motor_right"]), np.sort(pooled))


def test_runs_frame_names_each_run():
    run = simulate(random_genome(3), [(1.0, 1.0)], duration=1)
    frame = runs_frame({"intact": run, "lesioned": run})
    assert list(frame.columns[:3]) == ["run", "light", "light_x"]
    assert len(frame) == 2 * 101
    assert list(frame["run"].unique()) == ["intact", "lesioned"]


def test_lesion_comparison_gives_orbit_types_of_both_runs():
    comparison = compare_lesion(random_genome(4), Condition("squared", 0.5, 4.0), {"interference-left"})
    intact, lesioned = comparison.orbit_types()
    np.testing.assert_array_equal(intact, orbit_types(comparison.intact))
    assert lesioned.shape == (12,)


def test_the_orbit_key_says_what_each_type_is_without_claiming_what_the_ancestor_does():
    words = " ".join(ORBIT_MEANINGS.values()) + " ".join(orbit_rule())
    assert "ancestor" not in words
    assert "Type 1" in ORBIT_MEANINGS[1]
    assert "backward" in ORBIT_MEANINGS[1]


def test_threshold_shares_are_the_census_measure_per_side_and_per_light():
    from selfcause.analysis.paper import below_threshold_share, one_light, threshold_shares
    run = simulate(random_genome(3), "clock", Condition("sigmoid", 0.5, 6.0))
    shares = threshold_shares(run, (2.0, 6.0))
    assert shares == {side: below_threshold_share(run, side, (2.0, 6.0), 0.5) for side in ("left", "right")}
    light = one_light(run, 4)
    mask = (run.t >= 2.0 - 1e-9) & (run.t <= 6.0 + 1e-9)
    expected = float(np.mean(np.abs(run.column("motor_left")[4, mask]) < 0.5))
    assert threshold_shares(light, (2.0, 6.0))["left"] == expected
    with pytest.raises(ValueError, match=re.escape("light: expected an index 0..11")):
        one_light(run, 12)


def test_psi_samples_are_the_recorded_interference_of_the_runs_own_function():
    from selfcause.analysis.paper import psi_samples
    genome = random_genome(4)
    sine = simulate(genome, "clock", Condition("sinusoidal", 0.5, 4.0))
    values = psi_samples(sine, (1.0, 4.0))
    mask = (sine.t >= 1.0 - 1e-9) & (sine.t <= 4.0 + 1e-9)
    assert np.array_equal(values["motor_right"], sine.column("psi_right")[:, mask].ravel())
    assert not np.allclose(values["motor_left"], motor_samples(sine, (1.0, 4.0), squared=True)["motor_left"])
    none = simulate(genome, "clock", Condition("none", 0.5, 4.0))
    assert np.all(psi_samples(none, (1.0, 4.0))["motor_left"] == 0)
