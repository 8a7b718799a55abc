"""What Explore adds to a trial beyond the paper's condition: lesions, a clamped neuron, a probe, a ψ replay.

Pure Python (no Dash components): ``Extras`` from the page's controls (checked) or from the URL's
values, and back into URL parameters, words and a file name's part.
"""

from __future__ import annotations

from dataclasses import dataclass

from selfcause.model.sim import PROBE_KINDS, SIDES, Probe, Replay

from ._analysis_common import lesion_text, lesion_words, parse_lesions
from ._lesions_state import check_clamp, check_clamp_from
from ._neurons import NEURON_KEY, check_neuron, neuron_words
from ._protocol import finite, num_text, number

NO_PROBE = "none"
"""The probe-kind control's value for 'no probe' (the URL leaves ``probe`` out)."""
NO_REPLAY = "none"
"""The replay control's value for 'ψ from the motors' (the URL leaves ``replay`` out)."""
REPLAY_CHOICES = ("own", "yoked", "delayed", "mean", "constant")
"""Explore's replays of ψ (selfcause.model.sim.Replay): yoked to the opposite light (+6); delayed by δ and
constant V take the value box."""
DEFAULT_REPLAY_VALUE = 0.5


@dataclass(frozen=True)
class Extras:
    """What Explore adds to a trial beyond the paper's condition: lesions, a clamped neuron, a probe
    and a replay of ψ.

    The controls, in this order: lesions (a list of sim.LESIONS ids), neuron (0..9 or "none"), clamp
    ("mean" or "0"), clamp_from (the time the clamp starts), the probe: kind ("none" or one of
    sim.PROBE_KINDS), side, onset, duration d, amplitude A; and the replay: mode ("none" or one of
    REPLAY_CHOICES), its sides, and its value (δ of a delayed replay, V of a constant one).
    """

    lesions: frozenset = frozenset()
    neuron: int | None = None
    clamp: str = "mean"
    clamp_from: float = 0.0
    probe: Probe | None = None
    replay: str = NO_REPLAY
    replay_sides: tuple = SIDES
    replay_value: float = DEFAULT_REPLAY_VALUE

    @classmethod
    def from_controls(cls, lesions=(), neuron="none", clamp="mean", clamp_from=0.0, kind=NO_PROBE,
                      side="right", onset=None, duration=None, amplitude=None, replay=NO_REPLAY,
                      replay_sides=SIDES, replay_value=DEFAULT_REPLAY_VALUE) -> Extras:
        """The checked extras (a one-line ValueError naming the bad value)."""
        neuron = check_neuron(neuron)
        clamp = check_clamp(clamp if clamp is not None else "mean")
        start = check_clamp_from(0.0 if clamp_from in (None, "") else clamp_from)
        probe = None
        if kind not in (None, "", NO_PROBE):
            if kind not in PROBE_KINDS:
                raise ValueError(f"probe: expected none or one of {', '.join(PROBE_KINDS)}, got {kind!r}")
            if side not in SIDES:
                raise ValueError(f"probe side: expected left or right, got {side!r}")
            probe = Probe(side, kind, number("probe onset", onset), number("probe duration", duration),
                          number("probe amplitude", amplitude))
        mode, sides, value = check_replay(replay, replay_sides, replay_value)
        return cls(parse_lesions(lesions), neuron, clamp, start if neuron is not None else 0.0, probe,
                   mode, sides, value)

    def replays(self) -> tuple:
        """The Condition's Replay objects (none unless a replay is chosen)."""
        if self.replay == NO_REPLAY:
            return ()
        how = {"own": "own", "yoked": "yoked:+6", "delayed": f"delayed:{self.replay_value:g}",
               "mean": "mean", "constant": f"constant:{self.replay_value:g}"}[self.replay]
        return tuple(Replay.parse(f"{side},{how}") for side in self.replay_sides)

    def condition_lesions(self) -> frozenset:
        """The Condition's lesions: the sensor lesions and 'neuron:I=mean|0[@T]' for a clamp."""
        if self.neuron is None:
            return self.lesions
        onset = f"@{self.clamp_from:g}" if self.clamp_from else ""
        return self.lesions | {f"neuron:{self.neuron}={self.clamp}{onset}"}

    @property
    def any(self) -> bool:
        return (bool(self.lesions) or self.neuron is not None or self.probe is not None
                or self.replay != NO_REPLAY)

    def query(self) -> dict:
        """The URL parameters (none for an intact run without a probe: old URLs stay as they were)."""
        params = {}
        if self.lesions:
            params["lesions"] = lesion_text(self.lesions)
        if self.neuron is not None:
            params.update({NEURON_KEY: str(self.neuron + 1), "clamp": self.clamp,
                           "clamp_from": num_text(self.clamp_from) if self.clamp_from else None})
        if self.probe is not None:
            params["probe"] = probe_text(self.probe)
        if self.replay != NO_REPLAY:
            params["replay"] = replay_url_text(self.replay, self.replay_value)
            if self.replay_sides != SIDES:
                params["replay_sides"] = ",".join(self.replay_sides)
        return params

    def words(self) -> str:
        """``left sensor blind to the light + neuron 4 clamped to its mean from t = 5 + probe ...`` (neurons
        numbered as the paper does, 1..10)."""
        parts = [lesion_words(self.lesions)] if self.lesions else []
        if self.neuron is not None:
            to = "its mean" if self.clamp == "mean" else "0"
            parts.append(f"{neuron_words(self.neuron)} clamped to {to}"
                         + (f" from t = {self.clamp_from:g}" if self.clamp_from else ""))
        if self.probe is not None:
            p = self.probe
            parts.append(f"{p.kind} probe on the {p.side} sensor at t = {p.onset:g} "
                         f"(d = {p.duration:g}, A = {p.amplitude:g})")
        if self.replay != NO_REPLAY:
            how = {"own": "its own recording", "yoked": "the opposite light's recording",
                   "delayed": f"its own recording {self.replay_value:g} late", "mean": "its mean",
                   "constant": f"the constant {self.replay_value:g}"}[self.replay]
            where = "both sides" if len(self.replay_sides) == 2 else f"{self.replay_sides[0]} side"
            parts.append(f"ψ replaced by {how} ({where})")
        return " + ".join(parts) or "intact"

    def file_part(self) -> str:
        """The extras in a file name: ``-environment-left-neuron4mean-probe-right-spike-8-0.5-1`` (the
        paper's neuron 4; its state is the file's column n3)."""
        parts = [x for x in ("interference-left", "interference-right", "environment-left",
                             "environment-right") if x in self.lesions]
        if self.neuron is not None:
            start = f"from{self.clamp_from:g}" if self.clamp_from else ""
            parts.append(f"neuron{self.neuron + 1}{self.clamp}{start}")
        if self.probe is not None:
            parts.append("probe-" + probe_text(self.probe).replace(",", "-"))
        if self.replay != NO_REPLAY:
            sides = "" if len(self.replay_sides) == 2 else f"-{self.replay_sides[0]}"
            parts.append(f"replay-{replay_url_text(self.replay, self.replay_value)}{sides}"
                         .replace(":", "-").replace("+", ""))
        return "".join(f"-{p}" for p in parts)


def replay_url_text(mode: str, value: float) -> str:
    """The URL's ``replay``: own, yoked:+6, delayed:DT, mean or constant:V."""
    if mode in ("delayed", "constant"):
        return f"{mode}:{value:g}"
    return "yoked:+6" if mode == "yoked" else mode


def check_replay(mode, sides, value) -> tuple[str, tuple, float]:
    """(mode, sides, value) of Explore's replay control, checked (a one-line ValueError)."""
    mode = NO_REPLAY if mode in (None, "") else str(mode)
    if mode != NO_REPLAY and mode not in REPLAY_CHOICES:
        raise ValueError(f"replay: expected none or one of {', '.join(REPLAY_CHOICES)}, got {mode[:40]!r}")
    items = sides.split(",") if isinstance(sides, str) else list(sides or ())
    bad = [x for x in items if x not in SIDES]
    if bad:
        raise ValueError(f"replay sides: expected left and/or right, got {str(bad[0])[:40]!r}")
    picked = tuple(x for x in SIDES if x in items)
    if mode == NO_REPLAY:
        return mode, SIDES, DEFAULT_REPLAY_VALUE
    if not picked:
        raise ValueError("replay sides: replay at least one side (or choose no replay)")
    number_ = DEFAULT_REPLAY_VALUE if value in (None, "") else finite("replay value", value)
    if mode == "constant" and not 0.0 <= number_ <= 1.0:
        raise ValueError(f"replay value: a constant ψ lies in [0, 1], got {number_:g}")
    if mode == "delayed" and not 0.0 < number_ <= 10.0:
        raise ValueError(f"replay value: a delay δ must be > 0 and <= 10, got {number_:g}")
    return mode, picked, number_ if mode in ("delayed", "constant") else DEFAULT_REPLAY_VALUE


def replay_from_url(raw: str) -> dict:
    mode, _, arg = str(raw).partition(":")
    if mode == "yoked" and arg not in ("", "+6"):
        raise ValueError("replay: Explore yokes to the opposite light only (yoked:+6)")
    if mode in ("own", "mean") and arg:
        raise ValueError(f"replay: {mode} takes no value")
    picked, _, value = check_replay(mode, SIDES, arg or None)
    return {"replay": picked, "replay_value": value}


def probe_text(probe: Probe) -> str:
    """SIDE,KIND,ONSET,DURATION,AMPLITUDE (the Probes page's and the CLI's --probe form)."""
    return ",".join([probe.side, probe.kind, *(f"{v:g}" for v in (probe.onset, probe.duration,
                                                                  probe.amplitude))])
