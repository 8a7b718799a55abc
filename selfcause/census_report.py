"""What a census found, in words and tables (the README's "What evolution finds" is this text).

    >>> from selfcause.census import read_census
    >>> from selfcause.census_report import findings
    >>> print(findings(read_census("data/census/census.csv")))

Everything here is computed from the table alone, so a test can hold the README to the shipped
``data/census/census.csv``.
"""

from __future__ import annotations

import numpy as np

from .census import LABELS, condition_order
from .ga import MUTATION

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


def main_rows(frame):
    """The main census: default mutation, descendants of the shipped ancestor (and the ancestors)."""
    default = np.isclose(frame["mutation"].astype(float), MUTATION)
    keep = default & ((frame["ancestor"] == MAIN_ANCESTOR) | (frame["condition"] == "ancestor"))
    return frame[keep]


def _label_table(frame) -> list[str]:
    lines = ["| condition | runs | " + " | ".join(LABELS) + " |", "|---|---|" + "---|" * len(LABELS)]
    for condition in sorted(set(frame["condition"]), key=condition_order):
        part = frame[frame["condition"] == condition]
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


def _claims(frame) -> list[str]:
    lines = []
    for condition, labels, words in CLAIMS:
        part = frame[frame["condition"] == condition]
        if part.empty:
            lines.append(f"- **{words}**: no {condition} runs in this census.")
            continue
        if labels == ("reaches-all",):
            k = int((part["reached"] == 12).sum())
        else:
            k = int(sum(_has(t, labels) for t in part["labels"]))
        verdict = f"reproduced in {k} of {len(part)} runs" if k else f"**not reproduced** (0 of {len(part)})"
        extra = "" if k else f"; {_closest(part, condition)}"
        lines.append(f"- **{words}**: {verdict}{extra}.")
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


def findings(frame) -> str:
    """The census's findings as Markdown: label counts, the paper's claims, the two side studies."""
    main = main_rows(frame)
    descendants = main[main["condition"] != "ancestor"]
    gens = ", ".join(f"{g}" for g in sorted(set(descendants["generations"]))) or "none"
    anc_gens = ", ".join(f"{g}" for g in sorted(set(main[main["condition"] == "ancestor"]["generations"])))
    out = [f"Label counts in the main census: runs from the shipped ancestor with the default mutation "
           f"{MUTATION:g} ({gens} generations)" + (f", and ancestors from random ({anc_gens} generations)"
                                                  if anc_gens else "") + ":", ""]
    out += _label_table(main)
    out += ["", "The paper's claims, in the main census:", ""]
    out += _claims(main)
    sigmoid = frame[frame["condition"] == "sigmoid"]
    by_mutation = sigmoid[sigmoid["ancestor"] == MAIN_ANCESTOR]
    if len(set(by_mutation["mutation"])) > 1:
        out += ["", "Sigmoid by mutation size (from the shipped ancestor):", ""]
        out += _study_table(by_mutation, "mutation", "mutation")
    by_ancestor = sigmoid[np.isclose(sigmoid["mutation"].astype(float), MUTATION)]
    if len(set(by_ancestor["ancestor"])) > 1:
        out += ["", f"Sigmoid by ancestor (mutation {MUTATION:g}):", ""]
        out += _study_table(by_ancestor, "ancestor", "ancestor")
    return "\n".join(out) + "\n"
