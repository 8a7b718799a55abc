"""Runs that draw themselves, for notebooks: ``run.plot()``, ``run.plot_timeseries()``.

    >>> from selfcause import load_genome, simulate
    >>> run = simulate(load_genome("data/populations/ancestor.json"), "clock", duration=50)
    >>> run.plot()                # the trajectories in the arena, a plotly Figure
    >>> run.plot_timeseries(11)   # light 12's sensors, motors and neurons

A layer above the model and the figures: the model's :class:`~selfcause.model.sim.Trajectories` knows
nothing of plotly, and the figures know nothing of how a run is made. ``selfcause.simulate`` is
this module's :func:`simulate`, which returns a :class:`Run`.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from selfcause.figures.arena import arena_figure
from selfcause.figures.series import timeseries_figure
from selfcause.genomes.types import Genome
from selfcause.model import sim
from selfcause.model.conditions import Condition

__all__ = ["Run", "simulate", "trace"]


class Run(sim.Trajectories):
    """A :class:`~selfcause.model.sim.Trajectories` with plot methods returning plotly Figures."""

    @classmethod
    def of(cls, run: sim.Trajectories) -> Run:
        """The same run as a Run: its arrays are shared, not copied."""
        return cls(*(getattr(run, f.name) for f in fields(run)))

    def plot(self, **options):
        """The trajectories in the arena, a plotly Figure (:func:`selfcause.figures.arena_figure`)."""
        return arena_figure(self, **options)

    def plot_timeseries(self, light: int = 0, genome: Genome | None = None, **options):
        """One light's sensors, motors and neurons: a plotly Figure (figures.timeseries_figure).

        light is the index of the light in this run (0 for the first; clock light h is h - 1);
        give the genome to see the neurons' outputs σ(y + β) rather than their states y.
        """
        if isinstance(light, bool) or not isinstance(light, (int, np.integer)) \
                or not 0 <= light < len(self.lights):
            raise ValueError(f"light: expected an index 0..{len(self.lights) - 1}, got {light!r}")
        return timeseries_figure(self, int(light), genome=genome, **options)


def simulate(genome: Genome, lights="clock", condition: Condition | None = None, *,
             record_every: int = 1, **overrides) -> Run:
    """:func:`selfcause.model.sim.simulate` (one genome on each light, every variable recorded), as a Run."""
    return Run.of(sim.simulate(genome, lights, condition, record_every=record_every, **overrides))


def trace(genome: Genome, lights="clock", condition: Condition | None = None, *, record_every: int = 10,
          **overrides) -> Run:
    """:func:`selfcause.model.sim.trace` (the fast, thin simulate: paths and motors), as a Run."""
    return Run.of(sim.trace(genome, lights, condition, record_every=record_every, **overrides))
