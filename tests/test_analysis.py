"""Analysis functions on constructed data and on small real runs."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import random_genome

from selfcause.analysis import (
    ORBIT_NEAR,
    box_stats,
    classify_orbit,
    compare_lesion,
    density,
    motor_samples,
    orbit_types,
)
from selfcause.sim import Condition, simulate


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
    assert stats.whisker_high == 8 and 100 > stats.q3 + 1.5 * iqr
    assert stats.whisker_low == 0 and stats.max == 100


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
    with pytest.raises(ValueError):
        classify_orbit(np.zeros(5), np.zeros(4))


def test_orbit_types_of_a_run_have_one_class_per_light():
    run = simulate(random_genome(2), "clock", interference="none", lam=0, duration=2)
    types = orbit_types(run)
    assert types.shape == (12,) and set(types) <= {0, 1, 2}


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
