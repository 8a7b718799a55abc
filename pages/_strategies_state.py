"""The Strategies page's state: Dash-free, so tests build it from a URL or from the controls."""

from __future__ import annotations

from dataclasses import dataclass
from urllib.parse import urlencode

from selfcause.census import LABELS
from selfcause.figures_census import SIDES

from ._common import first, query_string

ANY = "any"
TABLE_COLUMNS = (
    ("condition", "condition"),
    ("seed", "seed"),
    ("mutation", "mutation"),
    ("ancestor", "ancestor"),
    ("fitness", "F (clock, own T)"),
    ("reached", "reached"),
    ("reached_without_left", "reached, no ψ left"),
    ("reached_without_right", "reached, no ψ right"),
    ("below_threshold_left", "|m_L| < 0.5"),
    ("below_threshold_right", "|m_R| < 0.5"),
    ("psi_left", "mean ψ_L"),
    ("psi_right", "mean ψ_R"),
    ("bias_0", "β₀"),
    ("bias_1", "β₁"),
    ("labels", "labels"),
    ("orbits", "orbits (none/1/2/back)"),
    ("open", ""),
)
"""The table's columns: (field, heading)."""


@dataclass(frozen=True)
class StrategiesState:
    """What the page shows; Dash-free, so tests build it from a URL or from the controls."""

    census: str = "shipped"
    conditions: tuple[str, ...] = ()
    """Empty: every condition in the table."""
    label: str = ANY
    side: str = "larger"

    def to_query(self) -> str:
        return query_string(
            {
                "census": self.census,
                "conditions": ",".join(self.conditions) or None,
                "label": None if self.label == ANY else self.label,
                "side": None if self.side == "larger" else self.side,
            }
        )


def from_values(census, conditions, label, side, tables: dict) -> StrategiesState:
    """A checked state from control or URL values; one-line ValueError naming a bad one."""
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
    return StrategiesState(census, tuple(conditions or ()), label, side)


def from_query(query: dict, tables: dict) -> tuple[StrategiesState, list[str]]:
    """The state a URL asks for, and one message per refused value (which keeps its default)."""
    state = StrategiesState(census=next(iter(tables), "shipped"))
    problems = []
    for key in ("census", "conditions", "label", "side"):
        raw = first(query, key)
        if raw is None:
            continue
        try:
            state = from_values(**{**state.__dict__, key: raw}, tables=tables)
        except ValueError as exc:
            problems.append(f"URL {key}={str(raw)[:40]}: {exc}; using the default.")
    return state, problems


def selected(frame, state: StrategiesState):
    """The rows the state shows (conditions and label filters), their original row numbers kept."""
    keep = frame["condition"].isin(state.conditions) if state.conditions else frame["condition"].notna()
    if state.label != ANY:
        keep &= frame["labels"].map(lambda text: state.label in str(text).split(";"))
    return frame[keep]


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


def table_rows(state: StrategiesState, frame) -> list[dict]:
    rows = []
    for row, r in frame.iterrows():
        rows.append(
            {
                "row": int(row),
                "condition": r["condition"],
                "seed": int(r["seed"]),
                "mutation": float(r["mutation"]),
                "ancestor": r["ancestor"],
                "fitness": round(float(r["fitness"]), 4),
                "reached": int(r["reached"]),
                "reached_without_left": int(r["reached_without_left"]),
                "reached_without_right": int(r["reached_without_right"]),
                "below_threshold_left": round(float(r["below_threshold_left"]), 4),
                "below_threshold_right": round(float(r["below_threshold_right"]), 4),
                "psi_left": round(float(r["psi_left"]), 3),
                "psi_right": round(float(r["psi_right"]), 3),
                "bias_0": round(float(r["bias_0"]), 3),
                "bias_1": round(float(r["bias_1"]), 3),
                "labels": str(r["labels"]).replace(";", " "),
                "orbits": f"{r['orbit_none']}/{r['orbit_type1']}/{r['orbit_type2']}/{r['orbit_backwards']}",
                "open": f"[explore ›]({explore_href(state, frame, int(row))})",
            }
        )
    return rows
