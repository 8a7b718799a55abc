"""The Explore page's element ids, control lists and slider boxes, which its layout and callbacks share."""

from __future__ import annotations

from ._explore_state import APP_MAX_DURATION
from ._protocol import Ids, UrlSync
from ._slider import SliderBox

# Every element id of the page, for its layout and its callbacks (ID.x is "ex-x").
ID = Ids("ex", "solution", "interference", "lam", "duration", "lights", "light_x", "light_y", "focus",
         "view", "url_message", "solution_info", "upload", "upload_message", "psi", "download_csv",
         "download_parquet", "download", "message", "arena", "play", "time", "interval", "key", "summary",
         "orbits", "series_title", "timeseries", "extras", "lesions", "neuron", "clamp", "clamp_from",
         "probe_kind", "probe_side", "probe_onset", "probe_duration", "probe_amplitude", "poses",
         "click", "replay_mode", "replay_sides", "replay_value", "time_message")

URL = UrlSync("ex")
LAM = SliderBox(ID.lam, lo=0, hi=1, step=0.01, marks={0: "0", 0.5: "0.5", 1: "1"})
"""λ: the number box is ID.lam (what the callbacks read), its slider ID.lam + '-slider'."""
TIME = SliderBox(ID.time, lo=0, hi=APP_MAX_DURATION, step=0.05, updatemode="drag")
"""The time of the robot and the cursor: the box is ID.time, its slider (max: the run's T) TIME.slider."""
CONTROLS = (ID.solution, ID.interference, ID.lam, ID.duration, ID.lights, ID.light_x,
            ID.light_y, ID.focus)
EXTRA_CONTROLS = (ID.lesions, ID.neuron, ID.clamp, ID.clamp_from, ID.probe_kind, ID.probe_side,
                  ID.probe_onset, ID.probe_duration, ID.probe_amplitude, ID.replay_mode, ID.replay_sides,
                  ID.replay_value)
"""The lesion, probe and replay controls, in the order of _explore_extras.Extras.from_controls."""
