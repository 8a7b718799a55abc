"""A study's findings in words (findings.md): each hypothesis, its verdict, and the numbers behind it.

Computed from the study's table alone (and, for a mean hypothesis, the census it names), by
:mod:`selfcause.census.findings`' fixed rules, so a test can hold the text to the tables.
"""

from __future__ import annotations

import math

from selfcause.census.findings import FINDING_LABELS, findings_rows, verdicts

WORDS = {"holds": "**holds**", "fails": "**fails**", "undecided": "**undecided**", "mixed": "**mixed**"}


def _pct(part: dict) -> str:
    if not part["n"]:
        return "0 of 0"
    return (f"{part['k']} of {part['n']} ({100 * part['share']:.0f} %, "
            f"95 % CI {100 * part['low']:.0f}-{100 * part['high']:.0f} %)")


def _median(value: float) -> str:
    return "-" if math.isnan(value) else f"{value:+.2f}"


def _compare_lines(v: dict) -> list[str]:
    lines = [f"- {v['label']} in the baseline ({v['condition']}): {_pct(v['baseline'])}",
             f"- {v['label']} in the treatment: {_pct(v['treatment'])}", "",
             f"| cell | {v['label']} | reaches ≥ 10 of 12 lights |", "|---|---|---|"]
    lines += [f"| {cell} | {_pct(label)} | {_pct(reach)} |" for cell, label, reach in v["levels"]]
    return lines


def _mean_lines(v: dict) -> list[str]:
    lines = ["| condition | rows | needs only its mean, of runs that need their interference (a) | "
             "input bias moved ≥ half of −λ·ω_I·⟨ψ⟩ (b) | median bias shift / expected | verdict |",
             "|---|---|---|---|---|---|"]
    for condition, entry in v["conditions"].items():
        for source, (a, b, med, verdict) in entry.items():
            lines.append(f"| {condition} | {source} | {_pct(a)} | {_pct(b)} | "
                         f"{_median(med['bias_shift'])} / {_median(med['expected_shift'])} | {verdict} |")
    return lines


def rule_words(kind: str) -> str:
    if kind == "mean":
        return ("Rule: each part holds when its 95 % Wilson interval lies above 1/2 and fails when it "
                "lies below; the condition holds when both parts hold and fails when either fails.")
    return ("Rule: holds when the treatment's 95 % Wilson interval lies wholly above the baseline's; fails "
            "when the treatment's share is no larger than the baseline's; undecided otherwise.")


def findings_markdown(design, frame, census=None) -> str:
    """The text of findings.md for a study table (and the census of its mean hypothesis)."""
    out = [f"# {design.title}", "",
           f"{len(frame)} runs in {frame['cell_key'].nunique()} cells (`study.csv`); shares with their "
           f"95 % Wilson intervals. Labels: the census's, and avoids (either side), reaches-10 (at least "
           f"10 of 12 lights intact), avoids-and-reaches-10 (both).", ""]
    for v in verdicts(design, frame, census):
        out += [f"## {v['key']}: {WORDS[v['verdict']]}", "", v["claim"], ""]
        out += _mean_lines(v) if v["kind"] == "mean" else _compare_lines(v)
        out += ["", rule_words(v["kind"]), ""]
    avoiders = [r for r in findings_rows(frame) if r["label"] == "avoids-and-reaches-10" and r["k"]]
    if avoiders:
        out.append("Cells with an avoider that reaches at least 10 of 12 lights: "
                   + ", ".join(f"{r['cell']} ({r['condition']}, {r['k']} of {r['n']})" for r in avoiders)
                   + "; the fittest of each is an exhibit (`exhibits/`).")
    else:
        out.append("No cell evolved an avoider that reaches at least 10 of 12 lights.")
    return "\n".join(out) + "\n"


def readme_summary(design, frame, census=None) -> str:
    """The README's summary of a study: one bullet per hypothesis, its verdict and the shares behind it
    (k of N with 95 % intervals), from the same :func:`verdicts` as findings.md."""
    out = []
    for v in verdicts(design, frame, census):
        head = f"- **{v['key']}, {v['verdict']}.** {v['claim']}"
        if v["kind"] == "mean":
            parts = []
            for condition, entry in v["conditions"].items():
                for source, (a, b, _, verdict) in entry.items():
                    parts.append(f"{condition} ({source}): needs only its mean in {_pct(a)} of the runs that "
                                 f"need their interference, input bias moved ≥ half of what cancels the mean "
                                 f"in {_pct(b)}: {verdict}")
            out.append(head + " " + "; ".join(parts) + ".")
            continue
        levels = "; ".join(f"{cell}: {_pct(label)}, reaches-10 {_pct(reach)}"
                           for cell, label, reach in v["levels"])
        out.append(f"{head} {v['label']} ({v['condition']}) in the baseline {_pct(v['baseline'])}, in the "
                   f"treatment {_pct(v['treatment'])}. By cell: {levels}.")
    avoiders = [r for r in findings_rows(frame) if r["label"] == "avoids-and-reaches-10" and r["k"]]
    out.append("- " + ("Avoiders that reach at least 10 of 12 lights: " + ", ".join(
        f"{r['cell']} ({r['condition']}, {r['k']} of {r['n']})" for r in avoiders) + "; the fittest of each "
        "is a study exhibit, listed first in the library." if avoiders else
        "No cell evolved an avoider that reaches at least 10 of 12 lights."))
    return "\n".join(out) + "\n"


__all__ = ["FINDING_LABELS", "findings_markdown", "readme_summary", "rule_words"]
