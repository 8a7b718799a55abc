"""The model's terms as jitted scalar functions, shared by both kernels: the motor output o(y),
a sensor's reading s, the interference ψ(m) and its tabulated form, the Σ t_k of the fitness, and the
columns the kernels record."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from selfcause.core.params import CUSTOM, N_NEURONS, SIGMOID, SINUSOIDAL, SQUARED

# Column order of the array ``record_trials`` writes; sim.py names them.
RECORD_COLUMNS = (
    "t", "x", "y", "alpha",
    "env_left", "env_right", "probe_left", "probe_right",
    "psi_left", "psi_right", "input_left", "input_right",
    "motor_left", "motor_right",
    *(f"n{i}" for i in range(N_NEURONS)),
)
N_RECORD_COLUMNS = len(RECORD_COLUMNS)
TRACE_COLUMNS = ("x", "y", "alpha", "motor_left", "motor_right")
"""What trace_trials keeps of each sample."""
N_TRACE_COLUMNS = len(TRACE_COLUMNS)


@njit(cache=True)
def motor_output(y, weight_max):
    """o(y) = 2/(1 + exp(−y/√ω_max)) − 1, the motor activity in [−1, 1]."""
    return 2.0 / (1.0 + math.exp(-y / math.sqrt(weight_max))) - 1.0


@njit(cache=True)
def sensor_reading(x, y, alpha, theta, light_x, light_y, params):
    """s = max(0, b·c/D)/(1 + D²)·ε for the sensor at angle θ from the facing α."""
    bx = math.cos(alpha + theta)
    by = math.sin(alpha + theta)
    cx = light_x - (x + params.radius * bx)
    cy = light_y - (y + params.radius * by)
    dist = math.sqrt(cx * cx + cy * cy)
    if dist == 0.0:
        return params.intensity
    return max(0.0, (bx * cx + by * cy) / dist) / (1.0 + dist * dist) * params.intensity


@njit(cache=True, inline="always")
def table_psi(table, m):
    """A tabulated ψ(m): linear interpolation in table[j] = ψ(−1 + 2j/M), j = 0..M (M = len − 1).

    The grid is chosen by selfcause.model.psi so that this is within 1e-6 of the expression.
    """
    last = table.shape[0] - 1
    u = (m + 1.0) * (0.5 * last)
    j = min(max(int(u), 0), last - 1)
    f = u - j
    return table[j] + f * (table[j + 1] - table[j])


NO_TABLE = np.zeros(2)
"""The ψ table passed when the interference is a built-in kind (never read then)."""


@njit(cache=True)
def interference(kind, m, phase, params, table):
    """ψ(m) of the ipsilateral motor m (phase c is used by the sinusoidal kind, table by custom)."""
    if kind == CUSTOM:
        return table_psi(table, m)
    if kind == SIGMOID:
        return 1.0 / (1.0 + math.exp(-params.sigmoid_k * (abs(m) - params.sigmoid_p)))
    if kind == SQUARED:
        return m * m
    if kind == SINUSOIDAL:
        return (math.sin(phase) + 1.0) / 2.0
    return 0.0


def psi_table_array(psi_table):
    """The ψ table as the kernels take it: NO_TABLE for a built-in interference."""
    return NO_TABLE if psi_table is None else np.ascontiguousarray(psi_table, dtype=np.float64)


@njit(cache=True)
def sum_of_times(n_steps, dt):
    """Σ_k t_k over the K + 1 samples, summed in step order (the fitness's denominator)."""
    sum_t = 0.0
    for k in range(n_steps + 1):
        sum_t += k * dt
    return sum_t
