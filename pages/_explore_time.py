"""Explore's time, in the browser without a request: the time slider moves the robot and the cursor (and the
URL's t), and Play steps the time."""

from __future__ import annotations

from dash import Input, Output, State, clientside_callback

from ._explore_ids import ID, TIME, URL

# The time slider moves the robot along its path and the cursor along the time series in the page,
# from the poses the last view sent: no request, no figure resent, no trace redrawn. Plotly has no
# call that moves a shape without recomputing every trace (a relayout or a new figure for dcc.Graph,
# even a Patch of one shape, took 60-100 ms per graph), so moveShape (assets/shapes.js) sets the
# drawn shape's SVG path and the shape in the figure the graph holds; a later redraw then draws it
# where it is. Without that script's hooks, Plotly.relayout does it, slowly. The URL's t follows.
clientside_callback(
    """
    function(typed, poses, search, end) {
        const nu = window.dash_clientside.no_update;
        const t = (typed === null || typed === undefined || typed === '') ? NaN : Number(typed);
        if (!poses || !(poses.n > 0)) { return [nu, nu]; }
        if (!Number.isFinite(t) || t < 0 || t > end + 1e-9) {  // refused: the robot, cursor and URL stay
            const text = Number.isFinite(t) ? `t: must be between 0 and ${end}, got ${t}`
                                            : `t: enter a number between 0 and ${end}`;
            return [nu, {namespace: 'dash_html_components', type: 'Div',
                         props: {className: 'message message-error', role: 'alert', children: text}}];
        }
        const k = Math.max(0, Math.min(poses.n - 1, Math.round(t / poses.dt)));
        if (!poses.columns) {
            const decode = (b64, unit) => {  // little-endian int16 in units of `unit`
                const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
                return Float64Array.from(new Int16Array(bytes.buffer), (v) => v * unit);
            };
            poses.columns = {x: decode(poses.x, poses.xy_step), y: decode(poses.y, poses.xy_step),
                             alpha: decode(poses.alpha, poses.alpha_step)};
        }
        const c = poses.columns, shapes = window.selfcauseShapes;
        if (shapes && c.x.length === poses.lights * poses.n) {
            const robots = {};
            for (let i = 0; i < poses.lights; i++) {
                const j = i * poses.n + k, x = c.x[j], y = c.y[j], co = Math.cos(c.alpha[j]),
                      si = Math.sin(c.alpha[j]);
                robots[i] = {path: 'M' + poses.triangle.map(
                    ([u, v]) => (x + co * u - si * v).toFixed(4) + ',' + (y + si * u + co * v).toFixed(4))
                    .join('L') + 'Z'};
            }
            shapes.move('ex-arena', robots);
            const at = k * poses.dt;
            shapes.move('ex-timeseries', {0: {x0: at, x1: at}});
        }
        if (typeof search !== 'string') { return [nu, null]; }
        const text = String(Math.round(t * 1e6) / 1e6);
        return [/[?&]t=/.test(search) ? search.replace(/([?&])t=[^&]*/, '$1t=' + text)
                                      : search + (search ? '&' : '?') + 't=' + text, null];
    }
    """,
    Output(URL.store, "data", allow_duplicate=True), Output(ID.time_message, "children"),
    Input(ID.time, "value"),
    State(ID.poses, "data"), State(URL.store, "data"), State(TIME.slider, "max"),
    prevent_initial_call=True,
)


clientside_callback(
    """
    function(n, disabled) {
        if (!n) { return [true, '▶ Play']; }
        const playing = disabled;  // it was stopped: start it
        return [!playing, playing ? '❚❚ Pause' : '▶ Play'];
    }
    """,
    Output(ID.interval, "disabled"),
    Output(ID.play, "children"),
    Input(ID.play, "n_clicks"),
    State(ID.interval, "disabled"),
)

clientside_callback(
    """
    function(n, value, max) {
        const step = max / 100;
        let next = (value || 0) + step;
        if (next > max + 1e-9) { next = 0; }
        return Math.round(next * 100) / 100;
    }
    """,
    Output(ID.time, "value", allow_duplicate=True),
    Input(ID.interval, "n_intervals"),
    State(TIME.slider, "value"),
    State(TIME.slider, "max"),
    prevent_initial_call=True,
)
