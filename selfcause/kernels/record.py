"""The record kernel: one genome on each light in plain scalar code (libm's exp, sin, cos), every
variable recorded, with the replays and neuron clamps of the extensions beyond the paper."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from selfcause.core.params import MOTOR_LEFT, MOTOR_RIGHT, N_NEURONS
from selfcause.kernels.terms import (
    N_RECORD_COLUMNS,
    interference,
    motor_output,
    psi_table_array,
    sensor_reading,
    sum_of_times,
)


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
    table = psi_table_array(psi_table)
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
    sum_t = sum_of_times(n_steps, params.dt)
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
