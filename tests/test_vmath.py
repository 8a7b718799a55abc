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
    assert np.isfinite(big[0])
    assert big[0] > 1e300
    assert 0 < big[1] < 1e-300


def test_sincos_is_within_two_ulp_of_libm_for_large_angles():
    x = np.concatenate([np.random.default_rng(2).uniform(-1e4, 1e4, 200_000),
                        np.random.default_rng(3).uniform(-4, 4, 200_000),
                        np.pi / 4 * np.arange(-16, 17)])
    s, c = _sincos_all(x)
    assert np.abs(s - np.sin(x)).max() <= 2 * np.finfo(float).eps
    assert np.abs(c - np.cos(x)).max() <= 2 * np.finfo(float).eps


def test_importing_vmath_leaves_the_decimal_context_alone():
    """vmath computes its constants in a context of its own: the process's precision is unchanged."""
    import subprocess
    import sys

    code = ("import decimal; before = decimal.getcontext().prec; import selfcause.vmath as v; "
            "after = decimal.getcontext().prec; "
            "print(before, after, repr((v.LOG2E, v.LN2_HI, v.LN2_LO, v.TWO_OVER_PI, "
            "v.PIO2_1, v.PIO2_2, v.PIO2_3)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    before, after, constants = out.split(" ", 2)
    assert before == after == "28"
    assert constants.strip() == repr((1.4426950408889634, 0.6931467056274414, 4.7493250390316726e-07,
                                      0.6366197723675814, 1.570796251296997, 7.549789415861596e-08,
                                      5.390302858158119e-15))
