"""What a study writes into its folder, each file replaced at once (:mod:`selfcause.core.atomic`).

* ``study.csv``: one row per run: ``cell``, ``optimizer``, ``hypotheses``, ``cell_key``, ``group``,
  then the census columns (:data:`selfcause.census.CENSUS_COLUMNS`); ``genome_file`` is
  ``genomes.json`` and ``genome_index`` the row's member there;
* ``genomes.json``: the best genome of every run, member i = row i;
* ``findings.csv``: :data:`selfcause.census.findings.FINDINGS_COLUMNS`, one row per cell, condition
  and label; ``findings.md``: :func:`selfcause.study.report.findings_markdown`;
* ``findings.png`` and ``findings.svg``: :func:`selfcause.figures.study.study_figure`;
* ``exhibits/``: for every cell with an avoider that reaches at least 10 of 12 lights, the fittest such
  run, as a named solution file (``{cell key}-avoids.json``); the library lists them first;
* ``cells.csv``: each cell's runs, reused runs, generations and the seconds its runs took
  (:data:`CELL_COLUMNS`).
"""

from __future__ import annotations

import os
from pathlib import Path

from selfcause.census import CENSUS_COLUMNS, condition_name, read_census, write_genomes
from selfcause.census.findings import FINDINGS_COLUMNS, findings_rows, has_label
from selfcause.core.atomic import write_bytes_atomic, write_text_atomic

STUDY_COLUMNS = ("cell", "optimizer", "hypotheses", "cell_key", "group", *CENSUS_COLUMNS)
EXHIBITS = "exhibits"


def _csv(frame) -> bytes:
    return frame.to_csv(index=False, float_format=None).encode("utf-8")


def read_study(path: str | os.PathLike):
    """study.csv as a DataFrame (labels and the text columns as strings, empty cells as NaN)."""
    import pandas as pd

    frame = read_census(path)
    for column in ("cell", "optimizer", "hypotheses", "cell_key", "group"):
        if column not in frame.columns:
            raise ValueError(f"{path}: not a study table (no column {column!r})")
        frame[column] = frame[column].astype(str).replace({"nan": ""})
    return pd.DataFrame(frame)


def write_study_outputs(design, cells, rows: list[dict], out_dir: str, runs_dir: str) -> None:
    """Every file above, from the censused rows (in cell and seed order) of a finished study."""
    import pandas as pd

    from selfcause.genomes.files import load_genome

    out = Path(out_dir)
    genomes = []
    for i, row in enumerate(rows):
        folder = next(r.folder for part in cells for r in part.runs
                      if part.key == row["cell_key"] and _run_label(r.folder) == row["run"])
        genomes.append(load_genome(Path(folder) / "best.json"))
        row["genome_file"], row["genome_index"] = "genomes.json", i
    write_genomes(genomes, rows, out / "genomes.json")
    frame = pd.DataFrame(rows, columns=list(STUDY_COLUMNS))
    frame["labels"] = frame["labels"].fillna("")
    write_bytes_atomic(out / "study.csv", _csv(frame))
    frame = read_study(out / "study.csv")
    write_bytes_atomic(out / "findings.csv", _csv(pd.DataFrame(findings_rows(frame),
                                                                columns=list(FINDINGS_COLUMNS))))
    census = _census_of(design)
    from selfcause.study.report import findings_markdown

    write_text_atomic(out / "findings.md", findings_markdown(design, frame, census))
    write_figure(design, frame, census, out)
    write_study_exhibits(frame, genomes, out)
    write_bytes_atomic(out / "cells.csv", _csv(pd.DataFrame(cell_rows(cells), columns=list(CELL_COLUMNS))))


CELL_COLUMNS = ("cell_key", "cell", "condition", "optimizer", "group", "runs", "reused", "generations",
                "seconds")
"""cells.csv: one row per cell: its runs, how many were reused from a sweep, their generations and the
wall seconds their runs took, summed over runs (each run on one core: the CPU time the cell cost;
an extension counts only its own generations, a reused run what its sweep recorded)."""


def cell_rows(cells) -> list[dict]:
    """:data:`CELL_COLUMNS` of every cell, from its runs' status files."""
    from selfcause.sweeps.run import read_status

    out = []
    for part in cells:
        seconds = 0.0
        for run in part.runs:
            status = read_status(str(Path(run.folder).parent.parent), run.name) or {}
            seconds += float(status.get("seconds") or 0.0)
        spec = part.spec
        out.append({"cell_key": part.key, "cell": part.label,
                    "condition": condition_name(spec.interference, spec.lam, spec.psi),
                    "optimizer": spec.optimizer,
                    "group": part.group, "runs": len(part.runs), "reused": sum(r.reused for r in part.runs),
                    "generations": spec.generations, "seconds": round(seconds, 3)})
    return out

def _run_label(folder: str) -> str:
    from selfcause.census.runs import run_label

    return run_label(Path(folder))


def _census_of(design):
    path = next((h.census for h in design.hypotheses if h.kind == "mean" and h.census), None)
    return read_census(path) if path else None


def write_figure(design, frame, census, out: Path) -> None:
    """findings.svg and findings.png (plotly's kaleido renders both in a headless Chrome or Chromium)."""
    from selfcause.figures.study import study_figure

    figure = study_figure(design, frame, census)
    for suffix in ("svg", "png"):
        data = figure.to_image(format=suffix, scale=1 if suffix == "svg" else 2)
        write_bytes_atomic(out / f"findings.{suffix}", data)


def write_study_exhibits(frame, genomes, out: Path) -> list[Path]:
    """exhibits/CELL-avoids.json for each cell's fittest avoider reaching ≥ 10 lights; its old own files
    (and only those: files named ``*-avoids.json`` that are study exhibits) are replaced."""
    from selfcause.genomes.files import load_population, save_population
    from selfcause.genomes.types import Genome, Population

    folder = out / EXHIBITS
    written = []
    for cell_key, part in frame.groupby("cell_key", sort=False):
        good = part[[has_label(r, "avoids-and-reaches-10") for r in part.to_dict("records")]]
        if good.empty:
            continue
        best = good.sort_values(["fitness", "seed"], kind="stable").iloc[0]
        side = "left" if "avoids-left" in str(best["labels"]).split(";") else "right"
        name = f"{best['condition']} avoids-{side}, {best['cell']} (seed {int(best['seed'])})"
        genome = genomes[int(best["genome_index"])]
        meta = {"name": name, "experiment": f"study exhibit: an avoider that reaches {int(best['reached'])} "
                                            f"of 12 lights, cell {best['cell']}",
                "condition": {"interference": best["interference"], "lam": float(best["lam"]),
                              "duration": float(best["duration"])},
                "seed": int(best["seed"]), "generations": int(best["generations"]), "run": best["run"],
                "label": f"avoids-{side}", "study_exhibit": True, "teaching": True,
                "fitness_lights": "clock", "fitness": [float(best["fitness"])]}
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"{cell_key}-avoids.json"
        save_population(path, Population([Genome.from_arrays(genome.tau, genome.bias, genome.weights,
                                                             name=name)], meta))
        written.append(path)
    for old in folder.glob("*-avoids.json") if folder.is_dir() else ():
        if old not in written:
            try:
                if load_population(old).meta.get("study_exhibit") is True:
                    old.unlink()
            except (OSError, ValueError):
                pass
    return written


__all__ = ["STUDY_COLUMNS", "read_study", "write_study_exhibits", "write_study_outputs"]

