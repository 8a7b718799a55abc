"""The shipped study (data/studies/why-not-avoid): it holds the cells its design names, every finding
follows from its table (recounted here, with the Wilson interval written out again), sampled rows
recompute from their genomes, and findings.md and the README say what the table says."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from census_rules import labels, recompute

from selfcause.census import read_census
from selfcause.study.design import load_design
from selfcause.study.report import findings_markdown, readme_summary

ROOT = Path(__file__).resolve().parent.parent
STUDY = ROOT / "data" / "studies" / "why-not-avoid"
CENSUS = ROOT / "data" / "census" / "census.csv"
FRAME = read_census(STUDY / "study.csv")
DESIGN = load_design(STUDY / "study.toml")
SAMPLED = range(0, len(FRAME), max(1, len(FRAME) // 12))


def _labels(row) -> set[str]:
    return {x for x in str(row["labels"]).split(";") if x}


def _has(row, label: str) -> bool:
    got = _labels(row)
    if label in ("avoids", "needs-interference", "needs-only-mean"):
        return bool({f"{label}-left", f"{label}-right"} & got)
    if label == "reaches-10":
        return int(row["reached"]) >= 10
    if label == "avoids-and-reaches-10":
        return _has(row, "avoids") and int(row["reached"]) >= 10
    return label in got


def _wilson(k: int, n: int) -> tuple[float, float]:
    z = 1.959963984540054
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def test_the_study_holds_the_cells_its_design_names():
    own = {c for c in FRAME["cell_key"] if not c.startswith("descendants-")}
    assert own == {c.key for c in DESIGN.cells if not c.from_cell}
    assert FRAME["cell_key"].str.startswith("descendants-").sum() == 40  # 4 chosen ancestors x 10 runs
    sigmoid = FRAME[(FRAME["condition"] == "sigmoid") & (FRAME["ancestor"] == "ancestor")
                    & (FRAME["generations"] == 4000) & (FRAME["optimizer"] == "microbial")]
    per_lam = sigmoid.groupby("lam")["seed"].nunique()
    assert len(per_lam) >= 4
    assert (per_lam >= 10).all()
    assert (FRAME["optimizer"] == "cmaes").sum() >= 10
    assert (FRAME["generations"] == 16000).sum() >= 10
    assert FRAME[FRAME["condition"] == "sigmoid"]["ancestor"].nunique() >= 5
    for row in FRAME.itertuples():
        assert (STUDY / row.genome_file).is_file()


def test_every_finding_follows_from_the_study_table():
    findings = pd.read_csv(STUDY / "findings.csv", keep_default_na=False)
    assert list(findings.columns) == ["cell", "condition", "label", "k", "n", "share", "low", "high"]
    records = FRAME.to_dict("records")
    for f in findings.itertuples():
        rows = [r for r in records if (str(r["cell"]), r["condition"]) == (f.cell, f.condition)]
        k = sum(_has(r, f.label) for r in rows)
        assert (f.k, f.n) == (k, len(rows)), (f.cell, f.condition, f.label)
        assert f.share == pytest.approx(k / len(rows), abs=1e-12)
        assert (f.low, f.high) == pytest.approx(_wilson(k, len(rows)), abs=1e-9)
    groups = {(str(c), d) for c, d in zip(FRAME["cell"], FRAME["condition"], strict=True)}
    assert set(zip(findings["cell"], findings["condition"], strict=True)) == groups


@pytest.mark.slow
@pytest.mark.parametrize("index", SAMPLED)
def test_a_sampled_row_recomputes_from_its_genome(index):
    row = FRAME.iloc[index]
    m = recompute(row, STUDY)
    for key, value in m.items():
        assert float(row[key]) == pytest.approx(value, rel=1e-9, abs=1e-12), key
    random = row["ancestor"] == "random"
    assert row["labels"] == ";".join(labels(m, None if random else (row["ancestor_bias_0"],
                                                                     row["ancestor_bias_1"])))
    if not random:
        for i in (0, 1):
            assert row[f"bias_shift_{i}"] == pytest.approx(row[f"bias_{i}"] - row[f"ancestor_bias_{i}"],
                                                           abs=1e-12)


def test_findings_md_and_the_readme_say_what_the_table_says():
    census = read_census(CENSUS)
    assert (STUDY / "findings.md").read_text() == findings_markdown(DESIGN, FRAME, census)
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"<!-- study findings: start -->\n(.*?)<!-- study findings: end -->", readme, re.S)
    assert block, "README.md has the study findings block"
    assert block.group(1) == readme_summary(DESIGN, FRAME, census)


def test_the_figure_is_there_in_both_forms():
    assert (STUDY / "findings.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (STUDY / "findings.svg").read_text().lstrip().startswith(("<svg", "<?xml"))
    assert np.isfinite(FRAME["fitness"].astype(float)).all()
