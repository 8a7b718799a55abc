"""exp, log, tanh, sin, cos and x**e over arrays, with the same result on every CPU.

What feeds the kernels (a tabulated ψ(m), the probe waveforms, the neurons' mean outputs of a
clamp) used to be computed with numpy's ``exp``, ``tanh``, ``power``...; numpy dispatches those
to SIMD code chosen by the CPU (AVX2, AVX-512, SVML), whose last bits differ between machines,
so a run's numbers depended on where it ran. These are plain IEEE-754 double arithmetic compiled
by Numba without fastmath (so no FMA contraction, no reassociation) and without calls to the C
library, so any CPU that performs the IEEE operations as written computes the same bits (checked
across numpy's and Numba's x86-64 targets by tests/test_same_numbers.py):

* exp: vmath's range reduction and polynomial, extended to the whole double range (inf above
  ln(DBL_MAX), subnormals, then 0, below −708); the same value as ``vmath.vexp`` on [−708, 708].
* log: fdlibm's ``__ieee754_log`` (Sun Microsystems, 1993: under 1 ulp), operation for operation.
* tanh: its Taylor series below 0.625, 1 − 2/(e^{2|x|} + 1) above (where tanh ≥ 1/2, so the
  subtraction loses nothing), ±1 beyond 22.
* sin, cos: vmath's ``vsincos`` (for |x| ≤ SINCOS_MAX; the ψ walker refuses larger arguments).
* x**e: repeated multiplication (binary powering; x**2 is exactly x·x, x**n within |n| ulp) for
  an integer e with |e| ≤ POW_INT_MAX, e^(e·log x) otherwise (within 2 + 2|e·log x| ulp); 0**e is
  0 (e > 0) or inf (e < 0), a negative base NaN.

tests/test_vmath.py measures each against 40-digit decimal arithmetic.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
from numba import njit

from selfcause.kernels.vmath import (
    EXP_POLY,
    LN2_HI,
    LN2_LO,
    LOG2E,
    SHIFTER,
    SHIFTER_BITS,
    bits_f64,
    f64_bits,
    horner,
    vsincos,
)

EXP_OVERFLOW = 709.782712893384
"""Above this e^x is beyond the largest double (1.797e308): inf."""
EXP_UNDERFLOW = -745.1332191019412
"""Below this e^x is below half the smallest subnormal (2^−1075): 0."""
SINCOS_MAX = 1.0e6
"""Largest |x| whose sin and cos vsincos computes to 2 ulp (its reduction by π/2 is exact up to here)."""
POW_INT_MAX = 64
"""Integer exponents up to this magnitude are computed by multiplication (the ψ language's limit)."""

# fdlibm's e_log.c constants, bit for bit (its hexadecimal comments).
_LOG_LN2_HI = float.fromhex("0x1.62e42fee00000p-1")
_LOG_LN2_LO = float.fromhex("0x1.a39ef35793c76p-33")
_TWO54 = 2.0 ** 54
LG1, LG2, LG3, LG4, LG5, LG6, LG7 = (float.fromhex(h) for h in (
    "0x1.5555555555593p-1", "0x1.999999997fa04p-2", "0x1.2492494229359p-2", "0x1.c71c51d8e78afp-3",
    "0x1.7466496cb03dep-3", "0x1.39a09d078c69fp-3", "0x1.2f112df3e5244p-3"))


def _tanh_taylor(highest_power: int) -> tuple:
    """Coefficients of tanh(x) = x + x·z·P(z), z = x², as horner() takes them (highest first).

    tanh x = Σ 2^{2n}(2^{2n} − 1) B_{2n} x^{2n−1} / (2n)!, with the Bernoulli numbers B exact.
    """
    bernoulli = [Fraction(1)]
    for n in range(1, highest_power + 2):
        bernoulli.append(-sum(math.comb(n + 1, k) * bernoulli[k] for k in range(n)) / (n + 1))
    coefficients = [Fraction(4 ** n * (4 ** n - 1)) * bernoulli[2 * n] / math.factorial(2 * n)
                    for n in range(2, (highest_power + 1) // 2 + 1)]  # x^3, x^5, ..., x^highest
    return tuple(float(c) for c in reversed(coefficients))


TANH_SERIES_BELOW = 0.625
"""Below this |x|, tanh is its Taylor series (the next term is under 2e-18 of the value)."""
TANH_POLY = _tanh_taylor(43)
_TANH_HIGH, _TANH_LOW = TANH_POLY[:11], TANH_POLY[11:]
"""TANH_POLY in two tuples: LLVM unrolls (and so vectorises) a Horner loop of 11 steps, not of 21."""
TANH_TINY = 2.0 ** -28
"""Below this |x|, tanh(x) rounds to x."""
TANH_ONE_FROM = 22.0
"""From here on tanh(x) rounds to ±1 (1 − tanh 22 ≈ 1.6e-19)."""


@njit(cache=True, inline="always")
def _horner_on(p, x, coefficients):
    """Horner's rule continued from p: the same operations as one horner() over both tuples."""
    for k in range(len(coefficients)):
        p = p * x + coefficients[k]
    return p


@njit(cache=True, inline="always", error_model="numpy")
def exp_ieee(x):
    """e^x over the whole double range (NaN stays NaN).

    Written without branches (the argument clamped just beyond the range, the answer picked
    after), so that a loop over an array of them vectorises.
    """
    c = min(max(x, EXP_UNDERFLOW - 1.0), EXP_OVERFLOW + 1.0)
    t = c * LOG2E + SHIFTER
    n = t - SHIFTER
    k = f64_bits(t) - SHIFTER_BITS
    r = c - n * LN2_HI
    r = r - n * LN2_LO
    # 2^k as two normal factors, so k from −1076 to 1025 works; exact wherever the result is normal
    half = k >> 1
    y = horner(r, EXP_POLY) * bits_f64((half + 1023) << 52) * bits_f64((k - half + 1023) << 52)
    y = math.inf if x > EXP_OVERFLOW else y
    y = 0.0 if x < EXP_UNDERFLOW else y
    return x if x != x else y


@njit(cache=True, inline="always", error_model="numpy")
def log_ieee(x):
    """log x: fdlibm's __ieee754_log (log 0 = −inf, log of a negative number NaN)."""
    bits = f64_bits(x)
    hx = bits >> 32  # the high word, signed
    lx = bits & 0xFFFFFFFF
    k = 0
    if hx < 0x00100000:  # x < 2^−1022
        if ((hx & 0x7FFFFFFF) | lx) == 0:
            return -math.inf
        if hx < 0:
            return math.nan
        k -= 54
        x *= _TWO54  # a subnormal, scaled up
        bits = f64_bits(x)
        hx = bits >> 32
        lx = bits & 0xFFFFFFFF
    if hx >= 0x7FF00000:
        return x + x
    k += (hx >> 20) - 1023
    hx &= 0x000FFFFF
    i = (hx + 0x95F64) & 0x100000
    x = bits_f64(((hx | (i ^ 0x3FF00000)) << 32) | lx)  # x or x/2, within [√2/2, √2)
    k += i >> 20
    f = x - 1.0
    dk = float(k)
    if (0x000FFFFF & (2 + hx)) < 3:  # −2^−20 <= f < 2^−20
        if f == 0.0:
            return 0.0 if k == 0 else dk * _LOG_LN2_HI + dk * _LOG_LN2_LO
        r = f * f * (0.5 - 0.33333333333333333 * f)
        return f - r if k == 0 else dk * _LOG_LN2_HI - ((r - dk * _LOG_LN2_LO) - f)
    s = f / (2.0 + f)
    z = s * s
    i = hx - 0x6147A
    w = z * z
    j = 0x6B851 - hx
    t1 = w * (LG2 + w * (LG4 + w * LG6))
    t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)))
    i |= j
    r = t2 + t1
    if i > 0:
        hfsq = 0.5 * f * f
        if k == 0:
            return f - (hfsq - s * (hfsq + r))
        return dk * _LOG_LN2_HI - ((hfsq - (s * (hfsq + r) + dk * _LOG_LN2_LO)) - f)
    if k == 0:
        return f - s * (f - r)
    return dk * _LOG_LN2_HI - ((s * (f - r) - dk * _LOG_LN2_LO) - f)


@njit(cache=True, inline="always", error_model="numpy")
def tanh_ieee(x):
    """tanh x (odd, so tanh(−0) = −0; NaN stays NaN).

    Both forms are computed and one picked (no branches, so a loop of them vectorises); from
    TANH_ONE_FROM on, 1 − 2/(e^{2|x|} + 1) is 1 exactly, so |x| is capped there.
    """
    a = abs(x)
    z = x * x
    series = x + x * z * _horner_on(horner(z, _TANH_HIGH), z, _TANH_LOW)
    e = exp_ieee(2.0 * min(a, TANH_ONE_FROM))
    away = 1.0 - 2.0 / (e + 1.0)
    away = away if x > 0.0 else -away
    r = series if a < TANH_SERIES_BELOW else away
    r = x if a < TANH_TINY else r  # tanh x = x − x³/3 rounds to x (and −0 stays −0)
    return x if x != x else r


@njit(cache=True, inline="always", error_model="numpy")
def power_ieee(x, e):
    """x**e for a constant e: multiplication for an integer |e| <= POW_INT_MAX, else e^(e·log x)."""
    if abs(e) <= POW_INT_MAX and e == float(int(e)):
        n = int(abs(e))
        result = 1.0
        base = x
        while n:
            if n & 1:
                result *= base
            n >>= 1
            if n:
                base *= base
        return result if e >= 0.0 else 1.0 / result
    if x > 0.0:
        return exp_ieee(e * log_ieee(x))  # x = inf: e^(±inf) = inf or 0, as it should
    if x == 0.0:
        return 0.0 if e > 0.0 else math.inf
    return math.nan  # a negative base (or NaN) with a fractional exponent


_FUNCTIONS = {"exp": 0, "log": 1, "tanh": 2, "sin": 3, "cos": 4}
"""What :func:`apply` computes, each by the number the one loop (:func:`_apply`) takes for it."""


@njit(cache=True, error_model="numpy")
def _apply(function, x, out):
    """out[i] = f(x[i]) for the f numbered ``function`` in _FUNCTIONS: one loop for all five (a branch
    per element, the same for every element, so well predicted; each result is its function's bits)."""
    for i in range(x.size):
        if function == 0:
            out[i] = exp_ieee(x[i])
        elif function == 1:
            out[i] = log_ieee(x[i])
        elif function == 2:
            out[i] = tanh_ieee(x[i])
        elif function == 3:
            out[i] = vsincos(x[i])[0]
        else:
            out[i] = vsincos(x[i])[1]


@njit(cache=True, error_model="numpy")
def _power(x, e, out):
    for i in range(x.size):
        out[i] = power_ieee(x[i], e)


def apply(name: str, x) -> np.ndarray:
    """name(x) elementwise (name: exp, log, tanh, sin, cos), a new float64 array of x's shape."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    out = np.empty_like(x)
    _apply(_FUNCTIONS[name], x.reshape(-1), out.reshape(-1))
    return out


def power(x, e: float) -> np.ndarray:
    """x**e elementwise for a constant exponent e, a new float64 array of x's shape."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    out = np.empty_like(x)
    _power(x.reshape(-1), float(e), out.reshape(-1))
    return out


def exp(x) -> np.ndarray:
    """e^x elementwise."""
    return apply("exp", x)


def warm_up() -> None:
    """Compile (or load from Numba's cache) every loop here."""
    for name in _FUNCTIONS:
        apply(name, np.zeros(2))
    power(np.ones(2), 2.0)
    power(np.ones(2), 0.5)
