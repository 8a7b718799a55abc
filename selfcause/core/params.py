"""Every constant of the model, named once, with the paper's default.

Symbols follow Garner & Egbert (2022). Derived values (Δt/τ, √ω_max, Σt_k)
are computed where they are used, never stored as a second default.
"""

from __future__ import annotations

import math
from typing import NamedTuple

# --- indexing (code numbers neurons 0..9; the paper numbers them 1..10) ------
N_NEURONS = 10
"""N: neurons in the CTRNN."""
INPUT_LEFT, INPUT_RIGHT = 0, 1
"""Input neurons: I_0 = ω_I s'_L, I_1 = ω_I s'_R. Their incoming weights are 0."""
MOTOR_LEFT, MOTOR_RIGHT = 8, 9
"""Motor neurons: m_L = o(y_8), m_R = o(y_9)."""
INPUT_NEURONS = (INPUT_LEFT, INPUT_RIGHT)

# --- interference functions ψ(m) ---------------------------------------------
INTERFERENCE_KINDS = ("none", "sigmoid", "squared", "sinusoidal")
"""Names accepted everywhere; their position is the code the kernels see."""
NONE, SIGMOID, SQUARED, SINUSOIDAL = range(4)
CUSTOM = 4
"""The code of a user's ψ(m), tabulated by selfcause.model.psi (not in INTERFERENCE_KINDS: it needs an
expression)."""

# --- genome bounds -------------------------------------------------------------
DT = 0.01
"""Δt: explicit Euler step."""
TAU_BOUNDS = (DT, 3.0)
"""τ ∈ [Δt, 3]; the paper says 0 < τ < 3, the lower bound Δt keeps the Euler leak stable."""
BIAS_BOUNDS = (-5.0, 5.0)
"""β ∈ [−5, 5]."""
WEIGHT_BOUNDS = (-5.0, 5.0)
"""ω ∈ [−5, 5]."""

# --- lights ---------------------------------------------------------------------
LIGHT_DISTANCE = 3.0
"""Radius of the circle the evolution and clock lights lie on."""


class ModelParams(NamedTuple):
    """The physical and neural constants of one model, as the kernels see them.

    A NamedTuple (not a dataclass) because Numba takes NamedTuples as arguments.
    """

    dt: float = DT
    """Δt, the Euler step."""
    radius: float = 0.25
    """r: robot radius, sensor offset from the centre, and turning factor in α̇ = (m_R − m_L)·r."""
    intensity: float = 5.0
    """ε: light intensity in s = max(0, b·ĉ)/(1 + D²)·ε."""
    input_weight: float = 5.0
    """ω_I: input scaling, I_0 = ω_I s'_L."""
    weight_max: float = 5.0
    """ω_max: used in the motor output o(y) = 2/(1 + exp(−y/√ω_max)) − 1."""
    sensor_angle: float = math.pi / 3
    """θ: the left sensor sits at +θ from the facing, the right at −θ."""
    sigmoid_k: float = 50.0
    """k: steepness of the sigmoid interference ψ = 1/(1 + exp(−k(|m| − p)))."""
    sigmoid_p: float = 0.5
    """p: threshold of the sigmoid interference."""
    sine_base: float = 0.1
    """b: base frequency term of the sinusoidal interference, ċ = (b + |m|)·r_f."""
    sine_rate: float = 8.0
    """r_f: frequency range of the sinusoidal interference."""


DEFAULT_PARAMS = ModelParams()


def interference_code(kind: str) -> int:
    """The kernel code of an interference function named by the user."""
    try:
        return INTERFERENCE_KINDS.index(kind)
    except ValueError:
        raise ValueError(
            f"interference: unknown kind {kind!r}; choose one of {', '.join(INTERFERENCE_KINDS)}"
        ) from None


def n_updates(duration: float, dt: float = DT) -> int:
    """K = round(T/Δt): the number of Euler updates of a trial of duration T."""
    return round(duration / dt)


NEURON_ROLES = {0: "left input", 1: "right input", 8: "left motor", 9: "right motor"}
"""What each neuron (0..9, as in the trajectory columns) is wired to; the others are interneurons."""
