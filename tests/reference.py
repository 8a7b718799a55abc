"""Independent pure-Python reference implementation of the model.

This module re-implements the Garner & Egbert (2022) model (a two-wheeled,
light-seeking robot controlled by a 10-neuron CTRNN, with motor-to-sensor
"interference") directly from the specification (the README's "The model" section) plus
the project's decisions on probes, lesions and recorded columns.  The test
suite uses it to check the fast Numba kernels number for number.

It is deliberately slow and literal: standard library only (``math``), plain
floats and lists, one line per equation where possible, with the equation in a
comment.  It MUST NOT import anything from ``selfcause`` (nor be derived from
its code): its whole value is that it is independent.

Public functions
----------------
reference_trajectory(tau, bias, weights, light, interference, lam, duration,
                     lesions=(), probes=(), light_on=True, dt=0.01,
                     replay=None, clamps=None, clamp_from=0.0, psi=None)
reference_fitness(tau, bias, weights, light, interference, lam, duration,
                  dt=0.01)
clock_lights()
probe_value(kind, onset, duration, amplitude, t)
"""

import math

# ---------------------------------------------------------------------------
# Model constants (README.md, "The model")
# ---------------------------------------------------------------------------
DT = 0.01                      # Δt, Euler step
ROBOT_RADIUS = 0.25            # r, robot radius and turning factor in α̇
LIGHT_INTENSITY = 5.0          # ε, light intensity
INPUT_WEIGHT = 5.0             # ω_I, input scaling weight
WEIGHT_MAX = 5.0               # ω_max, weight bound used in the motor output
N_NEURONS = 10                 # N, number of neurons
SENSOR_ANGLE_LEFT = math.pi / 3     # θ_L, left sensor angle relative to facing
SENSOR_ANGLE_RIGHT = -math.pi / 3   # θ_R, right sensor angle relative to facing

# Neuron roles (0-based)
INPUT_LEFT = 0                 # left input neuron (receives I_0 = ω_I s'_L)
INPUT_RIGHT = 1                # right input neuron (receives I_1 = ω_I s'_R)
MOTOR_LEFT = 8                 # left motor neuron (m_L = o(y_8))
MOTOR_RIGHT = 9                # right motor neuron (m_R = o(y_9))

# Interference functions
SIGMOID_K = 50.0               # k, steepness of the "avoidable" sigmoid ψ
SIGMOID_P = 0.5                # p, midpoint of the "avoidable" sigmoid ψ
SINUSOID_B = 0.1               # b, baseline phase speed of the sinusoidal ψ
SINUSOID_RF = 8.0              # r_f, phase-rate factor of the sinusoidal ψ

# Initial state
INITIAL_X = 0.0                # x(0)
INITIAL_Y = 0.0                # y(0)
INITIAL_ALPHA = math.pi / 2    # α(0), facing +y
INITIAL_NEURON = 0.0           # y_i(0)
INITIAL_PHASE = 0.0            # c(0), both sides

# Lights
LIGHT_RADIUS = 3.0             # radius of the evaluation (clock) lights

INTERFERENCE_KINDS = ("none", "sigmoid", "squared", "sinusoidal")
PROBE_KINDS = ("spike", "plateau", "spike-and-plateau", "square")
SIDES = ("left", "right")
LESIONS = ("interference-left", "interference-right",
           "environment-left", "environment-right")

COLUMNS = (
    ["t", "x", "y", "alpha",
     "env_left", "env_right",
     "probe_left", "probe_right",
     "psi_left", "psi_right",
     "input_left", "input_right",
     "motor_left", "motor_right"]
    + ["n%d" % i for i in range(N_NEURONS)]
)


# ---------------------------------------------------------------------------
# Small helpers
# ---------------------------------------------------------------------------
def _exp(x):
    """math.exp, but +inf on overflow (IEEE behaviour, like numpy) instead of raising."""
    try:
        return math.exp(x)
    except OverflowError:
        return math.inf


def logistic(x):
    """σ(x) = 1 / (1 + e^(−x)), the standard logistic."""
    return 1.0 / (1.0 + _exp(-x))


def motor_output(y):
    """o(y) = 2 / (1 + exp(−y / √ω_max)) − 1."""
    return 2.0 / (1.0 + _exp(-y / math.sqrt(WEIGHT_MAX))) - 1.0


def sensor_stimulation(x, y, alpha, theta, lx, ly):
    """Environmental stimulation s of the sensor at angle θ (README.md, "The model", step 2)."""
    sx = x + ROBOT_RADIUS * math.cos(alpha + theta)   # sensor x = x + r cos(α+θ)
    sy = y + ROBOT_RADIUS * math.sin(alpha + theta)   # sensor y = y + r sin(α+θ)
    bx = math.cos(alpha + theta)                      # b = (cos(α+θ), ·)
    by = math.sin(alpha + theta)                      # b = (·, sin(α+θ))
    cx = lx - sx                                      # c = light − sensor
    cy = ly - sy
    d = math.sqrt(cx * cx + cy * cy)                  # D = |c|
    if d == 0.0:
        return LIGHT_INTENSITY                        # if D = 0, s = ε
    return max(0.0, (bx * cx + by * cy) / d) / (1.0 + d * d) * LIGHT_INTENSITY  # s = max(0, b·c/D)/(1+D²)·ε


def interference_value(kind, m, c):
    """ψ for the given interference kind, ipsilateral motor m and phase c."""
    if kind == "none":
        return 0.0                                                    # ψ = 0
    if kind == "sigmoid":
        return 1.0 / (1.0 + _exp(-SIGMOID_K * (abs(m) - SIGMOID_P)))  # ψ = 1/(1+exp(−k(|m|−p)))
    if kind == "squared":
        return m * m                                                  # ψ = m²
    if kind == "sinusoidal":
        return (math.sin(c) + 1.0) / 2.0                              # ψ = (sin c + 1)/2
    raise ValueError(f"unknown interference kind: {kind!r}")


def probe_value(kind, onset, duration, amplitude, t):
    """Value p(t) of one probe stimulus (project decision on probes).

    u = t − onset, A = amplitude, d = duration; p = 0 for u < 0, else
    square: A if u < d else 0; spike: A·exp(−u/d); plateau: A·min(1, u/d);
    spike-and-plateau: A·(1 + exp(−u/d))/2.
    """
    if kind not in PROBE_KINDS:
        raise ValueError(f"unknown probe kind: {kind!r}")
    if not duration > 0:
        raise ValueError(f"probe duration must be > 0, got {duration!r}")
    u = t - onset                                          # u = t − onset
    if u < 0:
        return 0.0                                         # p = 0 before onset
    if kind == "square":
        return amplitude if u < duration else 0.0          # p = A if u < d else 0
    if kind == "spike":
        return amplitude * math.exp(-u / duration)         # p = A exp(−u/d)
    if kind == "plateau":
        return amplitude * min(1.0, u / duration)          # p = A min(1, u/d)
    return amplitude * (1.0 + math.exp(-u / duration)) / 2.0  # p = A (1 + exp(−u/d))/2


def _unpack_probe(probe):
    """(side, kind, onset, duration, amplitude) from a 5-sequence or an object with those attributes."""
    if hasattr(probe, "side") and hasattr(probe, "kind"):
        side, kind = probe.side, probe.kind
        onset, duration, amplitude = probe.onset, probe.duration, probe.amplitude
    else:
        side, kind, onset, duration, amplitude = probe
    if side not in SIDES:
        raise ValueError(f"unknown probe side: {side!r}")
    if kind not in PROBE_KINDS:
        raise ValueError(f"unknown probe kind: {kind!r}")
    if not duration > 0:
        raise ValueError(f"probe duration must be > 0, got {duration!r}")
    return side, kind, float(onset), float(duration), float(amplitude)


def _check_genome(tau, bias, weights):
    tau = [float(v) for v in tau]
    bias = [float(v) for v in bias]
    weights = [[float(v) for v in row] for row in weights]
    if len(tau) != N_NEURONS or len(bias) != N_NEURONS:
        raise ValueError("tau and bias must have %d values" % N_NEURONS)
    if len(weights) != N_NEURONS or any(len(row) != N_NEURONS for row in weights):
        raise ValueError("weights must be %dx%d" % (N_NEURONS, N_NEURONS))
    return tau, bias, weights


# ---------------------------------------------------------------------------
# The trajectory
# ---------------------------------------------------------------------------
def reference_trajectory(tau, bias, weights, light, interference, lam, duration,
                         lesions=(), probes=(), light_on=True, dt=DT,
                         replay=None, clamps=None, clamp_from=0.0, psi=None):
    """Simulate one trial; return a dict of columns (lists of length K+1).

    tau, bias: 10 floats each; weights[i][j] = weight from neuron j to neuron i;
    light = (lx, ly); interference in {"none","sigmoid","squared","sinusoidal"};
    lam = λ in [0, 1]; duration = T, with K = round(T/dt) Euler updates and
    K+1 samples at t_k = k*dt.  Values in sample k are computed from the state
    at t_k, before the update.  The weight matrix is used exactly as given
    (rows 0 and 1 are not forced to zero here).

    Beyond the paper (project decisions):
    replay = {"left": [ψ_0, ..., ψ_K], ...}: that side's ψ at step k is replay[side][k]
    instead of ψ(m) (an interference lesion still zeroes it);
    clamps = {i: value}: neuron i's output σ(y_i + β_i) is value at every t_k ≥ clamp_from;
    psi: a Python function of m, the interference when interference == "custom".
    The outputs σ(y_i + β_i) that the neurons send (after clamps) are returned as
    columns "o0".."o9" (K values: the last sample has no update).
    """
    tau, bias, weights = _check_genome(tau, bias, weights)
    if interference not in INTERFERENCE_KINDS and not (interference == "custom" and psi is not None):
        raise ValueError(f"unknown interference kind: {interference!r}")
    replay = dict(replay or {})
    clamps = dict(clamps or {})
    lesions = set(lesions)
    for lesion in lesions:
        if lesion not in LESIONS:
            raise ValueError(f"unknown lesion: {lesion!r}")
    probe_list = [_unpack_probe(p) for p in probes]
    lx, ly = float(light[0]), float(light[1])
    lam = float(lam)
    dt = float(dt)
    n_updates = round(duration / dt)                      # K = round(T/Δt)

    # Initial state
    x = INITIAL_X                                          # x(0) = 0
    y = INITIAL_Y                                          # y(0) = 0
    alpha = INITIAL_ALPHA                                  # α(0) = π/2
    neurons = [INITIAL_NEURON] * N_NEURONS                 # y_i(0) = 0
    phase_left = INITIAL_PHASE                             # c_L(0) = 0
    phase_right = INITIAL_PHASE                            # c_R(0) = 0

    out = {name: [] for name in COLUMNS}
    for i in range(N_NEURONS):
        out["o%d" % i] = []

    def side_interference(side, k, m, phase):
        """ψ of one side at step k, from its motor m (and phase c at t_k)."""
        if "interference-" + side in lesions:
            return 0.0                                     # ψ = 0 (lesion)
        if side in replay:
            return replay[side][k]                         # ψ = recorded ψ(t_k) (replay)
        if interference == "custom":
            return psi(m)                                  # ψ = the user's ψ(m)
        return interference_value(interference, m, phase)

    for k in range(n_updates + 1):
        t = k * dt                                         # t_k = kΔt (not accumulated)

        # 1. Motors, on the neuron state (not y + β)
        m_left = motor_output(neurons[MOTOR_LEFT])         # m_L = o(y_8)
        m_right = motor_output(neurons[MOTOR_RIGHT])       # m_R = o(y_9)

        # 2. Environmental stimulation, after light_on / environment lesions
        if light_on and "environment-left" not in lesions:
            s_left = sensor_stimulation(x, y, alpha, SENSOR_ANGLE_LEFT, lx, ly)
        else:
            s_left = 0.0                                   # s_L = 0 (light off / lesion)
        if light_on and "environment-right" not in lesions:
            s_right = sensor_stimulation(x, y, alpha, SENSOR_ANGLE_RIGHT, lx, ly)
        else:
            s_right = 0.0                                  # s_R = 0 (light off / lesion)

        # Probes: p(t_k), summed per side
        p_left = 0.0
        p_right = 0.0
        for side, kind, onset, pdur, amp in probe_list:
            if side == "left":
                p_left += probe_value(kind, onset, pdur, amp, t)
            else:
                p_right += probe_value(kind, onset, pdur, amp, t)

        # 3. Interference, from the ipsilateral motor (and phase c at t_k)
        psi_left = side_interference("left", k, m_left, phase_left)
        psi_right = side_interference("right", k, m_right, phase_right)

        # 4. Mixed input
        in_left = lam * psi_left + (1.0 - lam) * (s_left + p_left)      # s'_L = λψ_L + (1−λ)(s_L + p_L)
        in_right = lam * psi_right + (1.0 - lam) * (s_right + p_right)  # s'_R = λψ_R + (1−λ)(s_R + p_R)
        external = [0.0] * N_NEURONS                       # I_i = 0 for i ≥ 2
        external[INPUT_LEFT] = INPUT_WEIGHT * in_left      # I_0 = ω_I s'_L
        external[INPUT_RIGHT] = INPUT_WEIGHT * in_right    # I_1 = ω_I s'_R

        # Record sample k (state at t_k, before the update)
        out["t"].append(t)
        out["x"].append(x)
        out["y"].append(y)
        out["alpha"].append(alpha)
        out["env_left"].append(s_left)
        out["env_right"].append(s_right)
        out["probe_left"].append(p_left)
        out["probe_right"].append(p_right)
        out["psi_left"].append(psi_left)
        out["psi_right"].append(psi_right)
        out["input_left"].append(in_left)
        out["input_right"].append(in_right)
        out["motor_left"].append(m_left)
        out["motor_right"].append(m_right)
        for i in range(N_NEURONS):
            out["n%d" % i].append(neurons[i])

        if k == n_updates:
            break                                          # K updates, K+1 samples

        # 5. Neuron derivatives: τ_i ẏ_i = −y_i + Σ_j ω[i][j] σ(y_j + β_j) + I_i
        firing = [logistic(neurons[j] + bias[j]) for j in range(N_NEURONS)]  # σ(y_j + β_j)
        if t >= clamp_from - dt / 2:                      # a clamped neuron sends a constant
            for i, value in clamps.items():
                firing[i] = value                          # σ_i = clamp value
        for i in range(N_NEURONS):
            out["o%d" % i].append(firing[i])
        dneurons = []
        for i in range(N_NEURONS):
            total = 0.0
            for j in range(N_NEURONS):
                total += weights[i][j] * firing[j]         # Σ_j ω[i][j] σ(y_j + β_j)
            dneurons.append((-neurons[i] + total + external[i]) / tau[i])  # ẏ_i

        # 6. Body derivatives
        dx = (m_left + m_right) * math.cos(alpha)          # ẋ = (m_L + m_R) cos α
        dy = (m_left + m_right) * math.sin(alpha)          # ẏ = (m_L + m_R) sin α
        dalpha = (m_right - m_left) * ROBOT_RADIUS         # α̇ = (m_R − m_L) r

        # Phase of the sinusoidal ψ (integrates whatever the lesions / kind)
        dphase_left = (SINUSOID_B + abs(m_left)) * SINUSOID_RF    # ċ_L = (b + |m_L|) r_f
        dphase_right = (SINUSOID_B + abs(m_right)) * SINUSOID_RF  # ċ_R = (b + |m_R|) r_f

        # Explicit Euler: everything advances together by Δt
        neurons = [neurons[i] + dt * dneurons[i] for i in range(N_NEURONS)]  # y_i += Δt ẏ_i
        x = x + dt * dx                                    # x += Δt ẋ
        y = y + dt * dy                                    # y += Δt ẏ
        alpha = alpha + dt * dalpha                        # α += Δt α̇ (not wrapped)
        phase_left = phase_left + dt * dphase_left         # c_L += Δt ċ_L
        phase_right = phase_right + dt * dphase_right      # c_R += Δt ċ_R

    return out


def reference_fitness(tau, bias, weights, light, interference, lam, duration, dt=DT):
    """F = Σ_k d_k² t_k / Σ_k t_k over k = 0..K (lower is better).

    d_k is the distance from the robot's centre (x, y) at t_k to the light.
    Undefined (raises ValueError) when K = 0, since then Σ_k t_k = 0.
    """
    traj = reference_trajectory(tau, bias, weights, light, interference, lam,
                                duration, dt=dt)
    lx, ly = float(light[0]), float(light[1])
    numerator = 0.0
    denominator = 0.0
    for t, x, y in zip(traj["t"], traj["x"], traj["y"], strict=False):
        d2 = (x - lx) ** 2 + (y - ly) ** 2                 # d_k² = |(x, y) − light|²
        numerator += d2 * t                                # Σ_k d_k² t_k
        denominator += t                                   # Σ_k t_k
    if denominator == 0.0:
        raise ValueError("fitness undefined for a trial with no updates (K = 0)")
    return numerator / denominator                         # F


def clock_lights():
    """The 12 evaluation lights: (h, x, y), light h at angle π/2 − h·π/6, radius 3.

    Computed literally with cos/sin, so e.g. light 12's x is ~1e-16, not 0.
    """
    lights = []
    for h in range(1, 13):
        angle = math.pi / 2 - h * math.pi / 6              # angle_h = π/2 − hπ/6
        lights.append((h, LIGHT_RADIUS * math.cos(angle),  # x_h = 3 cos(angle_h)
                       LIGHT_RADIUS * math.sin(angle)))    # y_h = 3 sin(angle_h)
    return lights
