"""exp and sin/cos written so that LLVM can vectorise loops that call them.

libm's exp, sin and cos are opaque calls: a loop over trials that uses them
runs one lane at a time. These versions are range reduction plus a polynomial
in plain arithmetic, with 2^n and the quadrant built by bit-casting between
float64 and int64, so a loop over many trials compiles to SIMD instructions.

Accuracy: within a few ulp of libm over the model's range (tests/test_vmath.py
measures it). The rounding trick x + 1.5·2^52 − 1.5·2^52 == round(x) needs
IEEE arithmetic exactly as written: never compile callers with fastmath's
``reassoc`` flag, which would fold it away.
"""

from __future__ import annotations

import struct
from decimal import Context, Decimal, localcontext
from math import factorial

from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic


@intrinsic
def f64_bits(typingctx, x):
    """The IEEE-754 bits of a float64, as an int64 (no conversion)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def bits_f64(typingctx, n):
    """The float64 whose IEEE-754 bits are the int64 n (no conversion)."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


def _split(value: Decimal, zero_low_bits: int) -> tuple[float, float]:
    """Cody-Waite split: hi has its low mantissa bits zeroed so n*hi is exact."""
    (bits,) = struct.unpack("<q", struct.pack("<d", float(value)))
    hi = struct.unpack("<d", struct.pack("<q", bits & ~((1 << zero_low_bits) - 1)))[0]
    return hi, float(value - Decimal(hi))


SHIFTER = 6755399441055744.0  # 1.5·2^52: adding it rounds |x| < 2^51 to an integer
SHIFTER_BITS = 0x4338000000000000  # its bits; bits(x + SHIFTER) − SHIFTER_BITS == round(x)

# The constants in 60-digit arithmetic, in a context of their own (the process's stays as it was).
with localcontext(Context(prec=60)):
    _PI = Decimal("3.14159265358979323846264338327950288419716939937510582097494459")
    _LN2 = Decimal(2).ln()
    LOG2E = float(1 / _LN2)
    LN2_HI, LN2_LO = _split(_LN2, 32)
    TWO_OVER_PI = float(2 / _PI)
    _PIO2 = _PI / 2
    PIO2_1, _rest = _split(_PIO2, 30)
    PIO2_2, PIO2_3 = _split(_PIO2 - Decimal(PIO2_1), 30)
EXP_ARG_MAX = 708.0  # exp(±708) stays finite and normal

# Taylor coefficients 1/k!: on |r| ≤ ln2/2 the degree-13 remainder is < 1e-17.
_E = [1.0 / factorial(k) for k in range(14)]
E2, E3, E4, E5, E6, E7, E8, E9, E10, E11, E12, E13 = _E[2:]
# sin r = r + r·z·(S3 + z·(S5 + ...)), cos r = 1 − z/2 + z²·(C4 + ...), z = r², |r| ≤ π/4.
S3, S5, S7, S9, S11, S13, S15, S17 = [(-1) ** (k // 2) / factorial(k) for k in range(3, 18, 2)]
C4, C6, C8, C10, C12, C14, C16 = [(-1) ** (k // 2) / factorial(k) for k in range(4, 17, 2)]
# The same, highest degree first, as horner() takes them.
EXP_POLY = (E13, E12, E11, E10, E9, E8, E7, E6, E5, E4, E3, E2, 1.0, 1.0)
SIN_POLY = (S17, S15, S13, S11, S9, S7, S5, S3)
COS_POLY = (C16, C14, C12, C10, C8, C6, C4)


@njit(cache=True, inline="always")
def horner(x, coefficients):
    """Σ c_k x^(n−k) by Horner's rule, coefficients highest degree first (p = p·x + c, in that order).

    The tuple is a compile-time constant, so the loop unrolls into the same straight-line code
    as writing each step out.
    """
    p = coefficients[0]
    for k in range(1, len(coefficients)):
        p = p * x + coefficients[k]
    return p


@njit(cache=True, inline="always")
def vexp(x):
    """e^x, with the argument clamped to ±708 (far outside what the model reaches)."""
    x = min(max(x, -EXP_ARG_MAX), EXP_ARG_MAX)
    t = x * LOG2E + SHIFTER
    n = t - SHIFTER
    k = f64_bits(t) - SHIFTER_BITS
    r = x - n * LN2_HI
    r = r - n * LN2_LO
    return horner(r, EXP_POLY) * bits_f64((k + 1023) << 52)


@njit(cache=True, inline="always")
def vsincos(x):
    """(sin x, cos x) for |x| up to ~1e6 (three-part Cody-Waite reduction by π/2)."""
    t = x * TWO_OVER_PI + SHIFTER
    n = t - SHIFTER
    q = f64_bits(t) - SHIFTER_BITS
    r = x - n * PIO2_1
    r = r - n * PIO2_2
    r = r - n * PIO2_3
    z = r * r
    sin_r = r + r * z * horner(z, SIN_POLY)
    cos_r = 1.0 - 0.5 * z + z * z * horner(z, COS_POLY)
    # Quadrant q: sin x = (s, c, −s, −c)[q & 3], cos x = (c, −s, −c, s)[q & 3].
    swap = (q & 1) != 0
    s = cos_r if swap else sin_r
    c = sin_r if swap else cos_r
    s = -s if (q & 2) != 0 else s
    c = -c if ((q + 1) & 2) != 0 else c
    return s, c
