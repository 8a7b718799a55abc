"""``selfcause study FILE.toml --plan``: what each cell would run, reuse and find done; nothing runs."""

from __future__ import annotations

from selfcause.study.cells import CellRuns, check_design, expand, needs, run_finished, study_folders
from selfcause.study.design import CellSpec, StudyDesign


def study_plan(design: StudyDesign, runs_dir=None, reuse_dir=None) -> list[str]:
    """One line per cell: its runs, how many are reused, done and to run, or what it waits for."""
    check_design(design)
    runs_dir, sweeps = study_folders(design, runs_dir, reuse_dir)
    sources: dict[str, CellRuns] = {}
    lines, total = [], [0, 0, 0]
    for cell in _in_dependency_order(design):
        need = needs(cell)
        if need is not None and need not in sources:
            lines.append(f"cell {cell.key} ({cell.label}): waits for {need}")
            continue
        parts = expand(design, cell, runs_dir, sources, sweeps)
        for part in parts:
            runs = len(part.runs)
            reused = sum(r.reused for r in part.runs)
            done = sum(run_finished(r) for r in part.runs) - reused
            lines.append(f"cell {part.key} ({part.label}): {runs} runs, {reused} reused, {done} done, "
                         f"{runs - reused - done} to run")
            total = [total[0] + reused, total[1] + done, total[2] + runs - reused - done]
        if cell.from_cell is None and all(run_finished(r) for p in parts for r in p.runs):
            sources[cell.key] = parts[0]
    lines.append(f"in all: {total[0]} reused, {total[1]} done, {total[2]} to run (more wait for other cells)")
    return lines


def _in_dependency_order(design: StudyDesign) -> list[CellSpec]:
    order, seen = [], set()

    def visit(cell):
        if cell.key in seen:
            return
        if needs(cell):
            visit(design.cell(needs(cell)))
        seen.add(cell.key)
        order.append(cell)

    for cell in design.cells:
        visit(cell)
    return order
