"""The model's Numba kernels: arrays and scalars in, arrays out.

Two kernels compute the same model (README.md, "The model"):

* ``record_trials`` runs each trial in plain scalar code (lights in parallel) with libm's
  exp/sin/cos and records every variable for plotting and export. It is the
  straightforward transcription of the equations.
* ``score_trials`` only computes fitness, for many trials at once. Trials are
  packed ``LANES`` to a block, every inner loop runs across the lanes of a
  block so LLVM turns it into SIMD code, exp and sin/cos are the vectorisable
  versions of ``vmath``, and blocks are spread over the cores with ``prange``.

Both take a ``ModelParams`` NamedTuple. Kernels never seed or own randomness.
One Euler step: every derivative from the state at t, then all states advance.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .params import CUSTOM, MOTOR_LEFT, MOTOR_RIGHT, N_NEURONS, SIGMOID, SINUSOIDAL, SQUARED
from .vmath import vexp, vsincos

LANES = 64
"""Trials per SIMD block of ``score_trials`` (measured fastest here: fewer, longer vector loops per step)."""

# Column order of the array ``record_trials`` writes; sim.py names them.
RECORD_COLUMNS = (
    "t", "x", "y", "alpha",
    "env_left", "env_right", "probe_left", "probe_right",
    "psi_left", "psi_right", "input_left", "input_right",
    "motor_left", "motor_right",
) + tuple(f"n{i}" for i in range(N_NEURONS))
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

    The grid is chosen by selfcause.psi so that this is within 1e-6 of the expression.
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


def record_trials(tau, bias, weights, light_xy, kind, lam, n_steps, record_every,
                  env_gain, psi_gain, probe, params, *, replay=None, clamp=None, clamp_step=0,
                  psi_table=None):
    """Simulate one genome on each light (in parallel over lights) and record every variable.

    See _record_kernel for the arrays. The keywords extend the model beyond the paper:
    replay (n_lights, 2, K + 1) with NaN where a side is not replayed: ψ at step k is
    taken from replay[light, side, k] instead of ψ(m) (the reafference test);
    clamp (n_lights, N) with NaN for a free neuron: from step clamp_step on,
    neuron i's output σ(y_i + β_i) is clamp[light, i] (a neuron lesion);
    psi_table: the tabulated ψ of the custom kind (see table_psi).
    """
    n_lights = light_xy.shape[0]
    replay_sides = np.zeros(2)
    if replay is None:
        replay = np.zeros((1, 2, 1))
    elif replay.shape != (n_lights, 2, n_steps + 1):
        raise ValueError("replay: expected (n_lights, 2, K + 1) values")
    else:
        replay_sides = np.array([float(not np.isnan(replay[:, s]).all()) for s in range(2)])
    if clamp is None:
        clamp = np.full((1, N_NEURONS), np.nan)
        clamp_step = n_steps + 1
    elif clamp.shape[0] != n_lights:
        raise ValueError("clamp: one row per light")
    table = NO_TABLE if psi_table is None else np.ascontiguousarray(psi_table, dtype=np.float64)
    return _record_kernel(tau, bias, weights, light_xy, kind, lam, n_steps, record_every, env_gain, psi_gain,
                          probe, params, replay, replay_sides, clamp, int(clamp_step), table)


@njit(cache=True, parallel=True)
def _record_kernel(tau, bias, weights, light_xy, kind, lam, n_steps, record_every,
                   env_gain, psi_gain, probe, params, replay, replay_sides, clamp, clamp_step, table):
    """Simulate one genome on each light (in parallel over lights) and record every variable.

    tau, bias (N,), weights (N, N) with weights[i, j] from j to i; light_xy
    (n_lights, 2); kind the interference code; n_steps K; samples k = 0,
    record_every, 2·record_every, ... ≤ K are recorded. env_gain and psi_gain
    (2,) are 1 or 0 per side (0 = lesioned); probe (2, K + 1) is added to the
    environmental stimulation s before mixing.

    Returns (rec (n_lights, n_samples, N_RECORD_COLUMNS), fitness (n_lights,),
    final (n_lights, 3) = x, y, α after K updates).
    """
    n_lights = light_xy.shape[0]
    n_samples = n_steps // record_every + 1
    rec = np.zeros((n_lights, n_samples, N_RECORD_COLUMNS))
    fitness = np.empty(n_lights)
    final = np.empty((n_lights, 3))
    sum_t = 0.0
    for k in range(n_steps + 1):
        sum_t += k * params.dt
    for light in prange(n_lights):
        weighted = _record_one(tau, bias, weights, light_xy[light, 0], light_xy[light, 1], kind, lam,
                               n_steps, record_every, env_gain, psi_gain, probe, params, rec[light],
                               final[light], replay, replay_sides, light, clamp, clamp_step, table)
        fitness[light] = weighted / sum_t
    return rec, fitness, final


@njit(cache=True)
def _record_one(tau, bias, weights, lx, ly, kind, lam, n_steps, record_every, env_gain, psi_gain, probe,
                params, rec, final, replay, replay_sides, light, clamp, clamp_step, table):
    """One light of record_trials: fills rec (n_samples, columns) and final; returns Σ d_k² t_k."""
    theta = params.sensor_angle
    out = np.empty(N_NEURONS)
    dy = np.empty(N_NEURONS)
    x, y, alpha = 0.0, 0.0, math.pi / 2
    state = np.zeros(N_NEURONS)
    phase_l, phase_r = 0.0, 0.0
    weighted = 0.0
    for k in range(n_steps + 1):
        t = k * params.dt
        m_l = motor_output(state[MOTOR_LEFT], params.weight_max)
        m_r = motor_output(state[MOTOR_RIGHT], params.weight_max)
        s_l = env_gain[0] * sensor_reading(x, y, alpha, theta, lx, ly, params)
        s_r = env_gain[1] * sensor_reading(x, y, alpha, -theta, lx, ly, params)
        psi_l = psi_gain[0] * interference(kind, m_l, phase_l, params, table)
        psi_r = psi_gain[1] * interference(kind, m_r, phase_r, params, table)
        # A replayed side takes ψ from the recording (1·ψ and 0·ψ are exact, as above).
        if replay_sides[0] != 0.0:
            psi_l = psi_gain[0] * replay[light, 0, k]
        if replay_sides[1] != 0.0:
            psi_r = psi_gain[1] * replay[light, 1, k]
        in_l = lam * psi_l + (1.0 - lam) * (s_l + probe[0, k])
        in_r = lam * psi_r + (1.0 - lam) * (s_r + probe[1, k])
        weighted += ((x - lx) ** 2 + (y - ly) ** 2) * t
        if k % record_every == 0:
            row = rec[k // record_every]
            row[0], row[1], row[2], row[3] = t, x, y, alpha
            row[4], row[5], row[6], row[7] = s_l, s_r, probe[0, k], probe[1, k]
            row[8], row[9], row[10], row[11] = psi_l, psi_r, in_l, in_r
            row[12], row[13] = m_l, m_r
            for i in range(N_NEURONS):
                row[14 + i] = state[i]
        if k == n_steps:
            break
        # τ_i ẏ_i = −y_i + Σ_j ω_ij σ(y_j + β_j) + I_i
        for j in range(N_NEURONS):
            out[j] = 1.0 / (1.0 + math.exp(-(state[j] + bias[j])))
        if k >= clamp_step:  # a clamped neuron sends a constant output from then on
            for j in range(N_NEURONS):
                if not math.isnan(clamp[light, j]):
                    out[j] = clamp[light, j]
        for i in range(N_NEURONS):
            acc = 0.0
            for j in range(N_NEURONS):
                acc += weights[i, j] * out[j]
            dy[i] = -state[i] + acc
        dy[0] += params.input_weight * in_l
        dy[1] += params.input_weight * in_r
        for i in range(N_NEURONS):
            state[i] += params.dt * dy[i] / tau[i]
        speed = m_l + m_r
        x_new = x + params.dt * speed * math.cos(alpha)
        y_new = y + params.dt * speed * math.sin(alpha)
        alpha += params.dt * (m_r - m_l) * params.radius
        x, y = x_new, y_new
        phase_l += params.dt * (params.sine_base + abs(m_l)) * params.sine_rate
        phase_r += params.dt * (params.sine_base + abs(m_r)) * params.sine_rate
    final[0], final[1], final[2] = x, y, alpha
    return weighted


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
                       n_steps, env_gain, psi_gain, params, no_trace, 0, lanes, _table(psi_table))


def _lam_of_trial(lam, genome_of_trial):
    """λ per trial, as the kernel takes it (the gains per lane are then bit for bit the scalar's)."""
    lam = np.asarray(lam, dtype=np.float64)
    if lam.ndim == 0:
        return np.full(genome_of_trial.shape[0], float(lam))
    if lam.shape != genome_of_trial.shape:
        raise ValueError("lam: one value, or one per trial")
    return np.ascontiguousarray(lam)


def _table(psi_table):
    return NO_TABLE if psi_table is None else np.ascontiguousarray(psi_table, dtype=np.float64)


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
                          record_every, lanes, _table(psi_table))
    return fitness, trace


@njit(cache=True, parallel=True, error_model="numpy")
def _run_blocks(tau, bias, weights, genome_of_trial, light_xy, kind, lam, n_steps, env_gain, psi_gain,
                params, trace, record_every, lanes, table):
    n_trials = genome_of_trial.shape[0]
    n_blocks = (n_trials + lanes - 1) // lanes
    fitness = np.empty(n_trials)
    sum_t = 0.0
    for k in range(n_steps + 1):
        sum_t += k * params.dt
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
    # Input gains per lane (λ may differ per trial), each computed as the scalar one was.
    gain_env_l = np.empty(lanes)
    gain_env_r = np.empty(lanes)
    gain_psi_l = np.empty(lanes)
    gain_psi_r = np.empty(lanes)
    for lane in range(lanes):
        trial = min(first + lane, last)
        g = genome_of_trial[trial]
        lx[lane] = light_xy[trial, 0]
        ly[lane] = light_xy[trial, 1]
        lam_t = lam[trial]
        gain_env_l[lane] = env_gain[0] * (1.0 - lam_t) * params.input_weight
        gain_env_r[lane] = env_gain[1] * (1.0 - lam_t) * params.input_weight
        gain_psi_l[lane] = psi_gain[0] * lam_t * params.input_weight
        gain_psi_r[lane] = psi_gain[1] * lam_t * params.input_weight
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
    phase_l = np.zeros(lanes)
    phase_r = np.zeros(lanes)
    m_l = np.empty(lanes)
    m_r = np.empty(lanes)
    psi_l = np.zeros(lanes)
    psi_r = np.zeros(lanes)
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
            m_l[lane] = 2.0 / (1.0 + vexp(state[MOTOR_LEFT, lane] * neg_inv_sqrt_wmax)) - 1.0
            m_r[lane] = 2.0 / (1.0 + vexp(state[MOTOR_RIGHT, lane] * neg_inv_sqrt_wmax)) - 1.0
        if record_every > 0 and (k % record_every == 0 or k == n_steps):
            sample = (k + record_every - 1) // record_every
            for lane in range(min(lanes, last + 1 - first)):
                row = trace[first + lane, sample]
                row[0], row[1], row[2], row[3], row[4] = x[lane], y[lane], alpha[lane], m_l[lane], m_r[lane]
        if k == n_steps:
            break
        for j in range(n):
            for lane in range(lanes):
                out[j, lane] = 1.0 / (1.0 + vexp(neg_bias[j, lane] - state[j, lane]))
        if kind == SIGMOID:
            for lane in range(lanes):
                psi_l[lane] = 1.0 / (1.0 + vexp(-sig_k * (abs(m_l[lane]) - sig_p)))
                psi_r[lane] = 1.0 / (1.0 + vexp(-sig_k * (abs(m_r[lane]) - sig_p)))
        elif kind == SQUARED:
            for lane in range(lanes):
                psi_l[lane] = m_l[lane] * m_l[lane]
                psi_r[lane] = m_r[lane] * m_r[lane]
        elif kind == CUSTOM:
            for lane in range(lanes):
                psi_l[lane] = table_psi(table, m_l[lane])
                psi_r[lane] = table_psi(table, m_r[lane])
        elif kind == SINUSOIDAL:
            for lane in range(lanes):
                psi_l[lane] = (vsincos(phase_l[lane])[0] + 1.0) / 2.0
                psi_r[lane] = (vsincos(phase_r[lane])[0] + 1.0) / 2.0
                phase_l[lane] += dt * (sine_base + abs(m_l[lane])) * sine_rate
                phase_r[lane] += dt * (sine_base + abs(m_r[lane])) * sine_rate
        for lane in range(lanes):
            sin_a, cos_a = vsincos(alpha[lane])
            # Sensor facings b = (cos(α ± θ), sin(α ± θ)), by rotating (cos α, sin α).
            bxl = cos_a * cos_th - sin_a * sin_th
            byl = sin_a * cos_th + cos_a * sin_th
            bxr = cos_a * cos_th + sin_a * sin_th
            byr = sin_a * cos_th - cos_a * sin_th
            cx = lx[lane] - (x[lane] + radius * bxl)
            cy = ly[lane] - (y[lane] + radius * byl)
            dist = math.sqrt(cx * cx + cy * cy)
            s_l = max(0.0, (bxl * cx + byl * cy) / dist) / (1.0 + dist * dist) * intensity
            s_l = intensity if dist == 0.0 else s_l
            cx = lx[lane] - (x[lane] + radius * bxr)
            cy = ly[lane] - (y[lane] + radius * byr)
            dist = math.sqrt(cx * cx + cy * cy)
            s_r = max(0.0, (bxr * cx + byr * cy) / dist) / (1.0 + dist * dist) * intensity
            s_r = intensity if dist == 0.0 else s_r
            # Input neurons have no incoming weights: τ ẏ = −y + ω_I s'.
            i_l = gain_psi_l[lane] * psi_l[lane] + gain_env_l[lane] * s_l
            i_r = gain_psi_r[lane] * psi_r[lane] + gain_env_r[lane] * s_r
            state[0, lane] += dt_over_tau[0, lane] * (i_l - state[0, lane])
            state[1, lane] += dt_over_tau[1, lane] * (i_r - state[1, lane])
            speed = m_l[lane] + m_r[lane]
            x[lane] += dt * speed * cos_a
            y[lane] += dt * speed * sin_a
            alpha[lane] += dt * (m_r[lane] - m_l[lane]) * radius
        for i in range(2, n):
            for lane in range(lanes):
                acc[lane] = 0.0
            for j in range(n):
                for lane in range(lanes):
                    acc[lane] += w[i, j, lane] * out[j, lane]
            for lane in range(lanes):
                state[i, lane] += dt_over_tau[i, lane] * (acc[lane] - state[i, lane])
    return weighted
