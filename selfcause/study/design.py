"""A study's design: a TOML file of cells (each a set of evolve runs) and the hypotheses they test.

    >>> from selfcause.study.design import load_design
    >>> design = load_design("data/studies/why-not-avoid/study.toml")
    >>> [cell.key for cell in design.cells][:3]

The file (evorobotpy's ``.ini`` files are the model: every setting of every run is written down)::

    [study]
    name = "why-not-avoid"                       # the study's folder under $SELFCAUSE_HOME/studies
    title = "Why does evolution use its interference instead of avoiding it?"
    reuse = ["census-main"]                      # sweeps under $SELFCAUSE_HOME/sweeps: their finished
                                                 # runs are used where a cell asks for the same run

    [defaults]                                   # every cell's settings, unless the cell says otherwise
    interference = "sigmoid"                     # none, sigmoid, squared, sinusoidal or custom (psi = ...)
    lam = 0.5
    duration = "paper"                           # or a number
    generations = 4000
    seeds = "1..10"                              # A..B or "A,B,C" or a list of integers
    from = "../../populations/ancestor.json"     # relative to this file; "random" for a random start
    mutation = 0.04
    optimizer = "microbial"                      # or "cmaes"

    [cells.sigmoid-lam0.8]                       # a cell: its key names its folder
    cell = "lam=0.8"                             # the design cell, as study.csv and the findings name it
    lam = 0.8
    hypotheses = ["H3"]

    [cells.g16000]                               # a cell that continues another's runs
    cell = "generations=16000"
    extends = "sigmoid-lam0.5"                   # each of its runs, copied and resumed ...
    generations = 16000                          # ... to this many generations in all

    [cells.descendants]                          # cells started from chosen runs of another cell
    cell = "ancestor={ancestor}"                 # one design cell per chosen ancestor
    from_cell = "ancestors"                      # their final populations ...
    choose = { by = "crossings_left", most = 2, fewest = 2 }   # ... chosen by this rule
    hypotheses = ["H2"]

    [hypotheses.H3]
    claim = "..."
    label = "avoids"                             # a census label, or a derived one (study_findings)
    condition = "sigmoid"
    baseline = ["sigmoid-lam0.5"]                # cell keys; "KEY:most" / "KEY:fewest" for chosen groups
    treatment = ["sigmoid-lam0.95"]

A ``choose`` rule picks, among the finished runs of ``from_cell``, the ``most`` runs with the highest
and the ``fewest`` with the lowest value of ``by`` (a field of the ancestor's orbit profile,
:class:`selfcause.analysis.strategies.MotorProfile`, of the run's best genome in the ancestral condition, none
with λ 0), ties broken by the lower seed. It is written before the runs it starts exist, so it cannot
be tuned to their results.

Every key is checked before anything runs (:mod:`selfcause.study.toml_values` reads the values); a bad one
is a :class:`selfcause.study.toml_values.StudyError` of one line naming the file, the line and the key.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from selfcause.core.params import INTERFERENCE_KINDS
from selfcause.study.toml_values import MAX_SEEDS, StudyError, Where

OPTIMIZERS = ("microbial", "cmaes")
PROFILE_FIELDS = ("below_threshold_left", "below_threshold_right", "crossings_left", "crossings_right")
"""What a ``choose`` rule can sort ancestors by (:class:`selfcause.analysis.strategies.MotorProfile`)."""
CELL_KEYS = frozenset({"cell", "hypotheses", "interference", "lam", "duration", "generations", "seeds",
                       "from", "mutation", "optimizer", "psi", "extends", "from_cell", "choose"})
DEFAULT_KEYS = CELL_KEYS - {"cell", "hypotheses", "extends", "from_cell", "choose"}
STUDY_KEYS = frozenset({"name", "title", "reuse"})
HYPOTHESIS_KEYS = frozenset({"claim", "kind", "label", "condition", "baseline", "treatment", "conditions",
                             "census"})
HYPOTHESIS_KINDS = ("compare", "mean")
MAX_CELLS = 200


@dataclass(frozen=True)
class Choose:
    """Pick ``most`` runs with the highest ``by`` and ``fewest`` with the lowest (ties: lower seed first)."""

    by: str
    most: int
    fewest: int


@dataclass(frozen=True)
class CellSpec:
    """One cell of the design: a set of evolve runs that differ only in their seed."""

    key: str
    label: str
    hypotheses: tuple[str, ...]
    interference: str
    lam: float
    duration: float | str
    generations: int
    seeds: tuple[int, ...]
    start: str | None
    """The start population's absolute path, or None for a random start."""
    mutation: float
    optimizer: str
    psi: str = ""
    extends: str | None = None
    from_cell: str | None = None
    choose: Choose | None = None

    def duration_of(self) -> float:
        from selfcause.sweeps.grid import PAPER_DURATION

        return PAPER_DURATION[self.interference] if self.duration == "paper" else float(self.duration)


@dataclass(frozen=True)
class Hypothesis:
    key: str
    claim: str
    kind: str
    """compare: a label's share in the treatment cells against the baseline cells; mean: H1's test."""
    label: str = ""
    condition: str = ""
    baseline: tuple[str, ...] = ()
    treatment: tuple[str, ...] = ()
    conditions: tuple[str, ...] = ()
    census: str | None = None
    """kind mean: a census table (absolute path) whose rows are counted beside the study's own."""


@dataclass(frozen=True)
class StudyDesign:
    """A study file, read and checked: its cells in the file's order and the hypotheses they test."""

    path: Path
    """The study file (absolute); a cell's relative ``from`` is read beside it."""
    name: str
    """The study's [study] name: its runs go to $SELFCAUSE_HOME/studies/NAME."""
    title: str
    reuse: tuple[str, ...]
    """Sweeps whose finished runs with the very settings are used instead of running them again."""
    cells: tuple[CellSpec, ...]
    hypotheses: tuple[Hypothesis, ...] = field(default=())

    def cell(self, key: str) -> CellSpec:
        return next(c for c in self.cells if c.key == key)


def _cell(where: Where, key: str, raw: dict, defaults: dict, base: Path) -> CellSpec:
    at = ("cells", key)
    where.slug(at, key)
    if not isinstance(raw, dict):
        raise where.error(at, "expected a table of settings")
    for name in raw:
        if name not in CELL_KEYS and isinstance(raw[name], dict):
            raise where.error(at, f"a dot in a cell's name makes a table in TOML; quote the name: "
                                  f"[cells.\"{key}.{name}\"]")
        if name not in CELL_KEYS:
            raise where.error((*at, name), f"unknown setting; expected one of {', '.join(sorted(CELL_KEYS))}")
    v = {**defaults, **raw}
    src = {name: (at if name in raw else ("defaults",)) for name in v}

    def place(name):
        return (*src.get(name, at), name)

    interference = where.text(place("interference"), v.get("interference", "none"), 20)
    if interference not in (*INTERFERENCE_KINDS, "custom"):
        raise where.error(place("interference"), f"unknown kind {interference!r}; choose from "
                                                 f"{', '.join(INTERFERENCE_KINDS)} or custom")
    psi = where.text(place("psi"), v.get("psi", ""), 400)
    if (interference == "custom") != bool(psi):
        raise where.error(place("psi"), "give psi with interference custom, and only with it")
    duration = v.get("duration", "paper")
    if duration == "paper":
        if interference == "custom":
            raise where.error(place("duration"), "the paper has no duration for a custom psi; give a number")
    else:
        duration = where.number(place("duration"), duration, 0.01, 10_000.0)
    optimizer = where.text(place("optimizer"), v.get("optimizer", "microbial"), 20)
    if optimizer not in OPTIMIZERS:
        raise where.error(place("optimizer"), f"expected one of {', '.join(OPTIMIZERS)}, got {optimizer!r}")
    choose = None
    if "choose" in raw:
        rule = raw["choose"]
        if not isinstance(rule, dict) or set(rule) - {"by", "most", "fewest"} or "by" not in rule:
            raise where.error((*at, "choose"), "expected { by = FIELD, most = N, fewest = N }")
        if rule["by"] not in PROFILE_FIELDS:
            raise where.error((*at, "choose"), f"by: expected one of {', '.join(PROFILE_FIELDS)}, "
                                               f"got {str(rule['by'])[:40]!r}")
        choose = Choose(rule["by"], where.integer((*at, "choose"), rule.get("most", 0), 0, MAX_SEEDS),
                        where.integer((*at, "choose"), rule.get("fewest", 0), 0, MAX_SEEDS))
        if choose.most + choose.fewest == 0:
            raise where.error((*at, "choose"), "choose at least one run (most or fewest)")
    from_cell = where.slug((*at, "from_cell"), raw["from_cell"]) if "from_cell" in raw else None
    if (from_cell is None) != (choose is None):
        raise where.error((*at, "from_cell" if from_cell is None else "choose"),
                          "from_cell and choose go together")
    extends = where.slug((*at, "extends"), raw["extends"]) if "extends" in raw else None
    if extends and from_cell:
        raise where.error((*at, "extends"), "a cell either extends another's runs or starts from them")
    if extends and set(raw) - {"cell", "hypotheses", "extends", "generations"}:
        other = sorted(set(raw) - {"cell", "hypotheses", "extends", "generations"})[0]
        raise where.error((*at, other), "a cell that extends another takes its settings; give only "
                                        "cell, hypotheses and generations")
    label = where.text((*at, "cell"), raw.get("cell", key), 80)
    if from_cell and "{ancestor}" not in label:
        raise where.error((*at, "cell"), "a cell started from chosen runs names each by {ancestor}, "
                                         "e.g. 'ancestor={ancestor}'")
    start = None if from_cell else where.start(place("from"), v.get("from", "random"), base)
    return CellSpec(
        key=key, label=label, hypotheses=where.names((*at, "hypotheses"), raw.get("hypotheses", [])),
        interference=interference, lam=where.number(place("lam"), v.get("lam", 0.0), 0.0, 1.0),
        duration=duration,
        generations=where.integer(place("generations"), v.get("generations", 100), 1, 1_000_000),
        seeds=where.seeds(place("seeds"), v.get("seeds", "1")),
        start=start, mutation=where.number(place("mutation"), v.get("mutation", 0.04), 1e-6, 1.0),
        optimizer=optimizer, psi=psi, extends=extends, from_cell=from_cell, choose=choose)


def _hypothesis(where: Where, key: str, raw, cells: dict, base: Path) -> Hypothesis:
    at = ("hypotheses", key)
    where.slug(at, key)
    if not isinstance(raw, dict):
        raise where.error(at, "expected a table")
    for name in raw:
        if name not in HYPOTHESIS_KEYS:
            raise where.error((*at, name), f"unknown setting; expected one of "
                                           f"{', '.join(sorted(HYPOTHESIS_KEYS))}")
    kind = raw.get("kind", "compare")
    if kind not in HYPOTHESIS_KINDS:
        raise where.error((*at, "kind"), f"expected one of {', '.join(HYPOTHESIS_KINDS)}, got {kind!r}")
    claim = where.text((*at, "claim"), raw.get("claim", ""), 400)
    if kind == "mean":
        census = None
        if "census" in raw:
            census = str((base / where.text((*at, "census"), raw["census"], 1000)).resolve())
            if not Path(census).is_file():
                raise where.error((*at, "census"), f"{raw['census']}: no such file (relative to {base})")
        return Hypothesis(key, claim, kind, conditions=where.names((*at, "conditions"),
                                                                   raw.get("conditions", [])), census=census)
    for name in ("label", "baseline", "treatment"):
        if name not in raw:
            raise where.error(at, f"a compare hypothesis needs {name}")
    groups = {}
    for name in ("baseline", "treatment"):
        groups[name] = where.names((*at, name), raw[name])
        for selector in groups[name]:
            cell, _, group = selector.partition(":")
            if cell not in cells or (group and group not in ("most", "fewest")) \
                    or (group and cells[cell].choose is None):
                raise where.error((*at, name), f"{selector!r} is not a cell (KEY, or KEY:most / KEY:fewest "
                                               f"of a cell with a choose rule)")
    return Hypothesis(key, claim, kind, label=where.text((*at, "label"), raw["label"], 60),
                      condition=where.text((*at, "condition"), raw.get("condition", ""), 60),
                      baseline=groups["baseline"], treatment=groups["treatment"])


def _check_links(where: Where, cells: dict) -> None:
    for cell in cells.values():
        for name in ("extends", "from_cell"):
            target = getattr(cell, name)
            if target is not None and target not in cells:
                raise where.error(("cells", cell.key, name), f"no cell {target!r} in this study")
    for cell in cells.values():
        if cell.from_cell is not None and cells[cell.from_cell].from_cell is not None:
            raise where.error(("cells", cell.key, "from_cell"), "choose among a cell of fixed runs, not "
                                                                "among chosen runs' descendants")
    for cell in cells.values():  # no cell may depend on itself, through any chain
        seen, current = {cell.key}, cell
        while (nxt := current.extends or current.from_cell) is not None:
            if nxt in seen:
                raise where.error(("cells", cell.key), "its cells depend on each other in a circle")
            seen.add(nxt)
            current = cells[nxt]


def _resolve_extensions(where: Where, cells: dict) -> dict:
    """Cells that extend another take its settings (all but the generations, which must be more)."""
    from dataclasses import replace

    def resolved(key):
        cell = cells[key]
        if cell.extends is None:
            return cell
        source = resolved(cell.extends)
        if source.from_cell is not None:
            raise where.error(("cells", key, "extends"), "extend a cell of fixed runs, not one started "
                                                         "from chosen runs")
        if cell.generations <= source.generations:
            raise where.error(("cells", key, "generations"), f"an extension runs more generations than "
                                                             f"{source.key}'s {source.generations}")
        return replace(source, key=cell.key, label=cell.label, hypotheses=cell.hypotheses,
                       generations=cell.generations, extends=cell.extends)

    return {key: resolved(key) for key in cells}


def load_design(path: str | os.PathLike) -> StudyDesign:
    """The checked design of a study file (a :class:`StudyError` of one line for anything wrong)."""
    path = Path(os.fsdecode(path))
    try:
        if not path.is_file():
            raise StudyError(f"{path}: no such file")
        if path.stat().st_size > 1_000_000:
            raise StudyError(f"{path}: a study file is at most 1 MB")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise StudyError(f"{path}: cannot read it ({exc})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyError(f"{path.name}: not TOML: {exc}") from None
    where = Where(path, text)
    for table in data:
        if table not in ("study", "defaults", "cells", "hypotheses"):
            raise where.error((table,), "unknown table; expected study, defaults, cells and hypotheses")
    study = data.get("study", {})
    for name in study:
        if name not in STUDY_KEYS:
            raise where.error(("study", name), f"unknown setting; expected one of "
                                               f"{', '.join(sorted(STUDY_KEYS))}")
    name = where.slug(("study", "name"), study.get("name", path.stem))
    defaults = data.get("defaults", {})
    for key in defaults:
        if key not in DEFAULT_KEYS:
            raise where.error(("defaults", key), f"unknown setting; expected one of "
                                                 f"{', '.join(sorted(DEFAULT_KEYS))}")
    raw_cells = data.get("cells", {})
    if not isinstance(raw_cells, dict) or not raw_cells:
        raise where.error(("cells",), "give at least one cell ([cells.NAME])")
    if len(raw_cells) > MAX_CELLS:
        raise where.error(("cells",), f"at most {MAX_CELLS} cells")
    cells = {key: _cell(where, key, raw, defaults, path.parent) for key, raw in raw_cells.items()}
    _check_links(where, cells)
    cells = _resolve_extensions(where, cells)
    reuse = tuple(where.slug(("study", "reuse"), r) for r in where.names(("study", "reuse"),
                                                                         study.get("reuse", [])))
    hypotheses = tuple(_hypothesis(where, key, raw, cells, path.parent)
                       for key, raw in data.get("hypotheses", {}).items())
    labels = [(c.label, c.interference) for c in cells.values()]
    if len(set(labels)) != len(labels):
        raise where.error(("cells",), "two cells of one interference have the same cell name")
    return StudyDesign(path, name, where.text(("study", "title"), study.get("title", name)), reuse,
                       tuple(cells.values()), hypotheses)
