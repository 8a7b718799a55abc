"""The Rainclouds page's state: parsed from the URL, checked, run, and back into a URL.

Pure Python (no Dash components), as every page's state: a frozen ``RaincloudState`` (what the
controls hold; ``to_query()`` spells it as a URL), ``rainclouds_from_query(query)`` that refuses bad
URL values one message each, and ``build_rainclouds(control values)`` that checks the values
(one-line ValueError / LookupError naming the bad one), runs or fetches the simulations from the
server-side caches, and returns the ``RaincloudView`` the callback turns into figures.
"""

from __future__ import annotations

from dataclasses import dataclass

from selfcause.analysis.paper import motor_samples, psi_samples, threshold_shares
from selfcause.library import Library, cached_simulate, default_library
from selfcause.model.sim import Condition

from ._analysis_common import (
    DEFAULT_LAM,
    OWN,
    PAPER_SOLUTIONS,
    at_least_one_step,
    check_interference,
    check_lam,
    condition_for,
    num_text,
    number,
    query_take,
)
from ._common import heavy, query_string

RC_MAX_T = 200.0
"""Latest window end on the Rainclouds page (the paper's window ends at 50)."""
RC_MAX_SOLUTIONS = 8


OWN_PSI = "own"
"""The Rainclouds ``psi`` value meaning: each solution's own interference ψ, as its run made it."""


@dataclass(frozen=True)
class RaincloudState:
    solutions: tuple = ()
    t0: float = 20.0
    t1: float = 50.0
    """The window is the paper's 20 ≤ t ≤ 50 whatever the solutions' evolution T (it does not depend on T)."""
    psi: bool | str = False
    """False: motor activity m (Figure 5); True: ψ = m² of it for every solution (Figure 8);
    ``"own"``: the interference ψ each solution made under its run's function (custom ψ included)."""
    interference: str = OWN
    lam: float = DEFAULT_LAM

    @property
    def own_psi(self) -> bool:
        return self.psi == OWN_PSI

    def to_query(self) -> str:
        psi = OWN_PSI if self.own_psi else "1" if self.psi else "0"
        params = {"solutions": ",".join(self.solutions), "t0": num_text(self.t0), "t1": num_text(self.t1),
                  "psi": psi, "interference": self.interference}
        if self.interference != OWN:
            params["lam"] = num_text(self.lam)
        return query_string(params)


def default_solutions(library: Library) -> tuple:
    """The paper's five where the library has them, else its first five solutions."""
    ids = [s.id for s in library.solutions()]
    chosen = tuple(s for s in PAPER_SOLUTIONS if s in ids)
    return chosen or tuple(ids[:5])


def check_solutions(library: Library, value) -> tuple:
    """Solution ids from a list or URL text ``ancestor,sigmoid``: at least one, each in the library."""
    items = value.split(",") if isinstance(value, str) else list(value or [])
    ids = tuple(dict.fromkeys(str(i).strip() for i in items if str(i).strip()))
    if not ids:
        raise ValueError("solutions: pick at least one")
    if len(ids) > RC_MAX_SOLUTIONS:
        raise ValueError(f"solutions: at most {RC_MAX_SOLUTIONS} at once, got {len(ids)}")
    for sid in ids:
        library.get(sid)
    return ids


def check_window(t0, t1) -> tuple[float, float]:
    start = number("window start t0", t0, 0.0, RC_MAX_T)
    end = at_least_one_step("window end t1", number("window end t1", t1, 0.0, RC_MAX_T, lo_open=True))
    if not start < end:
        raise ValueError(f"window: the start {start:g} must be before the end {end:g}")
    return start, end


def _psi(raw) -> bool | str:
    """0 or False: motor activity; 1 or True: ψ = m²; ``own``: each solution's own ψ."""
    text = {"False": "0", "True": "1"}.get(str(raw), str(raw))
    if text not in ("0", "1", OWN_PSI):
        raise ValueError("psi: expected 0 (motor activity), 1 (ψ = m² for every solution) or own (each "
                         "solution's own ψ)")
    return OWN_PSI if text == OWN_PSI else text == "1"


def rainclouds_from_query(query: dict, library: Library | None = None) -> tuple[RaincloudState, list[str]]:
    library = library or default_library()
    problems: list[str] = []
    base = RaincloudState(solutions=default_solutions(library))
    solutions = query_take(query, problems, "solutions", lambda raw: check_solutions(library, raw),
                           base.solutions)
    t0 = query_take(query, problems, "t0", lambda raw: number("t0", raw, 0.0, RC_MAX_T), base.t0)
    t1 = query_take(query, problems, "t1",
                    lambda raw: at_least_one_step("t1", number("t1", raw, 0.0, RC_MAX_T, lo_open=True)),
                    base.t1)
    if not t0 < t1:
        problems.append(f"URL t0={t0:g}, t1={t1:g}: the window must start before it ends; using 20..50.")
        t0, t1 = base.t0, base.t1
    psi = query_take(query, problems, "psi", _psi, base.psi)
    interference = query_take(query, problems, "interference", check_interference, base.interference)
    lam = query_take(query, problems, "lam", check_lam, base.lam)
    return RaincloudState(solutions, t0, t1, psi, interference, lam), problems


@dataclass(frozen=True)
class RaincloudView:
    state: RaincloudState
    solutions: dict
    """{id: Solution}, in display order."""
    conditions: dict
    """{id: the Condition it ran in}."""
    runs: dict
    """{id: Trajectories}: every sample of every variable (the runs Explore shows, from the same cache)."""
    samples: dict
    """{id: {"motor_left": values, "motor_right": values}} within the window: m, m² (psi) or the
    recorded ψ (psi == "own")."""

    @property
    def window(self) -> tuple[float, float]:
        return self.state.t0, self.state.t1

    def psi_names(self) -> dict | None:
        """{id: the name of the function its ψ came from} in the own-ψ view, else None."""
        if not self.state.own_psi:
            return None
        return {sid: psi_function_name(c) for sid, c in self.conditions.items()}

    def thresholds(self) -> dict:
        """{id: p} of the solutions that ran under the sigmoid interference (its threshold |m| = p)."""
        return {sid: float(c.params.sigmoid_p) for sid, c in self.conditions.items()
                if c.interference == "sigmoid"}

    def shares(self) -> dict:
        """{id: {side: share}} of the window with |m| < p, for the sigmoid ones: the census's measure."""
        return {sid: threshold_shares(self.runs[sid], self.window) for sid in self.thresholds()}


def psi_function_name(condition: Condition) -> str:
    """``sigmoid``, ``squared``…, or ``custom ψ = EXPR`` for a user's function."""
    if condition.interference == "custom":
        return f"custom ψ = {condition.psi}"
    return condition.interference


@heavy
def build_rainclouds(solutions, t0, t1, psi, interference, lam,
                     library: Library | None = None) -> RaincloudView:
    """Every chosen solution on the 12 clock lights up to t1, its motors pooled over t0 ≤ t ≤ t1."""
    library = library or default_library()
    ids = check_solutions(library, solutions)
    start, end = check_window(t0, t1)
    interference = check_interference(interference)
    psi = _psi(psi)
    chosen, conditions, runs, samples = {}, {}, {}, {}
    for sid in ids:
        solution = library.get(sid)
        condition = condition_for(solution, interference, lam, end)
        run = cached_simulate(library.genome(solution), "clock", condition)
        chosen[sid], conditions[sid], runs[sid] = solution, condition, run
        samples[sid] = (psi_samples(run, (start, end)) if psi == OWN_PSI
                        else motor_samples(run, (start, end), squared=psi))
    weight = lam if interference != OWN else DEFAULT_LAM
    state = RaincloudState(ids, start, end, psi, interference, float(weight))
    return RaincloudView(state, chosen, conditions, runs, samples)
