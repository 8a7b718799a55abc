"""Model (the home page): the robot, its sensors, the CTRNN and the interference functions.

URL query parameters: ``lam`` (λ, 0..1, default 0.5), ``s`` (the environmental
stimulation used in the plot of the mixed input, 0..1, default 0) and ``psi`` (your own ψ(m)).

The smallest page, and the example of the one way to write a page (pages/_protocol.py): copy it,
then change its ids, its state's fields, compute() and the layout and outputs it renders.
"""

from __future__ import annotations

import math

import dash
from dash import Input, callback, dcc, html, no_update

from selfcause import figures
from selfcause.core.params import DEFAULT_PARAMS as P

from ._common import graph_config, heavy_slot_if, message, problem_text, safe_layout
from ._math import with_mathml
from ._protocol import Field, Ids, PageState, UrlSync, num_text, number, outputs, safe_float
from ._slider import SliderBox

dash.register_page(__name__, path="/", name="Model", title="selfcause: the model", order=0)

# --- ids: every element id of the page, used by the layout and the callbacks ------------------------
ID = Ids("mo", "explore", "robot", "lam", "s", "custom", "message", "psi")
URL = UrlSync("mo")
MARKS = {0: "0", 0.5: "0.5", 1: "1"}
LAM = SliderBox(ID.lam, lo=0, hi=1, step=0.01, marks=MARKS)
S = SliderBox(ID.s, lo=0, hi=1, step=0.01, marks=MARKS)

INTRO = r"""
## The robot and its self-caused stimuli

A two-wheeled robot (radius $r = {r:g}$) has to find a light and stay near it. It is steered by a
continuous-time recurrent neural network (CTRNN) of $N = 10$ neurons: neurons 1 and 2 read the left and
right light sensors, neurons 9 and 10 drive the left and right wheels. The twist of Garner & Egbert (2022):
the robot's **own motors leak into its sensors**, so part of what it senses is caused by what it does.
How it copes without predicting its own stimulation is the paper's question.
"""

SENSORS = r"""
### Sensors

Each sensor sits on the body at $\theta = \pm\pi/3$ from the facing $\alpha$ and faces outwards along
$\mathbf b = (\cos(\alpha+\theta), \sin(\alpha+\theta))$. With $\mathbf c$ the vector from the sensor to the
light and $D = |\mathbf c|$, the environmental stimulation is

$$ s = \frac{{\max(0,\ \mathbf b \cdot \mathbf c / D)}}{{1 + D^2}}\,\varepsilon, \qquad \varepsilon = {eps:g}. $$

### Interference and the mixed input

Each sensor also receives interference $\psi(m)$ from the motor on its own side, weighted by $\lambda$:

$$ s' = \lambda\,\psi(m) + (1 - \lambda)\,s $$

and the input neurons receive $I_1 = \omega_I\, s'_L$ and $I_2 = \omega_I\, s'_R$, with $\omega_I = {wi:g}$.

| function | $\psi$ | in the paper |
|---|---|---|
| none | $0$ | the control |
| sigmoid | $1/(1 + e^{{-k(\lvert m\rvert - p)}})$, $k = {k:g}$, $p = {p:g}$ | avoidable |
| squared | $m^2$ | unavoidable |
| sinusoidal | $(\sin c + 1)/2$, $\dot c = (b + \lvert m\rvert)\, r_f$, $b = {b:g}$, $r_f = {rf:g}$ | time dependent |
"""  # noqa: E501 (a Markdown table row and display equations are one line each)

CTRNN = r"""
### The CTRNN and the body

$$ \tau_i\,\dot y_i = -y_i + \sum_j \omega_{{ij}}\,\sigma(y_j + \beta_j) + I_i, $$

$$ \sigma(x) = \frac{{1}}{{1 + e^{{-x}}}}, $$

with $\omega_{{ij}}$ the weight from neuron $j$ to neuron $i$. The motors are
$m = 2/(1 + e^{{-y/\sqrt{{\omega_{{max}}}}}}) - 1 \in (-1, 1)$ of the states of neurons 9 and 10
($\omega_{{max}} = {wmax:g}$), and the body moves by

$$ \dot x = (m_L + m_R)\cos\alpha, \qquad \dot y = (m_L + m_R)\sin\alpha, $$

$$ \dot\alpha = (m_R - m_L)\, r. $$

Everything is integrated by Euler steps of $\Delta t = {dt:g}$ from $x = y = 0$, $\alpha = \pi/2$ (facing
$+y$). Fitness (lower is better) is the time-weighted mean squared distance to the light,
$F = \sum_k d_k^2 t_k / \sum_k t_k$. A genetic algorithm evolved $\tau$, $\beta$ and $\omega$: first without
interference (the **ancestor**), then with each interference function at $\lambda = 0.5$.
"""


def _fmt(text: str) -> str:
    return text.format(r=P.radius, eps=P.intensity, wi=P.input_weight, k=P.sigmoid_k, p=P.sigmoid_p,
                       b=P.sine_base, rf=P.sine_rate, wmax=P.weight_max, dt=P.dt)


def _markdown(text: str) -> dcc.Markdown:
    """One of the texts above, its formulas as MathML (pages/_math.py: no MathJax to load and run)."""
    return dcc.Markdown(with_mathml(_fmt(text)), dangerously_allow_html=True)


# --- state: what the controls hold, from and to the URL --------------------------------------------

def _float(value) -> float:
    """A number, or NaN (which no bounds hold) for text that is not one."""
    return safe_float(value, math.nan)


class ModelState(PageState):
    """λ and s of the interference plot, and the user's own ψ(m) (text; checked when plotted)."""

    FIELDS = (Field("lam", 0.5, _float, num_text, bounds=(0.0, 1.0), refused="using 0.5"),
              Field("s", 0.0, _float, num_text, bounds=(0.0, 1.0), refused="using 0"),
              Field("psi", "", str, lambda text: text or None))

    @classmethod
    def from_controls(cls, lam, s, psi=""):
        """The checked state (a one-line ValueError naming the value out of 0..1)."""
        return cls(lam=number("lam", lam, 0.0, 1.0), s=number("s", s, 0.0, 1.0), psi=(psi or "").strip())


# --- compute and render ---------------------------------------------------------------------------

def compute(state: ModelState):
    """The interference figure (ValueError naming the problem if the user's ψ is not valid); a ψ
    of the user's is tabulated inside a heavy slot (ServerBusy when none is free)."""
    with heavy_slot_if(bool(state.psi)):
        return figures.interference_figure(state.lam, state.s, custom=state.psi)


@safe_layout
def layout(**query):
    state, problems = ModelState.from_query(query)
    try:
        figure = compute(state)
    except ValueError as exc:
        problems.append(f"URL psi: {exc}; not plotted.")
        state = state.replace(psi="")
        figure = compute(state)
    return html.Div(className="model", children=[
        *URL.components(state.to_query()),
        message(problems, "warning"),
        html.Div(className="model-grid", children=[
            # three blocks: beside the figures on a wide screen; on a narrow one the figures come
            # after the introduction, before the equations of the sensors and the network
            html.Div(className="model-text model-intro", children=[
                _markdown(INTRO),
                dcc.Link("Explore the ancestor's 12 trajectories ›", href="/explore", id=ID.explore,
                         className="button cta"),
                html.P(["What does evolution find, against what the paper claimed? ",
                        dcc.Link("Strategies: the paper against the census ›", href="/strategies",
                                 id="md-strategies"),
                        " · ", dcc.Link("A guided lesson ›", href="/lesson", id="md-lesson")],
                       className="model-more"),
            ]),
            html.Div(className="model-text model-details", children=[
                _markdown(SENSORS),
                _markdown(CTRNN),
            ]),
            html.Div(className="model-figures", children=[
                dcc.Graph(id=ID.robot, className="robot-graph", config=graph_config(static=True),
                          figure=figures.robot_figure().update_layout(dragmode=False, hovermode=False)),
                html.Div("The robot at the start, facing +y: wheels at ±π/2, light sensors (yellow) at ±π/3.",
                         className="caption"),
                html.H3("Interference functions (the paper's Figure 4)"),
                html.Div(className="psi-controls", children=[
                    html.Div(className="control", children=[
                        html.Label("λ, weight of interference", className="control-label"),
                        LAM.components(state.lam),
                    ]),
                    html.Div(className="control", children=[
                        html.Label("s, environmental stimulation", className="control-label"),
                        S.components(state.s),
                    ]),
                ]),
                html.Div(className="control", children=[
                    html.Label("Your own ψ(m) (plotted in green; use it as interference 'custom' anywhere)",
                               className="control-label"),
                    dcc.Input(id=ID.custom, type="text", value=state.psi, debounce=True,
                              className="text-input", placeholder="e.g. 0.5*(1 + tanh(20*(abs(m) - 0.3)))"),
                    html.Div("numbers, m, + - * / **, abs exp log sqrt tanh sin cos min max clip; values "
                             "within [0, 1] for m in [-1, 1]", className="hint"),
                ]),
                html.Div(id=ID.message),
                dcc.Graph(id=ID.psi, className="psi-graph", figure=figure,
                          config=graph_config()),
                html.Div(className="caption", children=(
                    "Left: the mixed input s′ = λψ(m) + (1 − λ)s (solid) and ψ(m) (dotted) against the motor "
                    "activity m. Right: the sinusoidal function follows the history of m (orange): its phase "
                    "runs faster when |m| is large. λ = 0: the sensor sees only the light; λ = 1: only its "
                    "own motor.")),
            ]),
        ]),
    ])


# --- the callback: controls -> state -> compute -> outputs by name ------------------------------------

@callback(
    output=outputs(figure=(ID.psi, "figure"), message=(ID.message, "children"), query=URL.output()),
    inputs=[Input(ID.lam, "value"), Input(ID.s, "value"), Input(ID.custom, "value")],
    prevent_initial_call=True,
)
def update_psi(lam, s, custom=""):
    """λ, s and the user's ψ -> the interference plot."""
    try:
        state = ModelState.from_controls(lam, s, custom)
        return {"figure": compute(state), "message": None, "query": state.to_query()}
    except Exception as exc:
        return {"figure": no_update, "message": message(problem_text(exc)), "query": no_update}
