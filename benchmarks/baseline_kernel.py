"""The straightforward parallel scoring kernel, kept as the speed baseline.

One trial per thread (``prange`` over trials), a scalar loop over time, libm's
exp/sin/cos: the obvious transcription of the model, with no batching. The
project's ``selfcause.kernels.score_trials`` must give the same fitness (to
1e-9 relative) at least twice as fast; ``bench_kernels.py`` measures both.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True)
def baseline_score_trials(tau, bias, weights, genome_of_trial, light_xy, kind, lam, n_steps,
                          env_gain, psi_gain, params):
    n_trials = genome_of_trial.shape[0]
    fitness = np.empty(n_trials)
    sum_t = 0.0
    for k in range(n_steps + 1):
        sum_t += k * params.dt
    for trial in prange(n_trials):
        g = genome_of_trial[trial]
        lx = light_xy[trial, 0]
        ly = light_xy[trial, 1]
        state = np.zeros(10)
        out = np.empty(10)
        x, y, alpha = 0.0, 0.0, math.pi / 2
        phase_l, phase_r = 0.0, 0.0
        weighted = 0.0
        sqrt_wmax = math.sqrt(params.weight_max)
        for k in range(n_steps + 1):
            weighted += ((x - lx) ** 2 + (y - ly) ** 2) * (k * params.dt)
            if k == n_steps:
                break
            m_l = 2.0 / (1.0 + math.exp(-state[8] / sqrt_wmax)) - 1.0
            m_r = 2.0 / (1.0 + math.exp(-state[9] / sqrt_wmax)) - 1.0
            s = np.empty(2)
            for side in range(2):
                theta = params.sensor_angle if side == 0 else -params.sensor_angle
                bx = math.cos(alpha + theta)
                by = math.sin(alpha + theta)
                cx = lx - (x + params.radius * bx)
                cy = ly - (y + params.radius * by)
                dist = math.sqrt(cx * cx + cy * cy)
                if dist == 0.0:
                    s[side] = params.intensity
                else:
                    s[side] = max(0.0, (bx * cx + by * cy) / dist) / (1.0 + dist * dist) * params.intensity
            psi_l, psi_r = 0.0, 0.0
            if kind == 1:
                psi_l = 1.0 / (1.0 + math.exp(-params.sigmoid_k * (abs(m_l) - params.sigmoid_p)))
                psi_r = 1.0 / (1.0 + math.exp(-params.sigmoid_k * (abs(m_r) - params.sigmoid_p)))
            elif kind == 2:
                psi_l, psi_r = m_l * m_l, m_r * m_r
            elif kind == 3:
                psi_l = (math.sin(phase_l) + 1.0) / 2.0
                psi_r = (math.sin(phase_r) + 1.0) / 2.0
            in_l = lam * psi_gain[0] * psi_l + (1.0 - lam) * env_gain[0] * s[0]
            in_r = lam * psi_gain[1] * psi_r + (1.0 - lam) * env_gain[1] * s[1]
            for j in range(10):
                out[j] = 1.0 / (1.0 + math.exp(-(state[j] + bias[g, j])))
            new = np.empty(10)
            for i in range(10):
                acc = 0.0
                for j in range(10):
                    acc += weights[g, i, j] * out[j]
                new[i] = state[i] + params.dt * (-state[i] + acc) / tau[g, i]
            new[0] += params.dt * params.input_weight * in_l / tau[g, 0]
            new[1] += params.dt * params.input_weight * in_r / tau[g, 1]
            state[:] = new
            speed = m_l + m_r
            x, y = x + params.dt * speed * math.cos(alpha), y + params.dt * speed * math.sin(alpha)
            alpha += params.dt * (m_r - m_l) * params.radius
            phase_l += params.dt * (params.sine_base + abs(m_l)) * params.sine_rate
            phase_r += params.dt * (params.sine_base + abs(m_r)) * params.sine_rate
        fitness[trial] = weighted / sum_t
    return fitness


def main(argv=None) -> int:
    """Whole process: `python benchmarks/baseline_kernel.py POPULATION.json T OUT.json [KIND LAM]`.

    Does what `selfcause evaluate --clock --interference KIND --lam LAM` does (default none, 0),
    with the baseline kernel, so the two can be timed as whole processes.
    """
    import json
    import sys

    from selfcause.core.params import DEFAULT_PARAMS, interference_code, n_updates
    from selfcause.genomes.files import load_population
    from selfcause.model.lights import clock_lights

    args = sys.argv[1:] if argv is None else argv
    path, duration, out = args[:3]
    kind, lam = (args[3], float(args[4])) if len(args) > 3 else ("none", 0.0)
    tau, bias, weights = load_population(path).arrays()
    n_pop = tau.shape[0]
    lights = np.ascontiguousarray(np.tile(clock_lights(), (n_pop, 1)))
    gains = np.ones(2)
    fitness = baseline_score_trials(tau, bias, weights, np.repeat(np.arange(n_pop), 12), lights,
                                    interference_code(kind), lam, n_updates(float(duration)), gains, gains,
                                    DEFAULT_PARAMS)
    with Path(out).open("w") as fh:
        json.dump({"fitness": fitness.reshape(n_pop, 12).mean(axis=1).tolist()}, fh)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
