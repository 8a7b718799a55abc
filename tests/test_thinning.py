"""Lines thinned for drawing keep every sample within their tolerance (selfcause.kernels.thinning)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import distance_to_polyline

from selfcause.kernels.thinning import simplify, simplify_rows, simplify_scaled, simplify_scaled_rows


@pytest.mark.parametrize("seed", range(6))
def test_every_sample_lies_within_the_tolerance_of_the_thinned_line(seed):
    rng = np.random.default_rng(seed)  # a random walk that turns, doubles back and dawdles
    steps = rng.normal(size=(3000, 2)) * rng.choice([0.001, 0.05], size=(3000, 1))
    x, y = np.cumsum(steps, axis=0).T
    for tolerance in (0.002, 0.02, 0.2):
        keep = simplify(x, y, tolerance)
        assert keep[0] == 0
        assert keep[-1] == x.size - 1
        assert np.all(np.diff(keep) > 0)
        assert distance_to_polyline(x, y, x[keep], y[keep]).max() <= tolerance + 1e-12
    assert simplify(x, y, 0.2).size < simplify(x, y, 0.002).size < x.size


def test_a_path_that_runs_out_past_its_chord_and_back_is_kept():
    # out along +x, far back past the start, then to the end: every point is on the chord's line,
    # but the turn points are far from the chord as a segment
    x = np.array([0.0, 1.0, 2.0, 3.0, 2.0, 1.0, 0.0, -1.0, -2.0, -1.0, 0.0, 0.5])
    y = np.zeros_like(x)
    keep = simplify(x, y, 0.01)
    assert {3, 8} <= set(keep.tolist())
    assert distance_to_polyline(x, y, x[keep], y[keep]).max() <= 0.01


def test_a_straight_line_keeps_its_ends_and_a_sine_its_turns():
    t = np.linspace(0, 1, 1001)
    assert simplify(t, 2 * t + 1, 1e-9).tolist() == [0, 1000]
    x = np.linspace(0, 4 * np.pi, 4001)
    keep = simplify(x, np.sin(x), 1e-3)
    peaks = [np.argmin(np.abs(x - v)) for v in (np.pi / 2, 3 * np.pi / 2, 5 * np.pi / 2, 7 * np.pi / 2)]
    assert all(np.min(np.abs(keep - p)) <= 40 for p in peaks)  # a point near every crest and trough


def test_gaps_stay_gaps():
    x = np.arange(10.0)
    y = np.zeros(10)
    y[4] = np.nan
    keep = simplify(x, y, 0.1).tolist()
    assert keep == [0, 3, 4, 5, 9]  # each finite run with its ends, and the gap itself


def test_scaled_tolerance_is_in_pixels_of_each_axis():
    t = np.linspace(0, 50, 5001)
    y = 0.01 * np.sin(t)  # a wiggle 0.02 high: on a 100-pixel row of span 0.02 it is all there
    fine = simplify_scaled(t, y, 50 / 600, 0.02 / 100, 0.25)
    coarse = simplify_scaled(t, y, 50 / 600, 10.0 / 100, 0.25)  # on a row of span 10 it is flat
    assert fine.size > 50
    assert coarse.tolist() == [0, 5000]


def test_bad_input_is_refused_with_a_message():
    with pytest.raises(ValueError, match="x and y must be 1-d and alike"):
        simplify(np.zeros(3), np.zeros(4), 0.1)
    with pytest.raises(ValueError, match="tolerance must be at least 0"):
        simplify(np.zeros(3), np.zeros(3), -1)
    assert simplify(np.zeros(0), np.zeros(0), 0.1).tolist() == []
    assert simplify(np.zeros(1), np.zeros(1), 0.1).tolist() == [0]


def test_rows_thinned_together_are_thinned_as_one_by_one():
    rng = np.random.default_rng(4)
    x = np.cumsum(rng.normal(size=(5, 2000)), axis=1)
    y = np.cumsum(rng.normal(size=(5, 2000)), axis=1)
    y[2, 700:705] = np.nan  # a gap: that row alone goes the slow way
    tolerances = [0.1, 0.5, 0.5, 2.0, 0.0]
    together = simplify_rows(x, y, tolerances)
    assert len(together) == 5
    for row, kept in enumerate(together):
        assert np.array_equal(kept, simplify(x[row], y[row], tolerances[row]))
    assert all(np.array_equal(a, b) for a, b in zip(simplify_rows(x, y, 0.5),
                                                     [simplify(x[r], y[r], 0.5) for r in range(5)],
                                                     strict=True))
    t = np.linspace(0, 50, 2000)
    scaled = simplify_scaled_rows(t, y[[0, 1]], 0.1, [0.02, 0.0], 0.25)
    assert np.array_equal(scaled[0], simplify_scaled(t, y[0], 0.1, 0.02, 0.25))
    assert np.array_equal(scaled[1], simplify_scaled(t, y[1], 0.1, 0.0, 0.25))  # 0 counts as 1


def test_bad_rows_are_refused_with_a_message():
    with pytest.raises(ValueError, match="2-d and alike"):
        simplify_rows(np.zeros(3), np.zeros(3), 0.1)
    with pytest.raises(ValueError, match="at least 0"):
        simplify_rows(np.zeros((2, 3)), np.zeros((2, 3)), [0.1, -1.0])
    with pytest.raises(ValueError, match="one pixel height per row"):
        simplify_scaled_rows(np.zeros(3), np.zeros((2, 3)), 1.0, [1.0], 0.25)
