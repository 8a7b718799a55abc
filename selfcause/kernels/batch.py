"""The scoring kernel: fitness (and optionally a thin trace) of many trials at once, LANES to a SIMD
block, with the vectorisable exp and sin/cos of vmath, blocks spread over the cores."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from selfcause.core.params import CUSTOM, MOTOR_LEFT, MOTOR_RIGHT, N_NEURONS, SIGMOID, SINUSOIDAL, SQUARED
from selfcause.kernels.terms import N_TRACE_COLUMNS, psi_table_array, sum_of_times, table_psi
from selfcause.kernels.vmath import vexp, vsincos

LANES = 64
"""Trials per SIMD block of ``score_trials`` (measured fastest here: fewer, longer vector loops per step)."""

def score_trials(tau, bias, weights, genome_of_trial, light_xy, kind, lam, n_steps,
                 env_gain, psi_gain, params, lanes=LANES, psi_table=None):
    """Fitness of many trials: trial n runs genome genome_of_trial[n] on light_xy[n].

    lam: one λ for every trial, or (n_trials,) one per trial (a λ sweep in one batch).
    psi_table: the tabulated ψ of the custom kind (see table_psi).
    tau, bias (P, N) and weights (P, N, N) hold the population. Returns
    fitness (n_trials,), F = Σ d_k² t_k / Σ t_k. Same model as record_trials.
    lanes: trials per SIMD block (see block_lanes for small batches). A plain
    function over the one jitted kernel _run_blocks, which score_trials and
    trace_trials share, so Numba compiles (and caches) it once.
    """
    no_trace = np.zeros((1, 1, N_TRACE_COLUMNS))
    lam_of_trial = _lam_of_trial(lam, genome_of_trial)
    return _run_blocks(tau, bias, weights, genome_of_trial, light_xy, kind, lam_of_trial,
                       n_steps, env_gain, psi_gain, params, no_trace, 0, lanes, psi_table_array(psi_table))


def _lam_of_trial(lam, genome_of_trial):
    """λ per trial, as the kernel takes it (the gains per lane are then bit for bit the scalar's)."""
    lam = np.asarray(lam, dtype=np.float64)
    if lam.ndim == 0:
        return np.full(genome_of_trial.shape[0], float(lam))
    if lam.shape != genome_of_trial.shape:
        raise ValueError("lam: one value, or one per trial")
    return np.ascontiguousarray(lam)


def trace_samples(n_steps, record_every):
    """Samples trace_trials keeps: every record_every-th, plus the last if it falls between."""
    return (n_steps + record_every - 1) // record_every + 1


def trace_trials(tau, bias, weights, genome_of_trial, light_xy, kind, lam, n_steps, record_every,
                 env_gain, psi_gain, params, lanes=LANES, psi_table=None):
    """score_trials that also keeps x, y, α, m_L, m_R every record_every samples.

    Returns (fitness (n_trials,), trace (n_trials, n_samples, 5)) with the
    columns of TRACE_COLUMNS at samples k = 0, record_every, 2·record_every, ...
    and always the last sample K: the fast path for long runs of many lights
    where only the path and the motors are plotted.
    """
    trace = np.zeros((genome_of_trial.shape[0], trace_samples(n_steps, record_every), N_TRACE_COLUMNS))
    fitness = _run_blocks(tau, bias, weights, genome_of_trial, light_xy, kind,
                          _lam_of_trial(lam, genome_of_trial), n_steps, env_gain, psi_gain, params, trace,
                          record_every, lanes, psi_table_array(psi_table))
    return fitness, trace


@njit(cache=True, parallel=True, error_model="numpy")
def _run_blocks(tau, bias, weights, genome_of_trial, light_xy, kind, lam, n_steps, env_gain, psi_gain,
                params, trace, record_every, lanes, table):
    n_trials = genome_of_trial.shape[0]
    n_blocks = (n_trials + lanes - 1) // lanes
    fitness = np.empty(n_trials)
    sum_t = sum_of_times(n_steps, params.dt)
    for block in prange(n_blocks):
        weighted = _score_block(block * lanes, lanes, tau, bias, weights, genome_of_trial, light_xy,
                                kind, lam, n_steps, env_gain, psi_gain, params, trace, record_every, table)
        for lane in range(lanes):
            trial = block * lanes + lane
            if trial < n_trials:
                fitness[trial] = weighted[lane] / sum_t
    return fitness


def block_lanes(n_trials: int, n_threads: int) -> int:
    """Lanes per block: at most LANES, a multiple of 4 (one AVX2 register), and sized so the
    blocks split evenly over the threads with little padding (200 trials on 2 threads: 4 x 52)."""
    n_blocks = -(-n_trials // LANES)
    n_blocks = -(-n_blocks // n_threads) * n_threads
    lanes = -(-n_trials // n_blocks)
    return max(4, min(LANES, -(-lanes // 4) * 4))


@njit(cache=True, inline="always", error_model="numpy")
def _facing_reading(light_x, light_y, x, y, bx, by, radius, intensity):
    """s of the sensor facing (bx, by) on the robot at (x, y): sensor_reading's formula, the facing
    given rather than computed, and branch-free (the division by a zero distance is discarded)."""
    cx = light_x - (x + radius * bx)
    cy = light_y - (y + radius * by)
    dist = math.sqrt(cx * cx + cy * cy)
    s = max(0.0, (bx * cx + by * cy) / dist) / (1.0 + dist * dist) * intensity
    return intensity if dist == 0.0 else s


@njit(cache=True, error_model="numpy")
def _score_block(first, lanes, tau, bias, weights, genome_of_trial, light_xy, kind, lam, n_steps,
                 env_gain, psi_gain, params, trace, record_every, table):
    """Σ_k d_k² t_k for the LANES trials starting at `first` (the last trial pads a short block).

    With record_every > 0, also writes TRACE_COLUMNS of every record_every-th sample into trace.
    """
    n = N_NEURONS
    last = genome_of_trial.shape[0] - 1
    # Per-lane copies, lane index last, so every inner loop is contiguous over lanes.
    w = np.empty((n, n, lanes))
    neg_bias = np.empty((n, lanes))
    dt_over_tau = np.empty((n, lanes))
    lx = np.empty(lanes)
    ly = np.empty(lanes)
    # Per side (row 0 left, 1 right, as env_gain and psi_gain): the input gains of each lane (λ may
    # differ per trial), each computed as the scalar one was; then motor outputs, ψ and ψ's phase.
    gain_env = np.empty((2, lanes))
    gain_psi = np.empty((2, lanes))
    for lane in range(lanes):
        trial = min(first + lane, last)
        g = genome_of_trial[trial]
        lx[lane] = light_xy[trial, 0]
        ly[lane] = light_xy[trial, 1]
        lam_t = lam[trial]
        for side in range(2):
            gain_env[side, lane] = env_gain[side] * (1.0 - lam_t) * params.input_weight
            gain_psi[side, lane] = psi_gain[side] * lam_t * params.input_weight
        for i in range(n):
            neg_bias[i, lane] = -bias[g, i]
            dt_over_tau[i, lane] = params.dt / tau[g, i]
            for j in range(n):
                w[i, j, lane] = weights[g, i, j]
    state = np.zeros((n, lanes))
    out = np.empty((n, lanes))
    acc = np.empty(lanes)
    x = np.zeros(lanes)
    y = np.zeros(lanes)
    alpha = np.full(lanes, math.pi / 2)
    m = np.empty((2, lanes))
    psi = np.zeros((2, lanes))
    phase = np.zeros((2, lanes))
    weighted = np.zeros(lanes)

    dt = params.dt
    radius = params.radius
    intensity = params.intensity
    neg_inv_sqrt_wmax = -1.0 / math.sqrt(params.weight_max)
    cos_th = math.cos(params.sensor_angle)
    sin_th = math.sin(params.sensor_angle)
    sig_k = params.sigmoid_k
    sig_p = params.sigmoid_p
    sine_base = params.sine_base
    sine_rate = params.sine_rate

    for k in range(n_steps + 1):
        t = k * dt
        for lane in range(lanes):
            d2 = (x[lane] - lx[lane]) ** 2 + (y[lane] - ly[lane]) ** 2
            weighted[lane] += d2 * t
        for lane in range(lanes):
            m[0, lane] = 2.0 / (1.0 + vexp(state[MOTOR_LEFT, lane] * neg_inv_sqrt_wmax)) - 1.0
            m[1, lane] = 2.0 / (1.0 + vexp(state[MOTOR_RIGHT, lane] * neg_inv_sqrt_wmax)) - 1.0
        if record_every > 0 and (k % record_every == 0 or k == n_steps):
            sample = (k + record_every - 1) // record_every
            for lane in range(min(lanes, last + 1 - first)):
                row = trace[first + lane, sample]
                row[0], row[1], row[2], row[3], row[4] = x[lane], y[lane], alpha[lane], m[0, lane], m[1, lane]
        if k == n_steps:
            break
        for j in range(n):
            for lane in range(lanes):
                out[j, lane] = 1.0 / (1.0 + vexp(neg_bias[j, lane] - state[j, lane]))
        if kind == SIGMOID:
            for lane in range(lanes):
                psi[0, lane] = 1.0 / (1.0 + vexp(-sig_k * (abs(m[0, lane]) - sig_p)))
                psi[1, lane] = 1.0 / (1.0 + vexp(-sig_k * (abs(m[1, lane]) - sig_p)))
        elif kind == SQUARED:
            for lane in range(lanes):
                psi[0, lane] = m[0, lane] * m[0, lane]
                psi[1, lane] = m[1, lane] * m[1, lane]
        elif kind == CUSTOM:
            for lane in range(lanes):
                psi[0, lane] = table_psi(table, m[0, lane])
                psi[1, lane] = table_psi(table, m[1, lane])
        elif kind == SINUSOIDAL:
            for lane in range(lanes):
                psi[0, lane] = (vsincos(phase[0, lane])[0] + 1.0) / 2.0
                psi[1, lane] = (vsincos(phase[1, lane])[0] + 1.0) / 2.0
                phase[0, lane] += dt * (sine_base + abs(m[0, lane])) * sine_rate
                phase[1, lane] += dt * (sine_base + abs(m[1, lane])) * sine_rate
        for lane in range(lanes):
            sin_a, cos_a = vsincos(alpha[lane])
            # Sensor facings b = (cos(α ± θ), sin(α ± θ)), by rotating (cos α, sin α).
            bxl = cos_a * cos_th - sin_a * sin_th
            byl = sin_a * cos_th + cos_a * sin_th
            bxr = cos_a * cos_th + sin_a * sin_th
            byr = sin_a * cos_th - cos_a * sin_th
            s_l = _facing_reading(lx[lane], ly[lane], x[lane], y[lane], bxl, byl, radius, intensity)
            s_r = _facing_reading(lx[lane], ly[lane], x[lane], y[lane], bxr, byr, radius, intensity)
            # Input neurons have no incoming weights: τ ẏ = −y + ω_I s'.
            i_l = gain_psi[0, lane] * psi[0, lane] + gain_env[0, lane] * s_l
            i_r = gain_psi[1, lane] * psi[1, lane] + gain_env[1, lane] * s_r
            state[0, lane] += dt_over_tau[0, lane] * (i_l - state[0, lane])
            state[1, lane] += dt_over_tau[1, lane] * (i_r - state[1, lane])
            speed = m[0, lane] + m[1, lane]
            x[lane] += dt * speed * cos_a
            y[lane] += dt * speed * sin_a
            alpha[lane] += dt * (m[1, lane] - m[0, lane]) * radius
        for i in range(2, n):
            for lane in range(lanes):
                acc[lane] = 0.0
            for j in range(n):
                for lane in range(lanes):
                    acc[lane] += w[i, j, lane] * out[j, lane]
            for lane in range(lanes):
                state[i, lane] += dt_over_tau[i, lane] * (acc[lane] - state[i, lane])
    return weighted
