"""The `selfcause census` command.

selfcause census RUNS... --out FILE.csv|FILE.parquet [--ancestor POPULATION.json ...]
                 [--genomes POPULATION.json] [--exhibits DIR] [--findings FILE.md]
selfcause census --recompute TABLE.csv --out FILE.csv|FILE.parquet [--ancestor ...] [...]
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from .common import UsageError, add_command


def register(sub) -> None:
    """Add the census subparser to ``sub``."""
    p = add_command(sub, "census", cmd_census,
                    "label the strategy of each run's best genome (avoids, needs its interference, ...)")
    p.add_argument(
        "runs",
        nargs="*",
        metavar="RUN",
        help="a run folder, or a sweep folder whose finished runs/* are all taken",
    )
    p.add_argument(
        "--recompute",
        metavar="TABLE.csv",
        help="instead of run folders, measure every row of this census table again from its own genome "
        "(genome_file beside the table) in its own condition, and say how many rows kept every "
        "column they had; ancestors evolved in the same census are found by their rows",
    )
    p.add_argument(
        "--out",
        required=True,
        metavar="FILE.csv|FILE.parquet",
        help="the census table; the extension picks the format",
    )
    p.add_argument(
        "--ancestor",
        action="append",
        default=[],
        metavar="POPULATION.json",
        help="the population runs started from (repeatable; each run is matched to its own by "
        "content); default: the shipped data/populations/ancestor.json",
    )
    p.add_argument(
        "--genomes",
        metavar="POPULATION.json",
        help="also write the runs' best genomes into one population file (member i = row i); "
        "genome_file and genome_index then point into it",
    )
    p.add_argument(
        "--exhibits",
        metavar="DIR",
        help="also write, per condition and label, the fittest run earning it as a solution "
        "file into DIR (replacing DIR's earlier census exhibits; any other file there is left alone, "
        "and one holding an exhibit's name is refused)",
    )
    p.add_argument(
        "--findings",
        metavar="FILE.md",
        help="also write what the census found as Markdown: label counts per condition, the "
        "paper's four claims reproduced in k of N runs (or the closest run), and the "
        "mutation-size and ancestor studies when the table has them",
    )


def cmd_census(args) -> None:
    """Classify the best genome of each run folder (a selfcause evolve output, or every finished run of a
    sweep folder) in its own condition: lights reached intact and without each side's interference, the
    share of time each motor stays below |m| = 0.5, mean interference, orbit classes and the input biases,
    and the labels those earn (README.md, 'What evolution finds'). Writes one row per run. A damaged run
    (unreadable best.json, damaged settings) is named on stderr and left out, the others are written, and
    the exit status is 1."""
    from selfcause.census import write_census, write_genomes
    from selfcause.census.runs import census_rows, find_runs
    from selfcause.core.paths import absolute, shipped_data_dir
    from selfcause.library.exhibits import plan_exhibits, write_planned

    out = args.out
    if not out.endswith((".csv", ".parquet")):
        raise UsageError(f"--out: expected a .csv or .parquet file, got {out!r}")
    out_dir = absolute(out).parent
    for flag, path in (("--out", out), ("--genomes", args.genomes), ("--findings", args.findings)):
        if path is not None and not absolute(path).parent.is_dir():
            raise UsageError(f"{flag}: folder {absolute(path).parent} does not exist")
    if args.findings is not None and not args.findings.endswith(".md"):
        raise UsageError(f"--findings: expected a .md file, got {args.findings!r}")
    if args.genomes is not None and not args.genomes.endswith(".json"):
        raise UsageError(f"--genomes: expected a .json file, got {args.genomes!r}")
    ancestors = args.ancestor or [str(shipped_data_dir() / "ancestor.json")]
    damaged: list[str] = []
    if args.recompute is not None:
        rows, genomes, note = _recomputed(args, ancestors, out_dir)
    else:
        if not args.runs:
            raise UsageError("give run or sweep folders, or --recompute TABLE.csv")
        runs, unfinished = find_runs(args.runs)
        if not runs:
            raise UsageError("no finished run in " + ", ".join(args.runs))

        def where(i, run):
            if args.genomes is not None:
                return os.path.relpath(absolute(args.genomes), out_dir), i
            return os.path.relpath(absolute(run / "best.json"), out_dir), 0

        rows, genomes = census_rows(runs, ancestors, genome_file=where, damaged=damaged)
        for line in damaged:
            print(f"selfcause census: damaged run, left out: {line}", file=sys.stderr)
        if not rows:
            print(f"selfcause census: no run could be censused ({len(damaged)} damaged); nothing written",
                  file=sys.stderr)
            raise SystemExit(1)
        note = f" (skipped {len(unfinished)} unfinished)" if unfinished else ""
        note += f", {len(damaged)} damaged left out" if damaged else ""
    planned = None
    if args.exhibits is not None:  # its checks first: a refused folder leaves every file unwritten
        from selfcause.census import census_frame

        planned = plan_exhibits(census_frame(rows), out_dir, args.exhibits, dict(enumerate(genomes)))
    if args.genomes is not None:
        write_genomes(genomes, rows, args.genomes)
    write_census(rows, out)
    labelled = sum(bool(r["labels"]) for r in rows)
    print(f"wrote {out}: {len(rows)} runs{note}, {labelled} with at least one label", file=sys.stderr)
    outside = sum(Path(r["genome_file"]).parts[0] == os.pardir for r in rows)
    if outside:
        print(f"note: {outside} rows' genome_file lie outside {out_dir}; the app and --exhibits open a "
              f"census's genomes only beside its table (write it into the sweep folder, or give --genomes "
              f"FILE beside it)", file=sys.stderr)
    if planned is not None:
        written = write_planned(planned, args.exhibits)
        print(f"wrote {len(written)} exhibits into {args.exhibits}", file=sys.stderr)
    if args.findings is not None:
        from selfcause.census import read_census
        from selfcause.census.report import findings
        from selfcause.core.atomic import write_text_atomic

        write_text_atomic(args.findings, findings(read_census(out)))
        print(f"wrote {args.findings}", file=sys.stderr)
    if damaged:
        raise SystemExit(1)


def _recomputed(args, ancestors, out_dir) -> tuple[list, list, str]:
    """The rows of --recompute's table measured again; genome files are rewritten relative to --out."""
    from selfcause.census.recompute import recompute_rows
    from selfcause.core.paths import absolute

    if args.runs:
        raise UsageError("--recompute: give the table alone, without run folders")
    table = absolute(args.recompute)
    if not table.is_file():
        raise UsageError(f"--recompute: {args.recompute}: no such file")
    rows, genomes, same = recompute_rows(table, ancestors)
    for i, row in enumerate(rows):
        if args.genomes is not None:
            row["genome_file"], row["genome_index"] = os.path.relpath(absolute(args.genomes), out_dir), i
        else:
            row["genome_file"] = os.path.relpath(table.parent / row["genome_file"], out_dir)
    kept = f"{same} of {len(rows)} keeping every column they had"
    return rows, genomes, f" recomputed from {args.recompute}, {kept}"
