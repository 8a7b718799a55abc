"""The lesson: the paper's story in steps, each a live figure, a few sentences and a guess to reveal.

    >>> from selfcause.lesson.steps import STEPS, build_step
    >>> step = build_step(1)                # the robot, its sensors and ψ
    >>> step.title, step.question, step.figure

Every number in a step's text is computed here, from the shipped solutions (``data/populations``),
the shipped census (``data/census``) and the shipped study (``data/studies/why-not-avoid``), never
typed in. The Lesson page (``/lesson/N``) and ``selfcause lesson --out lesson.html`` (one standalone
file, :mod:`selfcause.lesson.handout`) show the same steps. A step is built once per process (the
shipped files do not change while it runs).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from urllib.parse import urlencode

import numpy as np
import plotly.graph_objects as go

from selfcause.figures.style import FONT, without_template

STUDY = "why-not-avoid"
"""The shipped study whose findings the "why" step shows."""


@dataclass(frozen=True)
class Step:
    """One step of the lesson (numbers filled in): what the page and the handout show."""

    number: int
    """1, 2, ...: its place in the lesson, and its URL (/lesson/NUMBER)."""
    key: str
    """A short name of the step (robot, ancestor, dilemma, ...), fixed whatever its number."""
    title: str
    text: tuple[str, ...]
    """A few sentences, as paragraphs."""
    question: str
    """The guess asked before the answer is shown."""
    answer: tuple[str, ...]
    figure: go.Figure
    href: str
    """The full page with the same state (path and query)."""
    link: str
    """What the link opens, in words."""
    height: int | None = None
    """The figure's height in px where the lesson's usual box (470 px) would crowd it; None: that box."""

    def __post_init__(self):
        for name in ("text", "answer"):
            value = getattr(self, name)
            if not isinstance(value, tuple) or not all(isinstance(p, str) for p in value):
                raise TypeError(f"step {self.number}: {name} must be a tuple of paragraphs")


def _href(path: str, **query) -> str:
    return path + ("?" + urlencode({k: v for k, v in query.items() if v is not None}) if query else "")


def _solution(name: str):
    from selfcause.core.paths import shipped_data_dir
    from selfcause.genomes.files import load_genome

    return load_genome(shipped_data_dir() / f"{name}.json")


@functools.cache
def _run(name: str, interference: str, lam: float, duration: float, lesions: tuple = (),
         replays: tuple = ()):
    from selfcause.model.sim import Condition, Replay, simulate

    cond = Condition(interference, lam, duration, lesions=frozenset(lesions),
                     replays=tuple(Replay.parse(r) for r in replays))
    return simulate(_solution(name), "clock", cond)


def _reached(run) -> int:
    return int(np.count_nonzero(run.final_distance < 0.5))


def _layout(fig: go.Figure, height: int = 420, **extra) -> go.Figure:
    fig.update_layout(font=FONT, height=height,
                      margin={"l": 60, "r": 20, "t": 40, "b": 60}, plot_bgcolor="#ffffff",
                      paper_bgcolor="#ffffff", **extra)
    return without_template(fig)


def _bars(groups: dict[str, dict[str, int]], title: str, of: int = 12) -> go.Figure:
    """Grouped bars: {series: {category: lights reached}}, labelled with their counts."""
    from selfcause.figures.analysis import solution_colour

    fig = go.Figure()
    for i, (name, values) in enumerate(groups.items()):
        fig.add_bar(name=name, x=list(values), y=list(values.values()),
                    text=[str(v) for v in values.values()], textposition="outside", cliponaxis=False,
                    marker_color=solution_colour(name, i))
    fig.update_yaxes(title_text=title, range=[0, of * 1.18], dtick=2, gridcolor="#dddddd")
    return _layout(fig, barmode="group", legend={"orientation": "h", "y": 1.12, "x": 0})


# --- the steps ---------------------------------------------------------------------------------


def _robot() -> Step:
    from selfcause.figures.model import interference_figure

    return Step(1, "robot", "The robot, its sensors, and ψ",
                ("A two-wheeled robot seeks a light with two sensors at ±60° of its heading, steered by a "
                 "10-neuron network. Its own motors leak into its sensors: each sensor reads "
                 "s′ = λψ(m) + (1 − λ)s, a mix of the light s and an interference ψ of the motor m on its "
                 "side, weighted by λ.",
                 "The paper tries three ψ: a sigmoid that switches on when |m| passes 0.5, the square "
                 "m², and a sinusoid whose frequency grows with |m|. The figure draws each against m."),
                "Which ψ could the robot escape just by driving gently?",
                ("The sigmoid: while |m| < 0.5 it is almost 0. The square grows with any movement, and the "
                 "sinusoid oscillates whatever the speed, only faster or slower.",),
                interference_figure(lam=0.5), _href("/", lam="0.5"), "the Model page")


def _ancestor() -> Step:
    from selfcause.analysis.strategies import orbit_counts
    from selfcause.figures.arena import arena_figure

    run = _run("ancestor", "none", 0.0, 50.0)
    at_ten = _run("ancestor", "none", 0.0, 10.0)
    orbits = orbit_counts(run)
    return Step(2, "ancestor", "The ancestor: approach, then orbit",
                ("Evolved first without interference (λ = 0), the ancestor drives to each of the 12 clock "
                 "lights. The stars mark where it is at t = 10, the trial length it was evolved for; the "
                 "lines run on to t = 50.",),
                "Once it reaches the light, does the robot stop?",
                (f"No. It reaches {_reached(at_ten)} of 12 lights by t = 10, then keeps moving: "
                 f"{orbits[1] + orbits[2] + orbits[3]} of 12 lights end in an orbit around the light "
                 f"(Type 1: {orbits[1]}, Type 2: {orbits[2]}, circling backwards: {orbits[3]}). Two phases, "
                 "approach and orbit.",),
                arena_figure(run, star_time=10.0, t=50.0),
                _href("/explore", solution="ancestor", interference="none", lam="0", duration="50",
                      lights="clock"), "Explore")


def _what_would_you_do() -> Step:
    from selfcause.figures.arena import arena_figure

    run = _run("ancestor", "squared", 0.5, 20.0)
    return Step(3, "dilemma", "What would you do about self-caused stimulation?",
                ("Now switch the interference on. Here the same ancestor runs with squared ψ at λ = 0.5: its "
                 f"own movement now floods its sensors, and it reaches {_reached(run)} of 12 lights by "
                 "t = 20.",
                 "An engineer would predict the interference from the motor command and subtract it (an "
                 "efference copy). Evolution has four options: predict and subtract, avoid causing it, "
                 "use it, or ignore it."),
                "Which one did the paper's evolved controllers use?",
                ("None of them predicts. The paper's controllers avoid the interference (sigmoid), coordinate"
                 " it with the light (squared), or exploit its timescale (sinusoidal): embodied ways of "
                 "coping, not prediction.",),
                arena_figure(run, star_time=20.0, t=20.0),
                _href("/explore", solution="ancestor", interference="squared", lam="0.5", duration="20",
                      lights="clock"), "Explore")


def _papers_answer() -> Step:
    from selfcause.analysis.strategies import below_threshold_share
    from selfcause.figures import raincloud

    runs = {name: _run(name, name, 0.5, 50.0) for name in ("sigmoid", "squared", "sinusoidal")}
    share = {name: max(below_threshold_share(r, "left"), below_threshold_share(r, "right"))
             for name, r in runs.items()}
    fig = raincloud(runs)
    fig.update_layout(height=440)
    return Step(4, "paper", "The paper's answer: avoid, coordinate, exploit",
                ("The paper's fittest solutions, one per ψ: the sigmoid solution keeps one motor below "
                 "|m| = 0.5 (it avoids its interference); the squared solution fails without its "
                 "interference (it needs it); the sinusoidal one raises its input biases.",
                 "The figure shows the motors of the solutions this project evolved by the paper's "
                 "protocol (20 ≤ t ≤ 50, 12 clock lights)."),
                "Does our sigmoid solution keep a motor below 0.5, as the paper's does?",
                (f"Not quite: its more avoiding motor is below 0.5 in {share['sigmoid']:.0%} of the samples"
                 f" (squared {share['squared']:.0%}, sinusoidal {share['sinusoidal']:.0%}). One run says "
                 "little; the census asks the same question of many.",),
                fig, _href("/rainclouds"), "Rainclouds")


def _census() -> Step:
    from selfcause.census import condition_order, read_census
    from selfcause.census.report import claim_verdicts, main_rows
    from selfcause.core.paths import shipped_census_dir
    from selfcause.figures.census import label_share_grid

    main = main_rows(read_census(shipped_census_dir() / "census.csv"))
    claims = {c["condition"]: c for c in claim_verdicts(main)}
    ordered = main.iloc[sorted(range(len(main)), key=lambda i: condition_order(main["condition"].iloc[i]))]
    fig = label_share_grid(ordered)
    fig.update_layout(height=440)
    sig, sq, sin = claims["sigmoid"], claims["squared"], claims["sinusoidal"]
    return Step(5, "census", "The census: k of N",
                ("The census evolves many replicates by the paper's protocol and labels each run's best "
                 "genome by fixed rules. Each cell counts the runs of a condition earning a label in the "
                 "main census (λ 0.5, 4000 generations, from the shipped ancestor).",),
                f"Of {sig['n']} sigmoid runs, how many keep a motor below the threshold?",
                (f"Sigmoid avoidance: {sig['k']} of {sig['n']}" + (f" ({sig['closest']})." if sig["closest"]
                                                                  else "."),
                 f"Squared needs its interference in {sq['k']} of {sq['n']}; sinusoidal raises its biases in "
                 f"{sin['k']} of {sin['n']}" + (f" ({sin['closest']})." if sin["closest"] else ".")),
                fig, _href("/strategies", view="census"), "Strategies")


def _lesion() -> Step:
    groups = {}
    for name, kind, duration in (("sigmoid", "sigmoid", 10.0), ("squared", "squared", 20.0),
                                 ("sinusoidal", "sinusoidal", 20.0)):
        groups[name] = {"intact": _reached(_run(name, kind, 0.5, duration)),
                        "no left ψ": _reached(_run(name, kind, 0.5, duration, ("interference-left",))),
                        "no right ψ": _reached(_run(name, kind, 0.5, duration, ("interference-right",)))}
    sq = groups["squared"]
    return Step(6, "lesion", "A lesion: take the interference away",
                ("A lesion switches one sensor's interference off (ψ = 0 there). If the interference only "
                 "bothered the robot, it should do better without it. The bars count the lights each shipped"
                 " solution reaches by its evolution T, intact and lesioned.",),
                "Remove the squared solution's left interference: better or worse?",
                (f"Worse: {sq['no left ψ']} of 12 instead of {sq['intact']} (without the right one: "
                 f"{sq['no right ψ']}). It needs what it cannot avoid, as the paper says.",),
                _bars(groups, "lights reached of 12"),
                _href("/lesions", solution="squared", lesions="interference-left"), "Lesions")


def _replays() -> Step:
    from selfcause.analysis.paper import replay_table
    from selfcause.model.sim import Condition

    groups = {}
    for name, kind, duration in (("sigmoid", "sigmoid", 10.0), ("squared", "squared", 20.0),
                                 ("sinusoidal", "sinusoidal", 20.0)):
        table = replay_table(_solution(name), Condition(kind, 0.5, duration))
        rows = {r["replay"]: r["reached"] for r in table}
        groups[name] = {"intact": rows["intact"], "yoked": rows["yoked +6"],
                        "delayed 0.5": rows["delayed 0.5"], "mean ψ": rows["mean"], "no ψ": rows["removed"]}
    sq, sg = groups["squared"], groups["sigmoid"]
    return Step(7, "replays", "Replays: whose interference, when, and how much?",
                ("Replays feed a sensor a recording of ψ instead of its motor's: yoked gives it the opposite "
                 "light's recording, delayed its own 0.5 late, and mean its own trial's average, held "
                 "constant. The bars count lights reached with both sides replayed.",),
                "Give the squared robot only the mean of its interference: what happens?",
                (f"It still reaches {sq['mean ψ']} of 12 (intact {sq['intact']}, no ψ {sq['no ψ']}, yoked "
                 f"{sq['yoked']}). It needs how much interference there is, not how it "
                 f"changes. The sigmoid solution does not: {sg['mean ψ']} of 12 with the mean.",),
                _bars(groups, "lights reached of 12"),
                _href("/beyond", view="replay", solution="squared", mode="mean"), "Beyond: replays")


def _study_frame():
    from selfcause.core.paths import shipped_data_dir

    folder = shipped_data_dir().parent / "studies" / STUDY
    if not (folder / "study.csv").is_file():
        return None, folder
    from selfcause.study.files import read_study

    return read_study(folder / "study.csv"), folder


def _why() -> Step:
    frame, folder = _study_frame()
    if frame is None:
        return _why_from_census()
    from selfcause.census import read_census
    from selfcause.census.findings import verdicts
    from selfcause.core.paths import shipped_census_dir
    from selfcause.figures.study import study_figure
    from selfcause.study.design import load_design

    design = load_design(folder / "study.toml")
    census = read_census(shipped_census_dir() / "census.csv")
    found = verdicts(design, frame, census)
    fig = study_figure(design, frame, census, width=None)
    fig.update_layout(width=None, autosize=True)
    fig.layout.height = None  # it fills the step's box (Step.height); update_layout(height=None) keeps it
    lines = tuple(f"{v['key']} {v['verdict']}: {v['claim']}" for v in found)
    return Step(8, "why", "Why not avoid? Five hypotheses, tested",
                (f"Why does evolution here use its interference instead of avoiding it? The study "
                 f"'{design.title}' evolved {len(frame)} more runs to test five hypotheses, each by a rule "
                 "fixed before its runs finished.",),
                "Which hypothesis would you bet on?", lines, fig,
                _href("/strategies", view="why"), "Strategies: why",
                height=900)  # five panels in three rows: in 470 px their titles ran into the labels above


def _why_from_census() -> Step:
    """Until the study lands: the census's own test of H1, needs-only-mean among needs-interference."""
    from selfcause.census import read_census
    from selfcause.census.findings import mean_parts
    from selfcause.core.paths import shipped_census_dir

    frame = read_census(shipped_census_dir() / "census.csv")
    groups = {}
    for condition in ("sigmoid", "squared", "sinusoidal"):
        a, _, _ = mean_parts(frame[frame["condition"] == condition].to_dict("records"))
        groups[condition] = {"need their ψ": a["n"], "need only its mean": a["k"]}
    fig = go.Figure()
    for name in ("need their ψ", "need only its mean"):
        fig.add_bar(name=name, x=list(groups), y=[g[name] for g in groups.values()],
                    text=[str(g[name]) for g in groups.values()], textposition="outside", cliponaxis=False)
    _layout(fig, barmode="group", legend={"orientation": "h", "y": 1.12, "x": 0})
    fig.update_yaxes(title_text="census runs")
    sq, sg = groups["squared"], groups["sigmoid"]
    return Step(8, "why", "Why not avoid? Most need only the mean",
                ("Across the census, the runs that need their interference were replayed with only its "
                 "mean.",),
                "How many of them need its fluctuations, and how many only its mean?",
                (f"Squared: {sq['need only its mean']} of {sq['need their ψ']} need only the mean; sigmoid: "
                 f"{sg['need only its mean']} of {sg['need their ψ']}.",),
                fig, _href("/strategies"), "Strategies")


def _next() -> Step:
    from selfcause.analysis.beyond import robustness
    from selfcause.figures.analysis import robustness_figure
    from selfcause.model.sim import Condition

    curves = {}
    for name, kind, duration in (("sigmoid", "sigmoid", 10.0), ("squared", "squared", 20.0),
                                 ("sinusoidal", "sinusoidal", 20.0)):
        result = robustness(_solution(name), Condition(kind, 0.5, duration))
        curves[name] = (result.lams, result.fitness[0], result.reached[0])
    fig = robustness_figure(curves)
    _layout(fig, legend={"orientation": "h", "y": -0.25})
    best = {name: [float(lam) for lam, n in zip(c[0], c[2], strict=True) if n == max(c[2])]
            for name, c in curves.items()}
    ranges = ", ".join(f"{b[0]:g}" if b[0] == b[-1] else f"{b[0]:g}-{b[-1]:g}" for b in best.values())
    return Step(9, "next", "What would you try next?",
                ("The curves count the lights each solution reaches at every λ from 0 to 1. A solution that"
                 " avoided its interference would lose, as λ grows, only what dimming the light costs.",
                 "Evolve your own: a new ψ, another λ, another ancestor, longer runs, or CMA-ES instead of "
                 "the GA."),
                "What experiment would show whether a controller avoids or uses its interference?",
                ("Some to try: evolve at λ = 0.95, where no bias can cancel the interference; replay the "
                 "mean on one side only; evolve from an ancestor whose motors cross the threshold. These "
                 f"solutions do best only at λ = {ranges} (sigmoid, squared, sinusoidal): each is tuned to "
                 "the interference it evolved with.",),
                fig, _href("/evolve"), "Evolve")


STEPS = (_robot, _ancestor, _what_would_you_do, _papers_answer, _census, _lesion, _replays, _why, _next)
"""The steps in order (step N is ``STEPS[N - 1]``)."""


def step_count() -> int:
    return len(STEPS)


@functools.cache
def build_step(number: int) -> Step:
    """Step ``number`` (1-based), its numbers and figure computed from the shipped files."""
    if isinstance(number, bool) or not isinstance(number, int) or not 1 <= number <= len(STEPS):
        raise ValueError(f"step: expected 1..{len(STEPS)}, got {number!r}")
    return STEPS[number - 1]()
