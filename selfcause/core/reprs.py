"""One-line summaries and small HTML tables of genomes, populations and runs, for notebooks.

``repr()`` of a :class:`~selfcause.genomes.types.Genome`, :class:`~selfcause.genomes.types.Population` or
:class:`~selfcause.model.sim.Trajectories` is one line (the arrays are one attribute away:
``genome.weights``, ``run.data``); Jupyter shows ``_repr_html_``: a table of at most a dozen rows.
"""

from __future__ import annotations

import html
from typing import Any

import numpy as np

from selfcause.core.checked import real_or_none as _number
from selfcause.core.params import NEURON_ROLES as _ROLES

HTML_ROWS = 12
"""The most rows an HTML table shows (a population lists its best members)."""


def _range(values: np.ndarray) -> str:
    return f"{float(np.min(values)):.3g}..{float(np.max(values)):.3g}"


def _condition_text(condition: Any) -> str:
    if not isinstance(condition, dict):
        return ""
    try:
        return f"{condition['interference']} λ={float(condition['lam']):g} T={float(condition['duration']):g}"
    except (KeyError, TypeError, ValueError):
        return ""


def genome_line(genome) -> str:
    parts = [repr(genome.name) if genome.name is not None else "unnamed",
             f"τ {_range(genome.tau)}", f"β {_range(genome.bias)}",
             f"{int(np.count_nonzero(genome.weights))} non-zero weights in {_range(genome.weights)}"]
    fitness = _number(genome.meta.get("fitness"))
    if fitness is not None:
        parts.append(f"fitness {fitness:.4g}")
    return f"Genome({', '.join(parts)})"


def population_line(population) -> str:
    meta = population.meta
    parts = [f"{len(population)} genome{'s' if len(population) != 1 else ''}"]
    if isinstance(meta.get("name"), str):
        parts.append(repr(meta["name"]))
    if _condition_text(meta.get("condition")):
        parts.append(_condition_text(meta["condition"]))
    for key in ("seed", "generations"):
        if _number(meta.get(key)) is not None:
            parts.append(f"{key} {meta[key]}")
    if isinstance(meta.get("fitness"), list) and meta["fitness"]:
        parts.append(f"best fitness {min(meta['fitness']):.4g}")
    return f"Population({', '.join(parts)})"


def trajectories_line(run) -> str:
    c = run.condition
    extras = []
    if c.lesions:
        extras.append("lesions " + ",".join(sorted(c.lesions)))
    if c.probes:
        extras.append(f"{len(c.probes)} probe{'s' if len(c.probes) != 1 else ''}")
    if not c.light_on:
        extras.append("no light")
    n = len(run.lights)
    return (f"Trajectories({n} light{'s' if n != 1 else ''} x {run.t.size} samples, "
            f"{c.interference} λ={c.lam:g} T={c.duration:g}{''.join(', ' + e for e in extras)}, "
            f"mean fitness {run.mean_fitness:.4g}, final distance {_range(run.final_distance)})")


def _table(caption: str, header: list[str], rows: list[list[Any]], note: str = "") -> str:
    def cell(value: Any, tag: str = "td") -> str:
        text = f"{value:.4g}" if isinstance(value, (float, np.floating)) else str(value)
        return f"<{tag}>{html.escape(text)}</{tag}>"

    body = "".join("<tr>" + "".join(cell(v) for v in row) + "</tr>" for row in rows)
    foot = f"<p><small>{html.escape(note)}</small></p>" if note else ""
    head = "".join(cell(h, "th") for h in header)
    return (f"<div><p><code>{html.escape(caption)}</code></p><table><thead><tr>{head}</tr></thead>"
            f"<tbody>{body}</tbody></table>{foot}</div>")




def genome_html(genome) -> str:
    rows = [[i + 1, _ROLES.get(i, "interneuron"), float(genome.tau[i]), float(genome.bias[i]),
             float(np.abs(genome.weights[i]).sum())] for i in range(genome.tau.size)]
    return _table(genome_line(genome), ["neuron", "role", "τ", "β", "Σ|ω in|"], rows,
                  "Neurons in the paper's numbering; genome.weights[i][j] is the weight from j to i.")


def population_html(population) -> str:
    fitness = population.meta.get("fitness")
    order = list(range(len(population)))
    if isinstance(fitness, list) and len(fitness) == len(population):
        order.sort(key=lambda i: fitness[i])
    rows = [[i, g.name or "", fitness[i] if isinstance(fitness, list) else "", _range(g.tau)]
            for i, g in ((i, population[i]) for i in order[:HTML_ROWS])]
    more = len(population) - len(rows)
    return _table(population_line(population), ["index", "name", "fitness", "τ range"], rows,
                  f"best {len(rows)} shown, {more} more" if more > 0 else "")


def trajectories_html(run) -> str:
    rows = [[int(label), float(x), float(y), float(f), float(d)]
            for label, (x, y), f, d in zip(run.labels, run.lights, run.fitness, run.final_distance,
                                            strict=True)][:HTML_ROWS]
    more = len(run.lights) - len(rows)
    return _table(trajectories_line(run), ["light", "x", "y", "fitness", "final distance"], rows,
                  f"{more} more lights" if more > 0 else "")
