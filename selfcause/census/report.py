"""What a census found, in words and tables (the README's "What evolution finds" is this text).

    >>> from selfcause.census import read_census
    >>> from selfcause.census.report import findings
    >>> print(findings(read_census("data/census/census.csv")))

Everything here is computed from the table alone, so a test can hold the README to the shipped
``data/census/census.csv``.
"""

from __future__ import annotations

import numpy as np

from selfcause.census import LABELS, by_condition
from selfcause.evolution.ga import MUTATION

MAIN_ANCESTOR = "ancestor"
"""The shipped ancestor's name in the table's ``ancestor`` column."""

CLAIMS = (
    ("ancestor", ("reaches-all",), "the ancestor reaches all 12 lights"),
    ("sigmoid", ("avoids-left", "avoids-right"), "sigmoid: keeps one motor below the threshold (avoids)"),
    ("squared", ("needs-interference-left", "needs-interference-right"),
     "squared: needs its interference (fails without one side's ψ)"),
    ("sinusoidal", ("raised-input-biases",), "sinusoidal: raises its input biases"),
)
"""The paper's four claims: (condition, labels any of which reproduces it, words)."""


def _has(labels: str, wanted) -> bool:
    return bool(set(str(labels).split(";")) & set(wanted))


def _descendants(frame):
    return frame[frame["condition"] != "ancestor"]


def _most_common(values, preferred, same=lambda a, b: a == b):
    """`preferred` if it is among the values, else the most common value (the first in order on a tie)."""
    values = list(values)
    if any(same(v, preferred) for v in values):
        return preferred
    counts = {}
    for v in values:
        counts[v] = counts.get(v, 0) + 1
    return max(sorted(counts, key=str), key=lambda v: counts[v]) if counts else preferred


def main_group(frame) -> tuple[str, float]:
    """(ancestor, mutation) of the main census: the shipped ancestor and the default mutation where the
    table has runs of them, else its most common ancestor and, among that one's runs, mutation."""
    runs = _descendants(frame)
    ancestor = _most_common(runs["ancestor"].astype(str), MAIN_ANCESTOR)
    mutations = runs[runs["ancestor"].astype(str) == ancestor]["mutation"].astype(float)
    return ancestor, float(_most_common(mutations, MUTATION, lambda a, b: bool(np.isclose(a, b))))


def main_rows(frame):
    """The main census: the main group's descendants (main_group) and the ancestors with its mutation."""
    ancestor, mutation = main_group(frame)
    same_mutation = np.isclose(frame["mutation"].astype(float), mutation)
    keep = same_mutation & ((frame["ancestor"].astype(str) == ancestor) | (frame["condition"] == "ancestor"))
    return frame[keep]


def _ancestor_words(ancestor: str) -> str:
    return "the shipped ancestor" if ancestor == MAIN_ANCESTOR else f"the ancestor {ancestor}"


def _mutation_words(mutation: float) -> str:
    words = f"mutation {mutation:g}"
    return f"the default {words}" if np.isclose(mutation, MUTATION) else words


def _label_table(frame) -> list[str]:
    lines = ["| condition | runs | " + " | ".join(LABELS) + " |", "|---|---|" + "---|" * len(LABELS)]
    for condition, part in by_condition(frame):
        cells = [str(sum(_has(t, (label,)) for t in part["labels"])) for label in LABELS]
        lines.append(f"| {condition} | {len(part)} | " + " | ".join(cells) + " |")
    return lines


def _closest(part, condition: str) -> str:
    """The run nearest to earning the claim, with its figures (for a claim no run reproduced)."""
    if condition == "sigmoid":
        share = np.maximum(part["below_threshold_left"], part["below_threshold_right"])
        r = part.loc[share.idxmax()]
        side = "left" if r["below_threshold_left"] >= r["below_threshold_right"] else "right"
        return (f"closest: seed {int(r['seed'])}, |m_{side[0].upper()}| < 0.5 in {share.max():.1%} of "
                f"samples (the rule needs 99%), F = {r['fitness']:.3f}")
    if condition == "squared":
        worst = np.minimum(part["reached_without_left"], part["reached_without_right"])
        r = part.loc[worst.idxmin()]
        return (f"closest: seed {int(r['seed'])}, reaches {int(r['reached'])} of 12 intact, "
                f"{int(r['reached_without_left'])} without left ψ, {int(r['reached_without_right'])} without "
                f"right ψ (the rule needs ≥ 10 and ≤ 6)")
    if condition == "sinusoidal":
        rise = np.minimum(part["bias_0"] - part["ancestor_bias_0"], part["bias_1"] - part["ancestor_bias_1"])
        r = part.loc[rise.idxmax()]
        return (f"closest: seed {int(r['seed'])}, β₀ {r['bias_0'] - r['ancestor_bias_0']:+.2f} and β₁ "
                f"{r['bias_1'] - r['ancestor_bias_1']:+.2f} from the ancestor's (the rule needs +1.0 each)")
    r = part.loc[part["reached"].idxmax()]
    return f"closest: seed {int(r['seed'])}, reaches {int(r['reached'])} of 12"


def claim_verdicts(frame) -> list[dict]:
    """The paper's four claims in a census's rows (pass :func:`main_rows` for the main census): one dict
    each, {condition, words, k, n, closest} (closest: the run nearest to earning a claim no run
    reproduced, in words; empty otherwise; n 0 when the table has no runs of that condition)."""
    out = []
    for condition, labels, words in CLAIMS:
        part = frame[frame["condition"] == condition]
        if part.empty:
            out.append({"condition": condition, "words": words, "k": 0, "n": 0, "closest": ""})
            continue
        if labels == ("reaches-all",):
            k = int((part["reached"] == 12).sum())
        else:
            k = int(sum(_has(t, labels) for t in part["labels"]))
        out.append({"condition": condition, "words": words, "k": k, "n": len(part),
                    "closest": "" if k else _closest(part, condition)})
    return out


def _claims(frame) -> list[str]:
    lines = []
    for c in claim_verdicts(frame):
        if not c["n"]:
            lines.append(f"- **{c['words']}**: no {c['condition']} runs in this census.")
            continue
        k, n = c["k"], c["n"]
        verdict = f"reproduced in {k} of {n} runs" if k else f"**not reproduced** (0 of {n})"
        extra = f"; {c['closest']}" if c["closest"] else ""
        lines.append(f"- **{c['words']}**: {verdict}{extra}.")
    return lines


def _study_table(part, key: str, heading: str) -> list[str]:
    lines = [f"| {heading} | runs | avoids-left or -right | needs-interference-left or -right | "
             "median \\|m\\| < 0.5 share (more avoiding motor) | median F |", "|---|---|---|---|---|---|"]
    for value in sorted(set(part[key]), key=str):
        rows = part[part[key] == value]
        avoid = sum(_has(t, ("avoids-left", "avoids-right")) for t in rows["labels"])
        need = sum(_has(t, ("needs-interference-left", "needs-interference-right")) for t in rows["labels"])
        share = np.maximum(rows["below_threshold_left"], rows["below_threshold_right"]).median()
        shown = f"{float(value):g}" if key == "mutation" else str(value)
        median_f = rows["fitness"].median()
        lines.append(f"| {shown} | {len(rows)} | {avoid} | {need} | {share:.1%} | {median_f:.3f} |")
    return lines


def _generations(part) -> str:
    return ", ".join(f"{g}" for g in sorted(set(part["generations"])))


def findings(frame) -> str:
    """The census's findings as Markdown: label counts, the paper's claims, the side studies.

    Every heading comes from the table's own groups: the main census is main_group's (the shipped
    ancestor and default mutation when present), the side studies are the conditions run with more
    than one mutation size from that ancestor, or from more than one ancestor with that mutation.
    """
    ancestor, mutation = main_group(frame)
    main = main_rows(frame)
    groups = []
    descendants = _descendants(main)
    if not descendants.empty:
        groups.append(f"runs from {_ancestor_words(ancestor)} with {_mutation_words(mutation)} "
                      f"({_generations(descendants)} generations)")
    ancestors = main[main["condition"] == "ancestor"]
    if not ancestors.empty:
        groups.append(f"ancestors from random ({_generations(ancestors)} generations)")
    out = ["Label counts in the main census: " + (", and ".join(groups) or "no runs") + ":", ""]
    out += _label_table(main)
    out += ["", "The paper's claims, in the main census:", ""]
    out += _claims(main)
    runs = _descendants(frame)
    for condition, part in by_condition(runs):
        by_mutation = part[part["ancestor"].astype(str) == ancestor]
        if len(set(by_mutation["mutation"])) > 1:
            out += ["", f"{condition.capitalize()} by mutation size (from {_ancestor_words(ancestor)}):", ""]
            out += _study_table(by_mutation, "mutation", "mutation")
    for condition, part in by_condition(runs):
        by_ancestor = part[np.isclose(part["mutation"].astype(float), mutation)]
        if len(set(by_ancestor["ancestor"])) > 1:
            out += ["", f"{condition.capitalize()} by ancestor (mutation {mutation:g}):", ""]
            out += _study_table(by_ancestor, "ancestor", "ancestor")
    return "\n".join(out) + "\n"
