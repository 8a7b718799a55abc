"""A study's run found already finished in a ``reuse`` sweep, with the very settings: used where it is."""

from __future__ import annotations

from pathlib import Path

from selfcause.sweeps.run import SweepRun, run_dir


def run_record(spec: SweepRun) -> dict:
    """The record a run of these settings writes into its checkpoint (what a reused run must equal)."""
    from selfcause.evolution.evolve import _prepare

    return _prepare(spec.config())[0]


def reused_folder(spec: SweepRun, sweeps: list[Path]) -> str | None:
    """A finished run folder with exactly these settings in one of the reuse sweeps, or None."""
    from selfcause.evolution.run_folder import read_checkpoint

    record = None
    for sweep in sweeps:
        folder = Path(run_dir(str(sweep), spec.name))
        if not (folder / "best.json").is_file():
            continue
        try:
            saved = read_checkpoint(folder)[0]
        except (OSError, ValueError):
            continue
        record = record or run_record(spec)
        if saved == record:
            return str(folder)
    return None
