"""What a study found: each label's share per cell with its Wilson interval, and each hypothesis' verdict.

    >>> import pandas as pd
    >>> from selfcause.census.findings import findings_rows, verdicts
    >>> frame = pd.read_csv("data/studies/why-not-avoid/study.csv", keep_default_na=False)
    >>> findings_rows(frame)[0]          # {"cell": ..., "condition": ..., "label": ..., "k": ..., ...}

Everything here is computed from the study's table (``study.csv``) and, for a ``mean`` hypothesis, a
census table, so a test can hold findings.csv and findings.md to them. The labels counted are the
census's (:data:`selfcause.census.LABELS`) and these, derived from a row:

* ``avoids``: avoids-left or avoids-right; ``needs-interference``, ``needs-only-mean``: either side;
* ``reaches-10``: at least 10 of the 12 clock lights reached intact (``reached`` ≥ 10);
* ``avoids-and-reaches-10``: both (an avoider that still finds the light).

The rules of the verdicts, fixed before the study's runs finished:

* **compare** (a label's share in the treatment cells against the baseline cells, rows of the
  hypothesis' condition, each group's runs pooled): *holds* when the treatment's 95 % Wilson interval
  lies wholly above the baseline's; *fails* when the treatment's share is no larger than the
  baseline's; *undecided* otherwise (larger, but the intervals overlap).
* **mean** (H1), per condition: (a) of the runs that need their interference on a side, the share
  that need only its mean there (``needs-only-mean`` among ``needs-interference``); (b) of those
  sides, the share whose input bias moved at least half of what cancels the mean interference, in
  that direction (``bias_shift_i`` ≤ ``expected_shift_i`` / 2, ``expected_shift_i`` = −λ·ω_I·⟨ψ⟩).
  Each part *holds* when its Wilson interval lies above 1/2, *fails* when it lies below, and is
  *undecided* otherwise; the hypothesis holds for the condition when both parts hold and fails when
  either fails. Over its conditions it holds (fails, is undecided) when it does so for every one, and
  is *mixed* when the conditions differ.
"""

from __future__ import annotations

import math

import numpy as np

from selfcause.census import LABELS

Z95 = 1.959963984540054
"""The normal quantile of a two-sided 95 % interval."""
DERIVED = ("avoids", "needs-interference", "needs-only-mean", "reaches-10", "avoids-and-reaches-10")
FINDING_LABELS = (*LABELS, *DERIVED)
FINDINGS_COLUMNS = ("cell", "condition", "label", "k", "n", "share", "low", "high")
REACHES = 10


def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of k successes in n trials ((0, 1) for n = 0)."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def _labels(row) -> set[str]:
    return set(filter(None, str(row["labels"]).split(";")))


def has_label(row, label: str) -> bool:
    """Whether a census (or study) row earns ``label``, a census label or one of :data:`DERIVED`."""
    got = _labels(row)
    if label in ("avoids", "needs-interference", "needs-only-mean"):
        return f"{label}-left" in got or f"{label}-right" in got
    if label == "reaches-10":
        return int(row["reached"]) >= REACHES
    if label == "avoids-and-reaches-10":
        return has_label(row, "avoids") and int(row["reached"]) >= REACHES
    return label in got


def share(rows: list, label: str) -> dict:
    """{"k", "n", "share", "low", "high"} of ``label`` among ``rows``."""
    k, n = sum(has_label(r, label) for r in rows), len(rows)
    low, high = wilson(k, n)
    return {"k": k, "n": n, "share": k / n if n else float("nan"), "low": low, "high": high}


def _groups(frame) -> list[tuple[str, str, list]]:
    """(cell, condition, rows) in the table's order."""
    order, parts = [], {}
    for row in frame.to_dict("records"):
        key = (str(row["cell"]), str(row["condition"]))
        if key not in parts:
            order.append(key)
            parts[key] = []
        parts[key].append(row)
    return [(cell, condition, parts[(cell, condition)]) for cell, condition in order]


def findings_rows(frame) -> list[dict]:
    """One row per cell, condition and label (:data:`FINDINGS_COLUMNS`)."""
    return [{"cell": cell, "condition": condition, "label": label, **share(rows, label)}
            for cell, condition, rows in _groups(frame) for label in FINDING_LABELS]


# --- verdicts -----------------------------------------------------------------------------------


def _pick(frame, selectors, condition: str) -> list:
    rows = []
    for selector in selectors:
        key, _, group = selector.partition(":")
        for row in frame.to_dict("records"):
            mine = row["cell_key"] == key or str(row["cell_key"]).startswith(f"{key}-")
            in_group = not group or row["group"] == group
            if mine and in_group and (not condition or row["condition"] == condition):
                rows.append(row)
    return rows


def compare_verdict(baseline: dict, treatment: dict) -> str:
    """holds / fails / undecided by the rule above."""
    if treatment["n"] == 0 or baseline["n"] == 0:
        return "undecided"
    if treatment["low"] > baseline["high"]:
        return "holds"
    if treatment["share"] <= baseline["share"]:
        return "fails"
    return "undecided"


def half_verdict(part: dict) -> str:
    if part["n"] == 0:
        return "undecided"
    if part["low"] > 0.5:
        return "holds"
    if part["high"] < 0.5:
        return "fails"
    return "undecided"


def mean_parts(rows: list) -> tuple[dict, dict, dict]:
    """H1's parts (a), (b) of :func:`share`-like dicts over ``rows``, and the medians behind (b)."""
    needs = [(r, side) for r in rows for side in ("left", "right")
             if f"needs-interference-{side}" in _labels(r)]
    only = [(r, side) for r, side in needs if f"needs-only-mean-{side}" in _labels(r)]
    a = _counted(sum(1 for r in rows if has_label(r, "needs-only-mean")),
                 sum(1 for r in rows if has_label(r, "needs-interference")))
    moved = []
    for r, side in only:
        i = 0 if side == "left" else 1
        shift, expected = r.get(f"bias_shift_{i}"), r.get(f"expected_shift_{i}")
        if _number(shift) and _number(expected):
            moved.append((float(shift), float(expected)))
    b = _counted(sum(s <= e / 2 for s, e in moved), len(moved))
    medians = {"bias_shift": float(np.median([s for s, _ in moved])) if moved else float("nan"),
               "expected_shift": float(np.median([e for _, e in moved])) if moved else float("nan")}
    return a, b, medians


def _number(value) -> bool:
    try:
        return math.isfinite(float(value))
    except (TypeError, ValueError):
        return False


def _counted(k: int, n: int) -> dict:
    low, high = wilson(k, n)
    return {"k": int(k), "n": int(n), "share": k / n if n else float("nan"), "low": low, "high": high}


def mean_verdict(a: dict, b: dict) -> str:
    parts = (half_verdict(a), half_verdict(b))
    if "fails" in parts:
        return "fails"
    return "holds" if parts == ("holds", "holds") else "undecided"


def verdicts(design, frame, census=None) -> list[dict]:
    """One dict per hypothesis: key, claim, kind, verdict, and the numbers it rests on.

    compare: ``baseline``/``treatment`` (share dicts) and ``levels`` (cell, share of the label) of
    every cell of the hypothesis. mean: ``conditions``: {condition: {"study": (a, b, medians, verdict),
    "census": (...)}}, the census part over ``census`` (a DataFrame) when given.
    """
    out = []
    for h in design.hypotheses:
        if h.kind == "mean":
            per = {}
            for condition in h.conditions:
                entry = {}
                sources = (("study", frame), ("census", census))
                for name, table in sources:
                    if table is None:
                        continue
                    rows = [r for r in table.to_dict("records") if r["condition"] == condition]
                    a, b, med = mean_parts(rows)
                    entry[name] = (a, b, med, mean_verdict(a, b))
                per[condition] = entry
            both = [v for entry in per.values() for *_, v in entry.values()]
            overall = (both[0] if both and len(set(both)) == 1 else "mixed" if both else "undecided")
            out.append({"key": h.key, "claim": h.claim, "kind": h.kind, "verdict": overall,
                        "conditions": per})
            continue
        base = share(_pick(frame, h.baseline, h.condition), h.label)
        treat = share(_pick(frame, h.treatment, h.condition), h.label)
        levels = [(cell, share(rows, h.label), share(rows, "reaches-10"))
                  for cell, condition, rows in _groups(frame)
                  if condition == h.condition and any(h.key in str(r["hypotheses"]).split(";") for r in rows)]
        out.append({"key": h.key, "claim": h.claim, "kind": h.kind, "label": h.label,
                    "condition": h.condition, "baseline": base, "treatment": treat,
                    "verdict": compare_verdict(base, treat), "levels": levels})
    return out
