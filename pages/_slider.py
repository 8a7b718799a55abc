"""A slider with a number box beside it, where a typed value outside the slider's range is refused.

Dash 4's dcc.Slider has a number box of its own, but it clamps what is typed there: 1.5 typed in a
λ box (0..1) is committed as 1 when the box loses the focus (its onBlur snaps the value to the
slider's step and bounds), so the page's callback never sees the 1.5 and cannot refuse it. Here the
slider's own box is off (``allow_direct_input=False``) and a plain ``dcc.Input`` stands beside it:

* the **box** (id ``box_id``) holds the page's value: the callback reads ``Input(box_id, "value")``
  and gets exactly what was typed (a number, or None for text that is not one), checks it, and
  refuses a bad one with its message, the figure and the URL left as they were;
* the **slider** (id ``box_id + "-slider"``) follows the box when the box holds a number within
  its range, and moving the slider writes its value into the box (one clientside callback, both
  ways);
* disabling the box (``Output(box_id, "disabled")``) disables the slider too.

Create one :class:`SliderBox` per slider at import (it registers its clientside callbacks), and put
``components(value)`` in the layout.
"""

from __future__ import annotations

from dash import Input, Output, State, clientside_callback, dcc, html

SYNC_JS = """
function(sliderValue, boxValue, lo, hi) {
    const nu = window.dash_clientside.no_update;
    const ctx = window.dash_clientside.callback_context;
    const by = ctx && ctx.triggered_id;
    if (by === '%(slider)s') {
        return Number(boxValue) === sliderValue && boxValue !== null && boxValue !== '' ? [nu, nu]
                                                                                         : [nu, sliderValue];
    }
    const x = (boxValue === null || boxValue === '' || boxValue === undefined) ? NaN : Number(boxValue);
    if (!Number.isFinite(x) || x < lo || x > hi || x === sliderValue) { return [nu, nu]; }
    return [x, nu];
}
"""
"""Slider moved: the box shows its value. Box typed: the slider follows if the number lies in its
range; otherwise the slider stays where it is and the page's callback refuses the value."""

DISABLED_JS = "function(disabled) { return !!disabled; }"
_UNSET = object()


class SliderBox:
    """One slider and its number box (see the module docstring); ``box`` and ``slider`` are their ids."""

    def __init__(self, box_id: str, *, lo: float, hi: float, step: float, marks: dict | None = None,
                 updatemode: str = "mouseup"):
        self.box, self.slider = box_id, f"{box_id}-slider"
        self.lo, self.hi, self.step, self.marks, self.updatemode = lo, hi, step, marks, updatemode
        clientside_callback(SYNC_JS % {"slider": self.slider},
                            Output(self.slider, "value"), Output(self.box, "value", allow_duplicate=True),
                            Input(self.slider, "value"), Input(self.box, "value"),
                            State(self.slider, "min"), State(self.slider, "max"),
                            prevent_initial_call=True)
        clientside_callback(DISABLED_JS, Output(self.slider, "disabled"), Input(self.box, "disabled"),
                            prevent_initial_call=True)

    def components(self, value, *, disabled: bool = False, hi: float | None = None, marks=_UNSET,
                   box_class: str = "") -> html.Div:
        """The slider and its box side by side; ``hi`` and ``marks`` override the range's top and the
        marks this page starts with (Explore's time slider ends at the run's T)."""
        top = self.hi if hi is None else hi
        # no min, max or step on the box: the browser would hand Dash None for a value outside them
        # (an invalid input), and the page could not say what was wrong with it
        return html.Div(className="slider-box", children=[
            dcc.Slider(id=self.slider, min=self.lo, max=top, step=self.step,
                       value=_within(value, self.lo, top), marks=self.marks if marks is _UNSET else marks,
                       updatemode=self.updatemode, allow_direct_input=False, disabled=disabled),
            dcc.Input(id=self.box, type="number", value=value, step="any", debounce=True, disabled=disabled,
                      className=f"number-input slider-number {box_class}".strip()),
        ])


def _within(value, lo: float, hi: float):
    """``value`` for the slider's handle: a number within [lo, hi] (the box shows the value as it is)."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        return lo
    return min(max(x, lo), hi) if x == x else lo
