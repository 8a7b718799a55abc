"""The Explore page's column of controls: solution, condition, lights, lesions, probes, replays."""

from __future__ import annotations

from dash import dcc, html

from selfcause import figures
from selfcause.core.params import INTERFERENCE_KINDS
from selfcause.model.sim import LESIONS, PROBE_KINDS

from . import _explore_state as st
from ._analysis_common import (
    LESION_NAMES,
    downloads,
    label,
    neuron_clamp_control,
    number_box,
    solution_options,
)
from ._explore_extras import NO_PROBE, NO_REPLAY, Extras
from ._explore_ids import ID, LAM
from ._probes_state import DEFAULT_PROBE

REPLAY_OPTIONS = [{"label": "none: ψ from the motors", "value": NO_REPLAY},
                  {"label": "own recording (a check)", "value": "own"},
                  {"label": "the opposite light's (yoked +6)", "value": "yoked"},
                  {"label": "its own, δ late (delayed)", "value": "delayed"},
                  {"label": "its mean over the trial", "value": "mean"},
                  {"label": "a constant V", "value": "constant"}]
PROBE_OPTIONS = [{"label": "none", "value": NO_PROBE}] + [{"label": k, "value": k} for k in PROBE_KINDS]


def focus_options(mode):
    labels = range(1, 13) if mode == "clock" else range(1, 2)
    return [{"label": f"light {h}", "value": h} for h in labels]


def controls(state: st.ExploreState, library):
    """The column of controls, set to what ``state`` shows."""
    return html.Aside(className="controls", children=[
        label("Solution", dcc.Dropdown(
            id=ID.solution, options=solution_options(library, state.solution),
            value=state.solution,
            clearable=False, searchable=True), html.Div(id=ID.solution_info, className="hint")),
        # max_size -1: the server checks size and name, and says what is wrong
        dcc.Upload(id=ID.upload, className="upload upload-small", max_size=-1,
                   children=html.Div(["or load a genome / population file (", html.U("choose"),
                                      ")"])),
        html.Div(id=ID.upload_message),
        label("Interference ψ(m)", dcc.Dropdown(
            id=ID.interference, clearable=False, searchable=False, value=state.interference,
            options=[{"label": figures.INTERFERENCE_NAMES[k], "value": k}
                     for k in (*INTERFERENCE_KINDS, "custom")])),
        label("Your ψ(m) (for custom)", dcc.Input(
            id=ID.psi, type="text", value=state.psi, debounce=True, className="text-input",
            placeholder="e.g. 0.5*(1 + tanh(20*(abs(m) - 0.3)))")),
        label("λ (weight of interference)", LAM.components(state.lam), hint="0 ≤ λ ≤ 1"),
        label("Duration T (time units)", dcc.Input(
            id=ID.duration, type="number", value=state.duration, step="any", debounce=True,
            className="number-input"),
            hint=f"0 < T ≤ {st.APP_MAX_DURATION:g}; evolution used T = 10 or 20"),
        label("Lights", dcc.RadioItems(
            id=ID.lights, value=state.mode, className="radio",
            options=[{"label": " the 12 clock lights", "value": "clock"},
                     {"label": " one light at (x, y)", "value": "one"}])),
        html.Div(className="xy", children=[
            html.Label("x", htmlFor=ID.light_x),
            dcc.Input(id=ID.light_x, type="number", value=state.light[0], step="any",
                      debounce=True, className="number-input"),
            html.Label("y", htmlFor=ID.light_y),
            dcc.Input(id=ID.light_y, type="number", value=state.light[1], step="any",
                      debounce=True, className="number-input"),
        ]),
        html.Div("Tip: click the arena to put one light there.", className="hint"),
        _extras_box(state.extras),
        label("Time series of", dcc.Dropdown(
            id=ID.focus, options=focus_options(state.mode), value=state.focus, clearable=False,
            searchable=False)),
        downloads(ID.prefix),
    ])


def _extras_box(extras: Extras):
    """Lesions, a clamped neuron and a probe stimulus: folded away until used (open when the URL has some)."""
    probe = extras.probe or DEFAULT_PROBE
    return html.Details(id=ID.extras, className="explore-extras", open=extras.any, children=[
        html.Summary("Lesions, probes and replays"),
        label("Lesions", dcc.Checklist(
            id=ID.lesions, className="checklist", value=[x for x in LESIONS if x in extras.lesions],
            options=[{"label": f" {LESION_NAMES[x]}", "value": x} for x in LESIONS]),
            hint="no X interference: ψ = 0 on that sensor; blind: s = 0 there"),
        neuron_clamp_control(ID, extras.neuron, extras.clamp, extras.clamp_from,
                             hint="its mean over the intact run of each light"),
        html.Fieldset(className="probe-box", children=[
            html.Legend("Probe stimulus p(t)"),
            dcc.Dropdown(id=ID.probe_kind, options=PROBE_OPTIONS, clearable=False, searchable=False,
                         value=extras.probe.kind if extras.probe else NO_PROBE),
            dcc.RadioItems(id=ID.probe_side, value=probe.side, className="radio inline", options=[
                {"label": " left sensor", "value": "left"},
                {"label": " right sensor", "value": "right"}]),
            html.Div(className="probe-numbers", children=[
                number_box(ID.probe_onset, probe.onset, "onset"),
                number_box(ID.probe_duration, probe.duration, "duration d"),
                number_box(ID.probe_amplitude, probe.amplitude, "amplitude A"),
            ]),
            html.Div("added to that sensor's environmental stimulation s; spike A·e^(−u/d); plateau: "
                     "a ramp over d to A; spike-and-plateau jumps to A and relaxes to A/2; square: A "
                     "for d (u = t − onset)", className="hint"),
        ]),
        html.Fieldset(className="probe-box", children=[
            html.Legend("Replay ψ(t)"),
            dcc.Dropdown(id=ID.replay_mode, options=REPLAY_OPTIONS, clearable=False, searchable=False,
                         value=extras.replay),
            dcc.Checklist(id=ID.replay_sides, value=list(extras.replay_sides), className="checklist inline",
                          options=[{"label": " left", "value": "left"},
                                   {"label": " right", "value": "right"}]),
            html.Div(className="probe-numbers", children=[
                number_box(ID.replay_value, extras.replay_value, "δ or V")]),
            html.Div("ψ taken from a recording of the run without replays instead of from the motor; "
                     "mean: each light's own mean ψ, held constant (does it need only the mean?)",
                     className="hint"),
        ]),
    ])

