"""What the Evolve page shows of the queue: the jobs table, a job's fitness curve, its best genome's runs
and the link to its result on Explore."""

from __future__ import annotations

import datetime

from dash import dcc, html

from selfcause import figures
from selfcause.figures.analysis import fitness_figure
from selfcause.figures.style import without_template
from selfcause.library import default_library

from ._common import heavy_slot, query_string

EMPTY_CURVE_TEXT = "best and median fitness per generation<br>appear here when a run starts"
EMPTY_BEST_TEXT = "the current best genome's runs on the<br>12 clock lights appear here while a run goes"


def empty_figure(text: str, height: int = 420):
    """A blank plot that says what will appear in it (no axes until there is something to draw)."""
    import plotly.graph_objects as go

    return without_template(go.Figure(layout={
        "height": height, "plot_bgcolor": "white", "paper_bgcolor": "white",
        "margin": {"l": 20, "r": 20, "t": 20, "b": 20},
        "xaxis": {"visible": False}, "yaxis": {"visible": False},
        "annotations": [{"text": text, "showarrow": False, "xref": "paper", "yref": "paper",
                         "x": 0.5, "y": 0.5, "font": {"size": 16, "color": "#555"}}]}))


def curve_figure(rows: list[dict], spec: dict):
    """The selected job's fitness curve, its F named (that generation's 4 square lights, the run's T)."""
    if not rows:
        return empty_figure(EMPTY_CURVE_TEXT)
    figure = fitness_figure(rows, spec["generations"])
    figure.update_yaxes(
        title_text=f"F on that generation's 4 lights, T = {spec['duration']:g} (lower is better)")
    return figure


def _when(stamp) -> str:
    if not stamp:
        return "—"
    return datetime.datetime.fromtimestamp(stamp).strftime("%H:%M:%S")


def result_id(record) -> str | None:
    return (record.get("result") or {}).get("solution_id")


def deleted_results(records) -> set[str]:
    """The ids of the jobs' results that are no longer in the library (deleted on the Library page)."""
    results = {sid for sid in map(result_id, records) if sid}
    if not results:
        return set()
    return results - {s.id for s in default_library().solutions()}


def explore_href(record, deleted: set[str] = frozenset()) -> str | None:
    """The Explore view of a finished job's best genome, in the condition it was evolved under; None
    before it is done, or when that genome was deleted from the library (id in ``deleted``)."""
    solution = result_id(record)
    if not solution or solution in deleted:
        return None
    spec = record["spec"]
    duration = min(max(spec["duration"], 50.0), 200.0)  # long enough to see the orbit; Explore's limit
    return "/explore" + query_string({"solution": solution, "interference": spec["interference"],
                                      "lam": f"{spec['lam']:g}", "duration": f"{duration:g}",
                                      "psi": spec.get("psi") or None})


def jobs_table(records, table_id: str, selected=None, deleted: set[str] = frozenset()) -> html.Table:
    """The queue, newest first: one row per job, the selected one highlighted; a result deleted
    from the library says so instead of linking to it."""
    head = html.Thead(html.Tr([html.Th(h) for h in ("job", "state", "condition", "progress",
                                                    "best F on its generation's 4 lights",
                                                    "seed", "submitted", "")]))
    rows = []
    for r in reversed(records):
        spec = r["spec"]
        href = explore_href(r, deleted)
        links = [dcc.Link("explore ›", href=href, className="explore-link nowrap")] if href else []
        if result_id(r) in deleted:
            links = [html.Span("result deleted", className="hint nowrap",
                               title=f"{result_id(r)} was deleted from the library")]
        rows.append(html.Tr(className="selected" if r["id"] == selected else None, children=[
            html.Td(dcc.Link(r["id"], href=f"/evolve?job={r['id']}", className="solution-link mono nowrap")),
            html.Td(r["state"] + (" (cancelling)" if r["cancel"] and r["state"] == "running" else ""),
                    className=f"state state-{r['state']}"),
            html.Td(f"{spec['interference']}, λ = {spec['lam']:g}, T = {spec['duration']:g}",
                    className="nowrap"),
            html.Td(f"{r['generation']} / {spec['generations']}", className="num nowrap"),
            html.Td("—" if r["best"] is None else f"{r['best']:.3f} at T = {spec['duration']:g}",
                    className="num nowrap"),
            html.Td(str(spec["seed"]), className="num"),
            html.Td(_when(r["submitted"]), className="nowrap"),
            html.Td(links),
        ]))
    if not rows:
        rows = [html.Tr(html.Td("No jobs yet: submit one, or use `selfcause jobs submit`.", colSpan=8))]
    return html.Table([head, html.Tbody(rows)], className="table", id=table_id)


def _condition(spec: dict):
    from selfcause.model.sim import Condition

    return Condition(spec["interference"], spec["lam"], spec["duration"], psi=spec.get("psi") or "")


def best_view(record: dict, posted: dict | None) -> tuple:
    """(figure, caption) of the job's best genome: while it runs, the current best its worker last
    posted (refreshed with each progress flush); when done, the final population's best; each drawn as
    its trajectories on the 12 clock lights in the run's condition and T."""
    from selfcause.genomes.types import Genome
    from selfcause.library import cached_simulate

    spec = record["spec"]
    where = f"{spec['interference']}, λ = {spec['lam']:g}, T = {spec['duration']:g}"
    solution = (record.get("result") or {}).get("solution_id")
    genome = None
    if record["state"] == "done" and solution:
        try:
            genome = default_library().genome(solution)
        except LookupError:  # deleted from the library since
            if not posted:
                return empty_figure(EMPTY_BEST_TEXT), f"Its result {solution} is no longer in the library."
    if genome is not None:
        fitness = (record.get("result") or {}).get("clock_fitness")
        f_text = "" if fitness is None else f", F = {fitness:.3f} on the 12 clock lights"
        caption = f"The final best genome (generation {record['generation']}{f_text}): its runs at {where}."
    elif posted:
        genome = Genome.from_json_dict(posted["genome"])
        caption = (f"The current best genome (generation {posted['generation']}, F = {posted['fitness']:.3f} "
                   f"on that generation's 4 lights): its runs on the 12 clock lights at {where}; redrawn as "
                   "the run goes.")
    else:
        return empty_figure(EMPTY_BEST_TEXT), None
    with heavy_slot():  # 12 runs as long as the job's T (up to the longest a condition allows)
        run = cached_simulate(genome, "clock", _condition(spec))
    figure = figures.arena_figure(run, star_time=float(spec["duration"]), t=float(spec["duration"]))
    figure.update_layout(height=420, margin={"l": 40, "r": 10, "t": 10, "b": 40})
    return figure, caption

