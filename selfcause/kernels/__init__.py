"""The model's Numba code: the two kernels (arrays and scalars in, arrays out) and what they share.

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

The kernels' code is in three modules, named here as one: terms.py (the model's
terms both kernels call, and the recorded columns), record.py and batch.py;
vmath.py and elementary.py are the math they and the model share, and thinning.py
thins lines for drawing. Each jitted function exists once, so Numba compiles (and
caches) it once.
"""

from __future__ import annotations

from selfcause.kernels.batch import (
    LANES,
    _run_blocks,
    _score_block,
    block_lanes,
    score_trials,
    trace_samples,
    trace_trials,
)
from selfcause.kernels.record import _record_kernel, _record_one, record_trials
from selfcause.kernels.terms import (
    N_RECORD_COLUMNS,
    N_TRACE_COLUMNS,
    NO_TABLE,
    RECORD_COLUMNS,
    TRACE_COLUMNS,
    interference,
    motor_output,
    sensor_reading,
    table_psi,
)

__all__ = [
    "LANES",
    "NO_TABLE",
    "N_RECORD_COLUMNS",
    "N_TRACE_COLUMNS",
    "RECORD_COLUMNS",
    "TRACE_COLUMNS",
    "_record_kernel",
    "_record_one",
    "_run_blocks",
    "_score_block",
    "block_lanes",
    "interference",
    "motor_output",
    "record_trials",
    "score_trials",
    "sensor_reading",
    "table_psi",
    "trace_samples",
    "trace_trials",
]
