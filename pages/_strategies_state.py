"""The Strategies page's state: Dash-free, so tests build it from a URL or from the controls.

A state names the table (``census``: the shipped census, a shipped study's table or a sweep's), the
group of its rows shown (the study selector: the main census, the mutation study, the ancestors
study or every run of a census; every cell or one cell of a study), the view (the story, the census,
why), and the filters, which take plain numbers (``seed=17``, ``mutation=0.04``) and drive the
charts, the table and the URL alike.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from urllib.parse import urlencode

import numpy as np

from selfcause.census import LABELS, condition_order, natural_key
from selfcause.figures.census import SIDES

from ._common import first, query_string

ANY = "any"
VIEWS = ("story", "census", "why")
"""The paper's claims against the census; the census's charts and table; the study of why."""
CENSUS_GROUPS = {"main": "main (the shipped ancestor, mutation 0.04)",
                 "mutation": "sigmoid by mutation size", "ancestors": "sigmoid by ancestor",
                 "all": "every run"}
STUDY_ALL = "all"
FILTERS = ("seed", "mutation", "lam", "generations", "ancestor", "reached")
"""The table's filters: seed, mutation, λ, generations (equal to a plain number), ancestor (a name),
reached (at least this many lights)."""
TABLE_COLUMNS = (
    ("open", "open"),
    ("condition", "condition"),
    ("cell", "cell"),
    ("seed", "seed"),
    ("mutation", "mutation"),
    ("ancestor", "ancestor"),
    ("fitness", "F (clock, own T)"),
    ("reached", "reached"),
    ("reached_without_left", "reached, no ψ left"),
    ("reached_without_right", "reached, no ψ right"),
    ("reached_mean_left", "reached, mean ψ left"),
    ("reached_mean_right", "reached, mean ψ right"),
    ("below_threshold_left", "|m_L| < 0.5"),
    ("below_threshold_right", "|m_R| < 0.5"),
    ("bias_0", "β₁ (input L)"),
    ("bias_1", "β₂ (input R)"),
    ("labels", "labels"),
    ("orbits", "orbits (none/1/2/back)"),
)
"""The table's columns: (field, heading). Neurons are numbered as in the paper (1..10)."""


@dataclass(frozen=True)
class StrategiesState:
    """What the page shows; Dash-free, so tests build it from a URL or from the controls."""

    census: str = "shipped"
    conditions: tuple[str, ...] = ()
    """Empty: every condition in the table."""
    label: str = ANY
    side: str = "larger"
    view: str = "story"
    group: str = "main"
    seed: int | None = None
    mutation: float | None = None
    lam: float | None = None
    generations: int | None = None
    ancestor: str = ""
    reached: int | None = None
    """At least this many of the 12 lights reached."""

    def to_query(self) -> str:
        params = {
            "census": self.census,
            "view": None if self.view == "story" else self.view,
            "group": None if self.group == default_group(self.census) else self.group,
            "conditions": ",".join(self.conditions) or None,
            "label": None if self.label == ANY else self.label,
            "side": None if self.side == "larger" else self.side,
        }
        for key in FILTERS:
            value = getattr(self, key)
            if value not in (None, ""):
                params[key] = f"{value:g}" if isinstance(value, float) else value
        return query_string(params)

    def filtered(self) -> bool:
        return any(getattr(self, key) not in (None, "") for key in FILTERS)


def default_group(census: str) -> str:
    return "main" if census == "shipped" else STUDY_ALL


def is_study(frame) -> bool:
    return "cell_key" in frame.columns


def groups(frame, census: str) -> dict[str, str]:
    """{group: what it is} of a table: the census's studies, or a study's cells (the study selector)."""
    if is_study(frame):
        out = {STUDY_ALL: "every cell"}
        for key, part in frame.groupby("cell_key", sort=False):
            out[f"cell:{key}"] = f"{part['cell'].iloc[0]} ({part['condition'].iloc[0]})"
        return out
    if census != "shipped":
        return {STUDY_ALL: "every run"}
    return dict(CENSUS_GROUPS)


def _number(name: str, raw, integer: bool = False):
    if raw in (None, ""):
        return None
    text = str(raw).strip().lstrip("=").strip()
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"{name}: expected a number, got {text[:40]!r}") from None
    if not math.isfinite(value) or (integer and value != int(value)):
        wanted = "a whole number" if integer else "a finite number"
        raise ValueError(f"{name}: expected {wanted}, got {text[:40]!r}")
    return int(value) if integer else value


def from_values(census, conditions, label, side, tables: dict, view="story", group=None, seed=None,
                mutation=None, lam=None, generations=None, ancestor="", reached=None) -> StrategiesState:
    """A checked state from control or URL values; one-line ValueError naming a bad one.

    Filters take plain numbers (a leading ``=`` is allowed, as the old table filters wanted it).
    """
    if census not in tables:
        raise ValueError(
            f"census: no census called {str(census)[:40]!r}; there is {', '.join(tables) or 'none'}"
        )
    if isinstance(conditions, str):
        conditions = [c for c in conditions.split(",") if c]
    if label not in (ANY, *LABELS):
        raise ValueError(f"label: expected {ANY} or one of {', '.join(LABELS)}, got {str(label)[:40]!r}")
    if side not in SIDES:
        raise ValueError(f"side: expected one of {', '.join(SIDES)}, got {str(side)[:40]!r}")
    if view not in VIEWS:
        raise ValueError(f"view: expected one of {', '.join(VIEWS)}, got {str(view)[:40]!r}")
    group = default_group(census) if group in (None, "") else str(group)
    if group not in CENSUS_GROUPS and group != STUDY_ALL and not group.startswith("cell:"):
        raise ValueError(f"group: expected one of {', '.join(CENSUS_GROUPS)}, all or cell:KEY, "
                         f"got {group[:40]!r}")
    reached = _number("reached", reached, integer=True)
    if reached is not None and not 0 <= reached <= 12:
        raise ValueError(f"reached: expected 0..12 lights, got {reached}")
    return StrategiesState(census, tuple(conditions or ()), label, side, view, group,
                           _number("seed", seed, integer=True), _number("mutation", mutation),
                           _number("lam", lam), _number("generations", generations, integer=True),
                           str(ancestor or "").strip()[:80], reached)


def from_query(query: dict, tables: dict) -> tuple[StrategiesState, list[str]]:
    """The state a URL asks for, and one message per refused value (which keeps its default)."""
    state = StrategiesState(census=next(iter(tables), "shipped"))
    state = replace(state, group=default_group(state.census))
    problems = []
    keys = ("census", "view", "group", "conditions", "label", "side", *FILTERS)
    for key in keys:
        raw = first(query, key)
        if raw is None:
            continue
        try:
            values = {**state.__dict__, key: raw}
            if key == "census":
                values["group"] = None
            state = from_values(**values, tables=tables)
        except ValueError as exc:
            problems.append(f"URL {key}={str(raw)[:40]}: {exc}; using the default.")
    return state, problems


def group_rows(frame, group: str):
    """The rows of a group (the study selector), their row numbers kept."""
    from selfcause.census.report import main_group, main_rows

    if group == STUDY_ALL:
        return frame
    if group.startswith("cell:"):
        return frame[frame["cell_key"] == group[len("cell:"):]] if is_study(frame) else frame.iloc[0:0]
    if is_study(frame):
        return frame
    if group == "main":
        return main_rows(frame)
    ancestor, mutation = main_group(frame)
    runs = frame[frame["condition"] == "sigmoid"]
    if group == "mutation":
        return runs[runs["ancestor"].astype(str) == ancestor]
    return runs[np.isclose(runs["mutation"].astype(float), mutation)]  # ancestors


def group_by(frame, group: str) -> str:
    """The column the charts split the group by: its conditions, mutation sizes, ancestors or cells."""
    if group == "mutation":
        return "mutation"
    if group == "ancestors":
        return "ancestor"
    if is_study(frame) and group == STUDY_ALL:
        return "cell"
    return "condition"


def level_order(frame, by: str) -> list:
    values = list(dict.fromkeys(frame[by]))
    if by == "condition":
        return sorted(values, key=condition_order)
    if by == "mutation":
        return sorted(values, key=float)
    if by == "cell":
        return values  # the study's own order
    return sorted(values, key=lambda v: natural_key(str(v)))


def selected(frame, state: StrategiesState):
    """The rows the state shows (its group, conditions, label and filters), their row numbers kept."""
    rows = group_rows(frame, state.group)
    keep = rows["condition"].isin(state.conditions) if state.conditions else rows["condition"].notna()
    if state.label != ANY:
        keep &= rows["labels"].map(lambda text: state.label in str(text).split(";"))
    for key, column in (("seed", "seed"), ("generations", "generations")):
        if getattr(state, key) is not None:
            keep &= rows[column].astype(float) == getattr(state, key)
    for key in ("mutation", "lam"):
        if getattr(state, key) is not None:
            keep &= np.isclose(rows[key].astype(float), getattr(state, key), rtol=0, atol=1e-9)
    if state.ancestor:
        keep &= rows["ancestor"].astype(str) == state.ancestor
    if state.reached is not None:
        keep &= rows["reached"].astype(float) >= state.reached
    return rows[keep]


def explore_href(state: StrategiesState, frame, row: int) -> str:
    """Explore on census run ``row`` in its own condition (ψ, λ and its evolution T)."""
    r = frame.loc[row]
    params = {
        "solution": f"census.{state.census}.{row}",
        "interference": r["interference"],
        "lam": f"{float(r['lam']):g}",
        "duration": f"{float(r['duration']):g}",
    }
    if r.get("psi"):  # a custom ψ opens with its own expression
        params["psi"] = r["psi"]
    return "/explore?" + urlencode(params)


def _rounded(value, digits):
    try:
        value = float(value)
    except (TypeError, ValueError):
        return None
    return round(value, digits) if math.isfinite(value) else None


def table_rows(state: StrategiesState, frame) -> list[dict]:
    rows = []
    for row, r in frame.iterrows():
        rows.append(
            {
                "row": int(row),
                "open": f"[explore ›]({explore_href(state, frame, int(row))})",
                "condition": r["condition"],
                "cell": r.get("cell", ""),
                "seed": int(r["seed"]),
                "mutation": float(r["mutation"]),
                "ancestor": r["ancestor"],
                "fitness": _rounded(r["fitness"], 4),
                "reached": int(r["reached"]),
                "reached_without_left": int(r["reached_without_left"]),
                "reached_without_right": int(r["reached_without_right"]),
                "reached_mean_left": _rounded(r.get("reached_mean_left"), 0),
                "reached_mean_right": _rounded(r.get("reached_mean_right"), 0),
                "below_threshold_left": _rounded(r["below_threshold_left"], 4),
                "below_threshold_right": _rounded(r["below_threshold_right"], 4),
                "bias_0": _rounded(r["bias_0"], 3),
                "bias_1": _rounded(r["bias_1"], 3),
                "labels": str(r["labels"]).replace(";", " "),
                "orbits": f"{r['orbit_none']}/{r['orbit_type1']}/{r['orbit_type2']}/{r['orbit_backwards']}",
            }
        )
    return rows


def ancestor_profiles(frame) -> list[dict]:
    """One row per ancestor of the table's runs: its orbit profile (the share of 20 ≤ t ≤ 50 with |m| < 0.5
    and the crossings of |m| = 0.5 per time unit, each side) and how its sigmoid descendants fared."""
    out = []
    for name, part in frame[frame["condition"] != "ancestor"].groupby("ancestor", sort=False):
        if str(name) == "random":
            continue
        first_row = part.iloc[0]
        sigmoid = part[part["condition"] == "sigmoid"]
        labels = sigmoid["labels"].map(lambda t: set(str(t).split(";")))
        out.append({
            "ancestor": str(name),
            "below_left": _rounded(first_row.get("ancestor_below_threshold_left"), 4),
            "below_right": _rounded(first_row.get("ancestor_below_threshold_right"), 4),
            "crossings_left": _rounded(first_row.get("ancestor_crossings_left"), 2),
            "crossings_right": _rounded(first_row.get("ancestor_crossings_right"), 2),
            "sigmoid_runs": len(sigmoid),
            "avoid": int(sum(bool({"avoids-left", "avoids-right"} & x) for x in labels)),
            "needs": int(sum(bool({"needs-interference-left", "needs-interference-right"} & x)
                             for x in labels)),
        })
    return sorted(out, key=lambda r: natural_key(r["ancestor"]))
