"""The vectorisable exp and sin/cos against numpy's libm, over the ranges the model reaches; the ψ
language's and the probes' functions (selfcause.kernels.elementary) against 40-digit decimal arithmetic."""

from __future__ import annotations

import math
from decimal import Context, Decimal, localcontext

import numpy as np
import pytest
from numba import njit

from selfcause.kernels import elementary
from selfcause.kernels.vmath import vexp, vsincos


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

    code = ("import decimal; before = decimal.getcontext().prec; import selfcause.kernels.vmath as v; "
            "after = decimal.getcontext().prec; "
            "print(before, after, repr((v.LOG2E, v.LN2_HI, v.LN2_LO, v.TWO_OVER_PI, "
            "v.PIO2_1, v.PIO2_2, v.PIO2_3)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    before, after, constants = out.split(" ", 2)
    assert before == after == "28"
    assert constants.strip() == repr((1.4426950408889634, 0.6931467056274414, 4.7493250390316726e-07,
                                      0.6366197723675814, 1.570796251296997, 7.549789415861596e-08,
                                      5.390302858158119e-15))


# --- selfcause.kernels.elementary: the ψ language's and the probes' functions, against 40-digit decimals ---

DIGITS = Context(prec=40)
PI = Decimal("3.14159265358979323846264338327950288419716939937510582097494459")


def ulp_error(got: float, exact: Decimal) -> float:
    """|got − exact| in units of the last place of exact (rounded to a double)."""
    return float(abs(Decimal(got) - exact) / Decimal(math.ulp(float(exact))))


def worst(got, exact) -> float:
    return max(ulp_error(float(g), e) for g, e in zip(got, exact, strict=True))


def _sin_cos(x: float) -> tuple[Decimal, Decimal]:
    """sin x and cos x to 40 digits (Taylor series after reducing x by 2π to 60 digits)."""
    with localcontext(Context(prec=60)):
        r = Decimal(x)
        r -= (r / (2 * PI)).to_integral_value() * 2 * PI
        s, c, term, k = Decimal(0), Decimal(0), Decimal(1), 0
        while k < 200:
            if k % 4 == 0:
                c += term
            elif k % 4 == 1:
                s += term
            elif k % 4 == 2:
                c -= term
            else:
                s -= term
            k += 1
            term = term * r / k
        return +s, +c


def test_exp_is_within_two_ulp_over_the_whole_double_range():
    rng = np.random.default_rng(10)
    x = np.concatenate([rng.uniform(-745, 709.78, 4000), rng.uniform(-3, 3, 4000),
                        rng.uniform(-745.13, -708, 500)])  # subnormal results
    assert worst(elementary.exp(x), [DIGITS.exp(Decimal(v)) for v in x.tolist()]) <= 2.0


def test_exp_is_vmaths_exp_where_both_are_defined_and_ieee_outside():
    x = np.random.default_rng(11).uniform(-708, 708, 100_000)
    np.testing.assert_array_equal(elementary.exp(x), _exp_all(x))
    special = elementary.exp(np.array([np.nan, np.inf, -np.inf, 710.0, -746.0, 0.0, -0.0]))
    np.testing.assert_array_equal(special, [np.nan, np.inf, 0.0, np.inf, 0.0, 1.0, 1.0])


def test_log_is_within_one_ulp_and_ieee_at_the_edges():
    rng = np.random.default_rng(12)
    x = np.concatenate([np.exp(rng.uniform(-744, 709, 4000)), rng.uniform(0.5, 2.0, 4000),
                        rng.uniform(1 - 1e-6, 1 + 1e-6, 500), rng.uniform(5e-324, 1e-308, 500)])
    assert worst(elementary.apply("log", x), [DIGITS.ln(Decimal(v)) for v in x.tolist()]) <= 1.0
    special = elementary.apply("log", np.array([0.0, -0.0, -1.0, -np.inf, np.nan, np.inf, 1.0]))
    np.testing.assert_array_equal(special, [-np.inf, -np.inf, np.nan, np.nan, np.nan, np.inf, 0.0])


def _tanh(x: float) -> Decimal:
    with localcontext(Context(prec=60)):
        e = (2 * Decimal(x)).exp()
        return +((e - 1) / (e + 1))


def test_tanh_is_within_two_ulp_and_odd():
    rng = np.random.default_rng(13)
    x = np.concatenate([rng.uniform(-1, 1, 4000), rng.uniform(-25, 25, 4000), rng.uniform(-1e-7, 1e-7, 200),
                        np.array([0.625, -0.625, np.nextafter(0.625, 0), 22.0, 21.9])])
    got = elementary.apply("tanh", x)
    assert worst(got, [_tanh(v) for v in x.tolist()]) <= 2.0
    np.testing.assert_array_equal(elementary.apply("tanh", -x), -got)
    special = elementary.apply("tanh", np.array([-0.0, np.inf, -np.inf, np.nan]))
    np.testing.assert_array_equal(special, [-0.0, 1.0, -1.0, np.nan])
    assert np.signbit(special[0])


def test_sin_and_cos_are_within_two_ulp_up_to_the_limit_the_psi_walker_allows():
    rng = np.random.default_rng(14)
    x = np.concatenate([rng.uniform(-elementary.SINCOS_MAX, elementary.SINCOS_MAX, 1500),
                        rng.uniform(-10, 10, 1500)])
    exact = [_sin_cos(v) for v in x.tolist()]
    assert worst(elementary.apply("sin", x), [s for s, _ in exact]) <= 2.0
    assert worst(elementary.apply("cos", x), [c for _, c in exact]) <= 2.0


@pytest.mark.parametrize("n", [2, 3, 5, 7, -1, -2, -3, 17, 64, -64])
def test_integer_powers_are_repeated_multiplications(n):
    """x**n multiplies (binary powering: n−1 roundings at most), so x**2 is exactly x·x; the error
    is below |n| ulp where libm's pow has under 1 (the ψ tolerance, 1e-6, is 10^10 times that)."""
    x = np.random.default_rng(15).uniform(0.05, 3.0, 3000) * np.where(np.arange(3000) % 2, 1, -1)
    got = elementary.power(x, float(n))
    if n == 2:
        np.testing.assert_array_equal(got, x * x)
    assert worst(got, [Decimal(v) ** n for v in x.tolist()]) <= max(1.0, abs(n))


@pytest.mark.parametrize("e", [0.5, 1.5, -0.5, -2.5, 3.7, 63.5])
def test_fractional_powers_are_exp_of_e_log_x(e):
    """Within 2 + 2·|e·ln x| ulp (the rounding of e·ln x, magnified by exp)."""
    x = np.exp(np.random.default_rng(16).uniform(-7, 2.3, 3000))
    got = elementary.power(x, e)
    for v, g in zip(x.tolist(), got.tolist(), strict=True):
        with localcontext(Context(prec=60)):
            exact = +(Decimal(e) * Decimal(v).ln()).exp()
        assert ulp_error(g, exact) <= 2 + 2 * abs(e * math.log(v)), (v, e)


def test_powers_of_zero_negative_and_infinite_bases():
    bases = np.array([0.0, -0.0, -2.0, np.inf, np.nan, 1.0])
    np.testing.assert_array_equal(elementary.power(bases, 0.5), [0.0, 0.0, np.nan, np.inf, np.nan, 1.0])
    np.testing.assert_array_equal(elementary.power(bases, -0.5), [np.inf, np.inf, np.nan, 0.0, np.nan, 1.0])
    np.testing.assert_array_equal(elementary.power(bases, -1.0), [np.inf, -np.inf, -0.5, 0.0, np.nan, 1.0])
    np.testing.assert_array_equal(elementary.power(bases, 3.0), [0.0, -0.0, -8.0, np.inf, np.nan, 1.0])
    np.testing.assert_array_equal(elementary.power(bases, 0.0), np.ones(6))


def test_the_functions_keep_the_shape_of_their_argument():
    x = np.linspace(-1, 1, 12).reshape(3, 4)
    for name in ("exp", "log", "tanh", "sin", "cos"):
        assert elementary.apply(name, x).shape == (3, 4)
    assert elementary.power(x, 2.0).shape == (3, 4)
