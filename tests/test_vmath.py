"""The vectorisable exp and sin/cos against numpy's libm, over the ranges the model reaches."""

from __future__ import annotations

import numpy as np
from numba import njit

from selfcause.vmath import vexp, vsincos


@njit
def _exp_all(x):
    out = np.empty_like(x)
    for i in range(x.size):
        out[i] = vexp(x[i])
    return out


@njit
def _sincos_all(x):
    s = np.empty_like(x)
    c = np.empty_like(x)
    for i in range(x.size):
        s[i], c[i] = vsincos(x[i])
    return s, c


def test_exp_is_within_two_ulp_of_libm():
    x = np.concatenate([np.random.default_rng(0).uniform(-700, 700, 200_000),
                        np.random.default_rng(1).uniform(-30, 30, 200_000),
                        np.array([0.0, -0.0, 1.0, -1.0, 0.5 * np.log(2), 708.0, -708.0])])
    rel = np.abs(_exp_all(x) / np.exp(x) - 1)
    assert rel.max() <= 2 * np.finfo(float).eps


def test_exp_saturates_instead_of_overflowing():
    big = _exp_all(np.array([1e4, -1e4]))
    assert np.isfinite(big[0]) and big[0] > 1e300
    assert 0 < big[1] < 1e-300


def test_sincos_is_within_two_ulp_of_libm_for_large_angles():
    x = np.concatenate([np.random.default_rng(2).uniform(-1e4, 1e4, 200_000),
                        np.random.default_rng(3).uniform(-4, 4, 200_000),
                        np.pi / 4 * np.arange(-16, 17)])
    s, c = _sincos_all(x)
    assert np.abs(s - np.sin(x)).max() <= 2 * np.finfo(float).eps
    assert np.abs(c - np.cos(x)).max() <= 2 * np.finfo(float).eps
